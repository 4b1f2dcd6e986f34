//! Where methods fail: the paper's Case 1 (and the shallow Bouscasse case) run with the
//! variants the literature says break, each measured over time — volume drift, largest
//! density deviation, kinetic energy, pressure noise, closest particle pair — and classified
//! by the first failure the engine detects or the first metric that leaves its band. The dam
//! break with global against local APD gives the paper's Fig. 1 from the same study.

use crate::diagnostics::FailureKind;
use crate::fluid::Fluid;
use crate::math::{narrow2, wide};
use crate::particles::ParticleStore;
use crate::plot::{Figure, Panel, Series};
use crate::scene::{Motion, Scene, bundled};
use crate::systems::apd::{ApdVelocity, Shifting};
use crate::systems::continuity_momentum::ArtificialViscosity;
use crate::systems::density_correction::DensityCorrection;
use crate::systems::free_surface::FreeSurfaceDetection;
use crate::validation::cases::settled_level::{GLOBAL_BETA, local_against_global};
use crate::validation::{Level, run_scene};
use std::fmt::Write as _;
use std::path::Path;

/// A variant: a label and what it changes in the scene.
#[derive(Clone, Copy)]
pub struct Variant {
    /// Label.
    pub label: &'static str,
    /// The scene it starts from.
    pub scene: &'static str,
    /// Its change to that scene.
    pub apply: fn(&mut Scene),
}

fn sway(scene: &mut Scene) -> (&mut f64, &mut f64) {
    match scene.motion.as_mut() {
        Some(Motion::Sway {
            amplitude,
            frequency,
            ..
        }) => (amplitude, frequency),
        _ => panic!("the stability variants sway"),
    }
}

/// The variants, the paper's scheme first.
pub const VARIANTS: [Variant; 13] = [
    Variant {
        label: "paper scheme",
        scene: "case1.ron",
        apply: |_| {},
    },
    Variant {
        label: "no shifting",
        scene: "case1.ron",
        apply: |s| s.set::<Shifting>(None),
    },
    Variant {
        label: "global APD (u_max, β = 0.05)",
        scene: "case1.ron",
        apply: |s| {
            if let Some(sh) = s.get_mut::<Shifting>() {
                sh.velocity = ApdVelocity::Global;
                sh.beta = GLOBAL_BETA;
            }
        },
    },
    Variant {
        label: "no density correction",
        scene: "case1.ron",
        apply: |s| s.set::<DensityCorrection>(None),
    },
    Variant {
        label: "no artificial viscosity",
        scene: "case1.ron",
        apply: |s| s.set::<ArtificialViscosity>(None),
    },
    Variant {
        label: "α = 0.005 (too small)",
        scene: "case1.ron",
        apply: |s| {
            if let Some(v) = s.get_mut::<ArtificialViscosity>() {
                v.alpha = 0.005;
            }
        },
    },
    Variant {
        label: "Δt × 3 (above CFL)",
        scene: "case1.ron",
        apply: |s| s.scheme.time_step *= 3.0,
    },
    Variant {
        label: "c₀ = 10 m/s (too low)",
        scene: "case1.ron",
        apply: |s| {
            s.scheme.time_step *= s.scheme.sound_speed / 10.0;
            s.scheme.sound_speed = 10.0;
        },
    },
    Variant {
        label: "forcing at resonance ω = ω₁",
        scene: "case1.ron",
        apply: |s| *sway(s).1 = 2.974338,
    },
    Variant {
        label: "twice the amplitude (A = 0.16 m)",
        scene: "case1.ron",
        apply: |s| *sway(s).0 *= 2.0,
    },
    Variant {
        label: "free-surface threshold 40 (too high)",
        scene: "case1.ron",
        apply: |s| {
            if let Some(fs) = s.get_mut::<FreeSurfaceDetection>() {
                fs.neighbour_threshold = 40;
            }
        },
    },
    Variant {
        label: "free-surface threshold 15 (too low)",
        scene: "case1.ron",
        apply: |s| {
            if let Some(fs) = s.get_mut::<FreeSurfaceDetection>() {
                fs.neighbour_threshold = 15;
            }
        },
    },
    Variant {
        label: "shallow violent (Bouscasse)",
        scene: "bouscasse.ron",
        apply: |_| {},
    },
];

/// Metrics over time of one variant.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Sample times \[s\].
    pub t: Vec<f64>,
    /// (Σm/ρ)/(Σm/ρ)₀ − 1 [%].
    pub volume_drift: Vec<f64>,
    /// max |ρ/ρ₀ − 1|.
    pub density_deviation: Vec<f64>,
    /// Kinetic energy over the initial potential energy above the bottom.
    pub kinetic_energy: Vec<f64>,
    /// RMS of pᵢ minus its kernel average over neighbours, over ρ₀gD.
    pub pressure_noise: Vec<f64>,
    /// Closest particle pair over Δx.
    pub closest_pair: Vec<f64>,
}

/// One variant's outcome.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Variant label.
    pub label: String,
    /// How it failed, or "stable".
    pub mode: String,
    /// Time of failure \[s\], `None` if stable to the end.
    pub failed_at: Option<f64>,
    /// Simulated end \[s\].
    pub end: f64,
    /// The engine's diagnosis, if it stopped the run.
    pub diagnosis: Option<String>,
    /// Metrics over time.
    pub trace: Trace,
}

/// Pressure noise and closest pair of the state. The noise is the RMS, over the particles
/// whose whole support holds interior particles only, of pᵢ minus the kernel average of its
/// neighbours' pressures: a smooth (even linear, hydrostatic) field gives zero there, while
/// near the surface a truncated support and the paper's p = 0 would bias it. All pairs
/// within the support: O(N²), sampled sparsely.
fn noise_and_clumping(store: &ParticleStore, fluid: &Fluid, depth: f64) -> (f64, f64) {
    let n = store.len();
    let support = fluid.kernel.support();
    let (mut sum2, mut counted, mut closest) = (0.0, 0usize, f64::INFINITY);
    for i in 0..n {
        let mut interior = store.phase[i] == crate::particles::Phase::Interior;
        let (mut num, mut den) = (0.0, 0.0);
        for j in 0..n {
            if i == j {
                continue;
            }
            let r = narrow2(store.pos[i] - store.pos[j]).length();
            closest = closest.min(wide(r));
            if r < support {
                interior &= store.phase[j] == crate::particles::Phase::Interior;
                let w = wide(fluid.kernel.value(r) * store.mass[j] / store.rho[j]);
                num += w * wide(store.pressure[j]);
                den += w;
            }
        }
        if interior && den > 0.0 {
            sum2 += (wide(store.pressure[i]) - num / den).powi(2);
            counted += 1;
        }
    }
    let scale = wide(fluid.rest_density * fluid.gravity) * depth;
    (
        (sum2 / counted.max(1) as f64).sqrt() / scale,
        closest / wide(fluid.spacing),
    )
}

/// Spacing multiplier on the scene's, simulated time of the Case 1 variants, sampling
/// interval [s].
fn settings(level: Level) -> (f64, f64, f64) {
    match level {
        Level::Quick => (4.0, 5.0, 0.1),
        Level::Full => (2.0, 20.0, 0.1),
    }
}

/// The shallow case's spacing multiplier (its scene spacing is 0.003 m: 10 particles over
/// the depth) and simulated time (three and four forcing periods).
fn shallow_settings(level: Level) -> (f64, f64) {
    match level {
        Level::Quick => (2.5, 9.0),
        Level::Full => (5.0 / 3.0, 12.0),
    }
}

/// Closest pair over Δx below which a pair counts as collapsed.
const COLLAPSED_PAIR: f64 = 0.1;

/// The first sample from which the closest pair stays below [`COLLAPSED_PAIR`]·Δx at every
/// sample for at least `hold` seconds: tensile clumping, where a pair merges and stays
/// merged. An instantaneous minimum is no criterion: in violent impacts the closest pair
/// of a healthy run dips below 0.3Δx and recovers within a sample or two (the full study's
/// `closest_pair.png` at Δx = 0.02 m shows it for every shifted variant).
fn sustained_collapse(t: &[f64], closest: &[f64], hold: f64) -> Option<usize> {
    let mut start = None;
    for (k, &c) in closest.iter().enumerate() {
        if c >= COLLAPSED_PAIR {
            start = None;
            continue;
        }
        let s = *start.get_or_insert(k);
        if t[k] - t[s] >= hold {
            return Some(s);
        }
    }
    None
}

/// The largest value of `x` over the `window` seconds up to each sample: the envelope of an
/// oscillating energy. A sloshing tank's kinetic energy passes near zero twice a period, so
/// two runs compared sample by sample would call a small phase shift growth.
fn envelope(t: &[f64], x: &[f64], window: f64) -> Vec<f64> {
    debug_assert!(window >= 0.0 && t.len() == x.len());
    let mut start = 0;
    (0..t.len())
        .map(|k| {
            while t[k] - t[start] > window {
                start += 1;
            }
            x[start..=k]
                .iter()
                .fold(f64::NEG_INFINITY, |m, v| m.max(*v))
        })
        .collect()
}

/// Classifies a run that the engine did not stop: the first band a metric leaves, with
/// clumping dated at the onset of a collapse that lasts `hold` seconds (a forcing period),
/// and the kinetic energy compared over the same window. The reference (the base run, which
/// ran to the end) is compared sample by sample: both sample every 0.1 s to within a step.
fn classify(trace: &Trace, reference: Option<&Trace>, hold: f64) -> (String, Option<f64>) {
    let collapse = sustained_collapse(&trace.t, &trace.closest_pair, hold);
    let energy = envelope(&trace.t, &trace.kinetic_energy, hold);
    let reference_energy = reference.map(|r| envelope(&r.t, &r.kinetic_energy, hold));
    for (k, &energy) in energy.iter().enumerate() {
        if trace.volume_drift[k].abs() > 1.0 {
            return ("volume drift beyond 1 %".into(), Some(trace.t[k]));
        }
        if collapse == Some(k) {
            return (
                "particle clumping (pair below 0.1Δx for a forcing period)".into(),
                Some(trace.t[k]),
            );
        }
        if let Some(r) = reference
            && let Some(&noise) = r.pressure_noise.get(k)
            && trace.pressure_noise[k] > 3.0 * noise.max(0.01)
        {
            return (
                "pressure noise above 3× the base scheme's".into(),
                Some(trace.t[k]),
            );
        }
        if let Some(r) = &reference_energy
            && let Some(&base) = r.get(k)
            && trace.t[k] > 1.0
            && energy > 3.0 * base
        {
            return (
                "energy growth: kinetic energy above 3× the base scheme's over a forcing period"
                    .into(),
                Some(trace.t[k]),
            );
        }
    }
    ("stable".into(), None)
}

fn run_variant(v: &Variant, level: Level, reference: Option<&Trace>) -> Outcome {
    let (mut coarsen, mut end, every_s) = settings(level);
    if v.scene == "bouscasse.ron" {
        (coarsen, end) = shallow_settings(level);
    }
    let mut scene = bundled(v.scene, &[]);
    let spacing = scene.fluid.spacing * coarsen;
    crate::validation::cases::at_spacing(&mut scene, spacing);
    (v.apply)(&mut scene);
    let depth = scene.still_level();
    let period = 2.0 * std::f64::consts::PI / *sway(&mut scene).1;
    let every = crate::validation::cases::steps_per_sample(&scene, every_s);
    let mut trace = Trace::default();
    let mut volume0 = None;
    let mut potential0 = None;
    let run = run_scene(&scene, end, |sim| {
        if sim.clock().step % every != 0 {
            return;
        }
        let stats = sim.stats();
        let v0 = *volume0.get_or_insert(stats.volume);
        let e0 = *potential0.get_or_insert(stats.potential_energy);
        let store = sim.world.resource::<ParticleStore>();
        let fluid = sim.world.resource::<Fluid>();
        let (noise, closest) = noise_and_clumping(store, fluid, depth);
        trace.t.push(stats.time);
        trace.volume_drift.push(100.0 * (stats.volume / v0 - 1.0));
        trace.density_deviation.push(stats.max_density_deviation);
        trace.kinetic_energy.push(stats.kinetic_energy / e0);
        trace.pressure_noise.push(noise);
        trace.closest_pair.push(closest);
    });
    let (mode, failed_at) = match &run.failure {
        Some(d) => {
            let mode = match d.kind {
                FailureKind::NonFinite => "NaN (blow-up)",
                FailureKind::OutsideTank => "particles escaping the tank",
                FailureKind::DensityBound => "over-compression (density bound)",
                FailureKind::SkinExceeded => "particle jump larger than the neighbour skin",
            };
            (mode.to_string(), Some(run.sim.clock().time))
        }
        None => classify(&trace, reference, period),
    };
    Outcome {
        label: v.label.to_string(),
        mode,
        failed_at,
        end,
        diagnosis: run.failure.map(|d| d.to_string()),
        trace,
    }
}

/// The dam break until still with local and global APD: (settled level local, global,
/// expected) \[m\] and their level histories.
pub struct VolumeResult {
    /// Settled level with local APD \[m\].
    pub local: f64,
    /// Settled level with global APD \[m\].
    pub global: f64,
    /// Initial area over the tank width \[m\].
    pub expected: f64,
    /// Simulated time \[s\].
    pub end: f64,
    /// (t, level) local.
    pub local_history: Vec<(f64, f64)>,
    /// (t, level) global.
    pub global_history: Vec<(f64, f64)>,
}

fn volume_study(level: Level) -> VolumeResult {
    let (spacing, end) = match level {
        Level::Quick => (0.03, 6.0),
        Level::Full => (0.01, 25.0),
    };
    let pair = local_against_global(spacing, end);
    let (local, global) = (&pair.local, &pair.global);
    let zip = |h: &crate::validation::cases::settled_level::LevelHistory| {
        h.t.iter().copied().zip(h.surface.iter().copied()).collect()
    };
    VolumeResult {
        local: local.settled(),
        global: global.settled(),
        expected: pair.expected,
        end,
        local_history: zip(local),
        global_history: zip(global),
    }
}

/// The whole study's results.
pub struct StabilityStudy {
    /// One outcome per variant, in [`VARIANTS`] order.
    pub outcomes: Vec<Outcome>,
    /// The Fig. 1 dam break.
    pub volume: VolumeResult,
}

/// Runs the study and writes `stability.csv` (one row per variant),
/// `stability_traces.csv` (every variant's metrics at every sample), one PNG per metric,
/// `volume.png` and `stability.md` into `dir`.
pub fn run(level: Level, dir: &Path) -> std::io::Result<StabilityStudy> {
    let mut outcomes: Vec<Outcome> = Vec::new();
    for v in &VARIANTS {
        // The base scheme's noise and energy are the reference bands for the variants of its
        // scene, if it ran to the end (a failed base run has nothing to compare against).
        let reference = outcomes
            .first()
            .filter(|o| v.scene == VARIANTS[0].scene && o.failed_at.is_none())
            .map(|o| o.trace.clone());
        outcomes.push(run_variant(v, level, reference.as_ref()));
    }
    // With `--scheme FILE` the first row is that scheme, not the paper's.
    if let Some(file) = crate::scene::bundled_scheme() {
        outcomes[0].label = format!("base scheme ({file})");
    }
    let volume = volume_study(level);
    let rows: Vec<Vec<String>> = outcomes
        .iter()
        .map(|o| {
            vec![
                o.label.clone(),
                o.mode.clone(),
                o.failed_at.map_or(String::new(), |t| format!("{t:.3}")),
                format!("{}", o.end),
                format!(
                    "{:.4}",
                    o.trace.volume_drift.last().copied().unwrap_or(f64::NAN)
                ),
                format!(
                    "{:.5}",
                    crate::validation::signal::mean(&o.trace.pressure_noise)
                ),
                format!(
                    "{:.4}",
                    o.trace
                        .density_deviation
                        .iter()
                        .fold(0.0f64, |m, v| m.max(*v))
                ),
            ]
        })
        .collect();
    crate::output::csv::write(
        &dir.join("stability.csv"),
        &[
            "variant",
            "failure_mode",
            "failed_at_s",
            "end_s",
            "final_volume_drift_percent",
            "mean_pressure_noise",
            "max_density_deviation",
        ],
        &rows,
    )?;
    let samples: Vec<Vec<String>> = outcomes
        .iter()
        .flat_map(|o| {
            let t = &o.trace;
            (0..t.t.len()).map(move |k| {
                vec![
                    o.label.clone(),
                    format!("{:.4}", t.t[k]),
                    format!("{:.5}", t.volume_drift[k]),
                    format!("{:.6}", t.density_deviation[k]),
                    format!("{:.6}", t.kinetic_energy[k]),
                    format!("{:.6}", t.pressure_noise[k]),
                    format!("{:.5}", t.closest_pair[k]),
                ]
            })
        })
        .collect();
    crate::output::csv::write(
        &dir.join("stability_traces.csv"),
        &[
            "variant",
            "t_s",
            "volume_drift_percent",
            "max_density_deviation",
            "kinetic_energy",
            "pressure_noise",
            "closest_pair_over_dx",
        ],
        &samples,
    )?;
    type Pick = fn(&Trace) -> &Vec<f64>;
    let charts: [(&str, &str, Pick, bool); 5] = [
        (
            "volume_drift",
            "volume drift [%]",
            |t| &t.volume_drift,
            false,
        ),
        (
            "density_deviation",
            "max |ρ/ρ₀ − 1|",
            |t| &t.density_deviation,
            true,
        ),
        (
            "kinetic_energy",
            "kinetic energy / initial potential energy",
            |t| &t.kinetic_energy,
            true,
        ),
        (
            "pressure_noise",
            "pressure noise / ρ₀gD",
            |t| &t.pressure_noise,
            true,
        ),
        (
            "closest_pair",
            "closest pair / Δx",
            |t| &t.closest_pair,
            false,
        ),
    ];
    for (file, label, pick, log_y) in charts {
        let mut panel = Panel {
            log_y,
            ..Panel::new(format!("Stability study: {label}"), "t [s]", label)
        };
        for o in &outcomes {
            let pts = o
                .trace
                .t
                .iter()
                .copied()
                .zip(pick(&o.trace).iter().copied())
                .collect();
            panel = panel.with(Series::line(o.label.clone(), pts));
        }
        if file == "closest_pair" {
            let end = outcomes.iter().map(|o| o.end).fold(0.0, f64::max);
            panel = panel.with(Series::line(
                "collapse band 0.1Δx",
                vec![(0.0, COLLAPSED_PAIR), (end, COLLAPSED_PAIR)],
            ));
        }
        crate::plot::render(&Figure::single(panel), &dir.join(format!("{file}.png")))
            .map_err(std::io::Error::other)?;
    }
    let vol_panel = Panel::new(
        "Dam break until still (paper Fig. 1): free-surface level",
        "t [s]",
        "level [m]",
    )
    .with(Series::line(
        "local APD (Eq. 11)",
        volume.local_history.clone(),
    ))
    .with(Series::line(
        format!("global APD (β = {GLOBAL_BETA})"),
        volume.global_history.clone(),
    ))
    .with(Series::line(
        "initial area / width",
        vec![(0.0, volume.expected), (volume.end, volume.expected)],
    ));
    crate::plot::render(&Figure::single(vol_panel), &dir.join("volume.png"))
        .map_err(std::io::Error::other)?;
    let study = StabilityStudy { outcomes, volume };
    std::fs::write(dir.join("stability.md"), summary(level, &study))?;
    Ok(study)
}

fn summary(level: Level, s: &StabilityStudy) -> String {
    let (coarsen, end, _) = settings(level);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Where methods fail ({level:?})\n\nCase 1 at {coarsen}× the scene spacing for {end} s \
         (the Bouscasse shallow case at {:.2}× for {} s), each variant changing one thing. Failure: the engine's \
         own detection (NaN, escape, density bound, skin jump), else the first of: volume drift \
         beyond 1 %, a pair closer than 0.1Δx at every sample for a forcing period (dated at \
         its onset), pressure noise above 3× the base scheme's (the first row), \
         kinetic energy's largest value over a forcing period above 3× the base scheme's \
         after 1 s. Regenerate: `slosh-ecs study stability{}{}`.\n",
        shallow_settings(level).0,
        shallow_settings(level).1,
        if level == Level::Quick {
            " --quick"
        } else {
            ""
        },
        crate::scene::scheme_flag()
    );
    let _ = writeln!(
        md,
        "| variant | failure mode | time to failure | final volume drift [%] | mean pressure noise / ρ₀gD | max density deviation |\n|---|---|---|---|---|---|"
    );
    for o in &s.outcomes {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3} | {:.4} | {:.4} |",
            o.label,
            o.mode,
            o.failed_at
                .map_or(format!("stable to {} s", o.end), |t| format!("{t:.2} s")),
            o.trace.volume_drift.last().copied().unwrap_or(f64::NAN),
            crate::validation::signal::mean(&o.trace.pressure_noise),
            o.trace
                .density_deviation
                .iter()
                .fold(0.0f64, |m, v| m.max(*v)),
        );
    }
    let v = &s.volume;
    let _ = writeln!(
        md,
        "\n## The paper's Fig. 1: settled level after a dam break, {} s\n\nExpected (initial \
         area / width) {:.4} m; local APD {:.4} m ({:+.2} %); global APD {:.4} m ({:+.2} %). \
         The global coefficient raises the level by {:.1} mm more than the local one.\n\n\
         ![volume](volume.png)\n",
        v.end,
        v.expected,
        v.local,
        100.0 * (v.local / v.expected - 1.0),
        v.global,
        100.0 * (v.global / v.expected - 1.0),
        1000.0 * (v.global - v.local)
    );
    for (file, label) in [
        ("volume_drift", "Volume drift"),
        ("density_deviation", "Density deviation"),
        ("kinetic_energy", "Kinetic energy"),
        ("pressure_noise", "Pressure noise"),
        ("closest_pair", "Closest pair"),
    ] {
        let _ = writeln!(md, "### {label}\n\n![{file}]({file}.png)\n");
    }
    for o in &s.outcomes {
        if let Some(d) = &o.diagnosis {
            let _ = writeln!(md, "- {}: {d}", o.label);
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn times(n: usize) -> Vec<f64> {
        (0..n).map(|k| 0.1 * k as f64).collect()
    }

    #[test]
    fn a_dip_that_recovers_is_not_a_collapse() {
        let mut closest = vec![0.4; 40];
        closest[10] = 0.0;
        closest[11] = 0.05;
        closest[25] = 0.01;
        assert_eq!(sustained_collapse(&times(40), &closest, 1.0), None);
    }

    /// A trace whose kinetic energy is `amplitude` sin²(π(t − `shift`)) above a floor (a
    /// sloshing energy, period 1 s), every other metric quiet.
    fn energy_trace(shift: f64, amplitude: f64) -> Trace {
        let t = times(60);
        let n = t.len();
        Trace {
            kinetic_energy: t
                .iter()
                .map(|&t| amplitude * (std::f64::consts::PI * (t - shift)).sin().powi(2) + 1e-3)
                .collect(),
            t,
            volume_drift: vec![0.0; n],
            density_deviation: vec![0.0; n],
            pressure_noise: vec![0.0; n],
            closest_pair: vec![0.5; n],
        }
    }

    #[test]
    fn the_envelope_is_the_largest_value_of_the_window_that_ends_at_each_sample() {
        let t = times(10);
        let x = [0.0, 5.0, 1.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        // Window 0.25 s: this sample and the two before it (0.1 s apart).
        let expected = [0.0, 5.0, 5.0, 5.0, 2.0, 2.0, 2.0, 0.0, 0.0, 0.0];
        assert_eq!(envelope(&t, &x, 0.25), expected);
    }

    #[test]
    fn a_phase_shift_is_not_energy_growth_but_a_larger_envelope_is() {
        // The window is the forcing period, 2 s (the energy's period is half of it).
        let reference = energy_trace(0.0, 1.0);
        let shifted = energy_trace(0.1, 1.0);
        let ratio = (11..60).fold(0.0f64, |m, k| {
            m.max(shifted.kinetic_energy[k] / reference.kinetic_energy[k])
        });
        assert!(ratio > 3.0, "the test needs a trough: {ratio}");
        assert_eq!(classify(&shifted, Some(&reference), 2.0).0, "stable");
        let (mode, at) = classify(&energy_trace(0.1, 4.0), Some(&reference), 2.0);
        assert!(mode.starts_with("energy growth"), "{mode}");
        assert!(at.is_some_and(|t| t > 1.0), "{at:?}");
    }

    #[test]
    fn a_collapse_is_dated_at_its_onset() {
        let mut closest = vec![0.4; 40];
        closest[5] = 0.05; // a dip, then the real collapse from sample 12
        closest[12..].fill(0.02);
        assert_eq!(sustained_collapse(&times(40), &closest, 1.0), Some(12));
        // Too short a record to confirm it.
        assert_eq!(sustained_collapse(&times(40), &closest, 3.0), None);
    }
}
