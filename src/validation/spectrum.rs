//! Amplitude spectra of evenly sampled signals: a Hann-windowed discrete-time Fourier
//! transform evaluated on a fine frequency grid (zero padding in effect), and its peaks.

use std::f64::consts::PI;

/// An amplitude spectrum: for each angular frequency, the amplitude of the sinusoid it
/// represents (a pure sinusoid of amplitude a at a grid frequency reads a).
#[derive(Clone, Debug, Default)]
pub struct Spectrum {
    /// Angular frequencies [rad/s].
    pub omega: Vec<f64>,
    /// Amplitudes, in the signal's unit.
    pub amplitude: Vec<f64>,
}

/// The amplitude spectrum of `x` sampled every `dt` seconds, from 0 to `omega_max` in steps
/// of `d_omega`. The mean is removed and a Hann window applied, so a peak's height is the
/// amplitude of the sinusoid and its width about 4π/T for a record of length T.
pub fn amplitude_spectrum(x: &[f64], dt: f64, omega_max: f64, d_omega: f64) -> Spectrum {
    let n = x.len();
    let mean = super::signal::mean(x);
    let window: Vec<f64> = (0..n)
        .map(|k| 0.5 - 0.5 * (2.0 * PI * k as f64 / (n.max(2) - 1) as f64).cos())
        .collect();
    let weight: f64 = window.iter().sum();
    let bins = (omega_max / d_omega).floor() as usize + 1;
    let mut s = Spectrum {
        omega: Vec::with_capacity(bins),
        amplitude: Vec::with_capacity(bins),
    };
    for b in 0..bins {
        let w = b as f64 * d_omega;
        // Rotating phasor e^{-iωk dt}, renormalised now and then against drift.
        let (c, sn) = ((w * dt).cos(), -(w * dt).sin());
        let (mut pr, mut pi) = (1.0, 0.0);
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..n {
            let v = window[k] * (x[k] - mean);
            re += v * pr;
            im += v * pi;
            let (nr, ni) = (pr * c - pi * sn, pr * sn + pi * c);
            (pr, pi) = (nr, ni);
            if k % 1024 == 1023 {
                let norm = (pr * pr + pi * pi).sqrt();
                pr /= norm;
                pi /= norm;
            }
        }
        s.omega.push(w);
        s.amplitude.push(2.0 * (re * re + im * im).sqrt() / weight);
    }
    s
}

/// The `count` highest local maxima of the spectrum, at least `min_separation` apart in ω,
/// as (ω, amplitude), highest first.
pub fn peaks(s: &Spectrum, count: usize, min_separation: f64) -> Vec<(f64, f64)> {
    let a = &s.amplitude;
    let mut maxima: Vec<(f64, f64)> = (1..a.len().saturating_sub(1))
        .filter(|&k| a[k] > a[k - 1] && a[k] >= a[k + 1])
        .map(|k| (s.omega[k], a[k]))
        .collect();
    maxima.sort_by(|p, q| q.1.total_cmp(&p.1));
    let mut chosen: Vec<(f64, f64)> = Vec::new();
    for m in maxima {
        if chosen.len() == count {
            break;
        }
        if chosen.iter().all(|c| (c.0 - m.0).abs() >= min_separation) {
            chosen.push(m);
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sinusoids_give_two_peaks_of_their_amplitudes() {
        let dt = 0.01;
        let x: Vec<f64> = (0..4000)
            .map(|k| {
                let t = k as f64 * dt;
                0.05 * (3.488 * t).sin() + 0.02 * (2.974 * t + 0.3).cos() + 0.1
            })
            .collect();
        let s = amplitude_spectrum(&x, dt, 10.0, 0.005);
        let p = peaks(&s, 2, 0.3);
        assert_eq!(p.len(), 2);
        assert!(
            (p[0].0 - 3.488).abs() < 0.01 && (p[0].1 - 0.05).abs() < 0.002,
            "{p:?}"
        );
        assert!(
            (p[1].0 - 2.974).abs() < 0.01 && (p[1].1 - 0.02).abs() < 0.002,
            "{p:?}"
        );
    }
}
