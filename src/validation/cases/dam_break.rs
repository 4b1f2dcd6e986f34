//! Dam breaks: the surge front of an n² = 2 column against Martin & Moyce (1952), and the
//! impact pressure on the downstream wall against Lobovsky et al. (2014).

use super::{at_spacing, pairs};
use crate::fluid::Fluid;
use crate::math::wide;
use crate::particles::ParticleStore;
use crate::plot::{Figure, Panel, Series};
use crate::scene::{FluidBody, bundled};
use crate::tank::Tank;
use crate::validation::measure::{pressure_at, surge_front};
use crate::validation::reference::{
    Table, lobovsky_event5, martin_moyce_a1p125in, martin_moyce_a2p25in,
};
use crate::validation::signal::{interpolate, mean, rms};
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

/// Last non-dimensional time T = t√(2g/a) compared.
const FRONT_T_END: f64 = 3.0;

pub fn front(level: Level) -> CaseRun {
    let (spacing, tolerance) = match level {
        Level::Quick => (0.02, 6.0),
        Level::Full => (0.01, 3.0),
    };
    let mut scene = bundled("dam_break.ron", &[]);
    at_spacing(&mut scene, spacing);
    let FluidBody::Column { width: a, .. } = scene.fluid.body else {
        unreachable!("the dam break is a column")
    };
    let time_scale = (2.0 * scene.scheme.gravity / a).sqrt();
    let end = 1.05 * FRONT_T_END / time_scale;
    let (mut big_t, mut z) = (vec![], vec![]);
    let run = run_scene(&scene, end, |sim| {
        let store = sim.world.resource::<ParticleStore>();
        let tank = sim.world.resource::<Tank>();
        big_t.push(sim.clock().time * time_scale);
        z.push(surge_front(store, tank, spacing) / a);
    });
    let sets = [
        ("a = 2.25 in", martin_moyce_a2p25in()),
        ("a = 1.125 in", martin_moyce_a1p125in()),
    ];
    let mut metrics = Vec::new();
    let mut panel = Panel::new(
        format!("Dam break surge front, n² = 2, a = {a} m, Δx = {spacing} m"),
        "T = t √(2g/a)",
        "Z = x / a",
    )
    .with(Series::line("SPH", pairs(&big_t, &z)));
    for (label, table) in &sets {
        let (tr, zr) = (table.column("T"), table.column("Z"));
        let errors: Vec<f64> = tr
            .iter()
            .zip(&zr)
            .filter(|(t, _)| **t > 0.0 && **t <= FRONT_T_END)
            .map(|(t, zref)| interpolate(&big_t, &z, *t) / zref - 1.0)
            .collect();
        metrics.push(Metric::new(
            format!("front RMS relative error, Martin & Moyce {label}, T ≤ {FRONT_T_END}"),
            100.0 * rms(&errors),
            "%",
            Tolerance::AtMost(tolerance),
            match level {
                Level::Full => "the issue's target at Δx = 0.01 m; the digitisations agree with each other within about 3 %",
                Level::Quick => "twice the full target at twice the spacing",
            },
        ));
        panel = panel.with(Series::points(
            format!("Martin & Moyce {label}"),
            pairs(&tr, &zr),
        ));
    }
    CaseRun {
        metrics,
        figure: Some(Figure::single(panel)),
        notes: vec![format!(
            "Δx = {spacing} m (a/Δx = {:.0}), Δt = {:.3e} s; the front is the largest particle x \
             plus Δx/2, from the left wall.",
            a / spacing,
            scene.scheme.time_step
        )],
        failure: run.failure.map(|d| d.to_string()),
    }
}

/// Height of Lobovsky's sensor 1 above the bottom [m].
const SENSOR_1_HEIGHT: f64 = 0.003;
/// Impact: the first time p/(ρgH) exceeds this.
const IMPACT_LEVEL: f64 = 0.5;
/// Window of the quasi-static load after the impact, in τ.
const AFTER_IMPACT: (f64, f64) = (3.5, 5.5);

/// (impact τ, peak p*, mean p* after the impact) of a series.
fn pressure_features(tau: &[f64], p: &[f64]) -> (f64, f64, f64) {
    let impact = tau
        .iter()
        .zip(p)
        .find(|(_, p)| **p > IMPACT_LEVEL)
        .map_or(f64::NAN, |(t, _)| *t);
    let peak = p.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v));
    let after: Vec<f64> = tau
        .iter()
        .zip(p)
        .filter(|(t, _)| (AFTER_IMPACT.0..=AFTER_IMPACT.1).contains(*t))
        .map(|(_, p)| *p)
        .collect();
    (impact, peak, mean(&after))
}

pub fn pressure(level: Level) -> CaseRun {
    let spacing = match level {
        Level::Quick => 0.02,
        Level::Full => 0.01,
    };
    let mut scene = bundled("lobovsky.ron", &[]);
    at_spacing(&mut scene, spacing);
    let FluidBody::Column { height, .. } = scene.fluid.body else {
        unreachable!("a column")
    };
    let g = scene.scheme.gravity;
    let tau_scale = (g / height).sqrt();
    let end = 7.0 / tau_scale;
    let sensor = glam::DVec2::new(0.5 * scene.tank.length, SENSOR_1_HEIGHT);
    let (mut tau, mut p) = (vec![], vec![]);
    let run = run_scene(&scene, end, |sim| {
        let store = sim.world.resource::<ParticleStore>();
        let fluid = sim.world.resource::<Fluid>();
        tau.push(sim.clock().time * tau_scale);
        let pressure = pressure_at(store, fluid, sensor).unwrap_or(0.0);
        p.push(pressure / (wide(fluid.rest_density) * g * height));
    });
    let data: Table = lobovsky_event5();
    let (tau_ref, p_ref) = (data.column("tau"), data.column("p_star_sensor_1"));
    let (impact_ref, peak_ref, after_ref) = pressure_features(&tau_ref, &p_ref);
    let (impact, peak, after) = pressure_features(&tau, &p);
    let metrics = vec![
        Metric::new(
            format!(
                "impact time (first p* > {IMPACT_LEVEL}), error against the experiment's τ = {impact_ref:.3}"
            ),
            100.0 * (impact / impact_ref - 1.0),
            "%",
            Tolerance::Between(-3.0, 3.0),
            "the impact time is the surge front's arrival: the front case's 3 %",
        ),
        Metric::new(
            format!("impact peak p* / the experiment's {peak_ref:.2}"),
            peak / peak_ref,
            "",
            Tolerance::Between(0.5, 1.5),
            "impact peaks scatter widely between repetitions of the experiment (Lobovsky et \
             al. 2014 report statistics over 100 runs; this series is one of them), so ±50 %",
        ),
        Metric::new(
            format!(
                "mean p* for τ in {}..{} / the experiment's {after_ref:.3}",
                AFTER_IMPACT.0, AFTER_IMPACT.1
            ),
            after / after_ref,
            "",
            Tolerance::Between(0.8, 1.2),
            "the load after the impact is repeatable in the experiment; ±20 %",
        ),
    ];
    let decimated: Vec<(f64, f64)> = tau_ref
        .iter()
        .zip(&p_ref)
        .step_by(8)
        .map(|(t, p)| (*t, *p))
        .collect();
    let figure = Figure::single(
        Panel::new(
            format!(
                "Dam break H = {height} m, sensor 1 (z = 3 mm, downstream wall), Δx = {spacing} m"
            ),
            "τ = t √(g/H)",
            "p / (ρ g H)",
        )
        .with(Series::line(
            "Lobovsky et al. 2014, peak event 5",
            decimated,
        ))
        .with(Series::line(
            "SPH (Shepard interpolation at the sensor)",
            pairs(&tau, &p),
        )),
    );
    CaseRun {
        metrics,
        figure: Some(figure),
        notes: vec![format!(
            "Δx = {spacing} m, Δt = {:.3e} s; SPH impact τ = {impact:.3}, peak {peak:.2}, mean \
             after impact {after:.3}. The sensor (3 mm) lies inside the first particle layer \
             (Δx/2 = {:.1} mm).",
            scene.scheme.time_step,
            500.0 * spacing
        )],
        failure: run.failure.map(|d| d.to_string()),
    }
}
