//! Fuzzing the scene loader: no input, however mangled, makes it panic; every failure is a
//! one-line error.

use proptest::prelude::*;
use slosh_ecs::scene::load_str;

mod common;

fn base() -> String {
    std::fs::read_to_string(common::root().join("scenes/case1.ron")).unwrap()
}

fn check(text: &str, overrides: &[String]) {
    match load_str(text, "fuzz.ron", overrides) {
        Ok(_) => {}
        Err(e) => {
            let line = e.to_string();
            assert!(!line.contains('\n'), "multi-line error: {line}");
            assert!(
                line.starts_with("fuzz.ron") || line.starts_with("--set"),
                "{line}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn byte_edits_never_panic(edits in prop::collection::vec((0usize..2000, any::<u8>()), 1..6)) {
        let mut bytes = base().into_bytes();
        for (at, b) in edits {
            let at = at % bytes.len();
            bytes[at] = b;
        }
        let text = String::from_utf8_lossy(&bytes).into_owned();
        check(&text, &[]);
    }

    #[test]
    fn truncations_never_panic(cut in 0usize..2000) {
        let text = base();
        let cut = cut.min(text.len());
        let cut = (0..=cut).rev().find(|&c| text.is_char_boundary(c)).unwrap();
        check(&text[..cut], &[]);
    }

    #[test]
    fn numeric_values_never_panic(
        field in prop::sample::select(vec![
            "fluid.spacing", "tank.length", "tank.height", "fluid.body.depth",
            "scheme.time_step", "scheme.sound_speed", "scheme.smoothing_ratio",
            "scheme.gamma", "motion.amplitude", "motion.frequency", "probes[0].x",
            "output.rate", "end_time", "scheme.viscosity.alpha", "scheme.shifting.beta",
            "scheme.free_surface.neighbour_threshold", "scheme.density_correction.every",
        ]),
        value in prop::sample::select(vec![
            "0", "-1", "1e300", "-1e-300", "NaN", "inf", "1e-9", "3", "0.5", "\"x\"", "()",
            "Some(1)", "[]", "18446744073709551616",
        ]),
    ) {
        check(&base(), &[format!("{field}={value}")]);
    }

    #[test]
    fn override_paths_never_panic(path in "[a-z_\\.\\[\\]0-9]{0,24}", value in "[-0-9a-zA-Z\\.\\(\\)\\[\\]:, ]{0,12}") {
        check(&base(), &[format!("{path}={value}")]);
    }
}
