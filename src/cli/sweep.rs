//! `slosh-ecs sweep SCENE --over PATH=START:STOP:N [--over PATH=V1,V2,...]... [--duration S]
//! [--metric NAME]... [--jobs J] [--threads N] [--out DIR] [--set PATH=VALUE]... [--scheme FILE]
//! [--damping ZETA]`: every case a run of this same binary, J at a time, its file in
//! `DIR/runs/`; then `DIR/sweep.csv` and `DIR/response.png` (`src/sweep/`).

use crate::output::csv;
use crate::plot::{Figure, Panel, Series};
use crate::scene::{Motion, Scene};
use crate::sweep::{Axis, Case, cases, first_mode, metrics};
use crate::validation::linear_theory::RectangularTank;
use clap::Args;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Arguments of `sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The scene swept.
    pub scene: PathBuf,
    /// A swept scene path and its values: `PATH=START:STOP:N` (N values, ends included) or
    /// `PATH=V1,V2,...`; `motion.frequency=0.6w1:1.4w1:17` in multiples of ω₁ (Eq. 12).
    /// Repeatable: the cases are the product of the axes.
    #[arg(long, required = true)]
    pub over: Vec<String>,
    /// Simulated seconds of each case (default: the scene's end time).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Keep only these metrics in `sweep.csv` and the plot (e.g. `left.amplitude`).
    #[arg(long)]
    pub metric: Vec<String>,
    /// Cases run at once.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Worker threads in all, shared by the jobs (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// An override applied to every case before the swept values.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// A scheme file for every case, as for a run.
    #[arg(long)]
    pub scheme: Option<PathBuf>,
    /// Damping ratio ζ of the linear-theory curve drawn beside a sway's probe amplitudes
    /// (default 0.0298: the first mode's decay per period measured by the quick free-decay
    /// case at Δx = 2 cm, 0.829, as ζ = −ln(0.829)/2π).
    #[arg(long)]
    pub damping: Option<f64>,
}

/// The damping ratio the theory curve takes without `--damping` (see [`SweepArgs::damping`]).
const QUICK_FREE_DECAY_ZETA: f64 = 0.0298;

/// One row of `sweep.csv`.
#[derive(Clone, Debug)]
struct Row {
    status: i32,
    wall_s: f64,
    diagnosis: String,
    metrics: Vec<(String, f64)>,
}

/// Runs the sweep; returns the exit code (2 bad input, 1 if a case failed, else 0).
pub fn sweep(args: &SweepArgs) -> i32 {
    match run_sweep(args) {
        Ok(failed) => i32::from(failed > 0),
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn load(args: &SweepArgs, overrides: &[String]) -> Result<Scene, String> {
    let scheme = args
        .scheme
        .as_deref()
        .map(crate::scene::SchemeFile::read)
        .transpose()
        .map_err(|e| e.to_string())?;
    crate::scene::load_with_scheme(&args.scene, scheme.as_ref(), overrides)
        .map(|l| l.scene)
        .map_err(|e| e.to_string())
}

fn run_sweep(args: &SweepArgs) -> Result<usize, String> {
    if args.jobs == 0 {
        return Err("--jobs 0: at least one case must run at a time".to_string());
    }
    let base = load(args, &args.set)?;
    let omega_1 = first_mode(&base);
    let axes = args
        .over
        .iter()
        .map(|a| Axis::parse(a, omega_1))
        .collect::<Result<Vec<_>, _>>()?;
    let all = cases(&axes);
    // Every case's scene is checked before any runs: a bad value stops the sweep at once.
    let mut scenes = Vec::with_capacity(all.len());
    for case in &all {
        let overrides: Vec<String> = args
            .set
            .iter()
            .cloned()
            .chain(case.overrides(&axes))
            .collect();
        let scene = load(args, &overrides).map_err(|e| format!("{}: {e}", case.name()))?;
        scenes.push(scene);
    }
    let runs = args.out.join("runs");
    std::fs::create_dir_all(&runs).map_err(|e| {
        format!(
            "--out {}: cannot create the folder: {e}",
            args.out.display()
        )
    })?;
    let csv_path = args.out.join("sweep.csv");
    let kept = read_kept_rows(&csv_path, &axes);
    let rows: Mutex<BTreeMap<usize, Row>> = Mutex::new(BTreeMap::new());
    let todo: Vec<&Case> = all
        .iter()
        .filter(|c| kept.get(&c.name()).is_none_or(|r| r.status != 0))
        .collect();
    for case in &all {
        if let Some(row) = kept.get(&case.name()).filter(|r| r.status == 0) {
            // Its metrics are read again from its run file, so that a changed metric
            // applies to the finished cases without running them again.
            let mut row = row.clone();
            let file = runs.join(format!("{}.mcap", case.name()));
            if let Ok(metrics) = metrics::measure(&file, forcing_frequency(&scenes[case.index])) {
                row.metrics = metrics;
            }
            rows.lock()
                .unwrap_or_else(|e| e.into_inner())
                .insert(case.index, row);
        }
    }

    eprintln!(
        "sweep: {} cases ({} done before, {} to run), {} at a time, files in {}",
        all.len(),
        all.len() - todo.len(),
        todo.len(),
        args.jobs,
        runs.display()
    );
    let cores = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let threads = (cores / args.jobs).max(1);
    let bar = indicatif::ProgressBar::new(todo.len() as u64).with_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} cases  {elapsed} ({eta} left)  {msg}",
        )
        .expect("a valid template"),
    );
    let queue = Mutex::new(todo.into_iter());
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    std::thread::scope(|scope| {
        for _ in 0..args.jobs {
            scope.spawn(|| {
                loop {
                    let Some(case) = queue.lock().unwrap_or_else(|e| e.into_inner()).next() else {
                        break;
                    };
                    bar.set_message(case.name());
                    let row =
                        run_case(args, &exe, &axes, case, &scenes[case.index], &runs, threads);
                    rows.lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .insert(case.index, row);
                    bar.inc(1);
                    // The table after every case: a sweep stopped part-way resumes from it.
                    let rows = rows.lock().unwrap_or_else(|e| e.into_inner());
                    if let Err(e) = write_csv(&csv_path, &axes, &all, &rows, &args.metric) {
                        bar.println(format!("error: {e}"));
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    let rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    write_csv(&csv_path, &axes, &all, &rows, &args.metric)?;
    let png = args.out.join("response.png");
    let figure = response_figure(args, &axes, &all, &rows, &base);
    crate::plot::render(&figure, &png)?;
    std::fs::write(args.out.join("response.csv"), figure.csv())
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    let failed = rows.values().filter(|r| r.status != 0).count();
    eprintln!(
        "sweep: {} of {} cases ran to the end; {} and {}",
        all.len() - failed,
        all.len(),
        csv_path.display(),
        png.display()
    );
    Ok(failed)
}

/// Runs one case as its own process of this binary, then reads its metrics.
fn run_case(
    args: &SweepArgs,
    exe: &Path,
    axes: &[Axis],
    case: &Case,
    scene: &Scene,
    runs: &Path,
    threads: usize,
) -> Row {
    let file = runs.join(format!("{}.mcap", case.name()));
    let mut command = std::process::Command::new(exe);
    command.arg(&args.scene);
    for set in args.set.iter().cloned().chain(case.overrides(axes)) {
        command.arg("--set").arg(set);
    }
    if let Some(scheme) = &args.scheme {
        command.arg("--scheme").arg(scheme);
    }
    if let Some(d) = args.duration {
        command.arg("--duration").arg(d.to_string());
    }
    command
        .arg("--out")
        .arg(&file)
        .arg("--threads")
        .arg(threads.to_string())
        .arg("--quiet");
    let started = Instant::now();
    let output = command.output();
    let wall_s = started.elapsed().as_secs_f64();
    let (status, diagnosis) = match output {
        Ok(o) => {
            let stderr = String::from_utf8_lossy(&o.stderr);
            let last = stderr.lines().rev().find(|l| l.starts_with("error"));
            (
                o.status.code().unwrap_or(-1),
                last.unwrap_or("").to_string(),
            )
        }
        Err(e) => (-1, format!("could not start: {e}")),
    };
    let metrics = if file.exists() {
        metrics::measure(&file, forcing_frequency(scene)).unwrap_or_default()
    } else {
        Vec::new()
    };
    Row {
        status,
        wall_s,
        diagnosis,
        metrics,
    }
}

/// The angular frequency of a harmonic motion (sway, or the first harmonic signal of a
/// rigid motion), for the metrics' window.
fn forcing_frequency(scene: &Scene) -> Option<f64> {
    use crate::scene::MotionSignal;
    match scene.motion.as_ref()? {
        Motion::Sway { frequency, .. } => Some(*frequency),
        Motion::Rigid {
            surge, heave, roll, ..
        } => [surge, heave, roll]
            .into_iter()
            .flatten()
            .find_map(|s| match s {
                MotionSignal::Harmonic { frequency, .. } => Some(*frequency),
                _ => None,
            }),
    }
}

const FIXED: [&str; 4] = ["case", "status", "wall_s", "diagnosis"];

fn metric_names(rows: &BTreeMap<usize, Row>, only: &[String]) -> Vec<String> {
    if !only.is_empty() {
        return only.to_vec();
    }
    let mut names: Vec<String> = Vec::new();
    for row in rows.values() {
        for (name, _) in &row.metrics {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    names
}

fn write_csv(
    path: &Path,
    axes: &[Axis],
    all: &[Case],
    rows: &BTreeMap<usize, Row>,
    only: &[String],
) -> Result<(), String> {
    let names = metric_names(rows, only);
    let mut out = String::new();
    let header: Vec<String> = FIXED[..1]
        .iter()
        .map(|s| s.to_string())
        .chain(axes.iter().map(|a| a.path.clone()))
        .chain(FIXED[1..].iter().map(|s| s.to_string()))
        .chain(names.iter().cloned())
        .collect();
    csv::push_record(&mut out, &header);
    for case in all {
        let Some(row) = rows.get(&case.index) else {
            continue;
        };
        let mut fields = vec![case.name()];
        fields.extend(axes.iter().zip(&case.at).map(|(a, &k)| a.values[k].clone()));
        fields.push(row.status.to_string());
        fields.push(format!("{:.2}", row.wall_s));
        fields.push(row.diagnosis.clone());
        for name in &names {
            let v = row.metrics.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
            fields.push(v.map_or(String::new(), |v| format!("{v}")));
        }
        csv::push_record(&mut out, &fields);
    }
    std::fs::write(path, out).map_err(|e| format!("{}: {e}", path.display()))
}

/// The rows of an earlier `sweep.csv` of the same axes, by case name; empty when there is
/// none or its columns are another sweep's.
fn read_kept_rows(path: &Path, axes: &[Axis]) -> BTreeMap<String, Row> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return BTreeMap::new();
    };
    let mut lines = text.lines().map(csv::parse_record);
    let Some(header) = lines.next() else {
        return BTreeMap::new();
    };
    let expected: Vec<&str> = FIXED[..1]
        .iter()
        .copied()
        .chain(axes.iter().map(|a| a.path.as_str()))
        .chain(FIXED[1..].iter().copied())
        .collect();
    if header.len() < expected.len() || header[..expected.len()] != expected[..] {
        return BTreeMap::new();
    }
    let first_metric = expected.len();
    lines
        .filter(|f| f.len() == header.len())
        .map(|f| {
            let n = axes.len();
            let row = Row {
                status: f[1 + n].parse().unwrap_or(-1),
                wall_s: f[2 + n].parse().unwrap_or(f64::NAN),
                diagnosis: f[3 + n].clone(),
                metrics: header[first_metric..]
                    .iter()
                    .zip(&f[first_metric..])
                    .filter_map(|(name, v)| v.parse().ok().map(|v| (name.clone(), v)))
                    .collect(),
            };
            (f[0].clone(), row)
        })
        .collect()
}

/// Each amplitude metric (or each `--metric`) against the first axis, one curve per value
/// of the second; damped linear theory beside a sway's probe amplitudes over frequency.
fn response_figure(
    args: &SweepArgs,
    axes: &[Axis],
    all: &[Case],
    rows: &BTreeMap<usize, Row>,
    base: &Scene,
) -> Figure {
    let names: Vec<String> = metric_names(rows, &args.metric)
        .into_iter()
        .filter(|n| !args.metric.is_empty() || n.ends_with("amplitude"))
        .collect();
    let x_axis = &axes[0];
    let mut figure = Figure::default();
    for name in &names {
        let mut panel = Panel::new(name.clone(), x_axis.path.clone(), name.clone());
        let curves = axes.get(1).map_or(1, |a| a.values.len());
        for curve in 0..curves {
            let points: Vec<(f64, f64)> = all
                .iter()
                .filter(|c| c.at.get(1).is_none_or(|&k| k == curve))
                .filter_map(|c| {
                    let row = rows.get(&c.index)?;
                    let v = row.metrics.iter().find(|(n, _)| n == name)?.1;
                    Some((x_axis.numbers[c.at[0]], v))
                })
                .collect();
            let label = axes.get(1).map_or_else(
                || "slosh-ecs".to_string(),
                |a| format!("{} = {}", a.path, a.values[curve]),
            );
            panel = panel.with(Series::points(label, points));
        }
        if let Some(theory) = theory_curve(args, x_axis, base, name) {
            panel = panel.with(theory);
        }
        if let (Some(w1), true) = (first_mode(base), x_axis.path == "motion.frequency") {
            panel = panel.marker(w1, "ω₁");
        }
        figure.panels.push(panel);
    }
    figure
}

/// Damped linear theory's steady amplitude at a probe, over the swept sway frequency.
fn theory_curve(args: &SweepArgs, x_axis: &Axis, base: &Scene, metric: &str) -> Option<Series> {
    let probe = metric
        .strip_suffix(".forced_amplitude")
        .or_else(|| metric.strip_suffix(".amplitude"))?;
    if x_axis.path != "motion.frequency" {
        return None;
    }
    let Some(Motion::Sway { amplitude, .. }) = base.motion else {
        return None;
    };
    let crate::scene::FluidBody::Layer { depth, .. } = base.fluid.body else {
        return None;
    };
    let x = crate::validation::cases::probes(base)
        .iter()
        .find(|p| p.name == probe)?
        .x;
    let tank = RectangularTank {
        length: base.tank.length,
        depth,
        gravity: base.scheme.gravity,
    };
    let zeta = args.damping.unwrap_or(QUICK_FREE_DECAY_ZETA);
    let (lo, hi) = x_axis
        .numbers
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let s = x + 0.5 * base.tank.length;
    let points = (0..=200)
        .map(|k| {
            let w = lo + (hi - lo) * f64::from(k) / 200.0;
            (w, tank.sway_steady_amplitude(s, amplitude, w, zeta, 50))
        })
        .collect();
    Some(Series::line(format!("linear theory, ζ = {zeta}"), points))
}
