//! Neighbour grid: re-sorts the cell-sorted store when the particles have moved too far for
//! the kept lists, and lists their neighbours.
//!
//! The engine gathers the particle entities into their slots at the start of every step;
//! this plugin then measures how far they moved. When the grid must be rebuilt (see
//! [`NeighbourGrid::needs_rebuild`]), a stable counting sort by cell, in particle-id order
//! (O(N), no allocation after the first step), decides new slots and the store is permuted
//! into them in place; the ghosts are then re-decided and binned, and one scan of the cell
//! blocks builds the neighbour lists that the pair loops walk until the next rebuild (none
//! where the pair passes run in lanes and nothing else walks them:
//! `NeighbourListsOptional`).

use crate::neighbours::{KeepNeighbourLists, NeighbourGrid, NeighbourListsOptional};
use crate::particles::{GhostParticles, ParticleStore, SlotScratch};
use crate::prelude::*;

/// Re-sorts the gathered particles into neighbour-grid cells (and lists their neighbours)
/// when the kept lists would no longer do.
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

/// Measures the largest move since the grid was built and over the last step (from the
/// step-start positions the engine kept), fits the skin to the latter, and, when the
/// particles have moved too far for the kept neighbour lists, re-sorts them by cell and
/// marks the grid rebuilt. Decides first whether the grid keeps lists at all
/// ([`NeighbourListsOptional`]; a change rebuilds it now).
pub fn sort_into_cells(
    mut grid: ResMut<NeighbourGrid>,
    mut store: ResMut<ParticleStore>,
    mut scratch: ResMut<SlotScratch>,
    optional: Option<Res<NeighbourListsOptional>>,
    keep: Option<Res<KeepNeighbourLists>>,
) {
    grid.set_keeps_lists(optional.is_none() || keep.is_some());
    let store = &mut *store;
    grid.rebuilt = false;
    let (mut farthest, mut last_move) = (0.0_f64, 0.0_f64);
    if grid.binned_pos.len() == store.len() {
        for ((p, binned), start) in store.pos.iter().zip(&grid.binned_pos).zip(&store.start_pos) {
            last_move = last_move.max((*p - *start).length_squared());
            farthest = farthest.max((*p - *binned).length_squared());
        }
        grid.fit_skin(last_move.sqrt() as Real);
    }
    if grid.needs_rebuild(farthest.sqrt() as Real, last_move.sqrt() as Real) {
        rebuild(&mut grid, store, &mut scratch);
    }
}

/// Re-sorts the particles by cell: new slots by a stable counting sort in id order (its
/// keys and cursors in the passes' shared scratch), the store permuted into them; marks the
/// grid rebuilt.
fn rebuild(grid: &mut NeighbourGrid, store: &mut ParticleStore, scratch: &mut SlotScratch) {
    let n = store.len();
    let (cell_of_id, slot_of_id, cursor) =
        scratch.parts::<(u32, u32, u32)>((n, n, grid.cell_count()));
    for (&id, &p) in store.id.iter().zip(&store.pos) {
        cell_of_id[id as usize] = grid.cell_of(p) as u32;
    }
    NeighbourGrid::counting_sort(cell_of_id, &mut grid.fluid_start, cursor, slot_of_id);
    // The keys are spent: their slice takes each slot's destination.
    let dest = cell_of_id;
    for (d, &id) in dest.iter_mut().zip(&store.id) {
        *d = slot_of_id[id as usize];
    }
    store.permute(dest);
    grid.mark_rebuilt(&store.pos);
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
