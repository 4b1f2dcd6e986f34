//! A second, independent implementation decodes every message: the official Python MCAP
//! readers (`mcap`, `mcap-protobuf-support`, `foxglove-schemas-protobuf` from PyPI),
//! installed into a virtual environment under target/ on first use.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

mod common;

/// The virtual environment's Python, set up once per test process and, under a lock file,
/// by one process at a time: two `pip install`s into one fresh environment collide, and
/// `cargo nextest` runs each test in a process of its own.
fn python_env() -> PathBuf {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON
        .get_or_init(|| {
            let target = common::root().join("target");
            std::fs::create_dir_all(&target).unwrap();
            let lock = std::fs::File::create(target.join("python-readers.lock")).unwrap();
            lock.lock().unwrap();
            install_readers()
        })
        .clone()
}

fn install_readers() -> PathBuf {
    let venv = common::root().join("target").join("python-readers");
    let python = venv.join("bin").join("python");
    if !python.exists() {
        let ok = Command::new("python3")
            .args(["-m", "venv", venv.to_str().unwrap()])
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "python3 -m venv failed");
    }
    let have = Command::new(&python)
        .args([
            "-c",
            "import mcap, mcap_protobuf, foxglove_schemas_protobuf",
        ])
        .status()
        .is_ok_and(|s| s.success());
    if !have {
        let ok = Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "mcap==1.6.0",
                "mcap-protobuf-support==0.6.0",
                "foxglove-schemas-protobuf==0.4.0",
            ])
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "pip install of the MCAP readers failed");
    }
    python
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn python_readers_decode_every_message() {
    let dir = common::temp_dir("python_readers");
    let file = dir.join("run.mcap");
    let (code, _, stderr) = common::slosh(&[
        "scenes/case1.ron",
        "--out",
        file.to_str().unwrap(),
        "--duration",
        "0.2",
        "--set",
        "fluid.spacing=0.03",
        "--set",
        "scheme.time_step=4e-4",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let out = Command::new(python_env())
        .arg(common::root().join("tests/python/read_mcap.py"))
        .arg(&file)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    for topic in ["/particles", "/tf", "/tank/walls", "/probes/left", "/stats"] {
        assert_eq!(report["counts"][topic], 3, "{topic}: {report}");
    }
    assert_eq!(report["points"], 580);
    let fields: Vec<String> = report["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f[0].as_str().unwrap().to_string())
        .collect();
    assert_eq!(
        fields,
        ["x", "y", "vx", "vy", "pressure", "density", "phase"]
    );
}

/// A file another tool wrote with lz4 chunks (the official Python writer here): this build
/// reads zstd and uncompressed chunks only, and says so in one line, exit code 2, instead of
/// calling the file damaged.
#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn lz4_chunks_from_another_writer_are_refused_in_one_line() {
    let dir = common::temp_dir("python_lz4");
    let file = dir.join("lz4.mcap");
    let script = r#"
import json, sys
from mcap.writer import Writer, CompressionType
with open(sys.argv[1], "wb") as f:
    w = Writer(f, compression=CompressionType.LZ4)
    w.start()
    schema = w.register_schema(name="stats", encoding="jsonschema", data=b'{"type":"object"}')
    channel = w.register_channel(topic="/stats", message_encoding="json", schema_id=schema)
    for i in range(10):
        data = json.dumps({"time": i * 0.1}).encode()
        w.add_message(channel_id=channel, log_time=i * 10**8, data=data, publish_time=i * 10**8)
    w.finish()
"#;
    let ok = Command::new(python_env())
        .args(["-c", script, file.to_str().unwrap()])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "the Python writer failed");
    let path = file.to_str().unwrap();
    for args in [
        vec!["inspect", path],
        vec!["export", path, "--topic", "/stats", "--csv"],
    ] {
        let (code, stdout, stderr) = common::slosh(&args);
        assert_eq!(code, 2, "{args:?}: {stdout}{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains("lz4.mcap")
                && stderr.contains("compressed with `lz4`")
                && stderr.contains("zstd"),
            "{args:?}: {stderr}"
        );
    }
}
