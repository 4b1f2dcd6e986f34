//! `slosh-ecs bench [SCENE] [--steps N] [--threads N[,N...]] [--rounds R] [--scale K]
//! [--profile] [--resume CHECKPOINT]`: the full step of a scene without output, timed after a
//! warm-up; one line of JSON.
//!
//! With `--rounds` and several thread counts, the rounds alternate the counts (1, 2, 1, 2,
//! ...), each from a fresh simulation, so that a shared host's drift between minutes falls
//! on every count alike; the line then carries each count's medians and the median of the
//! rounds' ratios, the figures docs/notes/performance-journal.md quotes.

use super::load_scene;
use crate::checkpoint::Checkpoint;
use crate::neighbours::{ClusterPairs, NeighbourGrid};
use crate::particles::{GhostParticles, ParticleStore};
use crate::profile::SetProfile;
use crate::scene::Scene;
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
    /// Worker threads [default: all cores]; a comma-separated list (`1,2`) times each
    /// count in every round, in turn.
    #[arg(long, value_delimiter = ',', num_args = 1)]
    pub threads: Vec<usize>,
    /// Timed rounds, each from a fresh simulation (and warm-up); the line reports the median
    /// round.
    #[arg(long, default_value_t = 1)]
    pub rounds: usize,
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
    /// A scheme file replacing fields of the scene's scheme, as for a run.
    #[arg(long, value_name = "FILE")]
    pub scheme: Option<PathBuf>,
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

/// One timed round: the JSON fields of one simulation's timed steps.
struct Round {
    threads: usize,
    steps_per_s: f64,
    json: serde_json::Value,
}

/// Runs the benchmark; returns the exit code.
pub fn bench(args: &BenchArgs) -> i32 {
    match prepare(args).and_then(|(scene, resume, pools)| {
        let mut rounds = Vec::with_capacity(args.rounds * pools.len());
        for _ in 0..args.rounds {
            for pool in &pools {
                rounds.push(pool.install(|| time_round(args, &scene, resume.as_ref()))?);
            }
        }
        Ok(rounds)
    }) {
        Ok(rounds) => {
            println!("{}", summary(args, rounds));
            0
        }
        Err((code, message)) => {
            eprintln!("error: {message}");
            code
        }
    }
}

/// The checkpoint a round starts from, and where it was read.
type Resume<'a> = (&'a std::path::Path, Checkpoint);

/// A failure: the exit code (2 for bad input, 1 for a failed run) and its one-line message.
type Failure = (i32, String);

/// The scene at the asked scale, the checkpoint to start from, and one pool per thread count.
fn prepare(
    args: &BenchArgs,
) -> Result<(Scene, Option<Resume<'_>>, Vec<rayon::ThreadPool>), Failure> {
    let bad = |e: String| (2, e);
    if args.rounds == 0 {
        return Err(bad("--rounds 0: must be at least 1".into()));
    }
    let counts: Vec<Option<usize>> = if args.threads.is_empty() {
        vec![None]
    } else {
        args.threads.iter().map(|&n| Some(n)).collect()
    };
    let pools = counts
        .into_iter()
        .map(super::thread_pool)
        .collect::<Result<Vec<_>, _>>()
        .map_err(bad)?;
    if !(args.scale.is_finite() && args.scale > 0.0) {
        return Err(bad(format!("--scale {}: must be positive", args.scale)));
    }
    let (mut scene, text) =
        load_scene(&args.scene, args.scheme.as_deref(), &args.set, None).map_err(bad)?;
    if let Some(path) = &args.resume
        && args.scale != 1.0
    {
        return Err(bad(format!(
            "--resume {}: a checkpoint holds the scene at its own resolution; drop --scale {}",
            path.display(),
            args.scale
        )));
    }
    let resume = super::read_resume(args.resume.as_deref(), &text).map_err(bad)?;
    scene.fluid.spacing /= args.scale;
    scene.scheme.time_step /= args.scale;
    if let Some(e) = crate::scene::check(&scene)
        .into_iter()
        .find(|f| f.is_error())
    {
        return Err(bad(format!(
            "--scale {}: {} (field `{}`)",
            args.scale, e.message, e.field
        )));
    }
    Ok((scene, resume, pools))
}

/// Builds the simulation, warms it up and times `args.steps` steps, in the calling pool.
fn time_round(
    args: &BenchArgs,
    scene: &Scene,
    resume: Option<&Resume<'_>>,
) -> Result<Round, Failure> {
    let mut sim = Simulation::from_scene(scene);
    if let Some((path, checkpoint)) = resume {
        checkpoint
            .restore(&mut sim)
            .map_err(|e| (2, format!("{}: {e}", path.display())))?;
    }
    if args.profile {
        sim.enable_profile();
    }
    sim.run_steps(args.warmup)
        .map_err(|d| (1, format!("the warm-up failed at {d}")))?;
    let rebuilds_before = sim.world.resource::<NeighbourGrid>().rebuilds;
    if let Some(mut profile) = sim.world.get_resource_mut::<SetProfile>() {
        profile.reset();
    }
    let start_time = sim.clock().time;
    let start = Instant::now();
    sim.run_steps(args.steps)
        .map_err(|d| (1, format!("the run failed at {d}")))?;
    let wall = start.elapsed().as_secs_f64();
    let particles = sim.particle_count() as f64;
    let ghosts = sim.world.resource::<GhostParticles>().len();
    // Neighbours inside the support per step, summed over particles (fluid and ghost
    // neighbours); each is evaluated twice per step by the predictor-corrector. These are
    // directed interactions (i with j and j with i count apart), so the figure stays
    // comparable when the symmetric pass computes one term for both.
    let store = sim.world.resource::<ParticleStore>();
    let pairs: u64 = if store.neighbour_count.iter().any(|&c| c > 0) {
        store.neighbour_count.iter().map(|&c| u64::from(c)).sum()
    } else {
        // No free-surface count in the scene: counted here, once, outside the timing.
        let grid = sim.world.resource::<NeighbourGrid>();
        let (view, ghosts) = (
            store.fields(),
            sim.world.resource::<GhostParticles>().fields(),
        );
        (0..store.len())
            .map(|i| {
                let mut n = 0;
                grid.for_each_neighbour(i, store.pos[i], &view, &ghosts, |_, _, _, _| n += 1);
                n
            })
            .sum()
    };
    let steps = args.steps as f64;
    let grid = sim.world.resource::<NeighbourGrid>();
    let walked = match sim.world.get_resource::<ClusterPairs>() {
        Some(clusters) if !grid.keeps_lists() => clusters.walked_pairs(),
        _ => grid.listed_pairs(),
    };
    let rebuilds = grid.rebuilds - rebuilds_before;
    let threads = rayon::current_num_threads();
    let mut json = serde_json::json!({
        "scene": args.scene.display().to_string(),
        "scale": args.scale,
        "particles": sim.particle_count(),
        "ghosts": ghosts,
        "neighbours_per_particle": pairs as f64 / particles,
        // Entries of the kept lists (within support + skin), or with the lanes and no lists
        // the lanes' pairs, and the skin at the end: what the pair loops walk, against what
        // they evaluate.
        "listed_neighbours_per_particle": walked as f64 / particles,
        "skin_over_support": grid.skin / grid.support,
        "steps": args.steps,
        // Simulated time at the first timed step [s]: the warm-up's, after the checkpoint's
        // with --resume.
        "start_time_s": start_time,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "particle_steps_per_s": steps * particles / wall,
        "pair_evaluations_per_s": 2.0 * pairs as f64 * steps / wall,
        "neighbour_rebuilds": rebuilds,
        "steps_per_neighbour_rebuild": (rebuilds > 0).then(|| steps / rebuilds as f64),
        "threads": threads,
    });
    if let Some(profile) = sim.world.get_resource::<SetProfile>() {
        json["profile_us_per_step"] = profile.per_step_micros(args.steps);
    }
    Ok(Round {
        threads,
        steps_per_s: steps / wall,
        json,
    })
}

/// The middle value of `values` (the lower of the two middle ones for an even count).
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[(sorted.len() - 1) / 2]
}

/// The line: the fields of the median round of the largest thread count (the only one by
/// default); with more than one round or count, each count's rounds and medians, and the
/// median over the rounds of the largest count's rate over the smallest's.
fn summary(args: &BenchArgs, rounds: Vec<Round>) -> serde_json::Value {
    let per_round = rounds.len() / args.rounds;
    let of_count = |k: usize| -> Vec<&Round> { rounds.iter().skip(k).step_by(per_round).collect() };
    let threads = |&k: &usize| rounds[k].threads;
    let largest = (0..per_round).max_by_key(threads).expect("a thread count");
    let smallest = (0..per_round).min_by_key(threads).expect("a thread count");
    let headline = of_count(largest);
    let rates: Vec<f64> = headline.iter().map(|r| r.steps_per_s).collect();
    let middle = median(&rates);
    let mut json = headline
        .iter()
        .find(|r| r.steps_per_s == middle)
        .expect("the median is one of the rounds")
        .json
        .clone();
    // The process's peak, over every round.
    let peak = peak_rss_bytes();
    json["peak_rss_bytes"] = peak.into();
    json["bytes_per_particle"] = (peak as f64 / json["particles"].as_f64().unwrap_or(1.0)).into();
    json["rounds"] = args.rounds.into();
    if rounds.len() > 1 {
        let counts: Vec<serde_json::Value> = (0..per_round)
            .map(|k| {
                let of = of_count(k);
                let rates: Vec<f64> = of.iter().map(|r| r.steps_per_s).collect();
                serde_json::json!({
                    "threads": of[0].threads,
                    "steps_per_s_median": median(&rates),
                    "steps_per_s": rates,
                })
            })
            .collect();
        json["by_threads"] = counts.into();
    }
    if rounds[largest].threads > rounds[smallest].threads {
        let base = of_count(smallest);
        let ratios: Vec<f64> = headline
            .iter()
            .zip(&base)
            .map(|(h, b)| h.steps_per_s / b.steps_per_s)
            .collect();
        json["speedup"] = serde_json::json!({
            "threads": headline[0].threads,
            "over_threads": base[0].threads,
            "median": median(&ratios),
            "rounds": ratios,
        });
    }
    json
}
