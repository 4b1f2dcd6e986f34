//! SPHERIC Test 10 (Souto-Iglesias et al. 2011), lateral impact, water, 18 % fill: the tank
//! rolls with the experiment's recorded angle; the pressure at sensor 1 (left wall, at the
//! still-water level) against the record, impact by impact.
//!
//! Both signals are resampled to 1 kHz and smoothed alike with a Gaussian of σ = 10 ms
//! (the record is the mean of each 1 ms of a 20 kHz trace). The record's impacts are the
//! peaks of its smoothed pressure above [`IMPACT_LEVEL`], one per cluster (a cluster ends
//! 0.5 s after its last sample above the level); the simulated impact k is the largest
//! smoothed pressure within ±[`SEARCH`] of the record's. For each: the impact time, the
//! smoothed peak and the impulse ∫ max(p, 0) dt over the signal's own peak ±[`IMPULSE_HALF`].

use super::at_spacing;
use crate::plot::{Figure, Panel, Series};
use crate::prelude::*;
use crate::scene::bundled;
use crate::systems::pressure_sensors::Sensors;
use crate::validation::reference::spheric10_lateral_water;
use crate::validation::signal::{gaussian_smooth, resample};
use crate::validation::{CaseRun, Level, Metric, Tolerance, run_scene};

/// Smoothing of both signals: a Gaussian of this standard deviation \[s\].
const SIGMA: f64 = 0.010;
/// Sampling of both signals before smoothing \[s\].
const SAMPLE: f64 = 0.001;
/// A smoothed record pressure above this is an impact \[Pa\] (10 mbar; between impacts the
/// record stays below 8 mbar).
const IMPACT_LEVEL: f64 = 1000.0;
/// The simulated peak is searched within this of the record's \[s\].
const SEARCH: f64 = 0.15;
/// Half the window of the impulse around each peak \[s\].
const IMPULSE_HALF: f64 = 0.1;
/// Impacts compared.
const IMPACTS: usize = 4;

/// The record's impact peaks (time, smoothed pressure), at most `IMPACTS`.
fn record_impacts(t: &[f64], p: &[f64]) -> Vec<(f64, f64)> {
    let mut impacts: Vec<(f64, f64)> = Vec::new();
    let mut last_above = f64::NEG_INFINITY;
    for (&ti, &pi) in t.iter().zip(p) {
        if pi < IMPACT_LEVEL {
            continue;
        }
        match impacts.last_mut() {
            Some(peak) if ti - last_above < 0.5 => {
                if pi > peak.1 {
                    *peak = (ti, pi);
                }
            }
            _ => impacts.push((ti, pi)),
        }
        last_above = ti;
    }
    impacts.truncate(IMPACTS);
    impacts
}

/// The largest value of (t, p) in [from, to], as (time, value).
fn peak_in(t: &[f64], p: &[f64], from: f64, to: f64) -> (f64, f64) {
    t.iter()
        .zip(p)
        .filter(|(ti, _)| (from..=to).contains(*ti))
        .fold((f64::NAN, f64::NEG_INFINITY), |best, (&ti, &pi)| {
            if pi > best.1 { (ti, pi) } else { best }
        })
}

/// ∫ max(p, 0) dt over [centre − IMPULSE_HALF, centre + IMPULSE_HALF] of evenly sampled p.
fn impulse(t: &[f64], p: &[f64], centre: f64) -> f64 {
    t.iter()
        .zip(p)
        .filter(|(ti, _)| (**ti - centre).abs() <= IMPULSE_HALF)
        .map(|(_, pi)| pi.max(0.0) * SAMPLE)
        .sum()
}

pub fn lateral(level: Level) -> CaseRun {
    // Quick: the first two impacts at 15 particles over the depth (2.4·10³ particles, about
    // 2 min on one core); full: all four at 31 (9.3·10³).
    let (spacing, impacts_compared, end) = match level {
        Level::Quick => (0.006, 2, 4.3),
        Level::Full => (0.003, IMPACTS, 7.6),
    };
    let mut scene = bundled("spheric10_lateral.ron", &[]);
    at_spacing(&mut scene, spacing);
    let record = spheric10_lateral_water();
    let (t_rec, p_rec) = resample(&record.time, &record.pressure, SAMPLE);
    let p_rec = gaussian_smooth(&p_rec, SAMPLE, SIGMA);
    let (mut t_sim, mut p_sim) = (vec![], vec![]);
    let run = run_scene(&scene, end, |sim| {
        let sensors = sim.world.resource::<Sensors>();
        if let ProbeValue::Number(p) = sim
            .world
            .resource::<ProbeTopics>()
            .get(sensors.0[0].topic, 0)
        {
            t_sim.push(sim.clock().time);
            p_sim.push(p);
        }
    });
    let (t_sim, p_sim) = resample(&t_sim, &p_sim, SAMPLE);
    let p_sim = gaussian_smooth(&p_sim, SAMPLE, SIGMA);
    let mut impacts = record_impacts(&t_rec, &p_rec);
    impacts.truncate(impacts_compared);
    let mut metrics = Vec::new();
    let mut found = Vec::new();
    for (k, &(t_r, peak_r)) in impacts.iter().enumerate() {
        let (t_s, peak_s) = peak_in(&t_sim, &p_sim, t_r - SEARCH, t_r + SEARCH);
        let (imp_r, imp_s) = (impulse(&t_rec, &p_rec, t_r), impulse(&t_sim, &p_sim, t_s));
        let n = k + 1;
        metrics.push(Metric::new(
            format!("impact {n}: time − the record's {t_r:.3} s"),
            1000.0 * (t_s - t_r),
            "ms",
            Tolerance::Between(-20.0, 20.0),
            "the issue's target: 20 ms",
        ));
        metrics.push(Metric::new(
            format!("impact {n}: smoothed peak / the record's {:.1} mbar", peak_r / 100.0),
            peak_s / peak_r,
            "",
            Tolerance::Between(0.7, 1.3),
            "the issue's target: ±30 % (impact peaks scatter between repetitions of the experiment)",
        ));
        metrics.push(Metric::new(
            format!(
                "impact {n}: impulse ∫p dt over the peak ± {IMPULSE_HALF} s / the record's {imp_r:.1} Pa·s"
            ),
            imp_s / imp_r,
            "",
            Tolerance::Between(0.75, 1.25),
            "the issue's target: ±25 %",
        ));
        found.push((t_s, peak_s));
    }
    let decimate = |t: &[f64], x: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(x)
            .step_by(4)
            .map(|(a, b)| (*a, b / 100.0))
            .collect()
    };
    let mut pressure = Panel::new(
        format!(
            "SPHERIC Test 10, lateral water 18 %: sensor 1 (σ = {} ms Gaussian on both), Δx = {spacing} m",
            SIGMA * 1000.0
        ),
        "t [s]",
        "p [mbar]",
    )
    .with(Series::line(
        "experiment (Souto-Iglesias et al. 2011)",
        decimate(&t_rec[..t_sim.len().min(t_rec.len())], &p_rec),
    ))
    .with(Series::line(
        "SPH, paper scheme",
        decimate(&t_sim, &p_sim),
    ));
    for (k, &(t_r, _)) in impacts.iter().enumerate() {
        pressure = pressure.marker(t_r, format!("{}", k + 1));
    }
    let roll = Panel::new(
        "Roll angle (the record's, which drives the tank)",
        "t [s]",
        "θ [deg]",
    )
    .with(Series::line(
        "smoothed record",
        record
            .time
            .iter()
            .zip(&record.roll_deg)
            .filter(|(t, _)| **t <= end)
            .step_by(4)
            .map(|(t, a)| (*t, *a))
            .collect(),
    ));
    let figure = Figure {
        panels: vec![pressure, roll],
    };
    let listed: Vec<String> = impacts
        .iter()
        .zip(&found)
        .map(|((tr, pr), (ts, ps))| {
            format!(
                "record {tr:.3} s {:.1} mbar, SPH {ts:.3} s {:.1} mbar",
                pr / 100.0,
                ps / 100.0
            )
        })
        .collect();
    CaseRun {
        metrics,
        figure: Some(figure),
        notes: vec![format!(
            "Δx = {spacing} m ({} particles), Δt = {:.2e} s, c₀ = {} m/s, {end} s simulated; impacts: {}.",
            run.sim.particle_count(),
            scene.scheme.time_step,
            scene.scheme.sound_speed,
            listed.join("; ")
        )],
        failure: run.failure.map(|d| d.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_record_has_four_impacts_one_per_roll_period() {
        let record = spheric10_lateral_water();
        let (t, p) = resample(&record.time, &record.pressure, SAMPLE);
        let impacts = record_impacts(&t, &gaussian_smooth(&p, SAMPLE, SIGMA));
        assert_eq!(impacts.len(), 4, "{impacts:?}");
        for pair in impacts.windows(2) {
            let gap = pair[1].0 - pair[0].0;
            assert!((gap - 1.6365).abs() < 0.1, "{impacts:?}");
        }
        assert!((impacts[0].0 - 2.38).abs() < 0.03, "{impacts:?}");
    }

    #[test]
    fn the_impulse_of_a_rectangular_pulse_is_its_area() {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * SAMPLE).collect();
        let p: Vec<f64> = t
            .iter()
            .map(|&t| {
                if (0.5..0.53).contains(&t) {
                    2000.0
                } else {
                    0.0
                }
            })
            .collect();
        assert!((impulse(&t, &p, 0.515) - 60.0).abs() < 2.5);
        assert_eq!(peak_in(&t, &p, 0.4, 0.6).1, 2000.0);
    }
}
