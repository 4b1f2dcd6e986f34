//! `slosh-ecs sweep SCENE --over PATH=START:STOP:N [--over PATH=V1,V2,...]... [--duration S]
//! [--metric NAME]... [--jobs J] [--threads N] [--out DIR] [--set PATH=VALUE]... [--scheme FILE]
//! [--damping ZETA]`: every case a run of this same binary, J at a time, its file in
//! `DIR/runs/`; then `DIR/sweep.csv` and `DIR/response.png` (`src/sweep/`).

mod slurm;
mod table;

use crate::scene::{Motion, Scene};
use crate::sweep::{Axis, Case, cases, first_mode, metrics};
use clap::Args;
use slurm::{collect, submit};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;
use table::{Row, read_kept_rows, response_figure, write_csv};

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
