//! `slosh-ecs sweep`: the product of the axes run as cases, their metrics in `sweep.csv`
//! (the same to the bit however many jobs run them), the response plot, a rerun that runs
//! nothing, and bad axes refused with exit code 2 before any case runs.

mod common;

use std::path::Path;
use std::process::Command;

fn sweep(out: &Path, jobs: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_slosh-ecs"))
        .args(["sweep", "scenes/linear_sway.ron"])
        .args(["--over", "motion.frequency=0.9w1:1.1w1:2"])
        .args(["--over", "motion.amplitude=0.004,0.008"])
        .args([
            "--set",
            "fluid.spacing=0.04",
            "--set",
            "scheme.time_step=6e-4",
        ])
        .args(["--duration", "0.6", "--jobs", jobs, "--threads", "2"])
        .arg("--out")
        .arg(out)
        .current_dir(common::root())
        .output()
        .unwrap()
}

fn metric_columns(csv: &str) -> Vec<Vec<String>> {
    csv.lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            // case, two axes, status, wall_s, diagnosis, then the metrics.
            f.iter()
                .enumerate()
                .filter(|(k, _)| *k != 4)
                .map(|(_, v)| v.to_string())
                .collect()
        })
        .collect()
}

#[test]
fn a_sweep_runs_every_case_and_resumes_without_rerunning() {
    let dir = std::env::temp_dir().join(format!("slosh-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (two, one) = (dir.join("two"), dir.join("one"));
    let first = sweep(&two, "2");
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let csv = std::fs::read_to_string(two.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(
        lines[0].starts_with("case,motion.frequency,motion.amplitude,status,wall_s,diagnosis,")
    );
    assert!(lines[0].contains("left.amplitude") && lines[0].contains("left.frequency"));
    for line in &lines[1..] {
        assert_eq!(line.split(',').nth(3), Some("0"), "{line}");
    }
    // ω₁ = 2.974 rad/s for D = 0.3 m: 0.9 ω₁ and 1.1 ω₁.
    assert!(lines[1].starts_with("case_000,2.676"), "{}", lines[1]);
    assert!(lines[2].starts_with("case_001,3.271"), "{}", lines[2]);
    for k in 0..4 {
        assert!(two.join("runs").join(format!("case_00{k}.mcap")).exists());
    }
    assert!(std::fs::metadata(two.join("response.png")).unwrap().len() > 1000);

    // A rerun runs no case and keeps the table.
    let again = sweep(&two, "2");
    assert!(again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("0 to run"));
    assert_eq!(
        metric_columns(&std::fs::read_to_string(two.join("sweep.csv")).unwrap()),
        metric_columns(&csv)
    );
    // One job at a time, on two threads each: the same metrics to the last digit.
    let single = sweep(&one, "1");
    assert!(single.status.success());
    assert_eq!(
        metric_columns(&std::fs::read_to_string(one.join("sweep.csv")).unwrap()),
        metric_columns(&csv)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_axes_are_refused_before_any_case_runs() {
    let dir = std::env::temp_dir().join(format!("slosh-sweep-bad-{}", std::process::id()));
    for over in [
        "motion.frequency",
        "motion.frequency=1:2:0",
        "motion.amplitude=abc",
        "fluid.spacing=-1,0.02",
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_slosh-ecs"))
            .args(["sweep", "scenes/linear_sway.ron", "--over", over])
            .arg("--out")
            .arg(&dir)
            .current_dir(common::root())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{over}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{over}: {stderr}");
        assert!(!dir.join("runs").exists(), "{over}: a case ran");
    }
}
