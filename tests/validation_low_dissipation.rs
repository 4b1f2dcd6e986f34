//! The quick validation suite under `scenes/schemes/low_dissipation.ron` (`slosh-ecs validate
//! --quick --scheme scenes/schemes/low_dissipation.ron`), one test per case, with the same
//! known-miss rule as the paper scheme's suite (`tests/common/quick_suite.rs`) against
//! `tests/validation_baseline_low_dissipation.json`. The slow tier, like `tests/validation.rs`.
//!
//! Every test of this file sets the same scheme file for the shipped scenes (a process-wide
//! setting; this file is its own test process, so the paper scheme's suite is untouched).

use slosh_ecs::scene::{SchemeFile, use_scheme_for_bundled};
use slosh_ecs::validation::cases;

mod common;

const SCHEME: &str = "scenes/schemes/low_dissipation.ron";

fn check(name: &str) {
    let scheme = SchemeFile::read(&common::root().join(SCHEME)).expect(SCHEME);
    use_scheme_for_bundled(Some(scheme)).expect("the scheme fits every shipped scene");
    common::quick_suite::check(
        "validation-low_dissipation",
        name,
        "tests/validation_baseline_low_dissipation.json",
    );
}

#[test]
fn every_case_has_a_test_here() {
    let here = include_str!("validation_low_dissipation.rs");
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
