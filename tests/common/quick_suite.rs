//! The quick validation suite's known-miss rule, shared by the suites of each shipped
//! scheme (`tests/validation.rs`, `tests/validation_low_dissipation.rs`).
//!
//! A metric within its tolerance passes. A metric outside it passes only if the suite's
//! baseline file lists it as a known miss (with its cause in `docs/validation.md`) and it
//! has not moved further outside than 1.2 × the recorded excess plus 2 % of the tolerance's
//! scale: a known miss may not grow, and a new miss fails.

use slosh_ecs::validation::{self, CaseResult, Level, Tolerance, cases};
use std::collections::BTreeMap;

/// How far `value` lies outside `tolerance` (0 inside), and the tolerance's scale.
pub fn excess(tolerance: Tolerance, value: f64) -> (f64, f64) {
    match tolerance {
        Tolerance::AtMost(l) => ((value - l).max(0.0), l.abs()),
        Tolerance::AtLeast(l) => ((l - value).max(0.0), l.abs()),
        Tolerance::Between(lo, hi) => ((lo - value).max(value - hi).max(0.0), hi - lo),
    }
}

/// The known misses of `file` (relative to the repository root): case → metric → value.
fn baseline(file: &str) -> BTreeMap<String, BTreeMap<String, f64>> {
    let text = std::fs::read_to_string(super::root().join(file)).expect(file);
    serde_json::from_str(&text).expect("baseline JSON")
}

/// Runs the quick case `name` on one worker, writing into the test folder `suite-name`, and
/// applies the known-miss rule with the baseline `file`.
pub fn check(suite: &str, name: &str, file: &str) {
    let case = cases::select(&[name.to_string()]).unwrap()[0];
    let dir = super::temp_dir(&format!("{suite}-{name}"));
    let result: CaseResult =
        super::on_one_worker(|| validation::run_case(&case, Level::Quick, &dir));
    for m in &result.metrics {
        eprintln!(
            "{name}: {} = {} ({})",
            m.name,
            m.value,
            m.tolerance.describe()
        );
    }
    assert!(
        result.failure.is_none(),
        "{name}: the run failed: {:?}",
        result.failure
    );
    assert!(!result.metrics.is_empty(), "{name}: no metric");
    assert!(
        result.plot.is_some(),
        "{name}: no figure: {:?}",
        result.notes
    );
    let data = std::fs::read_to_string(dir.join(format!("{name}.csv"))).unwrap_or_default();
    assert!(
        data.starts_with("panel,series,x,y\n") && data.lines().count() > 10,
        "{name}: the figure's data CSV is missing or empty"
    );
    let known = baseline(file).remove(name).unwrap_or_default();
    for m in &result.metrics {
        if m.passed() {
            continue;
        }
        let (now, scale) = excess(m.tolerance, m.value);
        let recorded = known.get(&m.name).unwrap_or_else(|| {
            panic!(
                "{name}: new miss: {} = {} outside {}",
                m.name,
                m.value,
                m.tolerance.describe()
            )
        });
        let (before, _) = excess(m.tolerance, *recorded);
        assert!(
            m.value.is_finite() && now <= 1.2 * before + 0.02 * scale,
            "{name}: known miss grew: {} = {} (recorded {recorded}), tolerance {}",
            m.name,
            m.value,
            m.tolerance.describe()
        );
    }
}

/// One slow-tier test per quick validation case, each calling `$check` with the case's name,
/// and a test that every case of the suite either has one or is named after `outside_ci`
/// (cases the suite leaves to `slosh-ecs validate --quick`, to keep CI within its time).
/// (Only the suites use it; the other test binaries share `common` without it.)
#[allow(unused_macros)]
macro_rules! quick_suite_tests {
    ($check:ident: $($name:ident),* $(,)?; outside_ci: $($left:ident),* $(,)?) => {
        $(
            #[test]
            #[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
            fn $name() {
                $check(stringify!($name));
            }
        )*

        #[test]
        fn every_case_has_a_test_here() {
            let here = [$(stringify!($name)),*];
            let left: &[&str] = &[$(stringify!($left)),*];
            for c in slosh_ecs::validation::cases::all() {
                assert!(
                    here.contains(&c.name) || left.contains(&c.name),
                    "{} untested",
                    c.name
                );
            }
        }
    };
}
