//! Free-slip walls by mirror ghost particles (the paper's boundary condition).
//!
//! Every fluid particle closer to a wall than the support radius (plus half the grid skin)
//! gets a mirror image across that wall, and a corner image across both walls near a corner.
//! A ghost carries its source's density, mass and pressure; its velocity is mirrored (normal
//! component reversed, tangential kept), which makes the wall free-slip and impermeable. The
//! ghosts are rebuilt every step in a dense buffer, binned into the neighbour grid, and
//! refreshed from their sources before each use.

use crate::neighbours::NeighbourGrid;
use crate::particles::{GhostParticles, ParticleStore};
use crate::prelude::*;
use crate::schedule::{Evaluation, Step};
use crate::tank::Mirror;

/// Mirror ghosts across the bottom, side walls and roof.
pub struct FreeSlipWallsPlugin;

impl Plugin for FreeSlipWallsPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.add_systems(
            Step,
            (
                build_ghosts
                    .in_set(StepSet::NeighbourGrid)
                    .after(super::neighbour_grid::sort_into_cells),
                mirror_ghosts.in_set(StepSet::Boundary),
            ),
        );
        sim.add_systems(Evaluation, mirror_ghosts.in_set(EvalSet::Ghosts));
    }
}

/// Scratch of the ghost build, kept between steps.
#[derive(Default)]
pub struct GhostScratch {
    images: Vec<(u32, Mirror)>,
    cells: Vec<u32>,
    slots: Vec<u32>,
    cursor: Vec<u32>,
}

/// Decides the ghosts of this step and sorts them into the grid cells.
pub fn build_ghosts(
    store: Res<ParticleStore>,
    mut ghosts: ResMut<GhostParticles>,
    mut grid: ResMut<NeighbourGrid>,
    tank: Res<Tank>,
    mut scratch: Local<GhostScratch>,
) {
    let scratch = &mut *scratch;
    let reach = grid.support + 0.5 * grid.skin;
    scratch.images.clear();
    for (k, &p) in store.pos.iter().enumerate() {
        tank.for_each_mirror(p, reach, |m| scratch.images.push((k as u32, m)));
    }
    let count = scratch.images.len();
    scratch.cells.clear();
    scratch.cells.extend(
        scratch
            .images
            .iter()
            .map(|&(k, m)| grid.cell_of(m.position(store.pos[k as usize])) as u32),
    );
    scratch.slots.resize(count, 0);
    scratch.cursor.resize(grid.cell_count(), 0);
    NeighbourGrid::counting_sort(
        &scratch.cells,
        &mut grid.ghost_start,
        &mut scratch.cursor,
        &mut scratch.slots,
    );
    ghosts.resize(count);
    for (g, &(source, mirror)) in scratch.images.iter().enumerate() {
        let d = scratch.slots[g] as usize;
        ghosts.source[d] = source;
        ghosts.mirror[d] = mirror;
    }
    ghosts.mirror_from(&store);
}

/// Refreshes every ghost from its source particle's current state.
pub fn mirror_ghosts(store: Res<ParticleStore>, mut ghosts: ResMut<GhostParticles>) {
    ghosts.mirror_from(&store);
}
