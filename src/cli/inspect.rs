//! `slosh-ecs inspect RUN.mcap`: channels, message counts, time span and run metadata.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// Prints a summary of an MCAP file; returns the exit code.
pub fn inspect(path: &Path) -> i32 {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {}: cannot read: {e}", path.display());
            return 2;
        }
    };
    let mut counts: BTreeMap<String, (String, u64, u64, u64)> = BTreeMap::new();
    let stream = match mcap::MessageStream::new(&bytes) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {}: not an MCAP file: {e}", path.display());
            return 2;
        }
    };
    let mut damaged = None;
    for message in stream {
        match message {
            Ok(m) => {
                let schema = m
                    .channel
                    .schema
                    .as_ref()
                    .map_or_else(String::new, |s| s.name.clone());
                let entry =
                    counts
                        .entry(m.channel.topic.clone())
                        .or_insert((schema, 0, u64::MAX, 0));
                entry.1 += 1;
                entry.2 = entry.2.min(m.log_time);
                entry.3 = entry.3.max(m.log_time);
            }
            Err(e) => {
                if let Some(why) = super::unsupported_compression(path, &e) {
                    eprintln!("error: {why}");
                    return 2;
                }
                damaged = Some(e.to_string());
                break;
            }
        }
    }
    let mut out = String::new();
    let _ = writeln!(out, "{}", path.display());
    let _ = writeln!(
        out,
        "{:<24} {:<24} {:>9} {:>12} {:>12}",
        "topic", "schema", "messages", "first [s]", "last [s]"
    );
    let (mut first, mut last) = (u64::MAX, 0);
    for (topic, (schema, n, t0, t1)) in &counts {
        let _ = writeln!(
            out,
            "{topic:<24} {schema:<24} {n:>9} {:>12.4} {:>12.4}",
            *t0 as f64 * 1e-9,
            *t1 as f64 * 1e-9
        );
        first = first.min(*t0);
        last = last.max(*t1);
    }
    if !counts.is_empty() {
        let _ = writeln!(
            out,
            "time span: {:.4} s to {:.4} s (simulated time)",
            first as f64 * 1e-9,
            last as f64 * 1e-9
        );
    }
    match mcap::Summary::read(&bytes) {
        Ok(Some(summary)) => {
            for index in &summary.metadata_indexes {
                if let Ok(meta) = mcap::read::metadata(&bytes, index) {
                    let _ = writeln!(out, "metadata `{}`:", meta.name);
                    for (k, v) in &meta.metadata {
                        if v.contains('\n') {
                            let _ = writeln!(out, "  {k}:");
                            for line in v.lines() {
                                let _ = writeln!(out, "    {line}");
                            }
                        } else {
                            let _ = writeln!(out, "  {k}: {v}");
                        }
                    }
                }
            }
        }
        _ => {
            let _ = writeln!(
                out,
                "no summary section: the file was not closed (repair it with `mcap recover`)"
            );
        }
    }
    if let Some(e) = damaged {
        let _ = writeln!(
            out,
            "the file ends in a damaged record after the messages above: {e}"
        );
    }
    // A closed pipe (`| head`) is not an error worth a message.
    let _ = std::io::stdout().write_all(out.as_bytes());
    0
}
