//! The particles are spawned in the neighbour grid's cell order, so that the order every
//! query walks (the entities' table order) is the store's slot order after the first sort by
//! cell, and the per-step gather and write-back run through the store in order.

use slosh_ecs::particles::{ParticleId, ParticleStore};
use slosh_ecs::prelude::*;

mod common;

fn assert_spawned_in_slot_order(name: &str) {
    let mut sim = Simulation::from_scene(&common::scene(name, &[]));
    sim.run_steps(1).unwrap();
    let mut query = sim.world.query::<&ParticleId>();
    let walked: Vec<u32> = query.iter(&sim.world).map(|id| id.0).collect();
    assert!(
        walked.iter().enumerate().all(|(k, &id)| id == k as u32),
        "{name}: the query does not walk the entities in id order"
    );
    let store = sim.world.resource::<ParticleStore>();
    let out_of_place = (0..store.len())
        .filter(|&id| store.slot_of_id[id] as usize != id)
        .count();
    assert_eq!(
        out_of_place, 0,
        "{name}: particles not at the slot of their id after the first sort by cell"
    );
}

#[test]
fn a_layer_is_spawned_in_slot_order() {
    assert_spawned_in_slot_order("case1.ron");
}

#[test]
fn a_column_is_spawned_in_slot_order() {
    assert_spawned_in_slot_order("dam_break.ron");
}
