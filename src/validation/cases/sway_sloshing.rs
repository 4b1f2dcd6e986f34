//! The paper's Case 1 and Case 2 at its settings: the probe's time history and amplitude
//! spectrum (forcing frequency and ω₁ marked), and the observed convergence of the probe
//! signal under refinement. Pakozdi's (2008) curves exist only as figures, so the checks are
//! physics (the response sits at the forcing frequency) and convergence.

use super::{at_spacing, pairs, probe, steps_per_sample};
use crate::plot::{Figure, Panel, Series};
use crate::scene::{FluidBody, Motion, bundled};
use crate::validation::linear_theory::RectangularTank;
use crate::validation::signal::rms_difference;
use crate::validation::spectrum::{amplitude_spectrum, peaks};
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

pub fn case1(level: Level) -> CaseRun {
    run(level, "case1.ron")
}

pub fn case2(level: Level) -> CaseRun {
    run(level, "case2.ron")
}

/// Probe sampling interval [s].
const SAMPLE: f64 = 0.01;

struct ProbeRecord {
    spacing: f64,
    t: Vec<f64>,
    eta: Vec<f64>,
    failure: Option<String>,
}

fn run(level: Level, file: &str) -> CaseRun {
    // (spacing, simulated time), coarse to fine; the spectrum uses the longest record of
    // the finest spacing that has one.
    let ladder: &[(f64, f64)] = match level {
        Level::Quick => &[(0.04, 5.0), (0.03, 5.0)],
        Level::Full => &[(0.02, 40.0), (0.01, 40.0), (0.005, 3.0)],
    };
    let base = bundled(file, &[]);
    let Some(Motion::Sway {
        frequency: omega, ..
    }) = base.motion
    else {
        unreachable!("the paper's cases sway")
    };
    let FluidBody::Layer { depth, .. } = base.fluid.body else {
        unreachable!("a layer")
    };
    let omega1 = RectangularTank {
        length: base.tank.length,
        depth,
        gravity: base.scheme.gravity,
    }
    .natural_frequency(1);
    let records: Vec<ProbeRecord> = ladder
        .iter()
        .map(|&(spacing, end)| {
            let mut scene = base.clone();
            at_spacing(&mut scene, spacing);
            let every = steps_per_sample(&scene, SAMPLE);
            let (mut t, mut eta) = (vec![], vec![]);
            let run = run_scene(&scene, end, |sim| {
                if sim.clock().step % every == 0 {
                    t.push(sim.clock().time);
                    eta.push(probe(sim, 0));
                }
            });
            ProbeRecord {
                spacing,
                t,
                eta,
                failure: run.failure.map(|d| d.to_string()),
            }
        })
        .collect();
    let long = records
        .iter()
        .rev()
        .find(|r| r.t.last().copied().unwrap_or(0.0) >= 0.99 * ladder[0].1)
        .expect("the coarsest record is long");
    let duration = long.t.last().copied().unwrap_or(0.0);
    let spectrum = amplitude_spectrum(&long.eta, SAMPLE, 12.0, 0.002);
    let resolution = 2.0 * std::f64::consts::PI / duration;
    // Peaks below the record's resolution are the window's leakage of the mean, not modes.
    let top: Vec<(f64, f64)> = peaks(&spectrum, 4, 2.0 * resolution)
        .into_iter()
        .filter(|p| p.0 > resolution)
        .take(3)
        .collect();
    let mut metrics = Vec::new();
    let dominant = top.first().map_or(f64::NAN, |p| p.0);
    metrics.push(Metric::new(
        format!("dominant spectral peak (Δx = {}) against the forcing ω = {omega}", long.spacing),
        100.0 * (dominant / omega - 1.0),
        "%",
        Tolerance::Between(-100.0 * resolution / omega, 100.0 * resolution / omega),
        format!("a forced response sits at the forcing frequency, to the record's resolution 2π/T = {resolution:.3} rad/s"),
    ));
    // Convergence: RMS difference of successive spacings over the shortest common window,
    // relative to the finer signal's peak there.
    let window = records
        .iter()
        .map(|r| r.t.last().copied().unwrap_or(0.0))
        .fold(f64::INFINITY, f64::min);
    let differences: Vec<(f64, f64)> = records
        .windows(2)
        .map(|w| {
            let peak = w[1]
                .t
                .iter()
                .zip(&w[1].eta)
                .filter(|(t, _)| **t <= window)
                .fold(0.0f64, |m, (_, e)| m.max(e.abs()));
            let d = rms_difference((&w[1].t, &w[1].eta), (&w[0].t, &w[0].eta), 0.0, window);
            (w[1].spacing, 100.0 * d / peak)
        })
        .collect();
    let mut notes = Vec::new();
    for (k, (fine, d)) in differences.iter().enumerate() {
        let coarse = records[k].spacing;
        let finest_full = level == Level::Full && k + 1 == differences.len();
        metrics.push(Metric::new(
            format!("RMS(probe Δx = {fine} − Δx = {coarse}) over 0..{window:.1} s, % of peak"),
            *d,
            "%",
            Tolerance::AtMost(if finest_full { 15.0 } else { 30.0 }),
            "violent sloshing with run-up at the probe: successive resolutions should agree \
             to 30 %, the finest pair of the full ladder to 15 % (our criterion; Pakozdi's curves are figures only)",
        ));
    }
    if differences.len() >= 2 {
        let (d1, d2) = (
            differences[differences.len() - 2].1,
            differences[differences.len() - 1].1,
        );
        metrics.push(Metric::new(
            "observed order of convergence log₂(d_coarse/d_fine)",
            (d1 / d2).log2(),
            "",
            Tolerance::AtLeast(0.0),
            "the difference between successive spacings must shrink under refinement",
        ));
    }
    notes.push(format!(
        "spacings and durations: {}; ω₁ = {omega1:.4} rad/s, ω/ω₁ = {:.3}; spectral peaks \
         (ω, amplitude): {}.",
        ladder
            .iter()
            .map(|(s, e)| format!("Δx = {s} m for {e} s"))
            .collect::<Vec<_>>()
            .join(", "),
        omega / omega1,
        top.iter()
            .map(|(w, a)| format!("({w:.3} rad/s, {a:.4} m)"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let failures: Vec<String> = records
        .iter()
        .filter_map(|r| {
            r.failure
                .as_ref()
                .map(|f| format!("Δx = {}: {f}", r.spacing))
        })
        .collect();
    let mut history = Panel::new(
        format!(
            "{} — probe at x = {} m",
            base.name,
            super::probes(&base)[0].x
        ),
        "t [s]",
        "ζ [m]",
    );
    for r in &records {
        history = history.with(Series::line(
            format!("Δx = {} m", r.spacing),
            pairs(&r.t, &r.eta),
        ));
    }
    let mut spectrum_panel = Panel::new(
        format!(
            "Amplitude spectrum of the probe (Δx = {} m, {duration:.0} s, Hann window)",
            long.spacing
        ),
        "ω [rad/s]",
        "amplitude [m]",
    )
    .with(Series::line(
        "spectrum",
        pairs(&spectrum.omega, &spectrum.amplitude),
    ))
    .marker(omega, format!("forcing ω = {omega}"))
    .marker(omega1, format!("ω₁ = {omega1:.3}"));
    for (k, (w, _)) in top.iter().enumerate() {
        spectrum_panel = spectrum_panel.marker(*w, format!("peak {}: {w:.2}", k + 1));
    }
    CaseRun {
        metrics,
        figure: Some(Figure {
            panels: vec![history, spectrum_panel],
        }),
        notes,
        failure: (!failures.is_empty()).then(|| failures.join("; ")),
    }
}
