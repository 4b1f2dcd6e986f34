//! A tank at rest (D = 0.30 m): the pressure must stay ρ₀g(D − z), the fluid at rest and the
//! level where it started.

use super::{at_spacing, pairs, steps_per_sample};
use crate::fluid::Fluid;
use crate::math::wide;
use crate::particles::ParticleStore;
use crate::plot::{Figure, Panel, Series};
use crate::scene::{FluidBody, bundled};
use crate::tank::Tank;
use crate::validation::measure::{hydrostatic_pressure_error, max_speed, surface_level};
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

pub fn run(level: Level) -> CaseRun {
    let (spacing, end) = match level {
        Level::Quick => (0.03, 3.0),
        Level::Full => (0.01, 10.0),
    };
    let mut scene = bundled("hydrostatic.ron", &[]);
    at_spacing(&mut scene, spacing);
    let FluidBody::Layer { depth, .. } = scene.fluid.body else {
        unreachable!("the hydrostatic scene is a layer")
    };
    let g = scene.scheme.gravity;
    let every = steps_per_sample(&scene, 0.02);
    let margin = 3.0 * scene.smoothing_length();
    let (mut t, mut speed, mut l2, mut level_drift) = (vec![], vec![], vec![], vec![]);
    let mut start_level = None;
    let run = run_scene(&scene, end, |sim| {
        if sim.clock().step % every != 0 {
            return;
        }
        let store = sim.world.resource::<ParticleStore>();
        let fluid = sim.world.resource::<Fluid>();
        let tank = sim.world.resource::<Tank>();
        let lv = surface_level(store, tank, spacing, margin).unwrap_or(f64::NAN);
        let l0 = *start_level.get_or_insert(lv);
        t.push(sim.clock().time);
        speed.push(max_speed(store) / (g * depth).sqrt());
        l2.push(100.0 * hydrostatic_pressure_error(store, fluid, depth));
        level_drift.push(100.0 * (lv - l0) / depth);
    });
    let store = run.sim.world.resource::<ParticleStore>();
    let fluid = *run.sim.world.resource::<Fluid>();
    let max_spurious = speed.iter().fold(0.0f64, |m, v| m.max(*v));
    let drift = level_drift.last().copied().unwrap_or(f64::NAN);
    let metrics = vec![
        Metric::new(
            "pressure profile, relative L2 error at the end",
            *l2.last().unwrap_or(&f64::NAN),
            "%",
            Tolerance::AtMost(2.0),
            "WCSPH with a periodic density filter keeps particle pressure noise at 1–2 % of \
             ρ₀gD in a tank at rest (Colagrossi & Landrini 2003; Adami et al. 2012)",
        ),
        Metric::new(
            "max spurious speed / √(gD), whole run",
            max_spurious,
            "",
            Tolerance::AtMost(0.01),
            "a tank at rest should settle with spurious speeds of order 10⁻³ √(gD) \
             (Adami et al. 2012); 0.01 allows ten times that",
        ),
        Metric::new(
            "drift of the free-surface level at the end, relative to D",
            drift,
            "%",
            Tolerance::Between(-0.5, 0.5),
            "the level of a tank at rest must not move; 0.5 % of D is 0.15Δx at Δx = 0.01 m",
        ),
    ];
    let mut profile: Vec<(f64, f64)> = store
        .pos
        .iter()
        .zip(&store.pressure)
        .map(|(p, pr)| {
            (
                wide(*pr) / (wide(fluid.rest_density) * g * depth),
                p.y / depth,
            )
        })
        .collect();
    profile.sort_by(|a, b| a.1.total_cmp(&b.1));
    let exact = vec![(0.0, 1.0), (1.0, 0.0)];
    let figure = Figure {
        panels: vec![
            Panel::new(
                format!("Pressure at t = {end} s (Δx = {spacing} m)"),
                "p / (ρ₀ g D)",
                "z / D",
            )
            .with(Series::points("particles", profile))
            .with(Series::line("ρ₀ g (D − z)", exact)),
            Panel::new("Spurious motion and level", "t [s]", "")
                .with(Series::line("max |u| / √(gD)", pairs(&t, &speed)))
                .with(Series::line(
                    "level drift [% of D]",
                    pairs(&t, &level_drift),
                ))
                .with(Series::line("pressure L2 error [%]", pairs(&t, &l2))),
        ],
    };
    CaseRun {
        metrics,
        figure: Some(figure),
        notes: vec![format!(
            "Δx = {spacing} m, Δt = {:.3e} s, {end} s simulated, free-surface pressure {:?} \
             (the paper's scenes' setting).",
            scene.scheme.time_step,
            scene
                .get::<crate::systems::free_surface::FreeSurfaceDetection>()
                .map(|f| f.pressure)
        )],
        failure: run.failure.map(|d| d.to_string()),
    }
}
