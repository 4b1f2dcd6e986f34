//! The particles are spawned in the neighbour grid's cell order, so that the order every
//! query walks (the entities' table order) is the store's slot order after the first sort by
//! cell, and the per-step gather and write-back run through the store in order. Their ids
//! keep the lattice's order (column by column), which orders the particles within a cell.

use slosh_ecs::particles::{ParticleId, ParticleStore, Position};
use slosh_ecs::prelude::*;

mod common;

fn assert_spawned_in_slot_order(name: &str) {
    let mut sim = Simulation::from_scene(&common::scene(name, &[]));
    let mut query = sim.world.query::<(&ParticleId, &Position)>();
    let spawned: Vec<(u32, Point)> = query.iter(&sim.world).map(|(id, p)| (id.0, p.0)).collect();
    let mut by_id = spawned.clone();
    by_id.sort_by_key(|&(id, _)| id);
    assert!(
        by_id.iter().enumerate().all(|(k, &(id, _))| id == k as u32),
        "{name}: the ids are not 0..N"
    );
    assert!(
        by_id
            .windows(2)
            .all(|w| (w[0].1.x, w[0].1.y) < (w[1].1.x, w[1].1.y)),
        "{name}: the ids do not run column by column, bottom to top"
    );
    sim.run_steps(1).unwrap();
    let store = sim.world.resource::<ParticleStore>();
    let out_of_place = spawned
        .iter()
        .enumerate()
        .filter(|&(row, &(id, _))| store.slot_of_id[id as usize] as usize != row)
        .count();
    assert_eq!(
        out_of_place, 0,
        "{name}: entities whose slot after the first sort by cell is not their place in the walk"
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
