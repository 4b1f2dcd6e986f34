//! Moving particle state between the entities and the cell-sorted store: the gather at the
//! start of each step (the first set of the neighbour search, so that a checkpoint restore,
//! which runs that schedule, gathers too), the step-start positions kept after the search,
//! and the write-back at the end of the step. Which slot a particle has is the neighbour
//! grid's decision ([`ParticleStore::permute`]); these systems follow `slot_of_id`.

use super::{Density, Mass, ParticleId, ParticleStore, Phase, Position, Pressure, Velocity};
use bevy_ecs::change_detection::Tick;
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemChangeTick;

/// The change ticks of the last [`write_back`] and the last [`gather`]: a particle none of
/// whose components changed since holds in its components what its slot of the store
/// holds, and the gather leaves the slot alone. The fields the write-back writes
/// (position, velocity, density, pressure, phase) are compared with its tick; the mass,
/// which only the gather moves, with the gather's, so that an edit of it anywhere in the
/// step reaches the next one. `None` until the first of each.
///
/// Rewriting every slot with the values it already holds was a pass of six stores per
/// particle in every step, on one thread, into lines the step's parallel loops had last
/// written on either core. A component edited after the write-back (by a system of a later
/// set, of the next step's `StepSet::First` or from outside the schedule) carries a later
/// tick, since every system run advances the world's tick, so every edit still reaches the
/// store. A value written into the store directly between steps, not into the components,
/// is no longer overwritten by them where they did not change.
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct SyncTicks {
    written_back: Option<Tick>,
    gathered: Option<Tick>,
}

/// What [`gather`] reads of a particle: the components with their change ticks.
type GatheredComponents = (
    &'static ParticleId,
    Ref<'static, Position>,
    Ref<'static, Velocity>,
    Ref<'static, Density>,
    Ref<'static, Pressure>,
    Ref<'static, Mass>,
    Ref<'static, Phase>,
);

/// Copies position, velocity, density, pressure, mass and phase of every particle entity
/// that changed since the last write-back ([`SyncTicks`]), all of them before the first,
/// into its slot of the store (the pressure too, so that the initial state, before any
/// equation-of-state evaluation, keeps its hydrostatic pressure).
pub fn gather(
    mut store: ResMut<ParticleStore>,
    mut sync: ResMut<SyncTicks>,
    ticks: SystemChangeTick,
    particles: Query<GatheredComponents>,
) {
    let store = &mut *store;
    let this_run = ticks.this_run();
    for (id, pos, vel, rho, pressure, mass, phase) in &particles {
        if let (Some(written_back), Some(gathered)) = (sync.written_back, sync.gathered) {
            let changed = [
                pos.last_changed(),
                vel.last_changed(),
                rho.last_changed(),
                pressure.last_changed(),
                phase.last_changed(),
            ]
            .map(|tick| tick.is_newer_than(written_back, this_run));
            if !changed.contains(&true) && !mass.last_changed().is_newer_than(gathered, this_run) {
                continue;
            }
        }
        let k = store.slot_of_id[id.0 as usize] as usize;
        store.pos[k] = pos.0;
        store.vel[k] = vel.0;
        store.rho[k] = rho.0;
        store.pressure[k] = pressure.0;
        store.mass[k] = mass.0;
        store.phase[k] = *phase;
    }
    sync.gathered = Some(this_run);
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
    mut sync: ResMut<SyncTicks>,
    ticks: SystemChangeTick,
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
    sync.written_back = Some(ticks.this_run());
}
