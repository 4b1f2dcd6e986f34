//! CSV as RFC 4180 writes it, for every table the engine writes (`export --csv`, the
//! studies' tables, the validation figures' data): comma-separated, one record per line, a
//! field quoted (with its quotes doubled) only when it holds a comma, a quote or a line
//! break, so that labels such as "global APD (u_max, β = 0.05)" stay one column.

use std::borrow::Cow;
use std::io::Write;
use std::path::Path;

/// One field, quoted if it must be.
pub fn field(s: &str) -> Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        Cow::Owned(format!("\"{}\"", s.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(s)
    }
}

/// Appends one record (its fields quoted where needed) and its line break to `out`.
pub fn push_record<S: AsRef<str>>(out: &mut String, fields: impl IntoIterator<Item = S>) {
    for (k, f) in fields.into_iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        out.push_str(&field(f.as_ref()));
    }
    out.push('\n');
}

/// The fields of one record as [`push_record`] writes it (a record on one line: quoted
/// fields with doubled quotes, commas inside quotes kept).
pub fn parse_record(line: &str) -> Vec<String> {
    let (mut fields, mut current, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                current.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut current)),
            (c, _) => current.push(c),
        }
    }
    fields.push(current);
    fields
}

/// Writes a CSV file: the header record, then the rows.
pub fn write(path: &Path, header: &[&str], rows: &[Vec<String>]) -> std::io::Result<()> {
    let mut text = String::new();
    push_record(&mut text, header);
    for r in rows {
        push_record(&mut text, r);
    }
    let mut f = std::fs::File::create(path)?;
    f.write_all(text.as_bytes())?;
    f.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_as_written() {
        let fields = ["plain", "a, b", "say \"hi\"", ""];
        let mut out = String::new();
        push_record(&mut out, fields);
        assert_eq!(parse_record(out.trim_end()), fields);
    }

    #[test]
    fn quotes_only_fields_that_need_it() {
        let mut out = String::new();
        push_record(&mut out, ["plain", "a, b", "say \"hi\"", "1.5"]);
        assert_eq!(out, "plain,\"a, b\",\"say \"\"hi\"\"\",1.5\n");
    }

    #[test]
    fn writes_header_then_rows() {
        let dir = std::env::temp_dir().join(format!("slosh-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        let rows = vec![vec!["x".to_string(), "1".to_string()]];
        write(&path, &["name", "value"], &rows).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "name,value\nx,1\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
