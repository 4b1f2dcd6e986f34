//! The neighbour grid: a uniform cell grid over the tank and its ghost margin, with the
//! particles physically sorted by cell so that a pair loop walks contiguous slot ranges and
//! stores no neighbour list.
//!
//! The grid is rebuilt once per step (by `systems/neighbour_grid.rs`). Its cells are wider
//! than the kernel support by a *skin* so that the particles may move during the step (the
//! predictor half step, the corrector, the corrections) without a pair being missed; the
//! diagnostics check that no particle moved more than half the skin since the grid was built.

use crate::math::{Real, Vec2};
use crate::particles::FieldView;
use crate::tank::Tank;
use bevy_ecs::prelude::*;

/// Skin added to the support radius, as a fraction of the support.
pub const SKIN_FRACTION: Real = 0.1;

/// Cell grid with the slot ranges of fluid particles and of ghosts in each cell.
#[derive(Resource, Debug, Clone)]
pub struct NeighbourGrid {
    /// Lower-left corner of cell (0, 0).
    pub origin: Vec2,
    /// Cell edge length: support + skin.
    pub cell_size: Real,
    /// Kernel support radius 3h.
    pub support: Real,
    /// Skin width.
    pub skin: Real,
    /// Number of cells along x.
    pub nx: usize,
    /// Number of cells along z.
    pub nz: usize,
    /// `fluid_start[c]..fluid_start[c+1]` are the store slots in cell c.
    pub fluid_start: Vec<u32>,
    /// `ghost_start[c]..ghost_start[c+1]` are the ghost slots in cell c.
    pub ghost_start: Vec<u32>,
    /// Positions of the fluid particles when the grid was built (for the skin check).
    pub binned_pos: Vec<Vec2>,
}

impl NeighbourGrid {
    /// A grid covering `tank` plus one cell of margin on every side (where the ghosts live),
    /// for kernel support `support`.
    pub fn new(tank: &Tank, support: Real) -> Self {
        let skin = SKIN_FRACTION * support;
        let cell_size = support + skin;
        let origin = Vec2::new(tank.left() - cell_size, -cell_size);
        let nx = (tank.length / cell_size).ceil() as usize + 2;
        let nz = (tank.height / cell_size).ceil() as usize + 2;
        Self {
            origin,
            cell_size,
            support,
            skin,
            nx,
            nz,
            fluid_start: vec![0; nx * nz + 1],
            ghost_start: vec![0; nx * nz + 1],
            binned_pos: Vec::new(),
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.nx * self.nz
    }

    /// Cell coordinates of a position, clamped into the grid.
    #[inline]
    pub fn cell_xz(&self, p: Vec2) -> (usize, usize) {
        let rel = (p - self.origin) / self.cell_size;
        let cx = (rel.x.max(0.0) as usize).min(self.nx - 1);
        let cz = (rel.y.max(0.0) as usize).min(self.nz - 1);
        (cx, cz)
    }

    /// Linear cell index of a position (row-major in z).
    #[inline]
    pub fn cell_of(&self, p: Vec2) -> usize {
        let (cx, cz) = self.cell_xz(p);
        cz * self.nx + cx
    }

    /// Stable counting sort by cell. From the cell of each item, `cells[k]`, fills the range
    /// table `start` (length cells + 1) and writes the sorted slot of item k into `dest[k]`.
    /// `cursor` is scratch of one entry per cell. O(items + cells), no allocation.
    pub fn counting_sort(cells: &[u32], start: &mut [u32], cursor: &mut [u32], dest: &mut [u32]) {
        start.fill(0);
        for &c in cells {
            start[c as usize + 1] += 1;
        }
        for c in 1..start.len() {
            start[c] += start[c - 1];
        }
        cursor.copy_from_slice(&start[..start.len() - 1]);
        for (k, &c) in cells.iter().enumerate() {
            let slot = &mut cursor[c as usize];
            dest[k] = *slot;
            *slot += 1;
        }
    }

    /// Calls `f(j, r_ij, r)` for every slot j of `side` (fluid or ghost) within the support of
    /// position `p`, where r_ij = p − pos_j and r = |r_ij|. `starts` is the matching cell
    /// range table (`fluid_start` or `ghost_start`). The particle itself, if in `side`, is
    /// visited with r = 0; callers skip it where needed.
    #[inline(always)]
    pub fn for_each_within(
        &self,
        p: Vec2,
        starts: &[u32],
        side: &FieldView<'_>,
        mut f: impl FnMut(usize, Vec2, Real),
    ) {
        let (cx, cz) = self.cell_xz(p);
        let x0 = cx.saturating_sub(1);
        let x1 = (cx + 1).min(self.nx - 1);
        let z0 = cz.saturating_sub(1);
        let z1 = (cz + 1).min(self.nz - 1);
        let r2max = self.support * self.support;
        for z in z0..=z1 {
            let row = z * self.nx;
            let begin = starts[row + x0] as usize;
            let end = starts[row + x1 + 1] as usize;
            for j in begin..end {
                let r_ij = p - side.pos[j];
                let r2 = r_ij.length_squared();
                if r2 < r2max {
                    f(j, r_ij, r2.sqrt());
                }
            }
        }
    }

    /// Calls `f(view, j, r_ij, r)` for every fluid particle and every ghost j within the
    /// support of position `p`, with 0 < r < support: the particle itself (r = 0) is skipped.
    /// `view` is `fluid` or `ghosts`, whichever j belongs to, so the pair body is written once.
    #[inline(always)]
    pub fn for_each_neighbour(
        &self,
        p: Vec2,
        fluid: &FieldView<'_>,
        ghosts: &FieldView<'_>,
        mut f: impl FnMut(&FieldView<'_>, usize, Vec2, Real),
    ) {
        self.for_each_within(p, &self.fluid_start, fluid, |j, r_ij, r| {
            if r > 0.0 {
                f(fluid, j, r_ij, r)
            }
        });
        self.for_each_within(p, &self.ghost_start, ghosts, |j, r_ij, r| {
            if r > 0.0 {
                f(ghosts, j, r_ij, r)
            }
        });
    }
}
