//! Neighbour grid: gathers the particle entities into the cell-sorted store, once per step.
//!
//! A stable counting sort by cell (O(N), no allocation after the first step) decides each
//! particle's slot; the components are then copied straight into their slots, so gathering
//! and sorting are one pass. Once the ghosts are binned, one scan of the cell blocks builds
//! the neighbour lists that every pair loop of the step walks.

use crate::neighbours::NeighbourGrid;
use crate::particles::GhostParticles;
use crate::particles::{Density, Mass, ParticleId, ParticleStore, Phase, Position, Velocity};
use crate::prelude::*;
use crate::schedule::Step;

/// Sorts the particles into neighbour-grid cells at the start of every step.
pub struct NeighbourGridPlugin;

impl Plugin for NeighbourGridPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.add_systems(
            Step,
            (
                sort_into_cells.in_set(StepSet::NeighbourGrid),
                build_neighbour_lists
                    .in_set(StepSet::NeighbourGrid)
                    .after(sort_into_cells)
                    .after(super::free_slip_walls::build_ghosts),
            ),
        );
    }
}

/// Scratch of the sort, kept between steps.
#[derive(Default)]
pub struct SortScratch {
    cell_of_id: Vec<u32>,
    slot_of_id: Vec<u32>,
    cursor: Vec<u32>,
}

/// Gathers position, velocity, density, pressure, mass and phase of every particle entity
/// into the store in cell order (the pressure too, so that the initial state, before any
/// equation-of-state evaluation, keeps its hydrostatic pressure), and records the binning positions for the skin check.
pub fn sort_into_cells(
    mut grid: ResMut<NeighbourGrid>,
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
    mut scratch: Local<SortScratch>,
) {
    let n = store.len();
    let scratch = &mut *scratch;
    scratch.cell_of_id.resize(n, 0);
    scratch.slot_of_id.resize(n, 0);
    scratch.cursor.resize(grid.cell_count(), 0);
    for (id, pos, ..) in &particles {
        scratch.cell_of_id[id.0 as usize] = grid.cell_of(pos.0) as u32;
    }
    NeighbourGrid::counting_sort(
        &scratch.cell_of_id,
        &mut grid.fluid_start,
        &mut scratch.cursor,
        &mut scratch.slot_of_id,
    );
    let store = &mut *store;
    for (id, pos, vel, rho, pressure, mass, phase) in &particles {
        let k = scratch.slot_of_id[id.0 as usize] as usize;
        store.id[k] = id.0;
        store.slot_of_id[id.0 as usize] = k as u32;
        store.pos[k] = pos.0;
        store.vel[k] = vel.0;
        store.rho[k] = rho.0;
        store.pressure[k] = pressure.0;
        store.mass[k] = mass.0;
        store.phase[k] = *phase;
    }
    grid.binned_pos.clear();
    grid.binned_pos.extend_from_slice(&store.pos);
}

/// Lists every particle's neighbours (fluid and ghosts) for the pair loops of this step.
pub fn build_neighbour_lists(
    mut grid: ResMut<NeighbourGrid>,
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
) {
    grid.build_lists(&store.pos, &ghosts.pos);
}
