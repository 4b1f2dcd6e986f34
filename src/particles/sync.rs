//! Moving particle state between the entities and the cell-sorted store: the gather at the
//! start of each step (the first set of the neighbour search, so that a checkpoint restore,
//! which runs that schedule, gathers too), the step-start positions kept after the search,
//! and the write-back at the end of the step. Which slot a particle has is the neighbour
//! grid's decision ([`ParticleStore::permute`]); these systems follow `slot_of_id`.

use super::{Density, Mass, ParticleId, ParticleStore, Phase, Position, Pressure, Velocity};
use bevy_ecs::prelude::*;

/// Copies position, velocity, density, pressure, mass and phase of every particle entity
/// into its slot of the store (the pressure too, so that the initial state, before any
/// equation-of-state evaluation, keeps its hydrostatic pressure).
pub fn gather(
    mut store: ResMut<ParticleStore>,
    particles: Query<(
        &ParticleId,
        &Position,
        &Velocity,
        &Density,
        &Pressure,
        &Mass,
        &Phase,
    )>,
) {
    let store = &mut *store;
    for (id, pos, vel, rho, pressure, mass, phase) in &particles {
        let k = store.slot_of_id[id.0 as usize] as usize;
        store.pos[k] = pos.0;
        store.vel[k] = vel.0;
        store.rho[k] = rho.0;
        store.pressure[k] = pressure.0;
        store.mass[k] = mass.0;
        store.phase[k] = *phase;
    }
}

/// Keeps the positions the step starts from, in the slots the search left them in.
pub fn keep_step_start(mut store: ResMut<ParticleStore>) {
    let ParticleStore { pos, start_pos, .. } = &mut *store;
    start_pos.copy_from_slice(pos);
}

/// Writes the end-of-step state of every particle from the store back to its components.
/// The phase is marked changed only where it changed (a system can watch `Changed<Phase>`
/// for the particles that reached or left the free surface).
pub fn write_back(
    store: Res<ParticleStore>,
    mut particles: Query<(
        &ParticleId,
        &mut Position,
        &mut Velocity,
        &mut Density,
        &mut Pressure,
        &mut Phase,
    )>,
) {
    for (id, mut pos, mut vel, mut rho, mut p, mut phase) in &mut particles {
        let k = store.slot_of_id[id.0 as usize] as usize;
        pos.0 = store.pos[k];
        vel.0 = store.vel[k];
        rho.0 = store.rho[k];
        p.0 = store.pressure[k];
        phase.set_if_neq(store.phase[k]);
    }
}
