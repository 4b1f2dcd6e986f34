//! Bouscasse et al. (2013) Series 5: violent sway of a shallow layer (h = 0.03 m, A = 2.333h,
//! ω = 1.231ω₁); the probe 0.05 m from the left wall against their measured elevation for
//! t/T in 8.5..11.

use super::{at_spacing, pairs, probe, steps_per_sample};
use crate::plot::{Figure, Panel, Series};
use crate::scene::{Motion, bundled};
use crate::validation::reference::bouscasse_series5;
use crate::validation::signal::{interpolate, rms};
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

pub fn run(level: Level) -> CaseRun {
    let spacing = match level {
        Level::Quick => 0.0075,
        Level::Full => 0.003,
    };
    let mut scene = bundled("bouscasse.ron", &[]);
    at_spacing(&mut scene, spacing);
    let Some(Motion::Sway {
        frequency: omega, ..
    }) = scene.motion
    else {
        unreachable!("the shallow case sways")
    };
    let period = 2.0 * std::f64::consts::PI / omega;
    let data = bouscasse_series5();
    let (phase_ref, eta_ref) = (data.column("t_over_T"), data.column("eta_m"));
    let last = phase_ref.iter().fold(0.0f64, |m, v| m.max(*v));
    let end = (last + 0.05) * period;
    let every = steps_per_sample(&scene, period / 400.0);
    let (mut phase, mut eta) = (vec![], vec![]);
    let run = run_scene(&scene, end, |sim| {
        if sim.clock().step % every == 0 {
            phase.push(sim.clock().time / period);
            eta.push(probe(sim, 0));
        }
    });
    let errors: Vec<f64> = phase_ref
        .iter()
        .zip(&eta_ref)
        .map(|(p, e)| interpolate(&phase, &eta, *p) - e)
        .collect();
    let peak_ref = eta_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let first = phase_ref.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    let sph_peak = phase
        .iter()
        .zip(&eta)
        .filter(|(p, _)| **p >= first && **p <= last)
        .fold(0.0f64, |m, (_, e)| m.max(e.abs()));
    let tolerance = match level {
        Level::Quick => 40.0,
        Level::Full => 20.0,
    };
    let metrics = vec![
        Metric::new(
            format!("RMS(probe − data) for t/T in {first:.2}..{last:.2}, % of the data's peak"),
            100.0 * rms(&errors) / peak_ref,
            "%",
            Tolerance::AtMost(tolerance),
            match level {
                Level::Full => {
                    "a violent shallow bore, a digitised figure, 10 particles over the depth: 20 % (our criterion)"
                }
                Level::Quick => "4 particles over the depth: twice the full criterion",
            },
        ),
        Metric::new(
            "peak |η| of the probe / the data's peak, same window",
            sph_peak / peak_ref,
            "",
            Tolerance::Between(0.7, 1.3),
            "bore heights at the wall within 30 % (our criterion)",
        ),
    ];
    let window: Vec<(f64, f64)> = pairs(&phase, &eta)
        .into_iter()
        .filter(|(p, _)| *p >= first - 0.5)
        .collect();
    let figure = Figure::single(
        Panel::new(
            format!(
                "Bouscasse et al. 2013 Series 5, probe 0.05 m from the left wall, Δx = {spacing} m"
            ),
            "t / T",
            "η [m]",
        )
        .with(Series::line("SPH probe", window))
        .with(Series::points(
            "Bouscasse et al. (digitised)",
            pairs(&phase_ref, &eta_ref),
        )),
    );
    CaseRun {
        metrics,
        figure: Some(figure),
        notes: vec![format!(
            "Δx = {spacing} m ({:.0} particles over the depth), Δt = {:.3e} s, c₀ = {} m/s, \
             {end:.1} s simulated.",
            0.03 / spacing,
            scene.scheme.time_step,
            scene.scheme.sound_speed
        )],
        failure: run.failure.map(|d| d.to_string()),
    }
}
