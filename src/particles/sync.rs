//! Moving particle state between the entities and the cell-sorted store.
//!
//! The gather into cell order is the neighbour-grid system's job (it sorts as it gathers);
//! this module holds the write-back at the end of the step.

use super::{Density, ParticleId, ParticleStore, Phase, Position, Pressure, Velocity};
use bevy_ecs::prelude::*;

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
