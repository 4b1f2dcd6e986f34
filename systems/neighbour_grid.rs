//! Neighbour grid: gathers the particle entities into the cell-sorted store every step, and
//! rebuilds the grid when the particles have moved too far for the kept lists.
//!
//! Every step gathers position, velocity, density, pressure, mass and phase into each
//! particle's slot, measuring how far it moved. When the grid must be rebuilt (see
//! [`NeighbourGrid::needs_rebuild`]), a stable counting sort by cell (O(N), no allocation
//! after the first step) decides new slots and the components are copied straight into
//! them, so gathering and sorting are one pass; the ghosts are then re-decided and binned,
//! and one scan of the cell blocks builds the neighbour lists that every pair loop walks
//! until the next rebuild.

use crate::neighbours::NeighbourGrid;
use crate::particles::GhostParticles;
use crate::particles::{
    Density, Mass, ParticleId, ParticleStore, Phase, Position, SlotScratch, Velocity,
};
use crate::prelude::*;

/// Gathers the particles into the store at the start of every step, and re-sorts them into
/// neighbour-grid cells (and lists their neighbours) when the kept lists would no longer do.
pub struct NeighbourGridPlugin;

impl Plugin for NeighbourGridPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.add_systems(
            NeighbourSearch,
            (
                sort_into_cells.in_set(SearchSet::Sort),
                build_neighbour_lists.in_set(SearchSet::Lists),
            ),
        );
    }
}

/// The components the gather reads.
type Gathered<'a> = (
    &'a ParticleId,
    &'a Position,
    &'a Velocity,
    &'a Density,
    &'a Pressure,
    &'a Mass,
    &'a Phase,
);

/// Gathers position, velocity, density, pressure, mass and phase of every particle entity
/// into the store (the pressure too, so that the initial state, before any
/// equation-of-state evaluation, keeps its hydrostatic pressure), and, when the particles
/// have moved too far for the kept neighbour lists, re-sorts them by cell and marks the grid
/// rebuilt.
pub fn sort_into_cells(
    mut grid: ResMut<NeighbourGrid>,
    mut store: ResMut<ParticleStore>,
    particles: Query<Gathered>,
    mut scratch: ResMut<SlotScratch>,
) {
    let store = &mut *store;
    grid.rebuilt = false;
    let binned = &grid.binned_pos;
    let kept = binned.len() == store.len() && grid.gathered_pos.len() == store.len();
    let (mut farthest, mut last_move) = (0.0_f64, 0.0_f64);
    for row in &particles {
        let k = store.slot_of_id[row.0.0 as usize] as usize;
        let p = row.1.0;
        if kept {
            last_move = last_move.max((p - grid.gathered_pos[k]).length_squared());
            farthest = farthest.max((p - binned[k]).length_squared());
        }
        write_slot(store, k, row);
    }
    if kept {
        grid.fit_skin(last_move.sqrt() as Real);
    }
    if grid.needs_rebuild(farthest.sqrt() as Real, last_move.sqrt() as Real) {
        rebuild(&mut grid, store, &particles, &mut scratch);
    }
    grid.gathered_pos.clear();
    grid.gathered_pos.extend_from_slice(&store.pos);
}

/// Re-sorts the particles by cell: new slots by a stable counting sort (its keys and
/// cursors in the passes' shared scratch), the components copied straight into them; marks
/// the grid rebuilt.
fn rebuild(
    grid: &mut NeighbourGrid,
    store: &mut ParticleStore,
    particles: &Query<Gathered>,
    scratch: &mut SlotScratch,
) {
    let n = store.len();
    let (cell_of_id, slot_of_id, cursor) =
        scratch.parts::<(u32, u32, u32)>((n, n, grid.cell_count()));
    for (id, pos, ..) in particles {
        cell_of_id[id.0 as usize] = grid.cell_of(pos.0) as u32;
    }
    NeighbourGrid::counting_sort(cell_of_id, &mut grid.fluid_start, cursor, slot_of_id);
    for row in particles {
        let id = row.0.0 as usize;
        let k = slot_of_id[id] as usize;
        store.id[k] = id as u32;
        store.slot_of_id[id] = k as u32;
        write_slot(store, k, row);
    }
    grid.mark_rebuilt(&store.pos);
}

/// Copies one particle's components into store slot `k`.
#[inline]
fn write_slot(store: &mut ParticleStore, k: usize, row: Gathered<'_>) {
    let (_, pos, vel, rho, pressure, mass, phase) = row;
    store.pos[k] = pos.0;
    store.vel[k] = vel.0;
    store.rho[k] = rho.0;
    store.pressure[k] = pressure.0;
    store.mass[k] = mass.0;
    store.phase[k] = *phase;
}

/// Lists every particle's neighbours (fluid and ghosts) for the pair loops until the next
/// rebuild.
pub fn build_neighbour_lists(
    mut grid: ResMut<NeighbourGrid>,
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
) {
    if grid.rebuilt {
        grid.build_lists(&store.pos, &ghosts.pos);
    }
}
