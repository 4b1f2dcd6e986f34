//! The quick validation suite (`slosh-ecs validate --quick`) as tests, one per case, so CI
//! fails when accuracy regresses. They are the slow tier (`cargo test --release --
//! --ignored`, which `.ci/run` runs after the fast one).
//!
//! The known-miss rule is `tests/common/quick_suite.rs`'s, against
//! `tests/validation_baseline.json`. Regenerate the baseline from
//! `out/validation/results.json` after a deliberate change (see `docs/validation.md`).

#[macro_use]
mod common;

fn check(name: &str) {
    common::quick_suite::check("validation", name, "tests/validation_baseline.json");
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
    case2,
    bouscasse;
    // The longest (five minutes of one core, a third of the suite's time; CI's 20 minutes):
    // `slosh-ecs validate --quick --only spheric10_lateral`.
    outside_ci: spheric10_lateral,
);
