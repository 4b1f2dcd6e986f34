//! `slosh-ecs export RUN.mcap --topic /probes/left --csv [--output FILE]`: one JSON topic
//! (a probe, `/stats`) as CSV, one row per message, for spreadsheets and Python.

use crate::output::csv;
use std::io::Write;
use std::path::Path;

/// Writes the topic's messages as CSV to `output` (stdout if `None`); returns the exit code.
pub fn export(path: &Path, topic: &str, output: Option<&Path>) -> i32 {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {}: cannot read: {e}", path.display());
            return 2;
        }
    };
    let stream = match mcap::MessageStream::new(&bytes) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {}: not an MCAP file: {e}", path.display());
            return 2;
        }
    };
    let mut header: Option<Vec<String>> = None;
    let mut rows = String::new();
    // A file cut short (a killed run) is read up to the damage: what precedes it is
    // exported, and the damage reported.
    let mut damage = None;
    for message in stream {
        let m = match message {
            Ok(m) => m,
            Err(e) => {
                if let Some(why) = super::unsupported_compression(path, &e) {
                    eprintln!("error: {why}");
                    return 2;
                }
                damage = Some(e);
                break;
            }
        };
        if m.channel.topic != topic {
            continue;
        }
        if m.channel.message_encoding != "json" {
            eprintln!(
                "error: {topic} is encoded as `{}`; export writes JSON topics (probes, /stats)",
                m.channel.message_encoding
            );
            return 2;
        }
        let value: serde_json::Value = match serde_json::from_slice(&m.data) {
            Ok(v) => v,
            Err(e) => {
                eprintln!("error: {topic}: undecodable message: {e}");
                return 1;
            }
        };
        let Some(obj) = value.as_object() else {
            continue;
        };
        let keys = header.get_or_insert_with(|| obj.keys().cloned().collect());
        let time = (m.log_time as f64 * 1e-9).to_string();
        let cells = keys.iter().map(|k| match obj.get(k) {
            None => String::new(),
            Some(serde_json::Value::String(s)) => s.clone(),
            Some(v) => v.to_string(),
        });
        csv::push_record(&mut rows, std::iter::once(time).chain(cells));
    }
    let Some(keys) = header else {
        return match damage {
            Some(e) => {
                eprintln!(
                    "error: {}: damaged before any message on topic `{topic}` ({e})",
                    path.display()
                );
                1
            }
            None => {
                eprintln!("error: {}: no messages on topic `{topic}`", path.display());
                2
            }
        };
    };
    let mut text = String::new();
    csv::push_record(
        &mut text,
        std::iter::once("log_time").chain(keys.iter().map(String::as_str)),
    );
    text.push_str(&rows);
    let written = match output {
        Some(p) => std::fs::write(p, text),
        None => std::io::stdout().write_all(text.as_bytes()),
    };
    if let Err(e) = written {
        eprintln!("error: writing the CSV: {e}");
        return 1;
    }
    match damage {
        Some(e) => {
            eprintln!(
                "error: {}: damaged after the exported messages ({e}); the CSV holds what precedes it",
                path.display()
            );
            1
        }
        None => 0,
    }
}
