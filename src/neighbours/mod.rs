//! The neighbour grid: a uniform cell grid over the tank and its ghost margin, with the
//! particles physically sorted by cell, and the per-step neighbour lists built from it.
//!
//! The grid is rebuilt once per step (by `systems/neighbour_grid.rs`); one scan of the 3 × 3
//! cell blocks then lists, for every particle, the fluid particles and ghosts within the
//! support plus a *skin*. The five pair passes of a step (two evaluations, free-surface
//! detection, corrections) walk these short lists instead of scanning the cell blocks again:
//! the blocks hold about 3.5 times more candidates than neighbours, and that rejection test,
//! unpredictable for the branch predictor, was most of the cost (see docs/performance.md).
//! The lists are flat arrays of fixed stride, reused every step (no allocation once sized).
//! The skin lets particles move during the step without a pair being missed; the diagnostics
//! check that no particle moved more than half the skin since the lists were built.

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
    /// Entries per particle in the neighbour lists.
    stride: usize,
    /// Fluid neighbours of store slot i: `fluid_list[i*stride..][..fluid_len[i]]`.
    fluid_list: Vec<u32>,
    fluid_len: Vec<u32>,
    /// Ghost neighbours of store slot i, likewise.
    ghost_list: Vec<u32>,
    ghost_len: Vec<u32>,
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
            stride: 64,
            fluid_list: Vec::new(),
            fluid_len: Vec::new(),
            ghost_list: Vec::new(),
            ghost_len: Vec::new(),
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.nx * self.nz
    }

    /// Cell coordinates of a position, clamped into the grid.
    #[inline]
    pub fn cell_xz(&self, p: Vec2) -> (usize, usize) {
        cell_coords(self.origin, self.cell_size, self.nx, self.nz, p)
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

    /// Builds the neighbour lists of all fluid particles from the binned positions: every
    /// fluid particle (other than itself) and ghost within support + skin. Grows the stride
    /// (and rebuilds) if a particle has more entries than fit.
    pub fn build_lists(&mut self, fluid_pos: &[Vec2], ghost_pos: &[Vec2]) {
        use rayon::prelude::*;
        let n = fluid_pos.len();
        let reach = self.support + self.skin;
        let reach2 = reach * reach;
        loop {
            let stride = self.stride;
            self.fluid_list.resize(n * stride, 0);
            self.ghost_list.resize(n * stride, 0);
            self.fluid_len.resize(n, 0);
            self.ghost_len.resize(n, 0);
            let Self {
                origin,
                cell_size,
                nx,
                nz,
                fluid_start,
                ghost_start,
                fluid_list: fl,
                ghost_list: gl,
                fluid_len: flen,
                ghost_len: glen,
                ..
            } = self;
            let (origin, cell_size, nx, nz) = (*origin, *cell_size, *nx, *nz);
            let (fluid_starts, ghost_starts) = (&*fluid_start, &*ghost_start);
            let scan = |p: Vec2, starts: &[u32], pos: &[Vec2], skip: usize, out: &mut [u32]| {
                let (cx, cz) = cell_coords(origin, cell_size, nx, nz, p);
                let x0 = cx.saturating_sub(1);
                let x1 = (cx + 1).min(nx - 1);
                let z0 = cz.saturating_sub(1);
                let z1 = (cz + 1).min(nz - 1);
                let mut count = 0usize;
                for z in z0..=z1 {
                    let row = z * nx;
                    let (begin, end) = (starts[row + x0] as usize, starts[row + x1 + 1] as usize);
                    for (j, &q) in pos.iter().enumerate().take(end).skip(begin) {
                        if j != skip && (p - q).length_squared() < reach2 {
                            if count < out.len() {
                                out[count] = j as u32;
                            }
                            count += 1;
                        }
                    }
                }
                count
            };
            let needed = fl
                .par_chunks_mut(stride)
                .zip(gl.par_chunks_mut(stride))
                .zip(flen.par_iter_mut().zip(glen.par_iter_mut()))
                .enumerate()
                .with_min_len(64)
                .map(|(i, ((fo, go), (fc, gc)))| {
                    let p = fluid_pos[i];
                    let nf = scan(p, fluid_starts, fluid_pos, i, fo);
                    let ng = scan(p, ghost_starts, ghost_pos, usize::MAX, go);
                    *fc = nf.min(stride) as u32;
                    *gc = ng.min(stride) as u32;
                    nf.max(ng)
                })
                .max()
                .unwrap_or(0);
            if needed <= self.stride {
                return;
            }
            self.stride = needed.next_multiple_of(16);
        }
    }

    /// Entries in this step's neighbour lists (pairs within support + skin).
    pub fn listed_pairs(&self) -> usize {
        self.fluid_len
            .iter()
            .chain(&self.ghost_len)
            .map(|&n| n as usize)
            .sum()
    }

    /// Calls `f(view, j, r_ij, r)` for every fluid particle and every ghost j within the
    /// support of store slot `i` at its current position `p`, with 0 < r < support. `view`
    /// is `fluid` or `ghosts`, whichever j belongs to, so the pair body is written once.
    /// Valid while no particle has moved more than half the skin since [`Self::build_lists`].
    #[inline(always)]
    pub fn for_each_neighbour(
        &self,
        i: usize,
        p: Vec2,
        fluid: &FieldView<'_>,
        ghosts: &FieldView<'_>,
        mut f: impl FnMut(&FieldView<'_>, usize, Vec2, Real),
    ) {
        let r2max = self.support * self.support;
        let base = i * self.stride;
        for (list, len, view) in [
            (&self.fluid_list, &self.fluid_len, fluid),
            (&self.ghost_list, &self.ghost_len, ghosts),
        ] {
            for &j in &list[base..base + len[i] as usize] {
                let j = j as usize;
                let r_ij = p - view.pos[j];
                let r2 = r_ij.length_squared();
                if r2 < r2max && r2 > 0.0 {
                    f(view, j, r_ij, r2.sqrt());
                }
            }
        }
    }
}

/// Cell coordinates of `p` in a grid with lower-left corner `origin`, clamped into it.
#[inline]
fn cell_coords(origin: Vec2, cell_size: Real, nx: usize, nz: usize, p: Vec2) -> (usize, usize) {
    let rel = (p - origin) / cell_size;
    let cx = (rel.x.max(0.0) as usize).min(nx - 1);
    let cz = (rel.y.max(0.0) as usize).min(nz - 1);
    (cx, cz)
}
