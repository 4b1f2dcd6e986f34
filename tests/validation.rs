//! The quick validation suite (`slosh-ecs validate --quick`) as tests, one per case, so CI
//! fails when accuracy regresses. They are the slow tier (`cargo test --release --
//! --ignored`, which `.ci/run` runs after the fast one).
//!
//! The known-miss rule is `tests/common/quick_suite.rs`'s, against
//! `tests/validation_baseline.json`. Regenerate the baseline from
//! `out/validation/results.json` after a deliberate change (see `docs/validation.md`).

use slosh_ecs::validation::cases;

mod common;

fn check(name: &str) {
    common::quick_suite::check("validation", name, "tests/validation_baseline.json");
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
