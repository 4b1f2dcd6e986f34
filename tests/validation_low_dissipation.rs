//! The quick validation suite under `scenes/schemes/low_dissipation.ron` (`slosh-ecs validate
//! --quick --scheme scenes/schemes/low_dissipation.ron`), one test per case but the two
//! longest (CI's time; they stay in the baseline for the command), with the same
//! known-miss rule as the paper scheme's suite (`tests/common/quick_suite.rs`) against
//! `tests/validation_baseline_low_dissipation.json`. The slow tier, like `tests/validation.rs`.
//!
//! Every test of this file sets the same scheme file for the shipped scenes (a process-wide
//! setting; this file is its own test process, so the paper scheme's suite is untouched).

use slosh_ecs::scene::{SchemeFile, use_scheme_for_bundled};

#[macro_use]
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

quick_suite_tests!(check:
    hydrostatic,
    free_decay_d030,
    free_decay_d050,
    linear_sway_w3488,
    linear_sway_w2500,
    linear_roll_w2500,
    dam_break_front,
    dam_break_pressure,
    settled_level,
    case1,
    case2;
    // The two longest (5 and 2 minutes of one core): `slosh-ecs validate --quick --scheme
    // scenes/schemes/low_dissipation.ron --only spheric10_lateral --only bouscasse`.
    outside_ci: spheric10_lateral, bouscasse,
);
