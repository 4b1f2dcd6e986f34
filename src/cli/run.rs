//! Running a scene from the command line.

use crate::checkpoint::Checkpoint;
use crate::output::{McapOutputPlugin, RunMetadata, close_output};
use crate::scene::{self, Scene};
use crate::simulation::Simulation;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Arguments of a run.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// The scene file (RON), e.g. scenes/case1.ron.
    #[arg(required = true)]
    pub scene: Option<PathBuf>,
    /// Output MCAP file [default: out/STEM.mcap, STEM the scene file's name without
    /// extension; with --resume, out/STEM.from-Ts.mcap, T the checkpoint's time, so that the
    /// file of the run it continues stays as it was].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated duration in seconds; overrides the scene's end_time.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override a scene field by its path, e.g. `--set fluid.spacing=0.02`,
    /// `--set scheme.time_step=1e-4`, `--set fluid.body.depth=0.5`, `--set tank.length=2.0`,
    /// `--set motion.amplitude=0.002`, `--set motion.frequency=3.0`, `--set motion.phase=0.0`,
    /// `--set probes[0].x=-0.8`. Values are RON. Repeatable; applied in order.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// A scheme file (e.g. scenes/schemes/paper.ron) whose fields replace those
    /// of the scene's `scheme` block; `--set scheme....` applies after it.
    #[arg(long, value_name = "FILE")]
    pub scheme: Option<PathBuf>,
    /// Do not show the progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Write a checkpoint every SECONDS of simulated time, to the output path with the
    /// extension .ckpt (atomically: a temporary file, then rename).
    #[arg(long, value_name = "SECONDS")]
    pub checkpoint_every: Option<f64>,
    /// Serve the run live to Foxglove over WebSocket (protocol foxglove.sdk.v1), with the
    /// same channels as the file [default address: 127.0.0.1:8765].
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    pub live: Option<String>,
    /// Continue from a checkpoint written by a run of the same scene and overrides (into
    /// a new output file: see --out).
    #[arg(long, value_name = "CHECKPOINT")]
    pub resume: Option<PathBuf>,
}

/// Loads a scene with its overrides and `--duration`, printing warnings; the error line on
/// failure.
pub fn load_scene(
    path: &Path,
    scheme: Option<&Path>,
    set: &[String],
    duration: Option<f64>,
) -> Result<(Scene, String), String> {
    let scheme = scheme
        .map(scene::SchemeFile::read)
        .transpose()
        .map_err(|e| e.to_string())?;
    let loaded = scene::load_with_scheme(path, scheme.as_ref(), set).map_err(|e| e.to_string())?;
    for w in &loaded.warnings {
        eprintln!("{}: {w}", path.display());
    }
    let mut scene = loaded.scene;
    if let Some(d) = duration {
        if !(d.is_finite() && d >= 0.0) {
            return Err(format!("--duration {d}: must be zero or positive"));
        }
        scene.end_time = d;
        scene::check_motion_tables(&scene).map_err(|e| format!("{e} (with --duration {d})"))?;
    }
    Ok((scene, loaded.text))
}

/// The one rayon pool of a run, `threads` workers (all cores by default). The run executes
/// inside it, so that every parallel loop starts from a worker thread: started from outside,
/// rayon's global job injector allocates a block every 63 jobs, i.e. every few steps.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err("--threads 0: must be at least 1".into());
        }
        builder = builder.num_threads(n);
    }
    builder.build().map_err(|e| format!("thread pool: {e}"))
}

/// Runs a scene; returns the exit code.
pub fn run(args: &RunArgs) -> i32 {
    match thread_pool(args.threads) {
        Ok(pool) => pool.install(|| run_in_pool(args, rayon::current_num_threads())),
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn run_in_pool(args: &RunArgs, threads: usize) -> i32 {
    let scene_path = args.scene.clone().expect("clap requires the scene");
    let scheme = args.scheme.as_deref();
    let (scene, text) = match load_scene(&scene_path, scheme, &args.set, args.duration) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    // Every argument is checked, and the checkpoint read, before the output file is
    // created: a rejected command leaves an earlier run's file as it was.
    if let Some(every) = args.checkpoint_every
        && !(every.is_finite() && every > 0.0)
    {
        eprintln!("error: --checkpoint-every {every}: must be positive");
        return 2;
    }
    let resume = match super::read_resume(args.resume.as_deref(), &text) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let out_path = args.out.clone().unwrap_or_else(|| {
        let stem = scene_path
            .file_stem()
            .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned());
        // A resumed run must not overwrite the file of the run it continues.
        let name = match &resume {
            Some((_, c)) => format!("{stem}.from-{}s.mcap", (c.time * 1e6).round() / 1e6),
            None => format!("{stem}.mcap"),
        };
        PathBuf::from("out").join(name)
    });
    let mut sim = Simulation::from_scene(&scene);
    let mut metadata = run_metadata(&scene_path, &text, &scene, &sim, threads);
    if let Some(file) = &args.scheme {
        // The scene text above already holds the file's fields.
        metadata.insert("scheme_file".into(), file.display().to_string());
    }
    match McapOutputPlugin::create_with_live(&out_path, metadata, args.live.as_deref()) {
        Ok(plugin) => {
            if let Some(addr) = &args.live {
                eprintln!("live view: open Foxglove and connect to ws://{addr}");
            }
            sim.add_plugin(plugin);
        }
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    }
    if let Some((ckpt_path, checkpoint)) = &resume
        && let Err(e) = checkpoint.restore(&mut sim)
    {
        eprintln!("error: {}: {e}", ckpt_path.display());
        return 2;
    }
    let ckpt_path = out_path.with_extension("ckpt");
    let mut next_checkpoint = args
        .checkpoint_every
        .map(|every| ((sim.clock().time / every).floor() + 1.0) * every);
    let steps = scene.step_count();
    eprintln!(
        "{}: {} particles, h = {:.4} m, Δt = {:e} s, {} steps to t = {} s; systems: {}",
        scene_path.display(),
        sim.particle_count(),
        scene.smoothing_length(),
        scene.scheme.time_step,
        steps,
        scene.end_time,
        sim.plugins().join(", ")
    );
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(steps);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:30} t = {msg} [{elapsed_precise} elapsed, ETA {eta_precise}] {per_sec}",
            )
            .expect("valid template"),
        );
        bar.enable_steady_tick(Duration::from_millis(250));
        bar
    };
    let interrupted = Arc::new(AtomicBool::new(false));
    let terminated = Arc::new(AtomicBool::new(false));
    // Ctrl-C and SIGTERM finish the current step, close the file, and exit 130 / 143.
    let _ = signal_hook::flag::register(signal_hook::consts::SIGINT, interrupted.clone());
    let _ = signal_hook::flag::register(signal_hook::consts::SIGTERM, terminated.clone());
    let stop = || interrupted.load(Ordering::Relaxed) || terminated.load(Ordering::Relaxed);
    let start = Instant::now();
    let mut result = sim.initialise();
    let first_step = sim.clock().step;
    while result.is_ok() && sim.clock().step < steps && !stop() {
        result = sim.step();
        let done = sim.clock().step;
        if done.is_multiple_of(64) || done == steps {
            bar.set_position(done);
            bar.set_message(format!("{:.3} s", sim.clock().time));
        }
        if let (Some(at), Some(every), Ok(())) = (next_checkpoint, args.checkpoint_every, &result)
            && sim.clock().time >= at - 0.5 * scene.scheme.time_step
        {
            if let Err(e) = Checkpoint::capture(&mut sim, &text).write(&ckpt_path) {
                eprintln!(
                    "warning: {}: checkpoint not written: {e}",
                    ckpt_path.display()
                );
            }
            next_checkpoint = Some(at + every);
        }
    }
    let stepped = sim.clock().step - first_step;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let closed = close_output(&mut sim.world);
    let particles = sim.particle_count() as f64;
    let file_bytes = std::fs::metadata(&out_path).map_or(0, |m| m.len());
    println!(
        "{} steps in {:.1} s ({:.0} steps/s, {:.3e} particle-steps/s), t = {:.4} s; output {}",
        stepped,
        wall,
        stepped as f64 / wall.max(1e-9),
        stepped as f64 * particles / wall.max(1e-9),
        sim.clock().time,
        out_path.display()
    );
    if let Ok(seconds) = &closed {
        println!(
            "output: {:.2} MB ({:.3} MB per simulated second), {:.1} % of the wall time",
            file_bytes as f64 * 1e-6,
            file_bytes as f64 * 1e-6 / sim.clock().time.max(1e-9),
            100.0 * seconds / wall.max(1e-9)
        );
    }
    if let Err(e) = closed {
        eprintln!(
            "error: {}: closing the output file: {e}",
            out_path.display()
        );
        return 1;
    }
    match result {
        Err(d) => {
            eprintln!("error: the run failed at {d}");
            1
        }
        Ok(()) if interrupted.load(Ordering::Relaxed) => {
            eprintln!(
                "interrupted at t = {:.4} s; the output is complete up to there",
                sim.clock().time
            );
            130
        }
        Ok(()) if terminated.load(Ordering::Relaxed) => {
            eprintln!(
                "terminated at t = {:.4} s; the output is complete up to there",
                sim.clock().time
            );
            143
        }
        Ok(()) => 0,
    }
}

fn run_metadata(
    path: &Path,
    text: &str,
    scene: &Scene,
    sim: &Simulation,
    threads: usize,
) -> RunMetadata {
    let mut m = RunMetadata::new();
    m.insert(
        "program".into(),
        format!("slosh-ecs {}", env!("CARGO_PKG_VERSION")),
    );
    m.insert("git_revision".into(), env!("SLOSH_GIT_REVISION").into());
    m.insert("scene_path".into(), path.display().to_string());
    m.insert("scene".into(), text.to_string());
    m.insert("plugins".into(), sim.plugins().join(", "));
    m.insert("threads".into(), threads.to_string());
    m.insert("particles".into(), sim.particle_count().to_string());
    m.insert(
        "smoothing_length".into(),
        scene.smoothing_length().to_string(),
    );
    m.insert("time_step".into(), scene.scheme.time_step.to_string());
    m.insert("sound_speed".into(), scene.scheme.sound_speed.to_string());
    m.insert("spacing".into(), scene.fluid.spacing.to_string());
    m.insert(
        "log_time".into(),
        "simulated time in nanoseconds from t = 0 (epoch 1970-01-01 in players)".into(),
    );
    m.insert(
        "start_time_unix_s".into(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs())
            .to_string(),
    );
    m
}
