//! What the lanes (`scheme.pair_kernels: Lanes`) keep less of: the grid keeps no neighbour
//! lists where no pass walks listed pairs (a user's system that walks them keeps them by
//! inserting `KeepNeighbourLists`), and APD keeps no shift factors (its shift reads them from
//! the lanes' sums, so no other pass may run in between).

mod common;

use slosh_ecs::neighbours::{KeepNeighbourLists, NeighbourGrid};
use slosh_ecs::particles::GhostParticles;
use slosh_ecs::prelude::*;
use slosh_ecs::systems::apd::{apd_shift, apd_sums};
use slosh_ecs::systems::free_surface::{classify_free_surface, count_neighbours};
use slosh_ecs::systems::wall_loads::WallLoads;

/// Fluid pairs and (fluid, ghost) pairs inside the support, counted by a user's pair loop.
#[derive(Resource, Default)]
struct PairsCounted(Vec<u32>);

fn count_pairs(
    grid: Res<NeighbourGrid>,
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    mut counted: ResMut<PairsCounted>,
) {
    let mut sums = vec![0u32; store.len()];
    grid.for_each_pair(
        &store.pos,
        &ghosts.pos,
        &mut sums,
        |a, b, _, _, _, _| {
            *a += 1;
            *b += 1;
        },
        |a, _, _, _, _| *a += 1,
    );
    counted.0 = sums;
}

/// The low-dissipation scheme's Riemann solver.
const RIEMANN: &str =
    "scheme.riemann_solver=Some((limiter: 3.0, continuity: Dynamic, surface_pairs: NoJump))";

fn lanes_case1(overrides: &[&str]) -> Simulation {
    let mut all = vec!["scheme.pair_kernels=Lanes"];
    all.extend_from_slice(overrides);
    Simulation::from_scene(&common::coarse_case1(&all))
}

#[test]
fn the_lanes_keep_no_lists_unless_a_pass_walks_them() {
    let mut lanes = lanes_case1(&[]);
    lanes.run_steps(3).unwrap();
    assert!(!lanes.world.resource::<NeighbourGrid>().keeps_lists());
    // The Riemann solver's rates have lanes too; the laminar term's keep the reference
    // loop, over the lists.
    let mut riemann = lanes_case1(&[RIEMANN]);
    riemann.run_steps(3).unwrap();
    assert!(!riemann.world.resource::<NeighbourGrid>().keeps_lists());
    let mut laminar = lanes_case1(&["scheme.laminar_viscosity=Some((nu: 1.0e-6))"]);
    laminar.run_steps(3).unwrap();
    assert!(laminar.world.resource::<NeighbourGrid>().keeps_lists());
    let mut reference = Simulation::from_scene(&common::coarse_case1(&[]));
    reference.run_steps(3).unwrap();
    assert!(reference.world.resource::<NeighbourGrid>().keeps_lists());
}

#[test]
fn a_run_without_lists_is_the_run_with_them_to_the_last_bit() {
    // Past a Shepard filter step (every 30) and the rebuilds of the first steps: VXSPH, the
    // wall loads and the layer's normals walk the cells without the lists.
    for overrides in [
        vec!["loads=true"],
        vec!["scheme.shifting=Some((velocity: Local, beta: 0.02, surface: Tangent))"],
        vec!["loads=true", RIEMANN],
    ] {
        let mut without = lanes_case1(&overrides);
        let mut with = lanes_case1(&overrides);
        with.insert_resource(KeepNeighbourLists);
        without.run_steps(40).unwrap();
        with.run_steps(40).unwrap();
        assert!(!without.world.resource::<NeighbourGrid>().keeps_lists());
        assert!(with.world.resource::<NeighbourGrid>().keeps_lists());
        assert_eq!(without.state_hash(), with.state_hash(), "{overrides:?}");
        // The loads are read, not integrated: compared apart.
        let loads = |sim: &Simulation| sim.world.get_resource::<WallLoads>().copied();
        assert_eq!(loads(&without), loads(&with), "{overrides:?}");
        if overrides[0] == "loads=true" {
            assert!(
                loads(&with).is_some_and(|l| l.force.y != 0.0),
                "no loads measured"
            );
        }
    }
}

#[test]
fn a_users_pair_loop_keeps_the_lists_and_sees_the_lanes_neighbours() {
    let mut sim = lanes_case1(&[]);
    sim.insert_resource(KeepNeighbourLists);
    sim.insert_resource(PairsCounted::default());
    sim.add_systems(
        Step,
        count_pairs
            .after(count_neighbours)
            .before(classify_free_surface)
            .in_set(StepSet::FreeSurface),
    );
    sim.run_steps(20).unwrap();
    assert!(sim.world.resource::<NeighbourGrid>().keeps_lists());
    // The pairs of the positions the lanes' free-surface count saw (f32 on the support's
    // edge: a pair may count on one side only).
    let counted = &sim.world.resource::<PairsCounted>().0;
    let store = sim.world.resource::<ParticleStore>();
    let differ = counted
        .iter()
        .zip(&store.neighbour_count)
        .filter(|(a, b)| **a != u32::from(**b))
        .count();
    assert!(counted.iter().all(|&n| n > 0));
    assert!(differ <= store.len() / 200, "{differ} counts differ");
}

#[test]
#[should_panic(expected = "a pass in lanes ran between APD's sums and its shift")]
fn a_lanes_pass_between_apds_sums_and_its_shift_is_refused() {
    // With the lanes, APD's shift reads its factors from the lanes' sums its own pass left:
    // another pass in between would replace them.
    let mut sim = lanes_case1(&[]);
    sim.add_systems(
        Step,
        count_neighbours
            .after(apd_sums)
            .before(apd_shift)
            .in_set(StepSet::Shifting),
    );
    sim.run_steps(2).unwrap();
}
