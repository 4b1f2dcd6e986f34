//! First-mode free decay: the fluid starts at rest with the surface D + a cos(πs/L) and
//! oscillates at ω₁ of the paper's Eq. 12; its decay per period measures the scheme's
//! numerical damping.

use super::{at_spacing, pairs, probe, steps_per_sample};
use crate::plot::{Figure, Panel, Series};
use crate::scene::{FluidBody, Scene, bundled};
use crate::validation::linear_theory::RectangularTank;
use crate::validation::signal::{
    crossing_frequency, decay_per_period, half_cycle_amplitudes, oscillation_centre,
};
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

pub fn depth_030(level: Level) -> CaseRun {
    run(level, 0.30)
}

pub fn depth_050(level: Level) -> CaseRun {
    run(level, 0.50)
}

/// Initial amplitude a [m]: k₁a ≈ 0.036 keeps the motion nearly linear (the second-order
/// amplitude correction to ω₁, Tadjbakhsh & Keller 1960, is +0.19 % at D = 0.3 and +0.01 % at
/// D = 0.5, which the linear ω₁ leaves out).
const AMPLITUDE: f64 = 0.02;

/// A free-decay run: the centre-of-mass and probe histories and what they give.
pub(crate) struct FreeDecay {
    pub t: Vec<f64>,
    pub cm: Vec<f64>,
    pub eta: Vec<f64>,
    /// Measured frequency (zero crossings of the centre of mass) [rad/s].
    pub omega: f64,
    /// ω₁ of Eq. 12 [rad/s].
    pub omega1: f64,
    /// Amplitude ratio per period.
    pub decay: f64,
    pub failure: Option<String>,
    pub wall_s: f64,
}

/// The free-decay scene of depth `depth` at `spacing`, with `overrides` (`--set`'s form)
/// after the validation's scheme file.
pub(crate) fn scene(spacing: f64, depth: f64, overrides: &[String]) -> Scene {
    let mut scene = bundled("free_decay.ron", overrides);
    at_spacing(&mut scene, spacing);
    scene.fluid.body = FluidBody::Layer {
        depth,
        first_mode_amplitude: AMPLITUDE,
    };
    scene
}

/// Runs a free-decay scene (a layer with a first-mode surface) for `end` seconds.
pub(crate) fn measure(scene: &Scene, end: f64) -> FreeDecay {
    let FluidBody::Layer { depth, .. } = scene.fluid.body else {
        panic!("a free decay needs a layer")
    };
    let omega1 = RectangularTank {
        length: scene.tank.length,
        depth,
        gravity: scene.scheme.gravity,
    }
    .natural_frequency(1);
    let every = steps_per_sample(scene, 0.005);
    let (mut t, mut cm, mut eta) = (vec![], vec![], vec![]);
    let run = run_scene(scene, end, |sim| {
        if sim.clock().step % every == 0 {
            t.push(sim.clock().time);
            cm.push(sim.stats().centre_of_mass_x);
            eta.push(probe(sim, 0));
        }
    });
    FreeDecay {
        omega: crossing_frequency(&t, &cm).unwrap_or(f64::NAN),
        decay: decay_per_period(&t, &cm).unwrap_or(f64::NAN),
        omega1,
        t,
        cm,
        eta,
        failure: run.failure.map(|d| d.to_string()),
        wall_s: run.wall_s,
    }
}

fn run(level: Level, depth: f64) -> CaseRun {
    let (spacing, end) = match level {
        Level::Quick => (0.025, 5.0),
        Level::Full => (0.01, 8.0),
    };
    let scene = scene(spacing, depth, &[]);
    let tank = RectangularTank {
        length: scene.tank.length,
        depth,
        gravity: scene.scheme.gravity,
    };
    let FreeDecay {
        t,
        cm,
        eta,
        omega,
        omega1,
        decay,
        failure,
        ..
    } = measure(&scene, end);
    // Damping expected from the artificial viscosity alone: its kinematic viscosity
    // ν = αhc₀/8 (Monaghan 2005, 2-D) damps a wave at 2νk² (Lamb 1932, §348).
    let alpha = scene
        .get::<crate::systems::continuity_momentum::ArtificialViscosity>()
        .map_or(0.0, |v| v.alpha);
    let nu = alpha * scene.smoothing_length() * scene.scheme.sound_speed / 8.0;
    let k1 = tank.wavenumber(1);
    let expected_decay = (-2.0 * nu * k1 * k1 * 2.0 * std::f64::consts::PI / omega1).exp();
    let frequency_tolerance = match level {
        Level::Quick => 3.0,
        Level::Full => 0.5,
    };
    let metrics = vec![
        Metric::new(
            "frequency error against ω₁ (centre of mass)",
            100.0 * (omega / omega1 - 1.0),
            "%",
            Tolerance::Between(-frequency_tolerance, frequency_tolerance),
            match level {
                Level::Full => "the issue's target at Δx = 0.01 m",
                Level::Quick => {
                    "regression guard at Δx = 0.025 m (h = 11 % of D): six times the full \
                     target, for an error that grows with h"
                }
            },
        ),
        Metric::new(
            "amplitude ratio per period",
            decay,
            "",
            Tolerance::AtLeast(expected_decay - 0.05),
            format!(
                "the artificial viscosity alone (ν = αhc₀/8 = {nu:.2e} m²/s, decay 2νk₁²) \
                 predicts {expected_decay:.3}; 0.05 below that allows for shifting and the \
                 density filter"
            ),
        ),
    ];
    let m = oscillation_centre(&t, &cm);
    let a0 = half_cycle_amplitudes(&t, &cm)
        .first()
        .copied()
        .unwrap_or(0.0);
    let undamped: Vec<(f64, f64)> = t.iter().map(|&ti| (ti, a0 * (omega1 * ti).cos())).collect();
    let centred: Vec<f64> = cm.iter().map(|x| x - m).collect();
    let figure = Figure {
        panels: vec![
            Panel::new(
                format!("Free decay, D = {depth} m, Δx = {spacing} m: centre of mass"),
                "t [s]",
                "x_cm − centre [m]",
            )
            .with(Series::line("SPH", pairs(&t, &centred)))
            .with(Series::line(
                "a₀ cos ω₁t (undamped linear theory)",
                undamped,
            )),
            Panel::new("Left probe (x = −0.815 m)", "t [s]", "ζ [m]")
                .with(Series::line("SPH probe", pairs(&t, &eta))),
        ],
    };
    CaseRun {
        metrics,
        figure: Some(figure),
        notes: vec![format!(
            "Δx = {spacing} m, Δt = {:.3e} s, a = {AMPLITUDE} m, {end} s simulated; measured \
             ω = {omega:.4} rad/s against ω₁ = {omega1:.4} rad/s.",
            scene.scheme.time_step
        )],
        failure,
    }
}
