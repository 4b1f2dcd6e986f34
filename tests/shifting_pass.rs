//! APD's pair sums taken in the free-surface count's pass (`scheme.shifting.pass:
//! WithFreeSurface`) against their own pass after VXSPH (`AfterVxsph`, the default): the
//! same neighbour count and phases, the same state wherever nothing changes the velocities
//! between the two passes, and a different one where VXSPH does.

use slosh_ecs::particles::{ParticleStore, Phase};
use slosh_ecs::prelude::*;

mod common;

/// Case 1, coarse, with `overrides` and the given pass.
fn case1(pass: &str, overrides: &[&str]) -> Simulation {
    let pass = format!("scheme.shifting.pass={pass}");
    let mut all = vec!["fluid.spacing=0.03", "scheme.time_step=4e-4", pass.as_str()];
    all.extend_from_slice(overrides);
    Simulation::from_scene(&common::scene("case1.ron", &all))
}

fn state_after(pass: &str, overrides: &[&str], steps: u64) -> u64 {
    let mut sim = case1(pass, overrides);
    sim.run_steps(steps).unwrap();
    sim.state_hash()
}

fn counts_and_phases(sim: &Simulation) -> (Vec<u16>, Vec<Phase>) {
    let store = sim.world.resource::<ParticleStore>();
    (store.neighbour_count.clone(), store.phase.clone())
}

#[test]
fn the_shared_pass_gives_the_free_surface_detection_its_own_count() {
    let (mut own, mut shared) = (case1("AfterVxsph", &[]), case1("WithFreeSurface", &[]));
    own.run_steps(1).unwrap();
    shared.run_steps(1).unwrap();
    let (own_counts, own_phases) = counts_and_phases(&own);
    let (shared_counts, shared_phases) = counts_and_phases(&shared);
    assert!(
        own_counts.iter().all(|&n| n > 0),
        "every particle has neighbours"
    );
    assert_eq!(
        own_counts, shared_counts,
        "APD's count is the detection's count"
    );
    assert_eq!(own_phases, shared_phases);
    assert!(own_phases.contains(&Phase::FreeSurface) && own_phases.contains(&Phase::Interior));
}

#[test]
fn with_the_global_speed_the_two_passes_give_the_same_state() {
    let global = [
        "scheme.shifting.velocity=Global",
        "scheme.shifting.beta=0.02",
    ];
    assert_eq!(
        state_after("AfterVxsph", &global, 300),
        state_after("WithFreeSurface", &global, 300)
    );
}

#[test]
fn without_vxsph_the_two_passes_give_the_same_state() {
    let no_vxsph = ["scheme.vxsph=None"];
    assert_eq!(
        state_after("AfterVxsph", &no_vxsph, 300),
        state_after("WithFreeSurface", &no_vxsph, 300)
    );
}

#[test]
fn with_vxsph_and_the_local_coefficient_the_shared_pass_reads_the_unsmoothed_velocities() {
    assert_ne!(
        state_after("AfterVxsph", &[], 300),
        state_after("WithFreeSurface", &[], 300)
    );
}
