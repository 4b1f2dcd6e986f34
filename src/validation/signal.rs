//! Signal processing for sampled time series: zero crossings, frequency, decay per period,
//! interpolation, resampling, Gaussian smoothing and error norms. Samples need not be evenly spaced unless a function says so.

/// Arithmetic mean (0 for an empty slice).
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }
}

/// Times at which `x − centre` changes sign, linearly interpolated between samples.
fn crossings_about(t: &[f64], x: &[f64], centre: f64) -> Vec<f64> {
    let mut crossings = Vec::new();
    for k in 1..x.len().min(t.len()) {
        let (a, b) = (x[k - 1] - centre, x[k] - centre);
        if a * b < 0.0 {
            crossings.push(t[k - 1] + (t[k] - t[k - 1]) * a / (a - b));
        }
    }
    crossings
}

/// The crossings that bound the most whole periods: the first and the last of an even
/// number of half periods (`None` with fewer than three crossings).
fn whole_periods(c: &[f64]) -> Option<(usize, f64)> {
    if c.len() < 3 {
        return None;
    }
    let half_periods = (c.len() - 1) / 2 * 2;
    Some((half_periods, c[half_periods] - c[0]))
}

/// The level an oscillation swings about: the time average of `x` over the whole periods
/// between its crossings of that level (found by iteration from the plain mean).
///
/// The plain mean of a record that is not a whole number of periods is off that level
/// (towards the part of a period the record has once more than the others), and crossings
/// of an off-centre level come alternately early and late: a free decay sampled from its
/// first maximum for 3.8 periods measured its frequency 0.3 % high that way.
pub fn oscillation_centre(t: &[f64], x: &[f64]) -> f64 {
    let mut centre = mean(x);
    // The last level with enough crossings to refine from (the mean, for a short record).
    let mut good = centre;
    for _ in 0..50 {
        let c = crossings_about(t, x, centre);
        let Some((n, _)) = whole_periods(&c) else {
            return good;
        };
        good = centre;
        let (from, to) = (c[0], c[n]);
        let (mut area, mut span) = (0.0, 0.0);
        for k in 1..x.len().min(t.len()) {
            let (a, b) = (t[k - 1].max(from), t[k].min(to));
            if b > a {
                // The trapezoid of the piece of this sample interval inside [from, to].
                let at = |s: f64| x[k - 1] + (x[k] - x[k - 1]) * (s - t[k - 1]) / (t[k] - t[k - 1]);
                area += 0.5 * (at(a) + at(b)) * (b - a);
                span += b - a;
            }
        }
        let next = area / span;
        if (next - centre).abs() <= 1e-12 * (1.0 + centre.abs()) {
            return next;
        }
        centre = next;
    }
    good
}

/// Times at which `x` crosses its [`oscillation_centre`], linearly interpolated between
/// samples.
pub fn zero_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    crossings_about(t, x, oscillation_centre(t, x))
}

/// Angular frequency from the [`zero_crossings`] over the most whole periods: π k/(t_k − t_0)
/// for crossings t_0 … t_k, k even. `None` with fewer than three crossings.
pub fn crossing_frequency(t: &[f64], x: &[f64]) -> Option<f64> {
    let (half_periods, span) = whole_periods(&zero_crossings(t, x))?;
    Some(std::f64::consts::PI * half_periods as f64 / span)
}

/// The largest |x − centre| in each half cycle between successive [`zero_crossings`]
/// (centre: the [`oscillation_centre`]).
pub fn half_cycle_amplitudes(t: &[f64], x: &[f64]) -> Vec<f64> {
    let m = oscillation_centre(t, x);
    let c = crossings_about(t, x, m);
    c.windows(2)
        .map(|w| {
            t.iter()
                .zip(x)
                .filter(|(ti, _)| **ti >= w[0] && **ti <= w[1])
                .fold(0.0f64, |a, (_, xi)| a.max((xi - m).abs()))
        })
        .collect()
}

/// Amplitude ratio per period of a decaying oscillation: the geometric mean of
/// a_{k+2}/a_k over the half-cycle amplitudes (a full period apart). `None` with fewer than
/// three half cycles.
pub fn decay_per_period(t: &[f64], x: &[f64]) -> Option<f64> {
    let a = half_cycle_amplitudes(t, x);
    if a.len() < 3 {
        return None;
    }
    let n = a.len() - 2;
    let log_sum: f64 = (0..n).map(|k| (a[k + 2] / a[k]).ln()).sum();
    Some((log_sum / n as f64).exp())
}

/// Linear interpolation of the series (t, x) at `at`; clamped to the end values outside.
/// `t` must be increasing.
pub fn interpolate(t: &[f64], x: &[f64], at: f64) -> f64 {
    match t.iter().position(|ti| *ti >= at) {
        None => *x.last().unwrap_or(&f64::NAN),
        Some(0) => x[0],
        Some(k) => {
            let f = (at - t[k - 1]) / (t[k] - t[k - 1]);
            x[k - 1] + f * (x[k] - x[k - 1])
        }
    }
}

/// RMS of a − b, with b interpolated at a's times, over the samples of a in [from, to].
pub fn rms_difference(
    (ta, xa): (&[f64], &[f64]),
    (tb, xb): (&[f64], &[f64]),
    from: f64,
    to: f64,
) -> f64 {
    let d: Vec<f64> = ta
        .iter()
        .zip(xa)
        .filter(|(t, _)| **t >= from && **t <= to)
        .map(|(t, x)| x - interpolate(tb, xb, *t))
        .collect();
    rms(&d)
}

/// The series (t, x) resampled every `dt` from t = 0 to its last time by linear
/// interpolation: (times, values).
pub fn resample(t: &[f64], x: &[f64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let end = t.last().copied().unwrap_or(0.0);
    let times: Vec<f64> = (0..=(end / dt + 1e-9) as usize)
        .map(|k| k as f64 * dt)
        .collect();
    let mut values = Vec::with_capacity(times.len());
    let mut k = 0;
    for &at in &times {
        while k + 1 < t.len() && t[k + 1] < at {
            k += 1;
        }
        values.push(if k + 1 < t.len() && t[k] < at {
            let f = (at - t[k]) / (t[k + 1] - t[k]);
            x[k] + f * (x[k + 1] - x[k])
        } else if at <= t[0] {
            x[0]
        } else {
            x[k.min(x.len() - 1)]
        });
    }
    (times, values)
}

/// Gaussian smoothing of evenly spaced samples (spacing `dt`) with standard deviation
/// `sigma`, the kernel cut at ±3σ and renormalised where it runs past the ends.
pub fn gaussian_smooth(x: &[f64], dt: f64, sigma: f64) -> Vec<f64> {
    let half = (3.0 * sigma / dt).ceil() as isize;
    let weights: Vec<f64> = (-half..=half)
        .map(|k| (-0.5 * (k as f64 * dt / sigma).powi(2)).exp())
        .collect();
    let n = x.len() as isize;
    (0..n)
        .map(|i| {
            let (mut sum, mut norm) = (0.0, 0.0);
            for (w, k) in weights.iter().zip(-half..=half) {
                let j = i + k;
                if (0..n).contains(&j) {
                    sum += w * x[j as usize];
                    norm += w;
                }
            }
            sum / norm
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_smoothing_keeps_a_line_and_the_area_of_a_pulse() {
        let line: Vec<f64> = (0..200).map(|k| 2.0 + 0.1 * k as f64).collect();
        let smooth = gaussian_smooth(&line, 1e-3, 5e-3);
        assert!((smooth[100] - line[100]).abs() < 1e-12);
        let mut pulse = vec![0.0; 400];
        pulse[200] = 1.0;
        let smooth = gaussian_smooth(&pulse, 1e-3, 10e-3);
        assert!((smooth.iter().sum::<f64>() - 1.0).abs() < 1e-3);
        // The peak of a unit impulse smoothed with σ is dt/(σ√(2π)).
        let peak = 1e-3 / (10e-3 * (2.0 * std::f64::consts::PI).sqrt());
        assert!((smooth[200] / peak - 1.0).abs() < 0.01, "{}", smooth[200]);
    }

    #[test]
    fn resampling_interpolates_between_uneven_samples() {
        let (t, x) = resample(&[0.0, 0.3, 1.0], &[0.0, 3.0, 10.0], 0.1);
        assert_eq!(t.len(), 11);
        assert!((x[2] - 2.0).abs() < 1e-12 && (x[5] - 5.0).abs() < 1e-12);
        assert!((x[10] - 10.0).abs() < 1e-12);
    }

    fn sampled(f: impl Fn(f64) -> f64, end: f64, dt: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..=(end / dt) as usize).map(|k| k as f64 * dt).collect();
        let x = t.iter().map(|t| f(*t)).collect();
        (t, x)
    }

    #[test]
    fn frequency_and_decay_of_a_damped_cosine() {
        // Zero crossings of C + e^(−γt) cos ωt are π/ω apart exactly. The record, like a free
        // decay's, starts at a maximum and is not a whole number of periods long (3.8).
        let (w, r, offset) = (2.9743, 0.93f64, 0.013);
        let gamma = -r.ln() * w / (2.0 * std::f64::consts::PI);
        let (t, x) = sampled(
            |t| offset + 0.025 * (-gamma * t).exp() * (w * t).cos(),
            8.0,
            5e-3,
        );
        // What is left is the centre's own bias: the average of a decaying cosine over
        // whole periods is not quite zero.
        let omega = crossing_frequency(&t, &x).unwrap();
        assert!((omega / w - 1.0).abs() < 2e-4, "{omega}");
        let d = decay_per_period(&t, &x).unwrap();
        assert!((d - r).abs() < 0.003, "{d}");
        // The crossings of the plain mean, over every half period, are off by more.
        let c = crossings_about(&t, &x, mean(&x));
        let plain = std::f64::consts::PI * (c.len() - 1) as f64 / (c[c.len() - 1] - c[0]);
        assert!((plain / w - 1.0).abs() > 2e-3, "{plain}");
    }

    #[test]
    fn too_short_a_signal_has_no_frequency() {
        let (t, x) = sampled(|t| t.sin(), 3.0, 0.01);
        assert_eq!(crossing_frequency(&t, &x), None);
    }

    #[test]
    fn interpolation_and_rms_difference() {
        let t = [0.0, 1.0, 2.0];
        let x = [0.0, 2.0, 0.0];
        assert_eq!(interpolate(&t, &x, 0.5), 1.0);
        assert_eq!(interpolate(&t, &x, -1.0), 0.0);
        assert_eq!(interpolate(&t, &x, 5.0), 0.0);
        let y = [1.0, 3.0, 1.0];
        assert!((rms_difference((&t, &y), (&t, &x), 0.0, 2.0) - 1.0).abs() < 1e-12);
    }
}
