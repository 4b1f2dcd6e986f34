//! The quick validation suite (`slosh-ecs validate --quick`) as tests, one per case, so CI
//! fails when accuracy regresses. They are the slow tier (`cargo test --release --
//! --ignored`, which `.ci/run` runs after the fast one).
//!
//! A metric within its tolerance passes. A metric outside it passes only if
//! `tests/validation_baseline.json` lists it as a known miss (with its cause in
//! `docs/validation.md`) and it has not moved further outside than 1.2 × the recorded
//! excess plus 2 % of the tolerance's scale: a known miss may not grow, and a new miss fails.
//! Regenerate the baseline from `out/validation/results.json` after a deliberate change
//! (see `docs/validation.md`).

use slosh_ecs::validation::{self, CaseResult, Level, Tolerance, cases};
use std::collections::BTreeMap;

mod common;

/// How far `value` lies outside `tolerance` (0 inside), and the tolerance's scale.
fn excess(tolerance: Tolerance, value: f64) -> (f64, f64) {
    match tolerance {
        Tolerance::AtMost(l) => ((value - l).max(0.0), l.abs()),
        Tolerance::AtLeast(l) => ((l - value).max(0.0), l.abs()),
        Tolerance::Between(lo, hi) => ((lo - value).max(value - hi).max(0.0), hi - lo),
    }
}

fn baseline() -> BTreeMap<String, BTreeMap<String, f64>> {
    let text = std::fs::read_to_string(common::root().join("tests/validation_baseline.json"))
        .expect("tests/validation_baseline.json");
    serde_json::from_str(&text).expect("baseline JSON")
}

fn check(name: &str) {
    let case = cases::select(&[name.to_string()]).unwrap()[0];
    let dir = common::temp_dir(&format!("validation-{name}"));
    let result: CaseResult =
        common::on_one_worker(|| validation::run_case(&case, Level::Quick, &dir));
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
    let known = baseline().remove(name).unwrap_or_default();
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

#[test]
fn every_case_has_a_test_here() {
    let here = include_str!("validation.rs");
    for c in cases::all() {
        assert!(
            here.contains(&format!("check(\"{}\")", c.name)),
            "{} untested",
            c.name
        );
    }
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn hydrostatic() {
    check("hydrostatic");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn free_decay_d030() {
    check("free_decay_d030");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn free_decay_d050() {
    check("free_decay_d050");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn linear_sway_w3488() {
    check("linear_sway_w3488");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn linear_sway_w2500() {
    check("linear_sway_w2500");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn linear_roll_w2500() {
    check("linear_roll_w2500");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn dam_break_front() {
    check("dam_break_front");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn dam_break_pressure() {
    check("dam_break_pressure");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn spheric10_lateral() {
    check("spheric10_lateral");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn settled_level() {
    check("settled_level");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn case1() {
    check("case1");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn case2() {
    check("case2");
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn bouscasse() {
    check("bouscasse");
}
