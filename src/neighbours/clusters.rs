//! Clusters of four nearby particles and, for each fluid cluster, the clusters within reach:
//! the neighbour relation of the pair kernels in lanes (`scheme.pair_kernels: Lanes`,
//! `systems/pair_kernels.rs`).
//!
//! A pair kernel in 16 lanes evaluates four particles of one cluster against four of
//! another at once. Filling the lanes from per-particle lists costs a gather and a scatter
//! per pair, which ate what the lanes gained (docs/notes/performance-journal.md, "SIMD, first
//! attempt"); clusters make every load a contiguous one. The particles are cut into vertical
//! strips half a support wide, sorted by height within a strip, and taken four at a time:
//! a cluster then spans about two spacings each way, so a cluster pair within reach holds
//! about 2.3 lanes per pair inside the support, against the 4.5 of whole cell rows (the
//! same design as GROMACS's cluster pair lists, Páll & Hess 2013).
//!
//! The fluid lists are *half* lists: cluster a lists the fluid clusters b > a within reach
//! (itself, always within reach, is not listed), so a kernel evaluates each fluid pair once
//! and adds its terms to both clusters' sums; the ghost lists hold every ghost cluster
//! within reach. Since b > a lies in a's strip or in one of the `reach_strips` after it, the
//! strips are taken in groups of `reach_strips`: a group's clusters add only to the sums of
//! their own group and the next, which lets the lanes' driver run the groups in parallel
//! under the grid's column schedule, in a fixed order (`src/neighbours/lanes.rs`).
//!
//! Built when the neighbour grid is rebuilt, from the same positions and the same reach
//! (support + skin): two particles that come within the support before the next rebuild
//! were within the reach at the build, and a cluster pair is listed when the gap between the
//! clusters' bounding boxes, at most the distance of any two of their particles, is below
//! the reach. So the lists stay valid exactly as long as the grid's.

use super::NeighbourGrid;
use crate::math::{Point, Real, wide};
use crate::particles::SlotScratch;
use bevy_ecs::prelude::*;
use std::ops::Range;

/// Particles per cluster.
pub const CLUSTER: usize = 4;

/// A cluster's slot that holds no particle (the last cluster of a strip is padded).
pub const NO_SLOT: u32 = u32::MAX;

/// One set of particles (the fluid, or the wall ghosts) cut into clusters.
#[derive(Default, Debug)]
pub struct ClusterSet {
    /// The store (or ghost) slot of each cluster member, [`CLUSTER`] per cluster, in
    /// cluster order; [`NO_SLOT`] for padding.
    pub slots: Vec<u32>,
    /// Each cluster's anchor (its first member's position at the build): the lanes take
    /// positions relative to it, so that f32 separations keep the precision of f64 ones.
    pub anchor: Vec<Point>,
    /// Bounding box of each cluster at the build, lower and upper corners.
    low: Vec<Point>,
    high: Vec<Point>,
    /// The clusters of strip `s` are `strip_start[s] .. strip_start[s + 1]`.
    strip_start: Vec<u32>,
}

impl ClusterSet {
    /// Cluster `a`'s member slots ([`NO_SLOT`] for padding).
    pub fn members(&self, a: usize) -> &[u32] {
        &self.slots[a * CLUSTER..(a + 1) * CLUSTER]
    }

    /// Number of clusters.
    pub fn len(&self) -> usize {
        self.anchor.len()
    }

    /// True without clusters.
    pub fn is_empty(&self) -> bool {
        self.anchor.is_empty()
    }

    /// Cuts `pos` into clusters: strips of `width` from `x_min`, `strips` of them, sorted by
    /// height (then slot) within a strip, four at a time. The sort's working arrays are
    /// taken from `scratch`.
    fn build(
        &mut self,
        pos: &[Point],
        x_min: f64,
        width: f64,
        strips: usize,
        scratch: &mut SlotScratch,
    ) {
        let strip_of = |p: Point| (((p.x - x_min) / width) as usize).min(strips - 1);
        let n = pos.len();
        let (strip, rank, order, cursor) = scratch.parts::<(u32, u32, u32, u32)>((n, n, n, strips));
        // A counting sort by strip, stable in slot order.
        for (s, &p) in strip.iter_mut().zip(pos) {
            *s = strip_of(p) as u32;
        }
        let mut start = std::mem::take(&mut self.strip_start);
        start.resize(strips + 1, 0);
        NeighbourGrid::counting_sort(strip, &mut start, cursor, rank);
        for (k, &r) in rank.iter().enumerate() {
            order[r as usize] = k as u32;
        }
        self.slots.clear();
        self.anchor.clear();
        self.low.clear();
        self.high.clear();
        let mut clusters = 0u32;
        for s in 0..strips {
            let members = &mut order[start[s] as usize..start[s + 1] as usize];
            members.sort_unstable_by(|&a, &b| {
                pos[a as usize]
                    .y
                    .total_cmp(&pos[b as usize].y)
                    .then(a.cmp(&b))
            });
            start[s] = clusters;
            for chunk in members.chunks(CLUSTER) {
                let first = pos[chunk[0] as usize];
                let (mut low, mut high) = (first, first);
                for &k in chunk {
                    low = low.min(pos[k as usize]);
                    high = high.max(pos[k as usize]);
                }
                self.slots.extend(chunk);
                self.slots
                    .extend(std::iter::repeat_n(NO_SLOT, CLUSTER - chunk.len()));
                self.anchor.push(first);
                self.low.push(low);
                self.high.push(high);
                clusters += 1;
            }
        }
        start[strips] = clusters;
        self.strip_start = start;
    }

    /// The clusters of strip `s` whose height range comes within `reach` of `low.y ..=
    /// high.y` (the strip's clusters are in height order, their ranges too).
    fn in_height_window(&self, s: usize, low: f64, high: f64, reach: f64) -> Range<usize> {
        let strip = self.strip_start[s] as usize..self.strip_start[s + 1] as usize;
        let first = strip.start + self.high[strip.clone()].partition_point(|h| h.y < low - reach);
        let end = first + self.low[first..strip.end].partition_point(|l| l.y <= high + reach);
        first..end
    }

    /// Squared gap between the bounding boxes of cluster `a` of `self` and cluster `b` of
    /// `other` (zero where they overlap).
    fn gap2(&self, a: usize, other: &ClusterSet, b: usize) -> f64 {
        let gap = (other.low[b] - self.high[a])
            .max(self.low[a] - other.high[b])
            .max(Point::ZERO);
        gap.length_squared()
    }
}

/// The fluid's and the ghosts' clusters and each fluid cluster's partners within reach, as
/// a resource (inserted by `systems/pair_kernels.rs`).
#[derive(Resource, Default, Debug)]
pub struct ClusterPairs {
    /// The fluid particles' clusters.
    pub fluid: ClusterSet,
    /// The wall ghosts' clusters.
    pub ghosts: ClusterSet,
    /// Fluid cluster `a`'s fluid partners (the clusters b > a within reach) are
    /// `partners[start[a] .. ghost_start[a]]`, its ghost partners (all within reach)
    /// `partners[ghost_start[a] .. start[a + 1]]`, each in strip order.
    start: Vec<u32>,
    ghost_start: Vec<u32>,
    partners: Vec<u32>,
    /// The position in `fluid.slots` of each store slot.
    pub position_of_slot: Vec<u32>,
    /// Strips per schedule group: at least the strips a fluid partner can lie ahead.
    group_strips: usize,
    /// The kernel support the pairs were listed for.
    pub support: Real,
}

impl ClusterPairs {
    /// Rebuilds the clusters and their partner lists from the positions the neighbour grid
    /// was just rebuilt with, for pairs within `reach` (the grid's support + skin).
    /// `support` sets the strip width (half of it). The build's working arrays are taken
    /// from the passes' shared `scratch`. No allocation once the buffers have grown to the
    /// largest counts seen.
    pub fn build(
        &mut self,
        fluid_pos: &[Point],
        ghost_pos: &[Point],
        support: Real,
        reach: Real,
        scratch: &mut SlotScratch,
    ) {
        self.support = support;
        let (support, reach) = (wide(support), wide(reach));
        let width = 0.5 * support;
        let (mut x_min, mut x_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in fluid_pos.iter().chain(ghost_pos) {
            x_min = x_min.min(p.x);
            x_max = x_max.max(p.x);
        }
        if fluid_pos.is_empty() {
            (x_min, x_max) = (0.0, 0.0);
        }
        let strips = ((x_max - x_min) / width) as usize + 1;
        self.fluid.build(fluid_pos, x_min, width, strips, scratch);
        self.ghosts.build(ghost_pos, x_min, width, strips, scratch);
        // Two clusters more than this many strips apart are more than the reach apart.
        let reach_strips = ((reach / width).ceil() as usize).max(1);
        self.group_strips = reach_strips;
        self.start.clear();
        self.ghost_start.clear();
        self.partners.clear();
        for s in 0..strips {
            let ahead = s..(s + reach_strips + 1).min(strips);
            let near = s.saturating_sub(reach_strips)..ahead.end;
            let own = self.fluid.strip_start[s] as usize..self.fluid.strip_start[s + 1] as usize;
            for a in own {
                let (low, high) = (self.fluid.low[a].y, self.fluid.high[a].y);
                self.start.push(self.partners.len() as u32);
                let fluid = &self.fluid;
                let list = |set: &ClusterSet,
                            strips: Range<usize>,
                            after: usize,
                            partners: &mut Vec<u32>| {
                    for t in strips {
                        for b in set.in_height_window(t, low, high, reach) {
                            if b >= after && fluid.gap2(a, set, b) < reach * reach {
                                partners.push(b as u32);
                            }
                        }
                    }
                };
                list(&self.fluid, ahead.clone(), a + 1, &mut self.partners);
                self.ghost_start.push(self.partners.len() as u32);
                list(&self.ghosts, near.clone(), 0, &mut self.partners);
            }
        }
        self.start.push(self.partners.len() as u32);
        self.position_of_slot.clear();
        self.position_of_slot.resize(fluid_pos.len(), NO_SLOT);
        for (k, &slot) in self.fluid.slots.iter().enumerate() {
            if slot != NO_SLOT {
                self.position_of_slot[slot as usize] = k as u32;
            }
        }
    }

    /// Number of schedule groups (runs of `group_strips` strips).
    pub fn groups(&self) -> usize {
        let strips = self.fluid.strip_start.len().saturating_sub(1);
        strips.div_ceil(self.group_strips.max(1))
    }

    /// The fluid clusters of schedule group `g`, which with their partners touch the sums of
    /// groups `g` and `g + 1` only.
    pub fn group_clusters(&self, g: usize) -> Range<usize> {
        let strips = self.fluid.strip_start.len() - 1;
        let first = (g * self.group_strips).min(strips);
        let end = ((g + 1) * self.group_strips).min(strips);
        self.fluid.strip_start[first] as usize..self.fluid.strip_start[end] as usize
    }

    /// Fluid cluster `a`'s fluid partners (b > a) and ghost partners.
    pub fn partners(&self, a: usize) -> (&[u32], &[u32]) {
        let (start, ghost, end) = (
            self.start[a] as usize,
            self.ghost_start[a] as usize,
            self.start[a + 1] as usize,
        );
        (&self.partners[start..ghost], &self.partners[ghost..end])
    }

    /// The pairs the lanes walk per pass, directed as [`super::NeighbourGrid::listed_pairs`]
    /// counts them: 16 lanes per cluster against itself and per ghost partner, twice 16 per
    /// fluid partner (each lane one pair for both particles), padding lanes included.
    pub fn walked_pairs(&self) -> usize {
        let lanes = super::lanes::LANES;
        let clusters = self.start.len().saturating_sub(1);
        let fluid: usize = (0..clusters)
            .map(|a| (self.ghost_start[a] - self.start[a]) as usize)
            .sum();
        let ghosts = self.partners.len() - fluid;
        lanes * (clusters + 2 * fluid + ghosts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A jittered lattice, deterministic.
    fn cloud(n: usize, dx: f64, origin: Point) -> Vec<Point> {
        let side = (n as f64).sqrt().ceil() as usize;
        (0..n)
            .map(|k| {
                let (a, b) = ((k % side) as f64, (k / side) as f64);
                let jitter = ((k * 7919) % 101) as f64 / 101.0 - 0.5;
                origin + Point::new(a * dx + 0.3 * dx * jitter, b * dx - 0.2 * dx * jitter)
            })
            .collect()
    }

    #[test]
    fn every_pair_within_reach_is_in_a_listed_cluster_pair_and_every_slot_in_one_cluster() {
        let fluid = cloud(900, 0.01, Point::ZERO);
        let ghosts = cloud(60, 0.01, Point::new(-0.04, -0.04));
        let (support, reach) = (0.04, 0.044);
        let mut c = ClusterPairs::default();
        let mut scratch = SlotScratch::default();
        c.build(
            &fluid,
            &ghosts,
            support as Real,
            reach as Real,
            &mut scratch,
        );
        // Every slot once; padding only at the end of a cluster.
        let mut seen = vec![0; fluid.len()];
        for (k, &s) in c.fluid.slots.iter().enumerate() {
            if s != NO_SLOT {
                seen[s as usize] += 1;
                assert_eq!(c.position_of_slot[s as usize], k as u32);
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
        let cluster_of = |set: &ClusterSet, slot: usize| {
            set.slots.iter().position(|&s| s == slot as u32).unwrap() / CLUSTER
        };
        // Brute force: every pair within the reach has its clusters listed, a fluid pair of
        // two clusters once, by the lower-numbered one, and within the next schedule group.
        let group_of = |a: usize| (0..c.groups()).find(|&g| c.group_clusters(g).contains(&a));
        for i in 0..fluid.len() {
            let a = cluster_of(&c.fluid, i);
            let (fp, gp) = c.partners(a);
            assert!(fp.iter().all(|&b| b as usize > a), "cluster {a}: {fp:?}");
            for (j, q) in fluid.iter().enumerate() {
                let b = cluster_of(&c.fluid, j);
                if (fluid[i] - *q).length() < reach && b > a {
                    assert!(fp.contains(&(b as u32)), "{i} {j}");
                    let (ga, gb) = (group_of(a).unwrap(), group_of(b).unwrap());
                    assert!(gb == ga || gb == ga + 1, "groups {ga} {gb}");
                }
            }
            for (j, q) in ghosts.iter().enumerate() {
                if (fluid[i] - *q).length() < reach {
                    assert!(gp.contains(&(cluster_of(&c.ghosts, j) as u32)), "{i} g{j}");
                }
            }
        }
        // Every cluster in exactly one group, in order.
        let grouped: Vec<usize> = (0..c.groups()).flat_map(|g| c.group_clusters(g)).collect();
        assert_eq!(grouped, (0..c.fluid.len()).collect::<Vec<_>>());
        // Compact clusters: far fewer lanes than an all-pairs list would have.
        let pairs: usize = (0..c.fluid.len()).map(|a| c.partners(a).0.len()).sum();
        assert!(pairs * CLUSTER * CLUSTER < 3 * 50 * fluid.len(), "{pairs}");
    }
}
