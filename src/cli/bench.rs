//! `slosh-ecs bench [SCENE] [--steps N] [--threads N] [--scale K] [--profile] [--resume
//! CHECKPOINT]`: the full step of a scene without output, timed after a warm-up; one line
//! of JSON.

use super::load_scene;
use crate::neighbours::NeighbourGrid;
use crate::particles::{GhostParticles, ParticleStore};
use crate::profile::SetProfile;
use crate::simulation::Simulation;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `bench`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// The scene file (RON).
    #[arg(default_value = "scenes/case1.ron")]
    pub scene: PathBuf,
    /// Timed steps.
    #[arg(long, default_value_t = 500)]
    pub steps: u64,
    /// Warm-up steps before timing.
    #[arg(long, default_value_t = 20)]
    pub warmup: u64,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Make the same tank K times finer: spacing and Δt divided by K (K² particles).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Also time every system set inside the step, printed as `profile_us_per_step`:
    /// microseconds per step, by schedule and set (`crate::profile`).
    #[arg(long)]
    pub profile: bool,
    /// Override a scene field, as for a run.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Start from a checkpoint written by a run of the same scene and overrides
    /// (`slosh-ecs run --checkpoint-every`), e.g. to time developed flow without a long
    /// warm-up; the warm-up steps then follow the checkpoint. Not with `--scale`.
    #[arg(long, value_name = "CHECKPOINT")]
    pub resume: Option<PathBuf>,
}

/// Peak resident set size of this process \[bytes\] (Linux; 0 elsewhere).
pub fn peak_rss_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// Runs the benchmark; returns the exit code.
pub fn bench(args: &BenchArgs) -> i32 {
    let pool = match super::thread_pool(args.threads) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if !(args.scale.is_finite() && args.scale > 0.0) {
        eprintln!("error: --scale {}: must be positive", args.scale);
        return 2;
    }
    let (mut scene, text) = match load_scene(&args.scene, &args.set, None) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if let Some(path) = &args.resume
        && args.scale != 1.0
    {
        eprintln!(
            "error: --resume {}: a checkpoint holds the scene at its own resolution; \
             drop --scale {}",
            path.display(),
            args.scale
        );
        return 2;
    }
    let resume = match super::read_resume(args.resume.as_deref(), &text) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    scene.fluid.spacing /= args.scale;
    scene.scheme.time_step /= args.scale;
    if let Some(e) = crate::scene::check(&scene)
        .into_iter()
        .find(|f| f.is_error())
    {
        eprintln!(
            "error: --scale {}: {} (field `{}`)",
            args.scale, e.message, e.field
        );
        return 2;
    }
    pool.install(|| {
        let mut sim = Simulation::from_scene(&scene);
        if let Some((path, checkpoint)) = &resume
            && let Err(e) = checkpoint.restore(&mut sim)
        {
            eprintln!("error: {}: {e}", path.display());
            return 2;
        }
        if args.profile {
            sim.enable_profile();
        }
        if let Err(d) = sim.run_steps(args.warmup) {
            eprintln!("error: the warm-up failed at {d}");
            return 1;
        }
        let rebuilds_before = sim.world.resource::<NeighbourGrid>().rebuilds;
        if let Some(mut profile) = sim.world.get_resource_mut::<SetProfile>() {
            profile.reset();
        }
        let start_time = sim.clock().time;
        let start = Instant::now();
        if let Err(d) = sim.run_steps(args.steps) {
            eprintln!("error: the run failed at {d}");
            return 1;
        }
        let wall = start.elapsed().as_secs_f64();
        let particles = sim.particle_count() as f64;
        let ghosts = sim.world.resource::<GhostParticles>().len();
        // Neighbours inside the support per step, summed over particles (fluid and ghost
        // neighbours); each is evaluated twice per step by the predictor-corrector. These
        // are directed interactions (i with j and j with i count apart), so the figure stays
        // comparable when the symmetric pass computes one term for both.
        let store = sim.world.resource::<ParticleStore>();
        let pairs: u64 = if store.neighbour_count.iter().any(|&c| c > 0) {
            store.neighbour_count.iter().map(|&c| u64::from(c)).sum()
        } else {
            sim.world.resource::<NeighbourGrid>().listed_pairs() as u64
        };
        let steps = args.steps as f64;
        let grid = sim.world.resource::<NeighbourGrid>();
        let rebuilds = grid.rebuilds - rebuilds_before;
        let mut json = serde_json::json!({
            "scene": args.scene.display().to_string(),
            "scale": args.scale,
            "particles": sim.particle_count(),
            "ghosts": ghosts,
            "neighbours_per_particle": pairs as f64 / particles,
            // Entries of the kept lists (within support + skin), and the skin at the end:
            // what the pair loops walk, against what they evaluate.
            "listed_neighbours_per_particle": grid.listed_pairs() as f64 / particles,
            "skin_over_support": grid.skin / grid.support,
            "steps": args.steps,
            // Simulated time at the first timed step [s]: the warm-up's, after the
            // checkpoint's with --resume.
            "start_time_s": start_time,
            "wall_s": wall,
            "steps_per_s": steps / wall,
            "particle_steps_per_s": steps * particles / wall,
            "pair_evaluations_per_s": 2.0 * pairs as f64 * steps / wall,
            "neighbour_rebuilds": rebuilds,
            "steps_per_neighbour_rebuild": (rebuilds > 0).then(|| steps / rebuilds as f64),
            "threads": rayon::current_num_threads(),
            "peak_rss_bytes": peak_rss_bytes(),
            "bytes_per_particle": peak_rss_bytes() as f64 / particles,
        });
        if let Some(profile) = sim.world.get_resource::<SetProfile>() {
            json["profile_us_per_step"] = profile.per_step_micros(args.steps);
        }
        println!("{json}");
        0
    })
}
