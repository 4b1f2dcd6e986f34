//! Small-amplitude forced sway (A = 2 mm) and roll (θ₀ = 0.002 rad about the bottom's
//! centre) of the Case 1 tank: the probe against linear theory started the way the engine
//! starts (fluid at rest relative to the tank).

use super::{at_spacing, pairs, probe, probes, steps_per_sample};
use crate::plot::{Figure, Panel, Series};
use crate::scene::{FluidBody, Motion, MotionSignal, Scene, bundled};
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

/// A forced run: the probe and linear theory at its place, sampled every 0.01 s.
pub(crate) struct ForcedRun {
    /// The scene as run.
    pub scene: Scene,
    /// Sample times [s].
    pub t: Vec<f64>,
    /// The probe's elevation [m].
    pub sph: Vec<f64>,
    /// Linear theory's elevation at the probe [m].
    pub theory: Vec<f64>,
    /// The motion's amplitude, as a label.
    pub amplitude: String,
    /// The first natural frequency [rad/s].
    pub omega1: f64,
    /// Wall time of the run [s].
    pub wall_s: f64,
    /// The failure, if the run failed.
    pub failure: Option<String>,
}

impl ForcedRun {
    /// The theory's largest |ζ| [m].
    pub fn theory_peak(&self) -> f64 {
        self.theory.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// RMS(probe − theory) in % of the theory's peak.
    pub fn rms_error(&self) -> f64 {
        let error: Vec<f64> = self
            .sph
            .iter()
            .zip(&self.theory)
            .map(|(a, b)| a - b)
            .collect();
        100.0 * rms(&error) / self.theory_peak()
    }
}

/// The shipped linear sway scene at `spacing` with `overrides` (`--set`'s form, after the
/// validation's scheme file), swayed at `omega` for `end` seconds.
pub(crate) fn sway(spacing: f64, omega: f64, end: f64, overrides: &[String]) -> ForcedRun {
    forced(Forcing::Sway, spacing, omega, end, overrides)
}

fn forced(forcing: Forcing, spacing: f64, omega: f64, end: f64, overrides: &[String]) -> ForcedRun {
    let file = match forcing {
        Forcing::Sway => "linear_sway.ron",
        Forcing::Roll => "linear_roll.ron",
    };
    let mut scene = bundled(file, overrides);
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
    ForcedRun {
        t,
        sph,
        theory,
        amplitude,
        omega1: tank.natural_frequency(1),
        wall_s: run.wall_s,
        failure: run.failure.map(|d| d.to_string()),
        scene,
    }
}

fn run(level: Level, omega: f64, forcing: Forcing) -> CaseRun {
    let (spacing, end, tolerance) = match level {
        Level::Quick => (0.02, 4.0, 15.0),
        Level::Full => (0.01, 10.0, 3.0),
    };
    let name = match forcing {
        Forcing::Sway => "sway",
        Forcing::Roll => "roll",
    };
    let run = forced(forcing, spacing, omega, end, &[]);
    let peak = run.theory_peak();
    let sph_peak = run.sph.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let metrics = vec![
        Metric::new(
            format!("RMS(probe − theory) over 0..{end} s, % of the theory's peak"),
            run.rms_error(),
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
    let (t, amplitude) = (&run.t, &run.amplitude);
    let figure = Figure::single(
        Panel::new(
            format!(
                "Linear {name}, {amplitude}, ω = {omega} rad/s (ω/ω₁ = {:.3}), Δx = {spacing} m",
                omega / run.omega1
            ),
            "t [s]",
            "ζ at x = −0.815 m [m]",
        )
        .with(Series::line("SPH probe", pairs(t, &run.sph)))
        .with(Series::line(
            format!("linear theory ({MODES} odd modes, fluid at rest in the tank at t = 0)"),
            pairs(t, &run.theory),
        )),
    );
    CaseRun {
        metrics,
        figure: Some(figure),
        notes: vec![format!(
            "Δx = {spacing} m, Δt = {:.3e} s, {end} s simulated; theory's peak {peak:.4} m, \
             probe's {sph_peak:.4} m.",
            run.scene.scheme.time_step
        )],
        failure: run.failure,
    }
}
