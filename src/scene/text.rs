//! Finding a field in RON text by its path, and replacing its value: the basis of `--set`
//! overrides and of the positions in error messages.
//!
//! Paths are dot-separated field names with list indices, e.g. `fluid.spacing`,
//! `motion.amplitude` (through the `Some(Sway(...))` wrappers) or `probes[0].x`.

use std::ops::Range;

/// One step of a field path.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Step {
    Field(String),
    Index(usize),
}

fn parse_path(path: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() && steps.is_empty() {
            return Err(format!("empty field name in path `{path}`"));
        }
        if !name.is_empty() {
            if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!("`{name}` is not a field name in path `{path}`"));
            }
            steps.push(Step::Field(name.to_string()));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let close = stripped
                .find(']')
                .ok_or_else(|| format!("missing `]` in path `{path}`"))?;
            let index = stripped[..close].parse::<usize>().map_err(|_| {
                format!(
                    "`{}` is not a list index in path `{path}`",
                    &stripped[..close]
                )
            })?;
            steps.push(Step::Index(index));
            rest = &stripped[close + 1..];
        }
        if !rest.is_empty() {
            return Err(format!("unexpected `{rest}` in path `{path}`"));
        }
    }
    Ok(steps)
}

/// A lexical token of RON that matters for locating values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tok {
    Open,
    Close,
    Comma,
    Colon,
    Ident,
    Other,
}

/// Tokens with their byte ranges, comments and whitespace dropped.
fn tokens(text: &str) -> Vec<(Tok, Range<usize>)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            let mut depth = 1;
            i += 2;
            while i < b.len() && depth > 0 {
                if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                    depth -= 1;
                    i += 2;
                } else {
                    i += 1;
                }
            }
        } else if c == b'"' {
            let start = i;
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                i += 1;
            }
            i = (i + 1).min(b.len());
            out.push((Tok::Other, start..i));
        } else if c == b'(' || c == b'[' || c == b'{' {
            out.push((Tok::Open, i..i + 1));
            i += 1;
        } else if c == b')' || c == b']' || c == b'}' {
            out.push((Tok::Close, i..i + 1));
            i += 1;
        } else if c == b',' {
            out.push((Tok::Comma, i..i + 1));
            i += 1;
        } else if c == b':' {
            out.push((Tok::Colon, i..i + 1));
            i += 1;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((Tok::Ident, start..i));
        } else {
            let start = i;
            while i < b.len()
                && !b[i].is_ascii_whitespace()
                && !b"()[]{},:\"".contains(&b[i])
                && (b[i] != b'/' || !matches!(b.get(i + 1), Some(b'/') | Some(b'*')))
            {
                i += 1;
            }
            out.push((Tok::Other, start..i.max(start + 1)));
        }
    }
    out
}

/// Where a path points in the text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// The byte range of the field's value.
    Value(Range<usize>),
    /// The field is absent from its struct; a `name: value,` entry would go at this offset.
    Missing {
        /// Byte offset for the insertion.
        insert_at: usize,
        /// The missing field's name.
        name: String,
    },
}

/// Finds the value of `path` in RON `text`. Errors say which part of the path is not there.
pub fn locate(text: &str, path: &str) -> Result<Location, String> {
    let steps = parse_path(path)?;
    let toks = tokens(text);
    // The token range of the value now searched: the whole document to start with.
    let mut lo = 0;
    let mut hi = toks.len();
    for (k, step) in steps.iter().enumerate() {
        let last = k + 1 == steps.len();
        match step {
            Step::Field(name) => match find_field(text, &toks[lo..hi], name) {
                FieldSearch::Found(a, b) => {
                    lo += a;
                    hi = lo + (b - a);
                }
                FieldSearch::Missing(insert_at) if last => {
                    return Ok(Location::Missing {
                        insert_at,
                        name: name.clone(),
                    });
                }
                FieldSearch::Missing(_) | FieldSearch::NotAStruct => {
                    let done = path_prefix(&steps[..=k]);
                    return Err(format!(
                        "`{done}` is not in the scene; set its enclosing value whole"
                    ));
                }
            },
            Step::Index(index) => match find_element(&toks[lo..hi], *index) {
                Some((a, b)) => {
                    lo += a;
                    hi = lo + (b - a);
                }
                None => {
                    let done = path_prefix(&steps[..=k]);
                    return Err(format!(
                        "`{done}` is not in the scene (no such list element)"
                    ));
                }
            },
        }
    }
    if lo >= hi {
        return Err(format!("`{path}` has no value in the scene"));
    }
    Ok(Location::Value(toks[lo].1.start..toks[hi - 1].1.end))
}

fn path_prefix(steps: &[Step]) -> String {
    let mut s = String::new();
    for st in steps {
        match st {
            Step::Field(n) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(n);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

enum FieldSearch {
    /// Token range of the value.
    Found(usize, usize),
    /// Absent: byte offset where it would be inserted.
    Missing(usize),
    /// The value holds no struct.
    NotAStruct,
}

/// Searches a value's tokens for the struct fields at the shallowest nesting that has any
/// (this looks through wrappers such as `Some(Sway( ... ))`), and returns `name`'s value.
fn find_field(text: &str, toks: &[(Tok, Range<usize>)], name: &str) -> FieldSearch {
    let mut depth = 0i32;
    let mut best_depth = i32::MAX;
    let mut found = None;
    let mut first_key_at = None;
    let mut innermost_open: Option<(i32, usize)> = None;
    for (k, (tok, range)) in toks.iter().enumerate() {
        match tok {
            Tok::Open => {
                depth += 1;
                if innermost_open.is_none_or(|(d, _)| depth > d) && best_depth == i32::MAX {
                    innermost_open = Some((depth, range.end));
                }
            }
            Tok::Close => depth -= 1,
            Tok::Ident if toks.get(k + 1).is_some_and(|t| t.0 == Tok::Colon) && depth >= 1 => {
                if depth < best_depth {
                    best_depth = depth;
                    found = None;
                    first_key_at = Some(range.start);
                }
                if depth == best_depth && found.is_none() && &text[range.clone()] == name {
                    found = Some(k);
                }
            }
            _ => {}
        }
    }
    if let Some(k) = found {
        let start = k + 2;
        let end = value_end(toks, start);
        return FieldSearch::Found(start, end);
    }
    if let Some(at) = first_key_at {
        return FieldSearch::Missing(at);
    }
    // An empty struct `Name()` or `()`: insert after its innermost opening bracket.
    match innermost_open {
        Some((_, at)) => FieldSearch::Missing(at),
        None => FieldSearch::NotAStruct,
    }
}

/// The token index one past the value starting at `start`: the next comma or closing
/// bracket at the value's own nesting level.
fn value_end(toks: &[(Tok, Range<usize>)], start: usize) -> usize {
    let mut depth = 0i32;
    let mut k = start;
    while k < toks.len() {
        match toks[k].0 {
            Tok::Open => depth += 1,
            Tok::Close => {
                if depth == 0 {
                    return k;
                }
                depth -= 1;
            }
            Tok::Comma if depth == 0 => return k,
            _ => {}
        }
        k += 1;
    }
    k
}

/// The token range of element `index` of the first list in `toks`.
fn find_element(toks: &[(Tok, Range<usize>)], index: usize) -> Option<(usize, usize)> {
    let open = toks.iter().position(|t| t.0 == Tok::Open)?;
    let mut k = open + 1;
    let mut element = 0;
    while k < toks.len() && toks[k].0 != Tok::Close {
        let end = value_end(toks, k);
        if end == k {
            return None;
        }
        if element == index {
            return Some((k, end));
        }
        element += 1;
        k = end;
        if k < toks.len() && toks[k].0 == Tok::Comma {
            k += 1;
        }
    }
    None
}

/// The fields of the outermost struct of `text`, `( name: value, ... )` (an optional
/// struct name before the parenthesis), each with the byte range of its value, in order.
pub fn top_level_fields(text: &str) -> Result<Vec<(String, Range<usize>)>, String> {
    let toks = tokens(text);
    let mut k = usize::from(toks.first().is_some_and(|t| t.0 == Tok::Ident));
    if toks.get(k).map(|t| t.0) != Some(Tok::Open) || &text[toks[k].1.clone()] != "(" {
        return Err("expected a struct `( field: value, ... )`".to_string());
    }
    k += 1;
    let mut fields = Vec::new();
    loop {
        match toks.get(k) {
            Some((Tok::Close, _)) if k + 1 == toks.len() => return Ok(fields),
            Some((Tok::Ident, name)) if toks.get(k + 1).map(|t| t.0) == Some(Tok::Colon) => {
                let name = text[name.clone()].to_string();
                let start = k + 2;
                let (mut end, mut depth) = (start, 0i32);
                while let Some((tok, _)) = toks.get(end) {
                    match tok {
                        Tok::Open => depth += 1,
                        Tok::Close if depth == 0 => break,
                        Tok::Close => depth -= 1,
                        Tok::Comma if depth == 0 => break,
                        _ => {}
                    }
                    end += 1;
                }
                if end == start || end >= toks.len() {
                    return Err(format!(
                        "field `{name}` has no value or the struct is not closed"
                    ));
                }
                fields.push((name, toks[start].1.start..toks[end - 1].1.end));
                k = end + usize::from(toks[end].0 == Tok::Comma);
            }
            _ => return Err("expected `field: value` or the closing `)`".to_string()),
        }
    }
}

/// Returns `text` with the value at `path` replaced by `value` (inserted if the field is
/// absent from its struct), and the byte range the new value occupies.
pub fn set_value(text: &str, path: &str, value: &str) -> Result<(String, Range<usize>), String> {
    match locate(text, path)? {
        Location::Value(range) => {
            let mut out = String::with_capacity(text.len() + value.len());
            out.push_str(&text[..range.start]);
            out.push_str(value);
            out.push_str(&text[range.end..]);
            Ok((out, range.start..range.start + value.len()))
        }
        Location::Missing { insert_at, name } => {
            let entry = format!("{name}: {value}, ");
            let mut out = String::with_capacity(text.len() + entry.len());
            out.push_str(&text[..insert_at]);
            out.push_str(&entry);
            out.push_str(&text[insert_at..]);
            let start = insert_at + name.len() + 2;
            Ok((out, start..start + value.len()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_level_fields_are_listed_with_their_value_ranges() {
        let text =
            "// a scheme\n(\n  viscosity: Some((alpha: 0.01, theta: 0.05)),\n  vxsph: None,\n)";
        let fields = top_level_fields(text).unwrap();
        let named: Vec<(&str, &str)> = fields
            .iter()
            .map(|(n, r)| (n.as_str(), &text[r.clone()]))
            .collect();
        assert_eq!(
            named,
            [
                ("viscosity", "Some((alpha: 0.01, theta: 0.05))"),
                ("vxsph", "None")
            ]
        );
        assert!(top_level_fields("Scheme(a: 1)").is_ok());
        assert!(top_level_fields("[1, 2]").is_err());
        assert!(top_level_fields("(a: 1").is_err());
        assert!(top_level_fields("(a 1)").is_err());
    }

    const SCENE: &str = r#"Scene( // a comment (with a paren
        tank: (length: 1.73, height: 1.05),
        motion: Some(Sway(amplitude: 0.08, frequency: 3.488)),
        probes: [(name: "left", x: -0.815), (name: "right", x: 0.815)],
        end_time: 1.0,
    )"#;

    fn value(path: &str) -> String {
        match locate(SCENE, path).unwrap() {
            Location::Value(r) => SCENE[r].to_string(),
            Location::Missing { .. } => panic!("missing"),
        }
    }

    #[test]
    fn finds_nested_values_through_wrappers_and_lists() {
        assert_eq!(value("tank.length"), "1.73");
        assert_eq!(value("motion.frequency"), "3.488");
        assert_eq!(value("probes[1].x"), "0.815");
        assert_eq!(value("probes[0].name"), "\"left\"");
        assert_eq!(value("end_time"), "1.0");
    }

    #[test]
    fn replaces_and_inserts() {
        let (t, _) = set_value(SCENE, "tank.height", "2.0").unwrap();
        assert!(t.contains("height: 2.0"));
        let (t, _) = set_value(SCENE, "motion.phase", "0.5").unwrap();
        assert!(t.contains("Sway(phase: 0.5, amplitude"));
        assert!(locate(SCENE, "fluid.spacing").is_err());
        assert!(locate(SCENE, "probes[2].x").is_err());
    }
}
