//! Moving particle state between the entities and the cell-sorted store: the gather at the
//! start of each step (the first set of the neighbour search, so that a checkpoint restore,
//! which runs that schedule, gathers too), the step-start positions kept after the search,
//! and the write-back at the end of the step. Which slot a particle has is the neighbour
//! grid's decision ([`ParticleStore::permute`]); these systems follow `slot_of_id`.

use super::{Density, Mass, ParticleId, ParticleStore, Phase, Position, Pressure, Velocity};
use bevy_ecs::change_detection::Tick;
use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemChangeTick;

/// The change tick of the last [`write_back`]: a particle none of whose components changed
/// after it holds in its components what its slot of the store holds, and [`gather`] leaves
/// the slot alone. `None` until the first write-back.
///
/// Rewriting every slot with the values it already holds was a pass of six stores per
/// particle in every step, on one thread, into lines the step's parallel loops had last
/// written on either core. A component edited after the write-back, by a system of a later
/// set, of the next step's `StepSet::First` or from outside the schedule, carries a later
/// tick (every system run advances the world's tick, and the core's `check_state` runs
/// after the write-back), so every edit still reaches the store.
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct WrittenBack(Option<Tick>);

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
/// that changed since the last write-back ([`WrittenBack`]), all of them before the first,
/// into its slot of the store (the pressure too, so that the initial state, before any
/// equation-of-state evaluation, keeps its hydrostatic pressure).
pub fn gather(
    mut store: ResMut<ParticleStore>,
    written_back: Res<WrittenBack>,
    ticks: SystemChangeTick,
    particles: Query<GatheredComponents>,
) {
    let store = &mut *store;
    let this_run = ticks.this_run();
    for (id, pos, vel, rho, pressure, mass, phase) in &particles {
        if let Some(at) = written_back.0 {
            let changed = [
                pos.last_changed(),
                vel.last_changed(),
                rho.last_changed(),
                pressure.last_changed(),
                mass.last_changed(),
                phase.last_changed(),
            ]
            .map(|tick| tick.is_newer_than(at, this_run));
            if !changed.contains(&true) {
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
    mut written_back: ResMut<WrittenBack>,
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
    written_back.0 = Some(ticks.this_run());
}
