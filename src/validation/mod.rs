//! The validation suite behind `slosh-ecs validate`: every case runs the engine against an
//! exact answer or a measured data set (`reference`), computes metrics with tolerances, draws
//! a figure, and the report (`report`) tabulates them with the command that reproduces each.
//!
//! * [`cases`]: the cases, one module per physical test, each at a `Quick` (CI) and a `Full`
//!   (paper resolution) level;
//! * [`linear_theory`]: natural frequencies and the linear forced-sway response;
//! * [`measure`]: surge front, surface level, point pressure, hydrostatic error;
//! * [`signal`] and [`spectrum`]: frequencies, decay, interpolation, amplitude spectra;
//! * [`reference`](mod@reference): the compiled-in data sets.

pub mod cases;
pub mod linear_theory;
pub mod measure;
pub mod reference;
pub mod report;
mod runner;
pub mod signal;
pub mod spectrum;

pub use runner::{SceneRun, run_scene};

use crate::plot::Figure;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// How hard a case runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Level {
    /// Coarse spacings and short times: the whole suite in a few minutes (CI).
    Quick,
    /// The paper's resolution and the durations.
    Full,
}

/// The accepted range of a metric.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Tolerance {
    /// value ≤ limit.
    AtMost(f64),
    /// value ≥ limit.
    AtLeast(f64),
    /// lo ≤ value ≤ hi.
    Between(f64, f64),
}

impl Tolerance {
    /// Whether `value` (finite) lies in the range.
    pub fn admits(&self, value: f64) -> bool {
        value.is_finite()
            && match *self {
                Self::AtMost(l) => value <= l,
                Self::AtLeast(l) => value >= l,
                Self::Between(lo, hi) => (lo..=hi).contains(&value),
            }
    }

    /// "≤ 0.5", "≥ 0.9", "0.5 … 1.5".
    pub fn describe(&self) -> String {
        match *self {
            Self::AtMost(l) => format!("≤ {}", number(l)),
            Self::AtLeast(l) => format!("≥ {}", number(l)),
            Self::Between(lo, hi) => format!("{} … {}", number(lo), number(hi)),
        }
    }
}

/// Four significant figures, without trailing zeros.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        return format!("{v:.3e}");
    }
    let decimals = if a == 0.0 {
        0
    } else {
        (3 - a.log10().floor() as i32).max(0) as usize
    };
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One measured number, its tolerance and where the tolerance comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metric {
    /// What is measured.
    pub name: String,
    /// The measured value; NaN when it could not be measured (a run that failed before the
    /// event), which JSON writes as `null` and reads back as NaN.
    #[serde(deserialize_with = "number_or_null")]
    pub value: f64,
    /// Its unit ("%", "rad/s", "" for a ratio).
    pub unit: String,
    /// The accepted range.
    pub tolerance: Tolerance,
    /// Where the tolerance comes from.
    pub basis: String,
}

/// A JSON number, or `null` (a non-finite value as serde_json writes it) as NaN.
fn number_or_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Metric {
    /// A metric.
    pub fn new(
        name: impl Into<String>,
        value: f64,
        unit: impl Into<String>,
        tolerance: Tolerance,
        basis: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            value,
            unit: unit.into(),
            tolerance,
            basis: basis.into(),
        }
    }

    /// Whether the value is within tolerance.
    pub fn passed(&self) -> bool {
        self.tolerance.admits(self.value)
    }
}

/// What a case's run produced.
#[derive(Clone, Debug, Default)]
pub struct CaseRun {
    /// The metrics.
    pub metrics: Vec<Metric>,
    /// The figure, saved as `<case>.png`, its data as `<case>.csv`.
    pub figure: Option<Figure>,
    /// Observations for the report (the resolution used, what a miss is caused by, ...).
    pub notes: Vec<String>,
    /// Why the case could not complete (a diverged run), if it did not.
    pub failure: Option<String>,
}

/// A validation case.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    /// Name, as given to `--only`.
    pub name: &'static str,
    /// One-line description.
    pub title: &'static str,
    /// Runs the case.
    pub run: fn(Level) -> CaseRun,
}

/// A case's outcome as the report and `results.json` keep it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// Description.
    pub title: String,
    /// Level it ran at.
    pub level: Level,
    /// Metrics.
    pub metrics: Vec<Metric>,
    /// Wall time of the case \[s\].
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// The command line that reproduces it.
    pub command: String,
    /// The figure's file name, if one was drawn.
    pub plot: Option<String>,
    /// Notes.
    pub notes: Vec<String>,
    /// Why it could not complete, if it did not.
    pub failure: Option<String>,
    /// Git revision of the build.
    pub revision: String,
}

impl CaseResult {
    /// Completed, with at least one metric, every one within tolerance.
    pub fn passed(&self) -> bool {
        self.failure.is_none()
            && !self.metrics.is_empty()
            && self.metrics.iter().all(Metric::passed)
    }
}

/// Runs one case and saves its figure and the figure's data under `out_dir`.
pub fn run_case(case: &Case, level: Level, out_dir: &Path) -> CaseResult {
    let start = Instant::now();
    let run = (case.run)(level);
    let wall_s = start.elapsed().as_secs_f64();
    let mut notes = run.notes;
    let plot = run.figure.as_ref().and_then(|figure| {
        let data = out_dir.join(format!("{}.csv", case.name));
        if let Err(e) = std::fs::write(&data, figure.csv()) {
            notes.push(format!("the figure's data could not be written: {e}"));
        }
        let file = format!("{}.png", case.name);
        match crate::plot::render(figure, &out_dir.join(&file)) {
            Ok(()) => Some(file),
            Err(e) => {
                notes.push(format!("the figure could not be drawn: {e}"));
                None
            }
        }
    });
    let quick = if level == Level::Quick {
        " --quick"
    } else {
        ""
    };
    CaseResult {
        name: case.name.to_string(),
        title: case.title.to_string(),
        level,
        metrics: run.metrics,
        wall_s,
        threads: rayon::current_num_threads(),
        command: format!(
            "slosh-ecs validate{quick}{} --only {}",
            crate::scene::scheme_flag(),
            case.name
        ),
        plot,
        notes,
        failure: run.failure.map(|d| d.to_string()),
        revision: env!("SLOSH_GIT_REVISION").to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_admit_their_ranges_and_reject_nan() {
        assert!(Tolerance::AtMost(1.0).admits(1.0));
        assert!(!Tolerance::AtMost(1.0).admits(1.01));
        assert!(Tolerance::AtLeast(0.9).admits(0.95));
        assert!(!Tolerance::Between(0.5, 1.5).admits(0.4));
        assert!(!Tolerance::AtMost(1.0).admits(f64::NAN));
        assert_eq!(Tolerance::Between(0.5, 1.5).describe(), "0.5 … 1.5");
    }

    #[test]
    fn an_unmeasured_metric_survives_the_round_trip_through_json() {
        let m = Metric::new("t", f64::NAN, "ms", Tolerance::AtMost(1.0), "b");
        let json = serde_json::to_string(&m).unwrap();
        assert!(json.contains("\"value\":null"), "{json}");
        let back: Metric = serde_json::from_str(&json).unwrap();
        assert!(back.value.is_nan() && !back.passed());
    }

    #[test]
    fn numbers_print_with_four_significant_figures() {
        assert_eq!(number(2.974338), "2.974");
        assert_eq!(number(0.0012345), "0.001234");
        assert_eq!(number(123.456), "123.5");
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(2.5e-5), "2.500e-5");
    }
}
