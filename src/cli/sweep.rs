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
#[derive(Args, Debug, Clone, serde::Serialize, serde::Deserialize)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `collect DIR`: build `sweep.csv` and the plot from a Slurm sweep's finished runs.
    #[command(subcommand)]
    #[serde(skip)]
    pub action: Option<SweepAction>,
    /// The scene swept.
    #[arg(required = true)]
    pub scene: Option<PathBuf>,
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
    /// Run the cases as a Slurm job array (one task per case not yet done) instead of here:
    /// writes `DIR/sweep.sbatch` and submits it with `sbatch`; `sweep collect DIR` then
    /// builds the table.
    #[arg(long)]
    #[serde(skip)]
    pub slurm: bool,
    /// With `--slurm`: the partition.
    #[arg(long, requires = "slurm")]
    #[serde(skip)]
    pub partition: Option<String>,
    /// With `--slurm`: each task's time limit, HH:MM:SS.
    #[arg(long, requires = "slurm")]
    #[serde(skip)]
    pub time: Option<String>,
    /// With `--slurm`: write the job script, do not submit it.
    #[arg(long, requires = "slurm")]
    #[serde(skip)]
    pub dry_run: bool,
    /// Damping ratio ζ of the linear-theory curve drawn beside a sway's probe amplitudes
    /// (default 0.0298: the first mode's decay per period measured by the quick free-decay
    /// case at Δx = 2 cm, 0.829, as ζ = −ln(0.829)/2π).
    #[arg(long)]
    pub damping: Option<f64>,
}

/// What `sweep` does besides running a sweep.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum SweepAction {
    /// Build `DIR/sweep.csv` and `DIR/response.png` from the runs of a `--slurm` sweep.
    Collect {
        /// The sweep's output folder.
        dir: PathBuf,
    },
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
    let result = match &args.action {
        Some(SweepAction::Collect { dir }) => collect(dir),
        None if args.slurm => submit(args).map(|()| 0),
        None => run_sweep(args),
    };
    match result {
        Ok(failed) => i32::from(failed > 0),
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn scene_path(args: &SweepArgs) -> &Path {
    args.scene
        .as_deref()
        .expect("clap requires the scene without a subcommand")
}

fn load(args: &SweepArgs, overrides: &[String]) -> Result<Scene, String> {
    let scheme = args
        .scheme
        .as_deref()
        .map(crate::scene::SchemeFile::read)
        .transpose()
        .map_err(|e| e.to_string())?;
    crate::scene::load_with_scheme(scene_path(args), scheme.as_ref(), overrides)
        .map(|l| l.scene)
        .map_err(|e| e.to_string())
}

/// A sweep's cases, checked, and where their files go.
struct Plan {
    base: Scene,
    axes: Vec<Axis>,
    all: Vec<Case>,
    scenes: Vec<Scene>,
    runs: PathBuf,
    csv_path: PathBuf,
}

impl Plan {
    /// Parses the axes and checks every case's scene before any runs: a bad value stops
    /// the sweep at once.
    fn new(args: &SweepArgs) -> Result<Self, String> {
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
        let mut scenes = Vec::with_capacity(all.len());
        for case in &all {
            let scene = load(args, &case_overrides(args, &axes, case))
                .map_err(|e| format!("{}: {e}", case.name()))?;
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
        Ok(Self {
            base,
            axes,
            all,
            scenes,
            runs,
            csv_path,
        })
    }

    fn run_file(&self, case: &Case) -> PathBuf {
        self.runs.join(format!("{}.mcap", case.name()))
    }

    /// The rows of the cases that finished earlier (status 0 in `sweep.csv`), their
    /// metrics read again from their run files, so that a changed metric applies to them
    /// without running them again.
    fn finished_rows(&self) -> BTreeMap<usize, Row> {
        let kept = read_kept_rows(&self.csv_path, &self.axes);
        self.all
            .iter()
            .filter_map(|case| {
                let mut row = kept.get(&case.name()).filter(|r| r.status == 0)?.clone();
                if let Ok(m) = metrics::measure(
                    &self.run_file(case),
                    forcing_frequency(&self.scenes[case.index]),
                ) {
                    row.metrics = m;
                }
                Some((case.index, row))
            })
            .collect()
    }

    /// `sweep.csv`, `response.png` and its data; returns the number of failed cases.
    fn finish(&self, args: &SweepArgs, rows: &BTreeMap<usize, Row>) -> Result<usize, String> {
        write_csv(&self.csv_path, &self.axes, &self.all, rows, &args.metric)?;
        let png = args.out.join("response.png");
        let figure = response_figure(args, &self.axes, &self.all, rows, &self.base);
        crate::plot::render(&figure, &png)?;
        std::fs::write(args.out.join("response.csv"), figure.csv())
            .map_err(|e| format!("{}: {e}", args.out.display()))?;
        let failed = self.all.len() - rows.values().filter(|r| r.status == 0).count();
        eprintln!(
            "sweep: {} of {} cases ran to the end; {} and {}",
            self.all.len() - failed,
            self.all.len(),
            self.csv_path.display(),
            png.display()
        );
        Ok(failed)
    }
}

/// The overrides of one case: the sweep's own, then the case's values.
fn case_overrides(args: &SweepArgs, axes: &[Axis], case: &Case) -> Vec<String> {
    args.set
        .iter()
        .cloned()
        .chain(case.overrides(axes))
        .collect()
}

fn run_sweep(args: &SweepArgs) -> Result<usize, String> {
    let plan = Plan::new(args)?;
    let done = plan.finished_rows();
    let todo: Vec<&Case> = plan
        .all
        .iter()
        .filter(|c| !done.contains_key(&c.index))
        .collect();
    eprintln!(
        "sweep: {} cases ({} done before, {} to run), {} at a time, files in {}",
        plan.all.len(),
        done.len(),
        todo.len(),
        args.jobs,
        plan.runs.display()
    );
    let rows = Mutex::new(done);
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
                    let row = run_case(args, &exe, &plan, case, threads);
                    let mut rows = rows.lock().unwrap_or_else(|e| e.into_inner());
                    rows.insert(case.index, row);
                    bar.inc(1);
                    // The table after every case: a sweep stopped part-way resumes from it.
                    if let Err(e) =
                        write_csv(&plan.csv_path, &plan.axes, &plan.all, &rows, &args.metric)
                    {
                        bar.println(format!("error: {e}"));
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    plan.finish(args, &rows.into_inner().unwrap_or_else(|e| e.into_inner()))
}

/// The command line that runs one case: this binary on the scene with the case's values.
fn case_command(args: &SweepArgs, exe: &Path, plan: &Plan, case: &Case) -> Vec<String> {
    let mut words = vec![
        exe.display().to_string(),
        scene_path(args).display().to_string(),
    ];
    for set in case_overrides(args, &plan.axes, case) {
        words.extend(["--set".to_string(), set]);
    }
    if let Some(scheme) = &args.scheme {
        words.extend(["--scheme".to_string(), scheme.display().to_string()]);
    }
    if let Some(d) = args.duration {
        words.extend(["--duration".to_string(), d.to_string()]);
    }
    words.extend([
        "--out".to_string(),
        plan.run_file(case).display().to_string(),
        "--quiet".to_string(),
    ]);
    words
}

/// The manifest `collect` rebuilds a Slurm sweep from.
const MANIFEST: &str = "sweep.json";

/// Writes `DIR/sweep.sbatch` (a job array, one task per case not yet done, each running
/// this binary on its case and leaving its exit status and wall time in
/// `runs/case_NNN.status`) and `DIR/sweep.json`, then submits it unless `--dry-run`.
fn submit(args: &SweepArgs) -> Result<(), String> {
    let plan = Plan::new(args)?;
    let done = plan.finished_rows();
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    // The tasks run wherever Slurm starts them: every path in their commands is absolute.
    let mut args = args.clone();
    args.scene = args.scene.as_deref().map(absolute);
    args.scheme = args.scheme.as_deref().map(absolute);
    args.out = absolute(&args.out);
    let plan = Plan {
        runs: absolute(&plan.runs),
        csv_path: absolute(&plan.csv_path),
        ..plan
    };
    let todo: Vec<&Case> = plan
        .all
        .iter()
        .filter(|c| !done.contains_key(&c.index))
        .collect();
    if todo.is_empty() {
        eprintln!("sweep: every case has run; nothing to submit");
        return Ok(());
    }
    let threads = args.threads.unwrap_or(1).max(1);
    let mut script = String::from("#!/bin/bash\n");
    script += &format!("#SBATCH --job-name=slosh-sweep\n#SBATCH --cpus-per-task={threads}\n");
    let list: Vec<String> = todo.iter().map(|c| c.index.to_string()).collect();
    script += &format!("#SBATCH --array={}\n", list.join(","));
    script += &format!("#SBATCH --output={}/case_%a.log\n", plan.runs.display());
    if let Some(p) = &args.partition {
        script += &format!("#SBATCH --partition={p}\n");
    }
    if let Some(t) = &args.time {
        script += &format!("#SBATCH --time={t}\n");
    }
    script += "\n# One task per case: this binary on the case's scene values (slosh-ecs sweep --slurm).\n";
    script += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
    for case in &todo {
        let words: Vec<String> = case_command(&args, &exe, &plan, case)
            .into_iter()
            .chain([
                "--threads".to_string(),
                "${SLURM_CPUS_PER_TASK:-1}".to_string(),
            ])
            .map(|w| shell_word(&w))
            .collect();
        script += &format!(
            "  {})\n    CASE={}\n    set -- {}\n    ;;\n",
            case.index,
            case.name(),
            words.join(" ")
        );
    }
    script += "  *) echo \"no case $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n";
    script += &format!(
        "STARTED=$(date +%s.%N)\n\"$@\" 2> {runs}/$CASE.err\nSTATUS=$?\nENDED=$(date +%s.%N)\n\
         echo \"$STATUS $(awk \"BEGIN {{ print $ENDED - $STARTED }}\")\" > {runs}/$CASE.status\nexit $STATUS\n",
        runs = plan.runs.display()
    );
    for case in &todo {
        let _ = std::fs::remove_file(plan.runs.join(format!("{}.status", case.name())));
    }
    let script_path = args.out.join("sweep.sbatch");
    std::fs::write(&script_path, script).map_err(|e| format!("{}: {e}", script_path.display()))?;
    let manifest = serde_json::to_string_pretty(&args).map_err(|e| e.to_string())?;
    std::fs::write(args.out.join(MANIFEST), manifest)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    eprintln!(
        "sweep: {} of {} cases in {}",
        todo.len(),
        plan.all.len(),
        script_path.display()
    );
    if args.dry_run {
        return Ok(());
    }
    let out = std::process::Command::new("sbatch")
        .arg(&script_path)
        .output()
        .map_err(|e| format!("sbatch: cannot run it ({e}): is Slurm installed here? --dry-run writes the script only"))?;
    if !out.status.success() {
        return Err(format!(
            "sbatch refused {}: {}",
            script_path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    print!("{}", String::from_utf8_lossy(&out.stdout));
    eprintln!(
        "sweep: when the job has ended, `slosh-ecs sweep collect {}` builds the table",
        args.out.display()
    );
    Ok(())
}

/// `word` quoted for bash where it must be; `${...}` left to expand.
fn shell_word(word: &str) -> String {
    if word.starts_with("${") {
        return format!("\"{word}\"");
    }
    if word
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "-_./=:+,".contains(c))
    {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// `sweep collect DIR`: the rows of a Slurm sweep's cases from their status files, error
/// logs and run files, then the table and the plot as a local sweep writes them.
fn collect(dir: &Path) -> Result<usize, String> {
    let manifest = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&manifest).map_err(|e| {
        format!(
            "{}: cannot read ({e}): not a `sweep --slurm` folder?",
            manifest.display()
        )
    })?;
    let args: SweepArgs =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", manifest.display()))?;
    let plan = Plan::new(&args)?;
    let mut rows = plan.finished_rows();
    let mut missing = 0;
    for case in &plan.all {
        if rows.contains_key(&case.index) {
            continue;
        }
        let status_path = plan.runs.join(format!("{}.status", case.name()));
        let Ok(status) = std::fs::read_to_string(&status_path) else {
            missing += 1;
            continue;
        };
        let mut words = status.split_whitespace();
        let code = words.next().and_then(|w| w.parse().ok()).unwrap_or(-1);
        let wall_s = words
            .next()
            .and_then(|w| w.parse().ok())
            .unwrap_or(f64::NAN);
        let stderr = std::fs::read_to_string(plan.runs.join(format!("{}.err", case.name())))
            .unwrap_or_default();
        let diagnosis = stderr
            .lines()
            .rev()
            .find(|l| l.starts_with("error"))
            .unwrap_or("")
            .to_string();
        let file = plan.run_file(case);
        let metrics = metrics::measure(&file, forcing_frequency(&plan.scenes[case.index]))
            .unwrap_or_default();
        rows.insert(
            case.index,
            Row {
                status: code,
                wall_s,
                diagnosis,
                metrics,
            },
        );
    }
    if missing > 0 {
        eprintln!(
            "sweep: {missing} cases have not finished (no status file yet); collect again later"
        );
    }
    plan.finish(&args, &rows).map(|failed| failed.max(missing))
}

/// Runs one case as its own process of this binary, then reads its metrics.
fn run_case(args: &SweepArgs, exe: &Path, plan: &Plan, case: &Case, threads: usize) -> Row {
    let words = case_command(args, exe, plan, case);
    let started = Instant::now();
    let output = std::process::Command::new(&words[0])
        .args(&words[1..])
        .arg("--threads")
        .arg(threads.to_string())
        .output();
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
    let metrics = metrics::measure(
        &plan.run_file(case),
        forcing_frequency(&plan.scenes[case.index]),
    )
    .unwrap_or_default();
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
