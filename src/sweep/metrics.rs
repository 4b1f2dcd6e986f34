//! The metrics of one finished run, read from its MCAP file.
//!
//! Over the *window*, the last N forcing periods of the run (N = [`PERIODS`]; the last
//! quarter of the run when the motion is not harmonic):
//! * `<probe>.amplitude`: half the crest-to-trough range of `/probes/<probe>.elevation` \[m\];
//! * `<probe>.frequency`: its dominant angular frequency from the zero crossings [rad/s];
//! * `<probe>.forced_amplitude` (harmonic motions only): the amplitude of the elevation's
//!   component at the forcing frequency ω, |(a, b)| of the least-squares fit
//!   a sin ωt + b cos ωt + c over the last half of the run \[m\]: the forced response alone,
//!   which the start-up transient's free oscillation at ω₁ (still there after tens of
//!   seconds at the scheme's damping) leaves nearly untouched when the half run spans
//!   several beats of ω against ω₁;
//! * `loads.fx_amplitude`: half the range of `/loads.fx` \[N/m\], where the run logs loads;
//!
//! and over the whole run `<probe>.max`, the largest |elevation| \[m\].

use crate::validation::signal::crossing_frequency;
use std::collections::BTreeMap;
use std::path::Path;

/// Forcing periods in the window.
pub const PERIODS: f64 = 3.0;

/// The named metrics of the run in `path`, in a stable order; `omega` is the forcing's
/// angular frequency, if harmonic.
pub fn measure(path: &Path, omega: Option<f64>) -> Result<Vec<(String, f64)>, String> {
    let series = read_series(path)?;
    let end = series
        .values()
        .filter_map(|(t, _)| t.last().copied())
        .fold(0.0f64, f64::max);
    let window = match omega {
        Some(w) if w > 0.0 => PERIODS * std::f64::consts::TAU / w,
        _ => 0.25 * end,
    };
    let start = end - window;
    let mut out = Vec::new();
    for (topic, (t, x)) in &series {
        let inside = since(t, x, start - 1e-12);
        let half_range = |v: &[f64]| {
            let (lo, hi) = v
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            if lo > hi { f64::NAN } else { 0.5 * (hi - lo) }
        };
        if let Some(probe) = topic.strip_prefix("/probes/") {
            out.push((format!("{probe}.amplitude"), half_range(&inside.1)));
            out.push((
                format!("{probe}.max"),
                x.iter().fold(0.0f64, |m, v| m.max(v.abs())),
            ));
            out.push((
                format!("{probe}.frequency"),
                crossing_frequency(&inside.0, &inside.1).unwrap_or(f64::NAN),
            ));
            if let Some(w) = omega.filter(|w| *w > 0.0) {
                let half = since(t, x, 0.5 * end);
                out.push((
                    format!("{probe}.forced_amplitude"),
                    harmonic_amplitude(&half.0, &half.1, w),
                ));
            }
        } else if topic == "/loads" {
            out.push(("loads.fx_amplitude".to_string(), half_range(&inside.1)));
        }
    }
    Ok(out)
}

/// The samples from time `from` on.
fn since(t: &[f64], x: &[f64], from: f64) -> TimeSeries {
    t.iter()
        .zip(x)
        .filter(|(ti, _)| **ti >= from)
        .map(|(a, b)| (*a, *b))
        .unzip()
}

/// |(a, b)| of the least-squares fit a sin ωt + b cos ωt + c to the samples (NaN with
/// fewer than three, or samples that do not tell the two apart).
pub fn harmonic_amplitude(t: &[f64], x: &[f64], omega: f64) -> f64 {
    // Normal equations of the three basis functions, solved by Cramer's rule.
    let basis = |ti: f64| [(omega * ti).sin(), (omega * ti).cos(), 1.0];
    let (mut m, mut r) = ([[0.0f64; 3]; 3], [0.0f64; 3]);
    for (&ti, &xi) in t.iter().zip(x) {
        let b = basis(ti);
        for p in 0..3 {
            r[p] += b[p] * xi;
            for q in 0..3 {
                m[p][q] += b[p] * b[q];
            }
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    if t.len() < 3 || d.abs() < 1e-12 * (m[0][0] * m[1][1] * m[2][2]).abs() {
        return f64::NAN;
    }
    let solve = |col: usize| {
        let mut mc = m;
        for p in 0..3 {
            mc[p][col] = r[p];
        }
        det(&mc) / d
    };
    solve(0).hypot(solve(1))
}

/// Sample times and values of one topic's field.
type TimeSeries = (Vec<f64>, Vec<f64>);

/// (time, value) of each probe's `elevation` and of `/loads.fx`, by topic.
fn read_series(path: &Path) -> Result<BTreeMap<String, TimeSeries>, String> {
    let name = path.display();
    let bytes = std::fs::read(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
    let stream =
        mcap::MessageStream::new(&bytes).map_err(|e| format!("{name}: not an MCAP file: {e}"))?;
    let mut series: BTreeMap<String, TimeSeries> = BTreeMap::new();
    // A run killed part-way is read up to the damage.
    for m in stream.map_while(Result::ok) {
        let topic = m.channel.topic.as_str();
        let field = if topic.starts_with("/probes/") {
            "elevation"
        } else if topic == "/loads" {
            "fx"
        } else {
            continue;
        };
        let Ok(value) = serde_json::from_slice::<serde_json::Value>(&m.data) else {
            continue;
        };
        let (Some(t), Some(x)) = (
            value.get("time").and_then(|v| v.as_f64()),
            value.get(field).and_then(|v| v.as_f64()),
        ) else {
            continue;
        };
        let entry = series.entry(topic.to_string()).or_default();
        entry.0.push(t);
        entry.1.push(x);
    }
    Ok(series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forced_component_is_found_beside_a_free_oscillation_and_an_offset() {
        let (w, w1) = (2.0, 2.97);
        let t: Vec<f64> = (0..4000).map(|k| 10.0 + 0.005 * f64::from(k)).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| 0.003 * (w * t + 0.4).sin() + 0.004 * (w1 * t).cos() + 0.001)
            .collect();
        let a = harmonic_amplitude(&t, &x, w);
        // 20 s of samples: the free oscillation at ω₁ leaks in below 2 %.
        assert!((a - 0.003).abs() < 0.02 * 0.003, "{a}");
        let pure: Vec<f64> = t.iter().map(|&t| 0.003 * (w * t).cos() - 0.5).collect();
        assert!((harmonic_amplitude(&t, &pure, w) - 0.003).abs() < 1e-12);
        assert!(harmonic_amplitude(&t[..2], &x[..2], w).is_nan());
    }
}
