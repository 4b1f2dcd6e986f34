//! Prescribed motion signals: one degree of freedom of the tank (surge, heave or roll) as a
//! function of time with its first two derivatives, given as a constant, a harmonic or a
//! table of recorded samples.
//!
//! A table is a CSV file of `time, value` rows (a header line and `#` comments allowed),
//! strictly increasing in time. Between the samples the value follows
//!
//! * [`Interpolation::Cubic`] (the default): the natural cubic spline through the samples,
//!   whose second derivative is continuous, so the acceleration the fluid feels is the
//!   spline's, piecewise linear, with no impulse at the samples;
//! * [`Interpolation::Linear`]: straight lines between the samples for the value; the
//!   velocity and the acceleration are central differences of the samples at each sample
//!   (one-sided at the ends), themselves interpolated linearly, since a polyline's own
//!   acceleration is a train of impulses.
//!
//! The scene checks a table when it is loaded ([`MotionTable::parse`], errors
//! `file:line: what is wrong`), and the motion plugin reads it again when it is built.

use crate::scene::{Interpolation, MotionSignal};
use std::sync::Arc;

/// Motion files compiled in beside the shipped scenes (`scenes/motions/`), so that the
/// validation suite runs from any directory: (path under `scenes/`, text).
pub const BUNDLED_MOTIONS: [(&str, &str); 1] = [(
    "motions/spheric10_lateral_roll.csv",
    include_str!("../scenes/motions/spheric10_lateral_roll.csv"),
)];

/// What is wrong with a motion table, and on which line of its file (1-based; `None` for
/// the file as a whole).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TableError {
    /// 1-based line, if the problem is on one.
    pub line: Option<usize>,
    /// What is wrong, in one line.
    pub message: String,
}

/// Recorded samples of one degree of freedom, with the interpolation's coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionTable {
    time: Vec<f64>,
    value: Vec<f64>,
    /// Second derivatives at the samples (cubic), or the nodal velocities (linear).
    slope: Vec<f64>,
    /// The nodal accelerations (linear only; empty for cubic).
    curvature: Vec<f64>,
    interpolation: Interpolation,
}

impl MotionTable {
    /// Parses `time, value` rows, multiplying each value by `scale`. Blank lines, lines
    /// starting with `#` and a first line that is not numeric (a header) are skipped.
    pub fn parse(text: &str, scale: f64, interpolation: Interpolation) -> Result<Self, TableError> {
        let (mut time, mut value) = (Vec::new(), Vec::new());
        let mut seen_data = false;
        for (k, line) in text.lines().enumerate() {
            let line_no = k + 1;
            let trimmed = line.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = trimmed.split(',').map(str::trim).collect();
            let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
            if !seen_data && numbers.iter().all(Option::is_none) {
                continue; // the header
            }
            seen_data = true;
            let at = |message: String| TableError {
                line: Some(line_no),
                message,
            };
            if fields.len() != 2 {
                return Err(at(format!(
                    "expected 2 fields `time, value`, found {}",
                    fields.len()
                )));
            }
            let (Some(t), Some(v)) = (numbers[0], numbers[1]) else {
                let bad = if numbers[0].is_none() { 0 } else { 1 };
                return Err(at(format!("`{}` is not a number", fields[bad])));
            };
            if !(t.is_finite() && v.is_finite()) {
                return Err(at(
                    "time and value must be finite numbers (NaN or infinity found)".into(),
                ));
            }
            if let Some(&last) = time.last()
                && t <= last
            {
                return Err(at(format!(
                    "time {t} s does not increase (the row before is at {last} s): rows must be sorted in time"
                )));
            }
            time.push(t);
            value.push(v * scale);
        }
        let needed = match interpolation {
            Interpolation::Linear => 2,
            Interpolation::Cubic => 3,
        };
        if time.len() < needed {
            return Err(TableError {
                line: None,
                message: format!(
                    "too few rows: {} found, {interpolation:?} interpolation needs at least {needed}",
                    time.len()
                ),
            });
        }
        let (slope, curvature) = match interpolation {
            Interpolation::Cubic => (natural_spline(&time, &value), Vec::new()),
            Interpolation::Linear => {
                let v = central_differences(&time, &value);
                let a = central_differences(&time, &v);
                (v, a)
            }
        };
        Ok(Self {
            time,
            value,
            slope,
            curvature,
            interpolation,
        })
    }

    /// Reads and parses the table at `path` (a shipped motion file if no such file exists
    /// and the path ends in one of [`BUNDLED_MOTIONS`]). Errors carry the line.
    pub fn read(
        path: &std::path::Path,
        scale: f64,
        interpolation: Interpolation,
    ) -> Result<Self, TableError> {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) => match bundled_motion(path) {
                Some(text) => text.to_string(),
                None => {
                    return Err(TableError {
                        line: None,
                        message: format!("cannot read the motion file: {e}"),
                    });
                }
            },
        };
        Self::parse(&text, scale, interpolation)
    }

    /// The time span the samples cover \[s\].
    pub fn span(&self) -> (f64, f64) {
        (self.time[0], self.time[self.time.len() - 1])
    }

    /// Value, first and second time derivative at `t`; held at the end values outside the
    /// span (a scene check keeps a run inside it).
    pub fn at(&self, t: f64) -> [f64; 3] {
        let n = self.time.len();
        let t = t.clamp(self.time[0], self.time[n - 1]);
        let k = (self.time.partition_point(|&x| x <= t)).clamp(1, n - 1) - 1;
        let (t0, t1) = (self.time[k], self.time[k + 1]);
        let h = t1 - t0;
        let (a, b) = ((t1 - t) / h, (t - t0) / h);
        let (y0, y1) = (self.value[k], self.value[k + 1]);
        match self.interpolation {
            Interpolation::Cubic => {
                let (m0, m1) = (self.slope[k], self.slope[k + 1]);
                let value =
                    a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
                let velocity =
                    (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
                let acceleration = a * m0 + b * m1;
                [value, velocity, acceleration]
            }
            Interpolation::Linear => [
                a * y0 + b * y1,
                a * self.slope[k] + b * self.slope[k + 1],
                a * self.curvature[k] + b * self.curvature[k + 1],
            ],
        }
    }
}

/// The shipped motion file whose name under `scenes/` ends `path`, if any.
fn bundled_motion(path: &std::path::Path) -> Option<&'static str> {
    BUNDLED_MOTIONS
        .iter()
        .find(|(name, _)| path.ends_with(name))
        .map(|(_, text)| *text)
}

/// Second derivatives of the natural cubic spline through (t, y) (zero at both ends), by
/// the tridiagonal (Thomas) solve of the continuity of the first derivative.
fn natural_spline(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let mut m = vec![0.0; n];
    let (mut diag, mut rhs) = (vec![0.0; n], vec![0.0; n]);
    for i in 1..n - 1 {
        let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        diag[i] = 2.0 * (h0 + h1);
        rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
        if i > 1 {
            // Eliminate the sub-diagonal entry h0 with the row above.
            let w = h0 / diag[i - 1];
            diag[i] -= w * h0;
            rhs[i] -= w * rhs[i - 1];
        }
    }
    for i in (1..n - 1).rev() {
        let upper = if i + 1 < n - 1 { t[i + 1] - t[i] } else { 0.0 };
        m[i] = (rhs[i] - upper * m[i + 1]) / diag[i];
    }
    m
}

/// dy/dt at each sample: central differences inside, one-sided at the ends.
fn central_differences(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (y[b] - y[a]) / (t[b] - t[a])
        })
        .collect()
}

/// One degree of freedom of the tank, ready to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    /// Held at a value (a tilted tank, an offset).
    Constant(f64),
    /// a sin(ωt + φ).
    Harmonic {
        /// Amplitude a.
        amplitude: f64,
        /// Angular frequency ω [rad/s].
        frequency: f64,
        /// Phase φ \[rad\].
        phase: f64,
    },
    /// Recorded samples.
    Table(Arc<MotionTable>),
}

impl Signal {
    /// The scene's signal, with a table read from its file (`file` as the scene loader
    /// resolved it).
    pub fn from_scene(spec: &MotionSignal) -> Result<Self, TableError> {
        Ok(match spec {
            MotionSignal::Constant(v) => Self::Constant(*v),
            MotionSignal::Harmonic {
                amplitude,
                frequency,
                phase,
            } => Self::Harmonic {
                amplitude: *amplitude,
                frequency: *frequency,
                phase: *phase,
            },
            MotionSignal::Table {
                file,
                interpolation,
                scale,
            } => Self::Table(Arc::new(MotionTable::read(
                std::path::Path::new(file),
                *scale,
                *interpolation,
            )?)),
        })
    }

    /// Value, first and second time derivative at `t`.
    pub fn at(&self, t: f64) -> [f64; 3] {
        match self {
            Self::Constant(v) => [*v, 0.0, 0.0],
            Self::Harmonic {
                amplitude: a,
                frequency: w,
                phase,
            } => {
                let arg = w * t + phase;
                let (s, c) = arg.sin_cos();
                [a * s, a * w * c, -a * w * w * s]
            }
            Self::Table(table) => table.at(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str, interpolation: Interpolation) -> MotionTable {
        MotionTable::parse(text, 1.0, interpolation).unwrap()
    }

    #[test]
    fn the_cubic_spline_is_exact_on_a_line_and_second_order_on_a_smooth_signal() {
        // A line is its own natural spline; sin 2t sampled every 10 ms gives the value,
        // velocity and acceleration to the spline's O(h²) away from the ends.
        let line: String = (0..6)
            .map(|k| format!("{k}, {}\n", 2.0 + 3.0 * k as f64))
            .collect();
        let t = table(&line, Interpolation::Cubic);
        let [v, d, a] = t.at(2.7);
        assert!((v - 10.1).abs() < 1e-12 && (d - 3.0).abs() < 1e-12 && a.abs() < 1e-12);
        let dense: String = (0..=400)
            .map(|k| {
                let x = k as f64 * 0.01;
                format!("{x}, {}\n", (2.0 * x).sin())
            })
            .collect();
        let t = table(&dense, Interpolation::Cubic);
        for x in [0.5, 1.333, 2.0, 3.1] {
            let [v, d, a] = t.at(x);
            assert!((v - (2.0 * x).sin()).abs() < 1e-7, "value at {x}");
            assert!((d - 2.0 * (2.0 * x).cos()).abs() < 1e-4, "velocity at {x}");
            assert!(
                (a + 4.0 * (2.0 * x).sin()).abs() < 2e-3,
                "acceleration at {x}: {a}"
            );
        }
    }

    #[test]
    fn linear_interpolation_follows_the_samples_and_differences_them() {
        let t = table("time,angle\n0,0\n1,2\n2,6\n", Interpolation::Linear);
        assert_eq!(t.at(0.5)[0], 1.0);
        // Nodal velocities 2, 3, 4; at t = 1.5 halfway: 3.5. Accelerations 1, 1, 1.
        assert_eq!(t.at(1.5)[1], 3.5);
        assert_eq!(t.at(1.5)[2], 1.0);
        assert_eq!(t.span(), (0.0, 2.0));
    }

    #[test]
    fn bad_tables_name_the_line_and_the_fault() {
        let err = |text: &str| MotionTable::parse(text, 1.0, Interpolation::Cubic).unwrap_err();
        let e = err("t,v\n0,0\n1,1\n0.5,2\n");
        assert_eq!(e.line, Some(4));
        assert!(e.message.contains("sorted in time"), "{}", e.message);
        let e = err("0,0\n1,NaN\n2,0\n");
        assert_eq!(e.line, Some(2));
        assert!(e.message.contains("NaN"), "{}", e.message);
        let e = err("0,0\n1,x\n2,0\n");
        assert_eq!(
            (e.line, e.message.as_str()),
            (Some(2), "`x` is not a number")
        );
        let e = err("0,0,1\n");
        assert!(e.message.contains("expected 2 fields"));
        let e = err("# only\n0,0\n1,1\n");
        assert_eq!(e.line, None);
        assert!(e.message.contains("too few rows"), "{}", e.message);
    }

    #[test]
    fn a_missing_file_is_an_error_not_a_panic() {
        let e = MotionTable::read(
            std::path::Path::new("/nonexistent/roll.csv"),
            1.0,
            Interpolation::Cubic,
        )
        .unwrap_err();
        assert!(e.message.starts_with("cannot read the motion file"));
    }

    #[test]
    fn a_harmonic_signal_has_the_closed_form_derivatives() {
        let s = Signal::Harmonic {
            amplitude: 0.1,
            frequency: 2.0,
            phase: 0.3,
        };
        let [v, d, a] = s.at(0.7);
        let arg: f64 = 2.0 * 0.7 + 0.3;
        assert_eq!(v, 0.1 * arg.sin());
        assert_eq!(d, 0.1 * 2.0 * arg.cos());
        assert_eq!(a, -0.1 * 4.0 * arg.sin());
    }
}
