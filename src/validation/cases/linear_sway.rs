//! Small-amplitude forced sway (A = 2 mm) and roll (θ₀ = 0.002 rad about the bottom's
//! centre) of the Case 1 tank: the probe against linear theory started the way the engine
//! starts (fluid at rest relative to the tank).

use super::{at_spacing, pairs, probe, probes, steps_per_sample};
use crate::plot::{Figure, Panel, Series};
use crate::scene::{FluidBody, Motion, MotionSignal, bundled};
use crate::validation::linear_theory::{RectangularTank, Start};
use crate::validation::signal::rms;
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

pub fn above_resonance(level: Level) -> CaseRun {
    run(level, 3.488, Forcing::Sway)
}

pub fn below_resonance(level: Level) -> CaseRun {
    run(level, 2.5, Forcing::Sway)
}

pub fn roll_below_resonance(level: Level) -> CaseRun {
    run(level, 2.5, Forcing::Roll)
}

/// Which motion forces the tank.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Forcing {
    /// `scenes/linear_sway.ron`: x_T = A sin ωt.
    Sway,
    /// `scenes/linear_roll.ron`: θ = θ₀ sin ωt about a pivot on the centre line.
    Roll,
}

/// Odd modes summed: the series converges like 1/n² at the probe 5 cm from the wall.
const MODES: u32 = 400;

fn run(level: Level, omega: f64, forcing: Forcing) -> CaseRun {
    let (spacing, end, tolerance) = match level {
        Level::Quick => (0.02, 4.0, 15.0),
        Level::Full => (0.01, 10.0, 3.0),
    };
    let (file, name) = match forcing {
        Forcing::Sway => ("linear_sway.ron", "sway"),
        Forcing::Roll => ("linear_roll.ron", "roll"),
    };
    let mut scene = bundled(file, &[]);
    at_spacing(&mut scene, spacing);
    let FluidBody::Layer { depth, .. } = scene.fluid.body else {
        unreachable!("a layer")
    };
    let tank = RectangularTank {
        length: scene.tank.length,
        depth,
        gravity: scene.scheme.gravity,
    };
    // The forced elevation at distance s from the left wall and time t, and the label of
    // the motion's amplitude.
    let (theory_at, amplitude): (Box<dyn Fn(f64, f64) -> f64>, String) = match scene.motion {
        Some(Motion::Sway {
            amplitude,
            ref mut frequency,
            phase,
        }) => {
            *frequency = omega;
            assert_eq!(phase, 0.0, "linear theory here is for x_T = A sin ωt");
            (
                Box::new(move |s, t| {
                    tank.sway_elevation(s, t, amplitude, omega, Start::RestInTank, MODES)
                }),
                format!("A = {amplitude} m"),
            )
        }
        Some(Motion::Rigid {
            pivot,
            roll:
                Some(MotionSignal::Harmonic {
                    amplitude,
                    ref mut frequency,
                    phase,
                }),
            surge: None,
            heave: None,
        }) => {
            *frequency = omega;
            assert!(
                phase == 0.0 && pivot.0 == 0.0,
                "linear theory here is for θ = θ₀ sin ωt about the centre line"
            );
            (
                Box::new(move |s, t| tank.roll_elevation(s, t, amplitude, omega, pivot.1, MODES)),
                format!("θ₀ = {amplitude} rad"),
            )
        }
        _ => unreachable!("the linear scenes sway or roll harmonically"),
    };
    let s = probes(&scene)[0].x + 0.5 * scene.tank.length;
    let every = steps_per_sample(&scene, 0.01);
    let (mut t, mut sph, mut theory) = (vec![], vec![], vec![]);
    let run = run_scene(&scene, end, |sim| {
        if sim.clock().step % every == 0 {
            let ti = sim.clock().time;
            t.push(ti);
            sph.push(probe(sim, 0));
            theory.push(theory_at(s, ti));
        }
    });
    let peak = theory.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let error: Vec<f64> = sph.iter().zip(&theory).map(|(a, b)| a - b).collect();
    let sph_peak = sph.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let metrics = vec![
        Metric::new(
            format!("RMS(probe − theory) over 0..{end} s, % of the theory's peak"),
            100.0 * rms(&error) / peak,
            "%",
            Tolerance::AtMost(tolerance),
            match level {
                Level::Full => "the issue's target at Δx = 0.01 m",
                Level::Quick => {
                    "at Δx = 0.02 m the peak elevation (about 1 cm) is half a particle \
                     spacing: 15 % guards against regressions, it is not an accuracy claim"
                }
            },
        ),
        Metric::new(
            "peak |ζ| of the probe / peak of the theory",
            sph_peak / peak,
            "",
            Tolerance::Between(0.9, 1.1),
            "linear theory has no damping; over a few periods a ±10 % peak error bounds \
             what the scheme's numerical damping may take",
        ),
    ];
    let w1 = tank.natural_frequency(1);
    let figure = Figure::single(
        Panel::new(
            format!(
                "Linear {name}, {amplitude}, ω = {omega} rad/s (ω/ω₁ = {:.3}), Δx = {spacing} m",
                omega / w1
            ),
            "t [s]",
            "ζ at x = −0.815 m [m]",
        )
        .with(Series::line("SPH probe", pairs(&t, &sph)))
        .with(Series::line(
            format!("linear theory ({MODES} odd modes, fluid at rest in the tank at t = 0)"),
            pairs(&t, &theory),
        )),
    );
    CaseRun {
        metrics,
        figure: Some(figure),
        notes: vec![format!(
            "Δx = {spacing} m, Δt = {:.3e} s, {end} s simulated; theory's peak {peak:.4} m, \
             probe's {sph_peak:.4} m.",
            scene.scheme.time_step
        )],
        failure: run.failure.map(|d| d.to_string()),
    }
}
