//! The neighbour grid: a uniform cell grid over the tank and its ghost margin, with the
//! particles physically sorted by cell, and the neighbour lists built from it (kept over
//! several steps).
//!
//! When the grid is rebuilt (by `systems/neighbour_grid.rs`), the particles are re-sorted
//! by cell and one scan of the 3 × 3 cell blocks lists, for every particle, the fluid
//! particles in later slots (each fluid pair once, by its lower slot) and the ghosts within
//! the support plus a *skin*. The pair passes of every step (two evaluations, the
//! free-surface count, APD) walk these short lists instead of scanning the cell blocks
//! again: the blocks hold about 3.5 times more candidates than neighbours, and that
//! rejection test, unpredictable for the branch predictor, was most of the cost (see
//! docs/notes/performance-journal.md). The lists are compressed rows (each particle's entries back to
//! back, no fixed stride) in blocks of [`LIST_BLOCK`] consecutive slots, one buffer per
//! block, so that the blocks are built in parallel in one scan and a particle's lists cost
//! what its neighbours need (2 bytes each, offsets from the particle's slot: `lists`), not
//! the most any particle needs. The buffers keep their capacity over rebuilds (no
//! allocation once grown).
//!
//! Two traversals: [`NeighbourGrid::for_each_pair`] gives every fluid pair once, with both
//! particles' sums, for interactions that are symmetric or antisymmetric in the pair (the
//! rates, APD, the neighbour count: half the pair evaluations); it walks the lists.
//! [`NeighbourGrid::for_each_neighbour`] gives one particle all its neighbours, for the
//! passes that run on a part of the particles (VXSPH: the free-surface layer) or of the
//! steps (the Shepard filter); it finds the fluid neighbours in earlier slots in the cell
//! block, without a branch, and the others in the list. With the pair passes in lanes
//! (`clusters.rs`, `lanes.rs`) the lists may be left out ([`NeighbourListsOptional`]): the
//! second traversal then walks the cell block for all of them.
//!
//! The lists stay valid while no particle has moved more than half the skin since they were
//! built (no pair can then have closed in from beyond support + skin to inside the support),
//! so they are kept for as many steps as that allows (Verlet lists): the grid is rebuilt
//! only when a particle's displacement since the build, plus twice the largest one-step move
//! of the last step and the [`NeighbourGrid::jump_margin`], would pass half the skin during
//! the coming step. The diagnostics check the invariant itself after every step. The skin
//! starts at [`SKIN_FRACTION`] of the support and widens (the cells with it) when even lists
//! rebuilt every step would not last one step ([`NeighbourGrid::fit_skin`]), then narrows
//! back once the flow calms.

use crate::fluid::Fluid;
use crate::math::{Point, Real, Vec2, narrow2, wide};
use crate::particles::{FieldView, GhostParticles};
use crate::tank::Tank;
use bevy_ecs::prelude::*;
pub use clusters::ClusterPairs;
use column_schedule::ColumnSchedule;
use lists::{ListBlock, ListBounds, ListBuffer, ListEntry};
use std::sync::{Mutex, PoisonError};

pub mod clusters;
mod column_schedule;
pub mod lanes;
#[macro_use]
mod lists;

/// What every pair pass reads besides the store it updates: the neighbour lists, the wall
/// ghosts and the fluid's constants (its kernel), as one system parameter.
#[derive(bevy_ecs::system::SystemParam)]
pub struct Neighbourhood<'w> {
    /// The grid and its neighbour lists.
    pub grid: Res<'w, NeighbourGrid>,
    /// The wall ghosts of this evaluation.
    pub ghosts: Res<'w, GhostParticles>,
    /// The fluid's constants and kernel.
    pub fluid: Res<'w, Fluid>,
}

/// Skin added to the support radius, as a fraction of the support.
pub const SKIN_FRACTION: Real = 0.1;

/// Consecutive store slots whose neighbour lists share one buffer (a unit of parallel work
/// for the list build).
pub const LIST_BLOCK: usize = 512;

/// Candidates of the cell walk of [`NeighbourGrid::for_each_neighbour`] tested before
/// those inside the support are visited (a stack buffer of this many slots).
pub const WALK_CHUNK: usize = 64;

/// Inserted with the pair passes in lanes (`scheme.pair_kernels: Lanes`), which walk
/// cluster pairs instead of the neighbour lists' pairs ([`NeighbourGrid::for_each_pair`],
/// [`NeighbourGrid::for_each_listed_pair`]). The grid then keeps no lists (86 bytes per
/// particle), unless a plugin whose systems walk them inserts [`KeepNeighbourLists`] (the
/// laminar term's and the density diffusion's do: their pair loops have no lanes), and [`NeighbourGrid::for_each_neighbour`] and
/// [`NeighbourGrid::for_each_ghost_neighbour`] walk the cells around the particle instead:
/// the same neighbours in the same order, the same bits.
#[derive(Resource, Debug)]
pub struct NeighbourListsOptional;

/// Inserted by a plugin whose systems walk [`NeighbourGrid::for_each_pair`] or
/// [`NeighbourGrid::for_each_listed_pair`]: the grid keeps its lists even where
/// [`NeighbourListsOptional`] would drop them.
#[derive(Resource, Debug)]
pub struct KeepNeighbourLists;

/// Cell grid with the slot ranges of fluid particles and of ghosts in each cell.
#[derive(Resource, Debug)]
pub struct NeighbourGrid {
    /// Lower-left corner of cell (0, 0).
    pub origin: Point,
    /// Cell edge length: support + skin.
    pub cell_size: Real,
    /// Kernel support radius 3h.
    pub support: Real,
    /// Skin width: [`SKIN_FRACTION`] of the support, or wider while the flow needs it
    /// ([`Self::fit_skin`]).
    pub skin: Real,
    /// The skin the grid starts with and shrinks back to.
    base_skin: Real,
    /// Lower-left corner of the tank (its left wall, its floor).
    tank_corner: Point,
    /// Length and height of the tank.
    tank_size: Vec2,
    /// Number of cells along x.
    pub nx: usize,
    /// Number of cells along z.
    pub nz: usize,
    /// `fluid_start[c]..fluid_start[c+1]` are the store slots in cell c.
    pub fluid_start: Vec<u32>,
    /// `ghost_start[c]..ghost_start[c+1]` are the ghost slots in cell c.
    pub ghost_start: Vec<u32>,
    /// Positions of the fluid particles when the grid was built (for the skin check).
    pub binned_pos: Vec<Point>,
    /// Whether this step's search rebuilt the grid (re-sorted the particles); the ghost set
    /// and the neighbour lists are rebuilt with it, and kept otherwise.
    pub rebuilt: bool,
    /// Rebuilds since the start of the run.
    pub rebuilds: u64,
    /// The largest displacement in one step that a system may add beyond the motion with the
    /// velocity (shifting, wall reflection) \[m\]. Starts at an eighth of the starting skin;
    /// a system that moves particles further raises it in its plugin (APD raises it to its
    /// cap, or to infinity, a rebuild every step, when uncapped).
    pub jump_margin: Real,
    /// No rebuild yet, or one requested: the next search rebuilds.
    stale: bool,
    /// Whether [`Self::build_lists`] lists the neighbours (see [`NeighbourListsOptional`]).
    keeps_lists: bool,
    /// The lists of each block of [`LIST_BLOCK`] slots.
    lists: Vec<ListBlock>,
    /// Store slot i's lists in `lists[i / LIST_BLOCK]`.
    bounds: Vec<ListBounds>,
    /// The order of the column tasks of [`Self::for_each_pair`].
    columns: Mutex<ColumnSchedule>,
}

impl NeighbourGrid {
    /// A grid covering `tank` plus one cell of margin on every side (where the ghosts live),
    /// for kernel support `support`.
    pub fn new(tank: &Tank, support: Real) -> Self {
        let skin = SKIN_FRACTION * support;
        let mut grid = Self {
            origin: Point::ZERO,
            cell_size: 0.0,
            support,
            skin: 0.0,
            base_skin: skin,
            tank_corner: Point::new(wide(tank.left()), 0.0),
            tank_size: Vec2::new(tank.length, tank.height),
            nx: 0,
            nz: 0,
            fluid_start: Vec::new(),
            ghost_start: Vec::new(),
            binned_pos: Vec::new(),
            rebuilt: false,
            rebuilds: 0,
            jump_margin: skin / 8.0,
            stale: true,
            keeps_lists: true,
            lists: Vec::new(),
            bounds: Vec::new(),
            columns: Mutex::new(ColumnSchedule::new(0)),
        };
        grid.set_skin(skin);
        grid
    }

    /// Lays the cells out for a skin of `skin` (clamped to between the starting skin,
    /// [`SKIN_FRACTION`] of the support, and the support) and requests a rebuild. Cell edge
    /// support + skin, one cell of margin around the tank.
    pub fn set_skin(&mut self, skin: Real) {
        let skin = skin.clamp(self.base_skin, self.support);
        if skin == self.skin {
            return;
        }
        self.skin = skin;
        self.cell_size = self.support + skin;
        self.origin = self.tank_corner - Point::splat(wide(self.cell_size));
        self.nx = (self.tank_size.x / self.cell_size).ceil() as usize + 2;
        self.nz = (self.tank_size.y / self.cell_size).ceil() as usize + 2;
        let cells = self.nx * self.nz + 1;
        self.fluid_start.resize(cells, 0);
        self.ghost_start.resize(cells, 0);
        self.columns
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner)
            .resize(self.nx);
        self.stale = true;
    }

    /// Fits the skin to the flow before the coming step, given `last_move`, the largest
    /// one-step displacement of the last step: lists rebuilt now must last at least this
    /// step, so the skin must hold twice the predicted move (twice the last move plus the
    /// jump margin, as in [`Self::needs_rebuild`]). Where it does not, the skin grows to four
    /// times the predicted move, so that the lists last about two steps; it shrinks back
    /// (to four times the predicted move, never below the starting skin) once the predicted
    /// move is below a sixteenth of it. Growth is what keeps a run going when a few
    /// particles are flung far faster than the bulk (a jet at a roof impact: Case 2 at the
    /// paper's resolution has one at 13 m/s, 0.2 Δx per step, for a tenth of a second); the
    /// hysteresis keeps a short event from costing longer lists for the rest of the run.
    /// Returns whether the cells changed (the next search then rebuilds).
    pub fn fit_skin(&mut self, last_move: Real) -> bool {
        // An unbounded jump (uncapped shifting) is handled by rebuilding every step, not by
        // the skin.
        let jump = if self.jump_margin.is_finite() {
            self.jump_margin
        } else {
            0.0
        };
        let step = 2.0 * last_move + jump;
        let too_narrow = step > 0.5 * self.skin;
        let too_wide = step < self.skin / 16.0 && self.skin > self.base_skin;
        if !(too_narrow || too_wide) {
            return false;
        }
        let before = self.skin;
        self.set_skin(4.0 * step);
        self.skin != before
    }

    /// Makes the next search rebuild the grid, the ghosts and the lists (for a state changed
    /// from outside the step, and for benchmarks of the rebuild).
    pub fn request_rebuild(&mut self) {
        self.stale = true;
    }

    /// Whether the grid must be rebuilt before the coming step: never built, rebuild
    /// requested, or `farthest` (the largest displacement of a particle since the build) plus
    /// twice `last_move` (the largest one-step displacement, measured over the last step) and
    /// the jump margin could pass half the skin during the step.
    pub fn needs_rebuild(&self, farthest: Real, last_move: Real) -> bool {
        self.stale || farthest + 2.0 * last_move + self.jump_margin > 0.5 * self.skin
    }

    /// Records that the grid was rebuilt from `pos` (the sorted positions).
    pub fn mark_rebuilt(&mut self, pos: &[Point]) {
        self.binned_pos.clear();
        self.binned_pos.extend_from_slice(pos);
        self.stale = false;
        self.rebuilt = true;
        self.rebuilds += 1;
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.nx * self.nz
    }

    /// Cell coordinates of a position, clamped into the grid.
    #[inline]
    pub fn cell_xz(&self, p: Point) -> (usize, usize) {
        cell_coords(self.origin, self.cell_size, self.nx, self.nz, p)
    }

    /// Linear cell index of a position (row-major in z).
    #[inline]
    pub fn cell_of(&self, p: Point) -> usize {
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

    /// Whether the grid lists the neighbours ([`NeighbourListsOptional`]).
    pub fn keeps_lists(&self) -> bool {
        self.keeps_lists
    }

    /// Lists the neighbours from the next rebuild on, or stops listing them and frees the
    /// lists; a change requests a rebuild, which must come before the next walk (the
    /// neighbour search calls this before its rebuild test).
    pub(crate) fn set_keeps_lists(&mut self, keep: bool) {
        if keep != self.keeps_lists {
            self.keeps_lists = keep;
            self.lists = Vec::new();
            self.bounds = Vec::new();
            self.stale = true;
        }
    }

    /// Builds the neighbour lists of all fluid particles from the binned positions: every
    /// fluid particle in a later slot (j > i: each fluid pair is listed once, by its lower
    /// slot) and every ghost within support + skin, in ascending slot order.
    pub fn build_lists(&mut self, fluid_pos: &[Point], ghost_pos: &[Point]) {
        use rayon::prelude::*;
        if !self.keeps_lists {
            return;
        }
        let n = fluid_pos.len();
        let reach = self.support + self.skin;
        self.lists
            .resize_with(n.div_ceil(LIST_BLOCK), ListBlock::default);
        self.bounds.resize(n, ListBounds::default());
        let scan = ListScan {
            origin: self.origin,
            cell_size: self.cell_size,
            nx: self.nx,
            nz: self.nz,
            reach2: wide(reach * reach),
            fluid_start: &self.fluid_start,
            ghost_start: &self.ghost_start,
            fluid_pos,
            ghost_pos,
        };
        self.lists
            .par_iter_mut()
            .zip(self.bounds.par_chunks_mut(LIST_BLOCK))
            .enumerate()
            .for_each(|(b, (block, bounds))| {
                let first = b * LIST_BLOCK;
                // The block's slots lie in the cell row of its first and those above, their
                // ghosts in the same rows and the one below.
                let (_, cz) = scan.cell_xz(fluid_pos[first]);
                let ghost_base = scan.ghost_start[cz.saturating_sub(1) * scan.nx];
                if let ListBuffer::Offsets(entries) = &mut block.entries {
                    if scan.fill(first, true, ghost_base as usize, entries, bounds) {
                        block.ghost_base = ghost_base;
                        return;
                    }
                    // A row of cells too long for 16-bit offsets: this block keeps slots
                    // from now on (allocated once).
                    block.entries = ListBuffer::Slots(Vec::new());
                }
                if let ListBuffer::Slots(entries) = &mut block.entries {
                    let fits = scan.fill(first, false, 0, entries, bounds);
                    debug_assert!(fits, "u32 slots always fit");
                }
            });
    }

    /// Whether a pair at squared distance `r2` interacts: within the support and not at the
    /// same point. Both tests are evaluated (no short circuit), so that a caller adding the
    /// result as a number gets no branch.
    #[inline(always)]
    pub fn in_support(&self, r2: Real) -> bool {
        self.support_test()(r2)
    }

    /// [`Self::in_support`] as a closure holding the support² itself, for the pair bodies of
    /// [`Self::for_each_listed_pair`], which capture by value.
    #[inline(always)]
    pub fn support_test(&self) -> impl Fn(Real) -> bool + Copy + Send + Sync + use<> {
        let support2 = self.support * self.support;
        move |r2| (r2 < support2) & (r2 > 0.0)
    }

    /// Neighbours within support + skin in this step's lists, summed over the fluid
    /// particles: a fluid pair, listed once, counts for both of its particles.
    pub fn listed_pairs(&self) -> usize {
        self.bounds
            .iter()
            .map(|b| (2 * (b.ghost - b.upper) + (b.end - b.ghost)) as usize)
            .sum()
    }

    /// Calls `f(view, j, r_ij, r)` for every fluid particle and every ghost j within the
    /// support of store slot `i` at its current position `p`, with 0 < r < support, in
    /// ascending slot order (the fluid particles, then the ghosts). `view` is `fluid` or
    /// `ghosts`, whichever j belongs to, so the pair body is written once. Valid while no
    /// particle has moved more than half the skin since the grid was rebuilt.
    ///
    /// The lists hold each fluid pair once, in its lower slot's tail, so the fluid
    /// neighbours in earlier slots (j < i) are found in the cell block around p (a
    /// neighbour's cell, binned at most half a skin from where it is now, lies within one
    /// cell of p's): the row below and p's own row up to i, in chunks of [`WALK_CHUNK`]
    /// candidates whose in-support slots are gathered without a branch and then visited.
    /// Those in later slots come from i's list, then the ghosts: the same neighbours in the
    /// same order as a whole list would give, for the passes that need a particle's whole
    /// neighbourhood at once (VXSPH, the Shepard filter), which visit a part of the
    /// particles or run on a part of the steps.
    #[inline(always)]
    pub fn for_each_neighbour(
        &self,
        i: usize,
        p: Point,
        fluid: &FieldView<'_>,
        ghosts: &FieldView<'_>,
        mut f: impl FnMut(&FieldView<'_>, usize, Vec2, Real),
    ) {
        let fluid = &fluid.trimmed();
        let (origin, cell_size) = (self.origin, self.cell_size);
        if !self.keeps_lists {
            let ghosts = &ghosts.trimmed();
            self.for_each_in_block(&self.fluid_start, fluid.pos, p, |j, r_ij, r| {
                f(fluid, j, r_ij, r)
            });
            self.for_each_in_block(&self.ghost_start, ghosts.pos, p, |j, r_ij, r| {
                f(ghosts, j, r_ij, r)
            });
            return;
        }
        for rows in block_rows(origin, cell_size, self.nx, self.nz, &self.fluid_start, p) {
            let earlier = rows.start.min(i)..rows.end.min(i);
            for begin in earlier.clone().step_by(WALK_CHUNK) {
                let chunk = begin..(begin + WALK_CHUNK).min(earlier.end);
                let mut inside = [0u32; WALK_CHUNK];
                let mut n = 0;
                for (j, &q) in fluid
                    .pos
                    .iter()
                    .enumerate()
                    .take(chunk.end)
                    .skip(chunk.start)
                {
                    inside[n] = j as u32;
                    n += usize::from(self.in_support(narrow2(p - q).length_squared()));
                }
                for &j in &inside[..n] {
                    let j = j as usize;
                    let r_ij = narrow2(p - fluid.pos[j]);
                    f(fluid, j, r_ij, r_ij.length_squared().sqrt());
                }
            }
        }
        let b = self.bounds[i];
        with_list_entries!(
            &self.lists[i / LIST_BLOCK],
            i,
            |entries, fluid_base, ghost_base| {
                for (range, base, view) in [
                    (b.upper..b.ghost, fluid_base, fluid),
                    (b.ghost..b.end, ghost_base, &ghosts.trimmed()),
                ] {
                    for &e in &entries[range.start as usize..range.end as usize] {
                        let j = base + e.offset();
                        let r_ij = narrow2(p - view.pos[j]);
                        let r2 = r_ij.length_squared();
                        if self.in_support(r2) {
                            f(view, j, r_ij, r2.sqrt());
                        }
                    }
                }
            }
        );
    }

    /// Calls `f(j, r_ij, r)` for every ghost j within the support of store slot `i` at its
    /// current position `p`, in ascending ghost order: the wall part of
    /// [`Self::for_each_neighbour`], for passes that need the fluid–wall pairs alone (the
    /// wall loads). Valid as that one.
    #[inline]
    pub fn for_each_ghost_neighbour(
        &self,
        i: usize,
        p: Point,
        ghost_pos: &[Point],
        mut f: impl FnMut(usize, Vec2, Real),
    ) {
        if !self.keeps_lists {
            self.for_each_in_block(&self.ghost_start, ghost_pos, p, f);
            return;
        }
        let b = self.bounds[i];
        if b.ghost == b.end {
            return;
        }
        with_list_entries!(
            &self.lists[i / LIST_BLOCK],
            i,
            |entries, _fluid_base, ghost_base| {
                for &e in &entries[b.ghost as usize..b.end as usize] {
                    let j = ghost_base + e.offset();
                    let r_ij = narrow2(p - ghost_pos[j]);
                    let r2 = r_ij.length_squared();
                    if self.in_support(r2) {
                        f(j, r_ij, r2.sqrt());
                    }
                }
            }
        );
    }

    /// The store slots of the fluid particles binned in the 3 × 3 cells around the point
    /// `p`: every particle within the support of `p` is among them while the lists are
    /// valid (it has moved at most half the skin from where it was binned, and a cell is
    /// support + skin wide). For probes of the fluid around a point (the wall sensors).
    pub fn fluid_slots_near(&self, p: Point) -> impl Iterator<Item = usize> + '_ {
        self.slots_near(&self.fluid_start, p)
    }

    /// The ghosts binned in the 3 × 3 cells around `p`, as [`Self::fluid_slots_near`].
    pub fn ghost_slots_near(&self, p: Point) -> impl Iterator<Item = usize> + '_ {
        self.slots_near(&self.ghost_start, p)
    }

    /// The entries of the cells `starts` indexes in the 3 × 3 block around `p`.
    fn slots_near<'a>(&self, starts: &'a [u32], p: Point) -> impl Iterator<Item = usize> + 'a {
        block_rows(self.origin, self.cell_size, self.nx, self.nz, starts, p).flatten()
    }

    /// Calls `f(j, rᵢⱼ, r)` for every entry j of the cells `starts` indexes (positions
    /// `pos`) in the block around `p` within the support, in ascending order: the
    /// neighbour walks without lists ([`NeighbourListsOptional`]), the same neighbours in
    /// the same order as the lists give them.
    #[inline(always)]
    fn for_each_in_block(
        &self,
        starts: &[u32],
        pos: &[Point],
        p: Point,
        mut f: impl FnMut(usize, Vec2, Real),
    ) {
        for rows in block_rows(self.origin, self.cell_size, self.nx, self.nz, starts, p) {
            for (j, &q) in rows.clone().zip(&pos[rows]) {
                let r_ij = narrow2(p - q);
                let r2 = r_ij.length_squared();
                if self.in_support(r2) {
                    f(j, r_ij, r2.sqrt());
                }
            }
        }
    }

    /// Visits every pair of fluid particles within the support once, as `pair(sᵢ, sⱼ, i, j,
    /// rᵢⱼ, r)` with i < j, and every (fluid particle, ghost) pair as `ghost_pair(sᵢ, i, j,
    /// rᵢⱼ, r)`, where sᵢ and sⱼ are the two particles' entries of `sums`: a pair term is
    /// evaluated once and added to both particles (symmetric pairs, half the work of
    /// [`Self::for_each_neighbour`] for an antisymmetric interaction).
    ///
    /// Parallel without locks and deterministic, as [`Self::for_each_listed_pair`], which it
    /// calls with the support test in front of the pair bodies.
    #[inline(always)]
    pub fn for_each_pair<S: Copy + Send + Sync>(
        &self,
        positions: &[Point],
        ghost_positions: &[Point],
        sums: &mut [S],
        pair: impl Fn(&mut S, &mut S, usize, usize, Vec2, Real) + Sync,
        ghost_pair: impl Fn(&mut S, usize, usize, Vec2, Real) + Sync,
    ) {
        let inside = self.support_test();
        self.for_each_listed_pair(
            positions,
            ghost_positions,
            sums,
            #[inline(always)]
            move |s_i, s_j, i, j, r_ij, r2| {
                if inside(r2) {
                    pair(s_i, s_j, i, j, r_ij, r2.sqrt());
                }
            },
            #[inline(always)]
            move |s_i, i, j, r_ij, r2| {
                if inside(r2) {
                    ghost_pair(s_i, i, j, r_ij, r2.sqrt());
                }
            },
        );
    }

    /// Visits every *listed* pair once, within the support or in the skin beyond it, as
    /// `pair(sᵢ, sⱼ, i, j, rᵢⱼ, r²)` with i < j (fluid pairs) and `ghost_pair(sᵢ, i, j, rᵢⱼ,
    /// r²)` (a fluid particle and a ghost): the pair bodies decide themselves what a pair
    /// beyond the support (r² ≥ support², or r² = 0) adds, which lets a cheap body add it
    /// without a branch (the free-surface count: in developed flow the in-support test is a
    /// coin the branch predictor cannot learn, docs/notes/performance-journal.md).
    ///
    /// Pass the bodies as `move` closures holding copies (slices, constants, the
    /// [`Self::support_test`]), not references: the traversal, a function of its own per
    /// column task, then holds them in its own frame, where the compiler knows that the
    /// stores to sⱼ cannot change them; what a body reaches through a captured reference it
    /// must load again, with its bounds checks, after every such store (docs/notes/performance-journal.md,
    /// "Pair bodies by value": a quarter of the rates pass).
    ///
    /// Parallel without locks and deterministic: a particle's fluid neighbours lie in its own
    /// cell column and the two beside it, so one task per column, bottom to top in slot
    /// order, touches only the entries of three columns; tasks whose columns are at most two
    /// apart never run at once, and run in a fixed order (ranked in three rounds by column
    /// index mod 3, each column started as soon as its conflicts of earlier rounds are done:
    /// `column_schedule`). Every entry so receives its terms in the same order whatever the
    /// thread count. `positions` are the current positions (the lists' validity as in
    /// [`Self::for_each_neighbour`]).
    pub fn for_each_listed_pair<S: Copy + Send + Sync>(
        &self,
        positions: &[Point],
        ghost_positions: &[Point],
        sums: &mut [S],
        pair: impl Fn(&mut S, &mut S, usize, usize, Vec2, Real) + Sync,
        ghost_pair: impl Fn(&mut S, usize, usize, Vec2, Real) + Sync,
    ) {
        assert!(
            self.keeps_lists,
            "the neighbour grid keeps no lists (NeighbourListsOptional): a plugin whose \
             systems walk the listed pairs inserts KeepNeighbourLists"
        );
        assert_eq!(sums.len(), self.bounds.len(), "one sum per listed slot");
        assert_eq!(
            positions.len(),
            self.bounds.len(),
            "one position per listed slot"
        );
        let shared = SharedSums(sums.as_mut_ptr());
        let column = move |cx: usize| {
            for cz in 0..self.nz {
                let cell = cz * self.nx + cx;
                for i in self.fluid_start[cell] as usize..self.fluid_start[cell + 1] as usize {
                    let p = positions[i];
                    let b = self.bounds[i];
                    // SAFETY: slot i is in this task's column; see `SharedSums`.
                    let mut s_i = unsafe { shared.read(i) };
                    let block = &self.lists[i / LIST_BLOCK];
                    with_list_entries!(block, i, |entries, fluid_base, ghost_base| {
                        for &e in &entries[b.upper as usize..b.ghost as usize] {
                            let j = fluid_base + e.offset();
                            let r_ij = narrow2(p - positions[j]);
                            // SAFETY: j ≠ i lies within one column of this task's.
                            pair(
                                &mut s_i,
                                unsafe { shared.get(j) },
                                i,
                                j,
                                r_ij,
                                r_ij.length_squared(),
                            );
                        }
                        for &e in &entries[b.ghost as usize..b.end as usize] {
                            let j = ghost_base + e.offset();
                            let r_ij = narrow2(p - ghost_positions[j]);
                            ghost_pair(&mut s_i, i, j, r_ij, r_ij.length_squared());
                        }
                    });
                    // SAFETY: as for the read.
                    unsafe { shared.write(i, s_i) };
                }
            }
        };
        self.columns
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .run(column);
    }
}

/// The sums of [`NeighbourGrid::for_each_pair`], shared by its column tasks (and those of
/// the lanes' driver, shared by its group tasks on the same terms: `lanes.rs`).
///
/// Soundness: a task owns one cell column cx and touches only the entries of slots in
/// columns cx − 1 ..= cx + 1 (its own slots, and the fluid neighbours in their lists, which
/// the list build took from those columns' cells only). Tasks of columns at most two apart
/// never run at once (`column_schedule`: a column starts only after its conflicts of earlier
/// rounds have finished, and those of later rounds wait for it), so concurrent tasks touch
/// disjoint entries, and a task holds at most one reference into the array at a time (sᵢ
/// is a copy, written back once).
struct SharedSums<S>(*mut S);

// SAFETY: see the type's documentation: concurrent tasks touch disjoint entries.
unsafe impl<S: Send> Sync for SharedSums<S> {}

impl<S: Copy> SharedSums<S> {
    /// # Safety
    /// `k` is in bounds and no concurrent task touches entry k.
    #[inline(always)]
    unsafe fn read(&self, k: usize) -> S {
        unsafe { *self.0.add(k) }
    }

    /// # Safety
    /// As for [`Self::read`].
    #[inline(always)]
    unsafe fn write(&self, k: usize, s: S) {
        unsafe { *self.0.add(k) = s }
    }

    /// # Safety
    /// As for [`Self::read`], and no other reference to entry k is alive.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    unsafe fn get(&self, k: usize) -> &mut S {
        unsafe { &mut *self.0.add(k) }
    }
}

/// What the list build reads: the grid's cells, the reach (support + skin) squared, and the
/// binned positions.
struct ListScan<'a> {
    origin: Point,
    cell_size: Real,
    nx: usize,
    nz: usize,
    reach2: f64,
    fluid_start: &'a [u32],
    ghost_start: &'a [u32],
    fluid_pos: &'a [Point],
    ghost_pos: &'a [Point],
}

impl ListScan<'_> {
    /// Cell coordinates of `p`.
    fn cell_xz(&self, p: Point) -> (usize, usize) {
        cell_coords(self.origin, self.cell_size, self.nx, self.nz, p)
    }

    /// Lists, for the block of slots from `first` (as many as `bounds`), the fluid slots
    /// j > i and the ghosts within the reach, into `entries` (cleared first) and `bounds`:
    /// the fluid ones as offsets from i when `relative`, else from 0, the ghosts from
    /// `ghost_base`. False when an offset does not fit `E`.
    fn fill<E: ListEntry>(
        &self,
        first: usize,
        relative: bool,
        ghost_base: usize,
        entries: &mut Vec<E>,
        bounds: &mut [ListBounds],
    ) -> bool {
        entries.clear();
        let mut overflow = false;
        for (k, bound) in bounds.iter_mut().enumerate() {
            let i = first + k;
            let p = self.fluid_pos[i];
            let fluid_base = if relative { i } else { 0 };
            let upper = entries.len() as u32;
            let fluid = (self.fluid_start, self.fluid_pos);
            let ghost = self.scan(p, fluid, i + 1, fluid_base, entries, &mut overflow);
            let ghosts = (self.ghost_start, self.ghost_pos);
            let end = self.scan(p, ghosts, ghost_base, ghost_base, entries, &mut overflow);
            *bound = ListBounds { upper, ghost, end };
        }
        !overflow
    }

    /// Appends the slots j ≥ `after` of `(starts, pos)` within the reach of p, from the
    /// cell block around p, as offsets from `base`; sets `overflow` if one does not fit.
    /// Returns the entries' new length.
    #[inline(always)]
    fn scan<E: ListEntry>(
        &self,
        p: Point,
        (starts, pos): (&[u32], &[Point]),
        after: usize,
        base: usize,
        out: &mut Vec<E>,
        overflow: &mut bool,
    ) -> u32 {
        let (origin, cell_size) = (self.origin, self.cell_size);
        for range in block_rows(origin, cell_size, self.nx, self.nz, starts, p) {
            let range = range.start.max(after)..range.end.max(after);
            // Every candidate is written and the end advanced by the test, without a
            // branch: in a moving flow the test is unpredictable.
            let mut len = out.len();
            out.resize(len + range.len(), E::default());
            let mut wide_offset = false;
            for (j, &q) in pos.iter().enumerate().take(range.end).skip(range.start) {
                let offset = j - base;
                out[len] = E::truncated(offset);
                let inside = (p - q).length_squared() < self.reach2;
                wide_offset |= inside & (offset > E::MAX);
                len += usize::from(inside);
            }
            *overflow |= wide_offset;
            out.truncate(len);
        }
        out.len() as u32
    }
}

/// The slot ranges of the 3 × 3 cell block around the cell of `p` (clamped at the grid's
/// edges), one per cell row, bottom row first: the slots are sorted by cell, row by row,
/// so the ranges follow one another in ascending slot order. `starts` is a range table
/// of the grid ([`NeighbourGrid::fluid_start`], [`NeighbourGrid::ghost_start`]).
#[inline]
fn block_rows(
    origin: Point,
    cell_size: Real,
    nx: usize,
    nz: usize,
    starts: &[u32],
    p: Point,
) -> impl Iterator<Item = std::ops::Range<usize>> {
    let (cx, cz) = cell_coords(origin, cell_size, nx, nz, p);
    let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
    (cz.saturating_sub(1)..=(cz + 1).min(nz - 1)).map(move |z| {
        let row = z * nx;
        starts[row + x0] as usize..starts[row + x1 + 1] as usize
    })
}

/// Cell coordinates of `p` in a grid with lower-left corner `origin`, clamped into it.
#[inline]
fn cell_coords(origin: Point, cell_size: Real, nx: usize, nz: usize, p: Point) -> (usize, usize) {
    let rel = (p - origin) / wide(cell_size);
    let cx = (rel.x.max(0.0) as usize).min(nx - 1);
    let cz = (rel.y.max(0.0) as usize).min(nz - 1);
    (cx, cz)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::wide2;

    /// A grid over a 1 × 0.5 m tank with a jittered lattice of `n_x` × `n_z` particles,
    /// sorted by cell as the neighbour-grid system sorts them, and a row of ghosts below;
    /// with the skin `skin` if given.
    fn cloud(
        n_x: usize,
        n_z: usize,
        skin: Option<Real>,
    ) -> (NeighbourGrid, Vec<Point>, Vec<Point>) {
        let tank = Tank {
            length: 1.0,
            height: 0.5,
        };
        let dx = 1.0 / n_x as Real;
        let mut grid = NeighbourGrid::new(&tank, 3.0 * 1.33 * dx);
        if let Some(skin) = skin {
            grid.set_skin(skin);
        }
        let mut seed = 12345u64;
        let mut jitter = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as Real / (1u64 << 31) as Real - 0.5) * 0.4 * dx
        };
        let mut pos: Vec<Point> = (0..n_x * n_z)
            .map(|k| {
                let (a, b) = ((k % n_x) as Real, (k / n_x) as Real);
                Point::new(
                    wide(tank.left() + (a + 0.5) * dx + jitter()),
                    wide((b + 0.5) * dx + jitter()),
                )
            })
            .collect();
        let ghosts: Vec<Point> = pos
            .iter()
            .filter(|p| p.y < wide(3.0 * dx))
            .map(|p| Point::new(p.x, -p.y))
            .collect();
        let sort = |grid: &NeighbourGrid, pts: &mut Vec<Point>, start: &mut Vec<u32>| {
            let cells: Vec<u32> = pts.iter().map(|&p| grid.cell_of(p) as u32).collect();
            let mut cursor = vec![0; grid.cell_count()];
            let mut dest = vec![0; pts.len()];
            NeighbourGrid::counting_sort(&cells, start, &mut cursor, &mut dest);
            let mut sorted = pts.clone();
            for (k, &d) in dest.iter().enumerate() {
                sorted[d as usize] = pts[k];
            }
            *pts = sorted;
        };
        let (mut fluid_start, mut ghost_start) =
            (grid.fluid_start.clone(), grid.ghost_start.clone());
        sort(&grid, &mut pos, &mut fluid_start);
        let mut ghosts = ghosts;
        sort(&grid, &mut ghosts, &mut ghost_start);
        grid.fluid_start = fluid_start;
        grid.ghost_start = ghost_start;
        grid.build_lists(&pos, &ghosts);
        (grid, pos, ghosts)
    }

    #[derive(Clone, Copy, Default, Debug, PartialEq)]
    struct Sum {
        count: u32,
        odd: Vec2,
        even: Real,
    }

    fn pair_sums(grid: &NeighbourGrid, pos: &[Point], ghosts: &[Point]) -> Vec<Sum> {
        let mut sums = vec![Sum::default(); pos.len()];
        grid.for_each_pair(
            pos,
            ghosts,
            &mut sums,
            |s_i, s_j, _, _, r_ij, r| {
                s_i.count += 1;
                s_j.count += 1;
                s_i.odd += r_ij * r;
                s_j.odd -= r_ij * r;
                s_i.even += r * r;
                s_j.even += r * r;
            },
            |s_i, _, _, r_ij, r| {
                s_i.count += 1;
                s_i.odd += r_ij * r;
                s_i.even += r * r;
            },
        );
        sums
    }

    /// Two orders of summing the same ~50 terms of size ≲ 0.1 agree to this.
    const ROUND_OFF: Real = 64.0 * Real::EPSILON;

    #[test]
    fn symmetric_pairs_give_every_particle_the_sums_of_its_own_neighbours() {
        let (grid, pos, ghosts) = cloud(60, 20, None);
        assert!(
            (grid.lists.iter()).all(|b| matches!(b.entries, ListBuffer::Offsets(_))),
            "a small grid's lists are 16-bit offsets"
        );
        assert_pair_sums_are_each_particles_own(&grid, &pos, &ghosts);
    }

    #[test]
    fn blocks_whose_offsets_pass_16_bits_keep_slots_and_the_same_sums() {
        // 18,000 particles across: about 79,000 in a row of cells, so a neighbour in the row
        // above lies more than 65,535 slots on; the top row's blocks see only their own row.
        let (grid, pos, ghosts) = cloud(18_000, 20, None);
        let slots = (grid.lists.iter())
            .filter(|b| matches!(b.entries, ListBuffer::Slots(_)))
            .count();
        assert!(
            slots > 0 && slots < grid.lists.len(),
            "{slots} of {} blocks keep slots",
            grid.lists.len()
        );
        assert_pair_sums_are_each_particles_own(&grid, &pos, &ghosts);
    }

    /// Checks that the symmetric pass gives every particle the count and sums of its own
    /// neighbours, as [`NeighbourGrid::for_each_neighbour`] visits them.
    fn assert_pair_sums_are_each_particles_own(
        grid: &NeighbourGrid,
        pos: &[Point],
        ghosts: &[Point],
    ) {
        let sums = pair_sums(grid, pos, ghosts);
        let store = crate::particles::ParticleStore::with_len(pos.len());
        let mut ghost_store = crate::particles::ParticleStore::with_len(ghosts.len());
        ghost_store.pos = ghosts.to_vec();
        let (fluid_view, ghost_view) = (
            crate::particles::FieldView {
                pos,
                ..store.fields()
            },
            ghost_store.fields(),
        );
        for (i, s) in sums.iter().enumerate() {
            let mut direct = Sum::default();
            grid.for_each_neighbour(i, pos[i], &fluid_view, &ghost_view, |_, _, r_ij, r| {
                direct.count += 1;
                direct.odd += r_ij * r;
                direct.even += r * r;
            });
            assert!(
                direct.count > 5,
                "slot {i}: only {} neighbours",
                direct.count
            );
            assert_eq!(s.count, direct.count, "slot {i}");
            assert!(
                (s.odd - direct.odd).length() < ROUND_OFF,
                "slot {i}: {s:?} {direct:?}"
            );
            assert!(
                (s.even - direct.even).abs() < ROUND_OFF,
                "slot {i}: {s:?} {direct:?}"
            );
        }
    }

    #[test]
    fn a_particle_meets_all_its_neighbours_in_ascending_slots_after_moving_within_the_skin() {
        let (mut grid, mut pos, ghosts) = cloud(60, 20, None);
        // Every particle moved by up to just under half the skin since the lists were built.
        for (k, p) in pos.iter_mut().enumerate() {
            let angle = k as Real * 2.399;
            let step = 0.49 * grid.skin * ((k % 7) as Real / 6.0);
            *p += wide2(Vec2::new(angle.cos(), angle.sin()) * step);
        }
        let store = crate::particles::ParticleStore::with_len(pos.len());
        let mut ghost_store = crate::particles::ParticleStore::with_len(ghosts.len());
        ghost_store.pos.clone_from(&ghosts);
        let fluid_view = crate::particles::FieldView {
            pos: &pos,
            ..store.fields()
        };
        let ghost_view = ghost_store.fields();
        let inside = grid.support_test();
        let within = |p: Point, all: &[Point]| -> Vec<usize> {
            (0..all.len())
                .filter(|&j| inside(narrow2(p - all[j]).length_squared()))
                .collect()
        };
        // With the lists, and walking the cells without them (`NeighbourListsOptional`).
        for keep in [true, false] {
            grid.set_keeps_lists(keep);
            for (i, &p) in pos.iter().enumerate() {
                let (mut fluid, mut wall, mut walls_alone) = (Vec::new(), Vec::new(), Vec::new());
                grid.for_each_neighbour(i, p, &fluid_view, &ghost_view, |view, j, r_ij, r| {
                    assert_eq!(r_ij, narrow2(p - view.pos[j]));
                    assert_eq!(r, r_ij.length());
                    if std::ptr::eq(view.pos.as_ptr(), pos.as_ptr()) {
                        fluid.push(j);
                    } else {
                        wall.push(j);
                    }
                });
                grid.for_each_ghost_neighbour(i, p, &ghosts, |j, r_ij, r| {
                    assert_eq!((r_ij, r), (narrow2(p - ghosts[j]), r_ij.length()));
                    walls_alone.push(j);
                });
                assert!(fluid.len() > 5, "slot {i}: only {} neighbours", fluid.len());
                assert_eq!(
                    fluid,
                    within(p, &pos),
                    "slot {i}, lists {keep}: fluid neighbours"
                );
                assert_eq!(wall, within(p, &ghosts), "slot {i}, lists {keep}: ghosts");
                assert_eq!(
                    walls_alone, wall,
                    "slot {i}, lists {keep}: the ghosts alone"
                );
            }
        }
    }

    #[test]
    #[should_panic(expected = "KeepNeighbourLists")]
    fn the_listed_pairs_without_lists_say_which_resource_keeps_them() {
        let (mut grid, pos, ghosts) = cloud(20, 10, None);
        grid.set_keeps_lists(false);
        let mut sums = vec![0u32; pos.len()];
        grid.for_each_pair(
            &pos,
            &ghosts,
            &mut sums,
            |a, _, _, _, _, _| *a += 1,
            |_, _, _, _, _| {},
        );
    }

    #[test]
    fn listed_pairs_hold_the_pairs_within_the_support_and_the_skin_beyond_it() {
        let (grid, pos, ghosts) = cloud(60, 20, None);
        let reach2 = (grid.support + grid.skin).powi(2);
        // (listed, within the support) per slot, from the listed traversal.
        let mut listed = vec![(0u32, 0u32); pos.len()];
        let inside = |r2: Real| u32::from(grid.in_support(r2));
        grid.for_each_listed_pair(
            &pos,
            &ghosts,
            &mut listed,
            |s_i, s_j, i, j, r_ij, r2| {
                assert!(i < j);
                assert_eq!(r2, r_ij.length_squared());
                assert!(r2 < reach2, "listed beyond support + skin");
                for s in [&mut *s_i, s_j] {
                    s.0 += 1;
                    s.1 += inside(r2);
                }
            },
            |s_i, _, _, _, r2| {
                assert!(r2 < reach2, "ghost listed beyond support + skin");
                s_i.0 += 1;
                s_i.1 += inside(r2);
            },
        );
        let counted = pair_sums(&grid, &pos, &ghosts);
        let total_listed: u32 = listed.iter().map(|s| s.0).sum();
        assert_eq!(total_listed as usize, grid.listed_pairs());
        assert!(listed.iter().zip(&counted).all(|(l, c)| l.1 == c.count));
        // The skin holds pairs beyond the support: the listed traversal sees them.
        assert!(listed.iter().any(|l| l.0 > l.1));
    }

    #[test]
    fn the_skin_widens_for_a_fast_step_and_narrows_back_when_calm() {
        let (mut grid, pos, _) = cloud(60, 20, None);
        grid.mark_rebuilt(&pos);
        let (base, support, margin) = (grid.skin, grid.support, grid.jump_margin);
        assert!(!grid.needs_rebuild(0.0, 0.0));
        // Predicted move 2 × 0.1 + 0.125 = 0.325 skins: lists last; nothing changes.
        assert!(!grid.fit_skin(0.1 * base));
        assert_eq!(grid.skin, base);
        // 2 × 0.3 + 0.125 = 0.725 skins: not even one step; four times the move.
        let fast = 0.3 * base;
        assert!(grid.fit_skin(fast));
        let wide = 4.0 * (2.0 * fast + margin);
        assert!((grid.skin - wide).abs() < 1e-15 * wide);
        assert_eq!(grid.cell_size, support + grid.skin);
        assert_eq!(grid.nx, (1.0 / grid.cell_size).ceil() as usize + 2);
        assert_eq!(grid.fluid_start.len(), grid.nx * grid.nz + 1);
        assert!(grid.needs_rebuild(0.0, 0.0), "new cells need a rebuild");
        assert!(!grid.fit_skin(fast), "the wide skin holds the same move");
        // Never wider than the support.
        grid.fit_skin(10.0 * support);
        assert_eq!(grid.skin, support);
        // Calm again: back to the starting skin.
        assert!(grid.fit_skin(0.0));
        assert_eq!(grid.skin, base);
    }

    #[test]
    fn a_widened_grid_gives_every_particle_the_same_neighbours() {
        let (narrow, pos, ghosts) = cloud(60, 20, None);
        let (wide, wide_pos, wide_ghosts) = cloud(60, 20, Some(3.0 * narrow.skin));
        assert!(wide.cell_size > 1.15 * narrow.cell_size);
        assert!(wide.listed_pairs() > narrow.listed_pairs());
        // The two sorts put the particles in different slots: match them by position.
        let key = |p: Point| (p.x.to_bits(), p.y.to_bits());
        let by_position: std::collections::HashMap<_, _> = pos
            .iter()
            .zip(pair_sums(&narrow, &pos, &ghosts))
            .map(|(&p, s)| (key(p), s))
            .collect();
        for (&p, s) in wide_pos
            .iter()
            .zip(pair_sums(&wide, &wide_pos, &wide_ghosts))
        {
            let n = by_position[&key(p)];
            assert_eq!(s.count, n.count, "at {p}");
            assert!((s.odd - n.odd).length() < ROUND_OFF, "at {p}: {s:?} {n:?}");
            assert!((s.even - n.even).abs() < ROUND_OFF, "at {p}: {s:?} {n:?}");
        }
    }

    #[test]
    fn symmetric_pairs_sum_in_the_same_order_on_any_thread_count() {
        let (grid, pos, ghosts) = cloud(60, 20, None);
        let on = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| pair_sums(&grid, &pos, &ghosts))
        };
        let one = on(1);
        for threads in [2, 3, 7] {
            assert!(
                one.iter().zip(on(threads)).all(|(a, b)| a.count == b.count
                    && a.odd.to_array().map(Real::to_bits) == b.odd.to_array().map(Real::to_bits)
                    && a.even.to_bits() == b.even.to_bits()),
                "{threads} threads differ from one"
            );
        }
    }
}
