//! The validation cases, in report order. Each module is one physical test with its
//! reference, metrics and tolerances; see `docs/validation.md` for the results.

mod dam_break;
pub mod free_decay;
mod hydrostatic;
pub mod linear_sway;
pub mod settled_level;
mod shallow_sway;
mod spheric10;
mod sway_sloshing;

use super::Case;
use crate::scene::Scene;
use crate::simulation::Simulation;
use crate::systems::elevation_probe::{ProbeReadings, Probes};

/// Every case, in report order.
pub fn all() -> Vec<Case> {
    vec![
        Case {
            name: "hydrostatic",
            title: "Tank at rest, D = 0.30 m: pressure profile, spurious speed, level drift",
            run: hydrostatic::run,
        },
        Case {
            name: "free_decay_d030",
            title: "First-mode free decay, D = 0.30 m: frequency against Eq. 12, decay per period",
            run: free_decay::depth_030,
        },
        Case {
            name: "free_decay_d050",
            title: "First-mode free decay, D = 0.50 m: frequency against Eq. 12, decay per period",
            run: free_decay::depth_050,
        },
        Case {
            name: "linear_sway_w3488",
            title: "Linear sway, Case 1 tank, A = 2 mm, ω = 3.488 rad/s: probe against linear theory",
            run: linear_sway::above_resonance,
        },
        Case {
            name: "linear_sway_w2500",
            title: "Linear sway, Case 1 tank, A = 2 mm, ω = 2.5 rad/s (0.84 ω₁): probe against linear theory",
            run: linear_sway::below_resonance,
        },
        Case {
            name: "linear_roll_w2500",
            title: "Linear roll, Case 1 tank, θ₀ = 0.002 rad about the bottom's centre, ω = 2.5 rad/s: probe against linear theory",
            run: linear_sway::roll_below_resonance,
        },
        Case {
            name: "dam_break_front",
            title: "Dam break, n² = 2: surge front against Martin & Moyce (1952)",
            run: dam_break::front,
        },
        Case {
            name: "dam_break_pressure",
            title: "Dam break, H = 0.3 m: pressure at sensor 1 against Lobovsky et al. (2014)",
            run: dam_break::pressure,
        },
        Case {
            name: "spheric10_lateral",
            title: "SPHERIC Test 10, lateral impact, water 18 %: recorded roll, sensor 1 against the record, four impacts",
            run: spheric10::lateral,
        },
        Case {
            name: "settled_level",
            title: "Long-term volume (paper Fig. 1): settled level after a dam break, local against global APD",
            run: settled_level::run,
        },
        Case {
            name: "case1",
            title: "Case 1 (D = 0.30 m, A = 0.08 m, ω = 3.488): probe history, spectrum, convergence",
            run: sway_sloshing::case1,
        },
        Case {
            name: "case2",
            title: "Case 2 (D = 0.50 m, A = 0.08 m, ω = 3.696): probe history, spectrum, convergence",
            run: sway_sloshing::case2,
        },
        Case {
            name: "bouscasse",
            title: "Shallow violent sway, Bouscasse et al. (2013) Series 5: probe against the data",
            run: shallow_sway::run,
        },
    ]
}

/// The cases `names` select: each name matches a case exactly or is a prefix of case names
/// (`free_decay` selects both depths). An unknown name is an error naming the valid ones.
pub fn select(names: &[String]) -> Result<Vec<Case>, String> {
    let all = all();
    if names.is_empty() {
        return Ok(all);
    }
    let mut chosen: Vec<Case> = Vec::new();
    for name in names {
        let matched: Vec<Case> = all
            .iter()
            .filter(|c| c.name == name || c.name.starts_with(name.as_str()))
            .copied()
            .collect();
        if matched.is_empty() {
            let valid: Vec<&str> = all.iter().map(|c| c.name).collect();
            return Err(format!(
                "--only {name}: no such case; the cases are {}",
                valid.join(", ")
            ));
        }
        for c in matched {
            if !chosen.iter().any(|k| k.name == c.name) {
                chosen.push(c);
            }
        }
    }
    Ok(chosen)
}

/// Sets the particle spacing and scales Δt with it (same Courant number, same c₀). A probe
/// window narrower than the spacing is widened to it: a narrower one can fall between two
/// particle columns and read a dry window.
pub fn at_spacing(scene: &mut Scene, spacing: f64) {
    scene.scheme.time_step *= spacing / scene.fluid.spacing;
    scene.fluid.spacing = spacing;
    if let Some(probes) = scene.get_mut::<Probes>() {
        for p in &mut probes.0 {
            p.width = p.width.max(spacing);
        }
    }
}

/// The scene's elevation probes (none if it has no `probes`).
pub fn probes(scene: &Scene) -> &[crate::systems::elevation_probe::ProbeSpec] {
    scene.get::<Probes>().map_or(&[], |p| &p.0)
}

/// Steps between samples for a sampling interval of `every` seconds (at least 1).
pub fn steps_per_sample(scene: &Scene, every: f64) -> u64 {
    ((every / scene.scheme.time_step).round() as u64).max(1)
}

/// The latest reading of the scene's probe `index` [m above the still level].
pub(crate) fn probe(sim: &Simulation, index: usize) -> f64 {
    sim.world.resource::<ProbeReadings>().readings[index].elevation
}

/// (t, value) pairs from two columns.
pub(crate) fn pairs(t: &[f64], x: &[f64]) -> Vec<(f64, f64)> {
    t.iter().copied().zip(x.iter().copied()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_select_exactly_or_by_prefix() {
        let names = |v: &[&str]| -> Vec<&'static str> {
            select(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>())
                .unwrap()
                .iter()
                .map(|c| c.name)
                .collect()
        };
        assert_eq!(
            names(&["free_decay"]),
            ["free_decay_d030", "free_decay_d050"]
        );
        assert_eq!(names(&["case1", "case1"]), ["case1"]);
        assert_eq!(names(&[]).len(), all().len());
        let err = select(&["nope".to_string()]).unwrap_err();
        assert!(
            err.contains("no such case") && err.contains("hydrostatic"),
            "{err}"
        );
    }

    #[test]
    fn case_names_are_unique() {
        let mut n: Vec<&str> = all().iter().map(|c| c.name).collect();
        n.sort();
        n.dedup();
        assert_eq!(n.len(), all().len());
    }
}
