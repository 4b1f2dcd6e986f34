//! The command line: a run writes a readable MCAP file, `--set` overrides work, bad input
//! exits with code 2 and one line naming file, line and field.

use std::process::Command;

mod common;

use common::slosh as run;

#[test]
fn a_run_writes_a_readable_mcap_with_the_contract_topics() {
    let dir = common::temp_dir("cli_run");
    let file = dir.join("case1.mcap");
    let (code, stdout, stderr) = run(&[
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
    assert!(stdout.contains("steps"), "{stdout}");
    let bytes = std::fs::read(&file).unwrap();
    let mut counts = std::collections::BTreeMap::new();
    let mut last_time = 0;
    let mut particles_field = None;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
        assert!(m.log_time >= last_time || m.channel.topic != "/stats");
        if m.channel.topic == "/stats" {
            last_time = m.log_time;
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            particles_field = v["particles"].as_u64();
        }
        if m.channel.topic == "/probes/left" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            assert!(v["elevation"].as_f64().unwrap().is_finite());
        }
        if m.channel.topic == "/particles" {
            let schema = m.channel.schema.as_ref().unwrap();
            assert_eq!(schema.name, "foxglove.PointCloud");
            assert_eq!(schema.encoding, "protobuf");
        }
    }
    // 0.2 s at 11.11 Hz: outputs at t = 0, 0.09, 0.18.
    for topic in ["/particles", "/probes/left", "/stats", "/tf"] {
        assert_eq!(counts.get(topic), Some(&3), "{topic}: {counts:?}");
    }
    assert!(particles_field.unwrap() > 100);
    // inspect and export read it back.
    let (code, stdout, _) = run(&["inspect", file.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(stdout.contains("/probes/left") && stdout.contains("scene_path"));
    let (code, csv, _) = run(&[
        "export",
        file.to_str().unwrap(),
        "--topic",
        "/probes/left",
        "--csv",
    ]);
    assert_eq!(code, 0);
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(csv.lines().next().unwrap().contains("elevation"));
    // A file cut short is reported, not passed off as complete.
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let (code, _, stderr) = run(&["export", cut.to_str().unwrap(), "--topic", "/stats"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("damaged"), "{stderr}");
}

#[test]
fn set_overrides_change_the_scene() {
    let dir = common::temp_dir("cli_set");
    let file = dir.join("o.mcap");
    let (code, _, stderr) = run(&[
        "scenes/case1.ron",
        "--out",
        file.to_str().unwrap(),
        "--duration",
        "0",
        "--set",
        "fluid.spacing=0.05",
        "--set",
        "tank.length=1.0",
        "--set",
        "fluid.body.depth=0.2",
        "--set",
        "motion.amplitude=0.01",
        "--set",
        "motion.phase=0.5",
        "--set",
        "scheme.time_step=5e-4",
        "--set",
        "probes[0].x=-0.4",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    // 1.0 m / 0.05 m = 20 columns, 0.2 m / 0.05 m = 4 rows.
    assert!(stderr.contains("80 particles"), "{stderr}");
    let (_, stdout, _) = run(&["inspect", file.to_str().unwrap()]);
    assert!(stdout.contains("amplitude: 0.01"), "{stdout}");
    assert!(stdout.contains("phase: 0.5"), "{stdout}");
    assert!(stdout.contains("x: -0.4"), "{stdout}");
}

fn assert_bad(args: &[&str], expected: &[&str]) {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 2, "{args:?}: stdout {stdout} stderr {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: one line expected, got {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: `{e}` not in {stderr}");
    }
    assert!(!stderr.contains("panicked"));
}

#[test]
fn bad_scenes_exit_2_with_file_line_and_field() {
    let dir = common::root().join("tests").join("bad_scenes");
    let mut tried = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let expected_path = path.with_extension("expected");
            let expected = std::fs::read_to_string(&expected_path)
                .unwrap_or_else(|_| panic!("{} has no .expected file", path.display()));
            let parts: Vec<&str> = expected.lines().filter(|l| !l.is_empty()).collect();
            assert_bad(&[path.to_str().unwrap(), "--duration", "0"], &parts);
            tried += 1;
        }
    }
    assert!(tried >= 5);
}

#[test]
fn a_scheme_file_replaces_the_scheme_and_a_bad_one_exits_2_naming_it() {
    let dir = common::temp_dir("cli_scheme");
    let file = dir.join("low.mcap");
    let scheme = dir.join("diffusion.ron");
    std::fs::write(
        &scheme,
        "(density_correction: None, density_diffusion: Some((delta: 0.1)))",
    )
    .unwrap();
    let (code, _, stderr) = run(&[
        "scenes/hydrostatic.ron",
        "--scheme",
        scheme.to_str().unwrap(),
        "--set",
        "fluid.spacing=0.05",
        "--set",
        "scheme.time_step=7.5e-4",
        "--duration",
        "0.05",
        "--out",
        file.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("DensityDiffusionPlugin"), "{stderr}");
    assert!(!stderr.contains("ShepardFilterPlugin"), "{stderr}");
    let (_, stdout, _) = run(&["inspect", file.to_str().unwrap()]);
    assert!(
        stdout.contains(&format!("scheme_file: {}", scheme.display())),
        "{stdout}"
    );
    let bad = dir.join("bad_scheme.ron");
    std::fs::write(
        &bad,
        "(\n  viscosity: None,\n  density_diffusion: Some((delta: 3.0)),\n)\n",
    )
    .unwrap();
    let bad = bad.to_str().unwrap();
    assert_bad(
        &["scenes/case1.ron", "--scheme", bad, "--duration", "0"],
        &[
            &format!("{bad}:3:"),
            "must be in [0, 1]",
            "scheme.density_diffusion.delta",
        ],
    );
    std::fs::write(dir.join("typo.ron"), "(viscosty: None)").unwrap();
    let typo = dir.join("typo.ron");
    assert_bad(
        &["validate", "--quick", "--scheme", typo.to_str().unwrap()],
        &["typo.ron", "viscosty"],
    );
    assert_bad(
        &[
            "bench",
            "scenes/case1.ron",
            "--scheme",
            "scenes/schemes/nope.ron",
        ],
        &["nope.ron", "cannot read the scheme file"],
    );
}

#[test]
fn bad_overrides_exit_2() {
    assert_bad(
        &["scenes/case1.ron", "--set", "fluid.spcing=0.02"],
        &["--set fluid.spcing=0.02", "spcing"],
    );
    assert_bad(
        &["scenes/case1.ron", "--set", "fluid.spacing=abc"],
        &["--set fluid.spacing=abc", "fluid.spacing"],
    );
    assert_bad(
        &["scenes/case1.ron", "--set", "fluid.spacing=-1"],
        &[
            "--set fluid.spacing=-1",
            "must be positive",
            "fluid.spacing",
        ],
    );
    assert_bad(
        &["scenes/case1.ron", "--set", "fluid.spacing=1e-6"],
        &[
            "--set fluid.spacing=1e-6",
            "particles in the tank",
            "fluid.spacing",
        ],
    );
    assert_bad(
        &["scenes/case1.ron", "--set", "scheme.smoothing_ratio=1e-5"],
        &["neighbour cells", "scheme.smoothing_ratio"],
    );
    assert_bad(
        &["bench", "scenes/case1.ron", "--scale", "1e4"],
        &["--scale 10000", "particles in the tank", "fluid.spacing"],
    );
    assert_bad(
        &["bench", "scenes/case1.ron", "--rounds", "0"],
        &["--rounds 0", "at least 1"],
    );
    assert_bad(
        &["bench", "scenes/case1.ron", "--threads", "1,0"],
        &["--threads 0", "at least 1"],
    );
    assert_bad(&["scenes/case1.ron", "--set", "nonsense"], &["PATH=VALUE"]);
    assert_bad(
        &["scenes/does_not_exist.ron"],
        &["does_not_exist.ron", "cannot read"],
    );
}

#[test]
fn sigint_and_sigterm_close_a_readable_file() {
    stop_with_signal("INT", 130);
    stop_with_signal("TERM", 143);
}

fn stop_with_signal(signal: &str, expected_code: i32) {
    let dir = common::temp_dir(&format!("cli_sig{signal}"));
    let file = dir.join("int.mcap");
    let child = Command::new(common::binary())
        .args([
            "scenes/case1.ron",
            "--out",
            file.to_str().unwrap(),
            "--set",
            "fluid.spacing=0.03",
            "--set",
            "scheme.time_step=4e-4",
            "--quiet",
        ])
        .current_dir(common::root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until at least one output frame beyond t = 0 has been written.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(expected_code),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&file).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap();
    assert!(
        summary.is_some(),
        "the interrupted file has no summary: not closed"
    );
    let n = mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| m.as_ref().is_ok_and(|m| m.channel.topic == "/stats"))
        .count();
    assert!(n >= 1);
}

/// A run that fails part-way exits 1 with a diagnosis, and its file is closed and readable.
fn assert_fails_readably(name: &str, sets: &[&str], expected: &[&str]) {
    let dir = common::temp_dir(name);
    let file = dir.join("f.mcap");
    let mut args = vec![
        "scenes/case1.ron",
        "--out",
        file.to_str().unwrap(),
        "--quiet",
        "--duration",
        "3",
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let (code, _, stderr) = run(&args);
    assert_eq!(code, 1, "{name}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{name}: `{e}` not in {stderr}");
    }
    let bytes = std::fs::read(&file).unwrap();
    assert!(
        mcap::Summary::read(&bytes).unwrap().is_some(),
        "{name}: file not closed"
    );
    assert!(mcap::MessageStream::new(&bytes).unwrap().all(|m| m.is_ok()));
}

#[test]
fn failing_runs_diagnose_and_keep_their_output() {
    // Too soft a fluid: the density bound trips.
    assert_fails_readably(
        "fail_soft",
        &[
            "fluid.spacing=0.03",
            "scheme.time_step=4e-4",
            "scheme.sound_speed=3.0",
        ],
        &["the run failed at step", "likely cause", "c₀ too low"],
    );
    // Δt near the CFL limit without viscosity: the state blows up.
    assert_fails_readably(
        "fail_cfl",
        &[
            "fluid.spacing=0.03",
            "scheme.time_step=3.9e-3",
            "scheme.sound_speed=10.0",
            "scheme.viscosity=None",
        ],
        &["the run failed at step", "particle", "likely cause"],
    );
}

/// `bench` on Case 1 at 0.4 × its resolution for 5 steps after 1, with `extra` arguments:
/// its one line of JSON.
fn bench_json(extra: &[&str]) -> serde_json::Value {
    bench_json_steps("5", extra)
}

/// As [`bench_json`], timing `steps` steps.
fn bench_json_steps(steps: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "bench",
        "scenes/case1.ron",
        "--steps",
        steps,
        "--warmup",
        "1",
        "--scale",
        "0.4",
    ];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, 0, "{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    serde_json::from_str(lines[0]).unwrap()
}

#[test]
fn bench_prints_one_json_line_with_the_contract_fields() {
    let v = bench_json(&[]);
    for field in [
        "particles",
        "ghosts",
        "steps",
        "wall_s",
        "steps_per_s",
        "particle_steps_per_s",
        "pair_evaluations_per_s",
        "threads",
        "peak_rss_bytes",
    ] {
        assert!(v[field].is_number(), "{field} missing in {v}");
    }
    assert_eq!(v["steps"], 5);
    assert!(v["particles"].as_u64().unwrap() > 100);
    // The lists hold every neighbour inside the support, and those in the skin besides.
    let (listed, inside) = (
        v["listed_neighbours_per_particle"].as_f64().unwrap(),
        v["neighbours_per_particle"].as_f64().unwrap(),
    );
    assert!(listed > inside && inside > 10.0, "{v}");
    assert!(v["skin_over_support"].as_f64().unwrap() >= 0.1, "{v}");
    assert!(
        v.get("profile_us_per_step").is_none(),
        "only with --profile"
    );
}

#[test]
fn bench_alternates_thread_counts_over_rounds_and_reports_medians() {
    let v = bench_json(&["--rounds", "3", "--threads", "2,1"]);
    assert_eq!(v["rounds"], 3);
    let counts = v["by_threads"].as_array().unwrap();
    assert_eq!(counts.len(), 2, "{v}");
    let rates = |k: usize| -> Vec<f64> {
        assert_eq!(counts[k]["threads"], [2, 1][k], "{v}");
        let rates: Vec<f64> = counts[k]["steps_per_s"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_f64().unwrap())
            .collect();
        assert_eq!(rates.len(), 3, "{v}");
        rates
    };
    let (two, one) = (rates(0), rates(1));
    let middle = |values: &[f64]| {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        sorted[1]
    };
    // The headline is the largest count's median round, whatever order the counts came in.
    assert_eq!(v["threads"], 2);
    assert_eq!(v["steps_per_s"].as_f64().unwrap(), middle(&two), "{v}");
    assert_eq!(
        counts[0]["steps_per_s_median"].as_f64().unwrap(),
        middle(&two)
    );
    assert_eq!(
        counts[1]["steps_per_s_median"].as_f64().unwrap(),
        middle(&one)
    );
    // The speed-up is taken round by round: the pairs run next to each other in time.
    let speedup = &v["speedup"];
    assert_eq!(
        (&speedup["threads"], &speedup["over_threads"]),
        (&2.into(), &1.into())
    );
    let ratios: Vec<f64> = two.iter().zip(&one).map(|(a, b)| a / b).collect();
    let reported: Vec<f64> = speedup["rounds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_f64().unwrap())
        .collect();
    // To round-off: serde_json's default float parser may miss the printed value by an ulp.
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(
        reported.len() == 3 && reported.iter().zip(&ratios).all(|(a, b)| close(*a, *b)),
        "{ratios:?} {v}"
    );
    assert!(
        close(speedup["median"].as_f64().unwrap(), middle(&ratios)),
        "{v}"
    );
    // One count and one round: the line as it always was, no medians to report.
    let single = bench_json(&["--threads", "1"]);
    assert_eq!(single["rounds"], 1);
    assert!(single.get("by_threads").is_none() && single.get("speedup").is_none());
}

#[test]
fn bench_profile_times_the_sets_of_the_step() {
    // 200 steps (about 0.1 s): with the tests' other processes beside it on two cores, the
    // bench can be descheduled for a few milliseconds between two stamps, which over 5
    // steps (3 ms in all) left the sets with a third of the wall time.
    let steps = 200;
    let v = bench_json_steps(&steps.to_string(), &["--profile"]);
    let profile = &v["profile_us_per_step"];
    let step: f64 = profile["Step"]
        .as_object()
        .unwrap()
        .values()
        .map(|t| t.as_f64().unwrap())
        .sum();
    let wall_per_step = v["wall_s"].as_f64().unwrap() * 1e6 / f64::from(steps);
    // The sets' times lie inside the step's, so they cannot add up to more. How much of
    // the wall time they cover depends on the machine's load (0.42 measured with two other
    // runs on the same two cores: the bench descheduled between two stamps); a profile
    // that timed nothing would give 0.
    assert!(
        step > 0.1 * wall_per_step && step < 1.01 * wall_per_step,
        "{v}"
    );
    for (schedule, set) in [
        ("Step", "Shifting"),
        ("Evaluation", "Rates"),
        ("NeighbourSearch", "Sort"),
    ] {
        assert!(
            profile[schedule][set].as_f64().unwrap() > 0.0,
            "{schedule} {set}: {v}"
        );
    }
}

#[test]
fn validate_and_study_reject_bad_arguments_and_list_the_cases() {
    let (code, stdout, _) = common::slosh(&["validate", "--list"]);
    assert_eq!(code, 0);
    for name in [
        "hydrostatic",
        "free_decay_d030",
        "dam_break_front",
        "case1",
        "bouscasse",
    ] {
        assert!(stdout.contains(name), "{name} not listed: {stdout}");
    }
    let (code, _, stderr) = common::slosh(&["validate", "--only", "nope"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--only nope: no such case") && stderr.contains("settled_level"),
        "{stderr}"
    );
    let (code, _, stderr) = common::slosh(&["study", "nope"]);
    assert_eq!(code, 2, "{stderr}");
    let (code, _, stderr) = common::slosh(&["validate", "--quick", "--threads", "0"]);
    assert_eq!(code, 2, "{stderr}");
    let (code, _, stderr) = common::slosh(&["validate", "--quick", "--jobs", "0"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--jobs 0: must be at least 1"), "{stderr}");
    // Kept results that cannot be read stop the suite before it runs, and stay as they were.
    let dir = common::temp_dir("validate-bad-results");
    std::fs::write(dir.join("results.json"), "{ not json").unwrap();
    let (code, _, stderr) = common::slosh(&[
        "validate",
        "--quick",
        "--only",
        "hydrostatic",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("results.json: not a results file"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("results.json")).unwrap(),
        "{ not json"
    );
}

#[test]
fn validate_writes_the_report_and_a_plot_and_reruns_keep_other_rows() {
    let dir = common::temp_dir("validate-cli");
    let out = dir.to_str().unwrap();
    let (code, stdout, stderr) = common::slosh(&[
        "validate",
        "--quick",
        "--only",
        "dam_break_front",
        "--out",
        out,
    ]);
    // The quick front misses its tolerance (a known miss): exit 1, report written.
    assert_eq!(code, 1, "{stdout}{stderr}");
    let report = std::fs::read_to_string(dir.join("validation.md")).unwrap();
    assert!(
        report.contains("| dam_break_front | quick | front RMS relative error"),
        "{report}"
    );
    assert!(report.contains("`slosh-ecs validate --quick --only dam_break_front`"));
    assert!(dir.join("dam_break_front.png").exists());
    let (code, _, stderr) =
        common::slosh(&["validate", "--quick", "--only", "hydrostatic", "--out", out]);
    assert!(code == 0 || code == 1, "{stderr}");
    let report = std::fs::read_to_string(dir.join("validation.md")).unwrap();
    assert!(
        report.contains("| hydrostatic | quick |")
            && report.contains("| dam_break_front | quick |")
    );
}

#[test]
fn validate_jobs_run_cases_side_by_side_to_the_same_numbers_longest_first() {
    // The two dam-break cases, front first, into `dir`: stderr.
    let run = |dir: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "validate",
            "--quick",
            "--only",
            "dam_break_front",
            "--only",
            "dam_break_pressure",
            "--out",
            dir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (code, _, stderr) = common::slosh(&args);
        assert!(code == 0 || code == 1, "{stderr}");
        stderr
    };
    let results = |dir: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap()
    };
    let one_by_one = common::temp_dir("validate-jobs-1");
    let side_by_side = common::temp_dir("validate-jobs-2");
    run(&one_by_one, &[]);
    run(&side_by_side, &["--jobs", "2", "--threads", "2"]);
    let (a, b) = (results(&one_by_one), results(&side_by_side));
    for case in ["dam_break_front", "dam_break_pressure"] {
        assert_eq!(a[case]["metrics"], b[case]["metrics"], "{case}");
        assert_eq!(
            b[case]["threads"], 1,
            "{case}: two jobs share the two threads"
        );
    }
    // With results kept in the folder, the case that took longest starts first, whatever
    // the order asked for (the front first).
    let mut kept = b.clone();
    kept["dam_break_pressure"]["wall_s"] = 1e6.into();
    std::fs::write(
        side_by_side.join("results.json"),
        serde_json::to_string(&kept).unwrap(),
    )
    .unwrap();
    let stderr = run(&side_by_side, &["--jobs", "2"]);
    assert!(
        stderr.contains("[1/2] dam_break_pressure ..."),
        "the longest case did not start first: {stderr}"
    );
}
