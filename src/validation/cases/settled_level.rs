//! The paper's Fig. 1 claim: after a dam break has come to rest, the level must equal the
//! initial area over the tank width. APD shifting with the global u_max coefficient spreads
//! the particles and raises it; the local coefficient (Eq. 11) must not.

use super::{at_spacing, pairs, steps_per_sample};
use crate::particles::ParticleStore;
use crate::plot::{Figure, Panel, Series};
use crate::scene::{FluidBody, Scene, bundled};
use crate::systems::apd::{ApdVelocity, Shifting};
use crate::tank::Tank;
use crate::validation::measure::surface_level;
use crate::validation::signal::mean;
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

/// β of the global-u_max APD (Eq. 10): the top of the paper's range 0.01–0.05.
pub(crate) const GLOBAL_BETA: f64 = 0.05;

/// The settled level is averaged over this last stretch of the run [s].
const AVERAGE_OVER: f64 = 2.0;

/// A run's level history: (t, surface level, Σm/ρ / L).
pub(crate) struct LevelHistory {
    pub t: Vec<f64>,
    pub surface: Vec<f64>,
    pub volume: Vec<f64>,
    pub failure: Option<String>,
}

impl LevelHistory {
    pub(crate) fn settled(&self) -> f64 {
        let end = self.t.last().copied().unwrap_or(0.0);
        let tail: Vec<f64> = self
            .t
            .iter()
            .zip(&self.surface)
            .filter(|(t, _)| **t >= end - AVERAGE_OVER)
            .map(|(_, l)| *l)
            .collect();
        mean(&tail)
    }
}

fn history(scene: &Scene, end: f64) -> LevelHistory {
    let every = steps_per_sample(scene, 0.05);
    let margin = 3.0 * scene.smoothing_length();
    let spacing = scene.fluid.spacing;
    let mut h = LevelHistory {
        t: vec![],
        surface: vec![],
        volume: vec![],
        failure: None,
    };
    let run = run_scene(scene, end, |sim| {
        if sim.clock().step % every == 0 {
            let store = sim.world.resource::<ParticleStore>();
            let tank = sim.world.resource::<Tank>();
            h.t.push(sim.clock().time);
            h.surface
                .push(surface_level(store, tank, spacing, margin).unwrap_or(f64::NAN));
            h.volume.push(sim.stats().settled_level);
        }
    });
    h.failure = run.failure.map(|d| d.to_string());
    h
}

/// The dam break of `dam_break.ron` at `spacing` run to `end` with local APD and with
/// global APD: the settled-level comparison of the paper's Fig. 1.
pub(crate) struct LocalAgainstGlobal {
    /// The scene both runs start from.
    pub scene: Scene,
    /// Initial area over the tank width [m].
    pub expected: f64,
    /// Local APD (Eq. 11).
    pub local: LevelHistory,
    /// Global APD (Eq. 10, β = [`GLOBAL_BETA`]).
    pub global: LevelHistory,
}

/// The bundled dam break (under the validation's scheme file, if one is set) at `spacing`,
/// and its initial area over the tank width [m].
fn dam_break(spacing: f64) -> (Scene, f64) {
    let mut scene = bundled("dam_break.ron", &[]);
    at_spacing(&mut scene, spacing);
    let FluidBody::Column { width, height } = scene.fluid.body else {
        unreachable!("a column")
    };
    let expected = width * height / scene.tank.length;
    (scene, expected)
}

/// Runs both dam breaks.
pub(crate) fn local_against_global(spacing: f64, end: f64) -> LocalAgainstGlobal {
    let (scene, expected) = dam_break(spacing);
    // A scheme without APD gets the paper's block, with its defaults, for this comparison
    // of APD's two coefficients, which is what it measures.
    let shifting = scene.get::<Shifting>().copied().unwrap_or_else(|| {
        ron::from_str("(velocity: Local, beta: 1.0)").expect("the paper's APD block")
    });
    let with = |velocity: ApdVelocity, beta: f64| {
        let mut s = scene.clone();
        s.set(Some(Shifting {
            velocity,
            beta,
            ..shifting
        }));
        history(&s, end)
    };
    // Eq. 11 needs no β (the scenes' 1; a scheme file's own local β is kept); Eq. 10's
    // global form takes β in 0.01–0.05.
    let local_beta = match shifting.velocity {
        ApdVelocity::Local => shifting.beta,
        ApdVelocity::Global => 1.0,
    };
    let local = with(ApdVelocity::Local, local_beta);
    let global = with(ApdVelocity::Global, GLOBAL_BETA);
    LocalAgainstGlobal {
        expected,
        scene,
        local,
        global,
    }
}

/// The tolerance on the settled level's error [%] at `level`, and why.
fn level_tolerance(level: Level, spacing: f64, expected: f64) -> (f64, String) {
    match level {
        Level::Full => (0.2, "the issue's target at Δx = 0.01 m".to_string()),
        Level::Quick => {
            let tolerance = 100.0 * 0.25 * spacing / expected;
            (
                tolerance,
                format!(
                    "a surface read off particle centres is good to about Δx/4 \
                     ({tolerance:.1} % of the level at Δx = {spacing} m)"
                ),
            )
        }
    }
}

pub fn run(level: Level) -> CaseRun {
    let (spacing, end) = match level {
        Level::Quick => (0.025, 8.0),
        Level::Full => (0.01, 25.0),
    };
    let (scene, expected) = dam_break(spacing);
    if scene.get::<Shifting>().is_none() {
        return without_shifting(&scene, expected, level, end);
    }
    let LocalAgainstGlobal {
        scene: base,
        expected,
        local,
        global,
    } = local_against_global(spacing, end);
    let err = |h: &LevelHistory| 100.0 * (h.settled() / expected - 1.0);
    let (local_tolerance, why) = level_tolerance(level, spacing, expected);
    let metrics = vec![
        Metric::new(
            "settled level error, local APD (Eq. 11)",
            err(&local),
            "%",
            Tolerance::Between(-local_tolerance, local_tolerance),
            why,
        ),
        Metric::new(
            "settled level, global APD minus local APD",
            1000.0 * (global.settled() - local.settled()),
            "mm",
            match level {
                Level::Full => Tolerance::AtLeast(0.0),
                Level::Quick => Tolerance::AtLeast(-250.0 * spacing),
            },
            match level {
                Level::Full => "the paper's Fig. 1: the global u_max coefficient raises the \
                                level, the local one does not"
                    .to_string(),
                Level::Quick => format!(
                    "at Δx = {spacing} m after {end} s the water still moves and the sign is \
                     not resolved (a change of summation order alone moved the difference by \
                     0.9 mm): only a drop beyond the level's resolution Δx/4 fails; the sign \
                     is the full level's test"
                ),
            },
        ),
    ];
    let mut notes = vec![format!(
        "Δx = {spacing} m, Δt = {:.3e} s, {end} s simulated; expected level {expected:.4} m; \
         settled (mean of the last {AVERAGE_OVER} s) local {:.4} m ({:+.2} %), global {:.4} m \
         ({:+.2} %); Σm/ρ over the width at the end: local {:.4} m, global {:.4} m.",
        base.scheme.time_step,
        local.settled(),
        err(&local),
        global.settled(),
        err(&global),
        local.volume.last().copied().unwrap_or(f64::NAN),
        global.volume.last().copied().unwrap_or(f64::NAN),
    )];
    let failure = match (&local.failure, &global.failure) {
        (None, None) => None,
        (l, g) => {
            let describe =
                |name: &str, f: &Option<String>| f.as_ref().map(|f| format!("{name} APD run: {f}"));
            let parts: Vec<String> = [describe("local", l), describe("global", g)]
                .into_iter()
                .flatten()
                .collect();
            notes.push(parts.join("; "));
            Some(parts.join("; "))
        }
    };
    let figure = Figure::single(
        Panel::new(
            format!("Dam break until still: free-surface level (Δx = {spacing} m)"),
            "t [s]",
            "level [m]",
        )
        .with(Series::line(
            "local APD (Eq. 11)",
            pairs(&local.t, &local.surface),
        ))
        .with(Series::line(
            format!("global APD (u_max, β = {GLOBAL_BETA})"),
            pairs(&global.t, &global.surface),
        ))
        .with(Series::line(
            "initial area / width",
            vec![(0.0, expected), (end, expected)],
        )),
    );
    CaseRun {
        metrics,
        figure: Some(figure),
        notes,
        failure,
    }
}

/// A scheme without APD (`shifting: None`): the settled level
/// of its one dam break; the local-against-global comparison needs APD and is not made.
fn without_shifting(scene: &Scene, expected: f64, level: Level, end: f64) -> CaseRun {
    let spacing = scene.fluid.spacing;
    let run = history(scene, end);
    let error = 100.0 * (run.settled() / expected - 1.0);
    let (tolerance, why) = level_tolerance(level, spacing, expected);
    let metrics = vec![Metric::new(
        "settled level error, without shifting",
        error,
        "%",
        Tolerance::Between(-tolerance, tolerance),
        why,
    )];
    let mut notes = vec![format!(
        "Δx = {spacing} m, Δt = {:.3e} s, {end} s simulated; expected level {expected:.4} m; \
         settled (mean of the last {AVERAGE_OVER} s) {:.4} m ({error:+.2} %); Σm/ρ over the \
         width at the end {:.4} m. The scheme has no APD shifting, so the paper's comparison \
         of its local and global coefficients is not made.",
        scene.scheme.time_step,
        run.settled(),
        run.volume.last().copied().unwrap_or(f64::NAN),
    )];
    notes.extend(run.failure.clone());
    let figure = Figure::single(
        Panel::new(
            format!("Dam break until still: free-surface level (Δx = {spacing} m)"),
            "t [s]",
            "level [m]",
        )
        .with(Series::line("no shifting", pairs(&run.t, &run.surface)))
        .with(Series::line(
            "initial area / width",
            vec![(0.0, expected), (end, expected)],
        )),
    );
    CaseRun {
        metrics,
        figure: Some(figure),
        notes,
        failure: run.failure,
    }
}
