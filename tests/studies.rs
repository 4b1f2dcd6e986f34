//! The quick studies (`slosh-ecs study ... --quick`) with assertions that catch a
//! regression in what they show.

use slosh_ecs::studies::{speed_accuracy, stability};
use slosh_ecs::validation::Level;

mod common;

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn quick_speed_accuracy_study() {
    let dir = common::temp_dir("study-speed-accuracy");
    let points = common::on_one_worker(|| speed_accuracy::run(Level::Quick, &dir)).expect("study");
    for f in [
        "speed_accuracy.csv",
        "speed_accuracy.png",
        "speed_accuracy.md",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("speed_accuracy.csv")).unwrap();
    assert_eq!(csv.lines().count(), points.len() + 1);
    assert!(points.iter().any(|p| p.pareto), "empty Pareto front");
    // Every configuration runs; the finest shipped scheme keeps ω₁ within 2 % and tracks
    // the undamped linear mode within 30 % RMS, and refining it reduces that error.
    assert!(points.iter().all(|p| p.failure.is_none()), "{points:?}");
    let finest = points
        .iter()
        .filter(|p| p.variant == speed_accuracy::Variant::Recommended)
        .min_by(|a, b| a.spacing.total_cmp(&b.spacing))
        .unwrap();
    assert!(
        finest.frequency_error < 2.0 && finest.error < 30.0,
        "{finest:?}"
    );
    // Finer costs more.
    let coarse = points
        .iter()
        .filter(|p| p.variant == finest.variant)
        .max_by(|a, b| a.spacing.total_cmp(&b.spacing))
        .unwrap();
    assert!(finest.particles > coarse.particles);
    assert!(finest.error < coarse.error, "{finest:?} {coarse:?}");
    // The low-dissipation scheme tracks the forced sway better than the recommended paper
    // scheme at the finest spacing (2.5 % against 7.9 % when this was written).
    let low = points
        .iter()
        .find(|p| {
            p.variant == speed_accuracy::Variant::LowDissipation && p.spacing == finest.spacing
        })
        .unwrap();
    assert!(
        low.sway_error < 0.7 * finest.sway_error,
        "{low:?} against {finest:?}"
    );
    assert!(
        points.iter().any(|p| p.sway_pareto),
        "empty sway Pareto front"
    );
}

#[test]
#[ignore = "second tier: cargo test --release -- --ignored (.ci/run runs both)"]
fn quick_stability_study() {
    let dir = common::temp_dir("study-stability");
    let study = common::on_one_worker(|| stability::run(Level::Quick, &dir)).expect("study");
    for f in [
        "stability.csv",
        "stability_traces.csv",
        "stability.md",
        "volume.png",
        "volume_drift.png",
        "density_deviation.png",
        "kinetic_energy.png",
        "pressure_noise.png",
        "closest_pair.png",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let by = |label: &str| {
        study
            .outcomes
            .iter()
            .find(|o| o.label.starts_with(label))
            .unwrap_or_else(|| panic!("no variant {label}"))
    };
    let traces = std::fs::read_to_string(dir.join("stability_traces.csv")).unwrap();
    let samples: usize = study.outcomes.iter().map(|o| o.trace.t.len()).sum();
    assert_eq!(traces.lines().count(), samples + 1);
    let paper = by("paper scheme");
    assert_eq!(paper.mode, "stable", "{paper:?}");
    // Past the CFL limit the engine itself stops the run.
    let cfl = by("Δt × 3");
    assert!(
        cfl.diagnosis.is_some(),
        "Δt × 3 was not stopped: {}",
        cfl.mode
    );
    // With c₀ far too low the run fails before the end, by whichever criterion comes first:
    // its density deviation ends near the engine's bound of 0.1 (0.103 at 4.56 s in the f64
    // build, stopped by the engine), and a run perturbed at round-off (an f32-rounded start)
    // or built with f32 particle quantities crossed the pressure-noise criterion first.
    let c0 = by("c₀ = 10");
    assert!(c0.failed_at.is_some(), "c₀ = 10 did not fail: {}", c0.mode);
    // Without shifting the particles clump well before the end.
    let no_shift = by("no shifting");
    assert!(
        no_shift.failed_at.is_some_and(|t| t < 0.5 * no_shift.end),
        "{}",
        no_shift.mode
    );
    assert!(study.volume.local.is_finite() && study.volume.global.is_finite());
}
