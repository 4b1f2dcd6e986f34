//! Pair sums in 16 f32 lanes over the cluster pairs of [`ClusterPairs`]: four particles of a
//! cluster against four of a partner per kernel call (lane 4m + n: member m of the own
//! cluster, member n of the partner), for the pair passes of `scheme.pair_kernels: Lanes`.
//!
//! A pass supplies its pair law ([`PairLaw`]: what a lane adds to each of its `N` sums) and
//! gets, for every fluid particle, its sums over every neighbour (fluid and ghosts) in f64.
//! The state stays f64; the lanes read it packed per cluster in f32 ([`Packed`]), positions
//! relative to the cluster's anchor, so that a separation keeps the precision of an f64 one
//! to ~10⁻⁷ of a spacing.
//!
//! Each fluid pair is evaluated once (the half lists of [`ClusterPairs`]): the law gives a
//! lane's terms for both particles, the own cluster's kept in the lanes, the partner's
//! folded from 16 lanes to 8 and added to the partner's f32 sums (eight lanes per sum, two
//! per member, added up in f64 at the end: [`by_slot`]). A cluster's sums so
//! receive terms from the tasks of its own strip group and of the group before; those two
//! never run at once and always in the same order (the grid's `column_schedule` over the
//! groups), and each task walks its clusters and their partners in list order, so every sum
//! is added up in one fixed order: the result is the same on any thread count.
//!
//! The driver is compiled three times, for AVX-512, for AVX2 + FMA and portably, and the
//! fastest the CPU has runs ([`LaneTarget::detect`]). Rust never fuses a multiply and an add
//! on its own, so the three perform the same IEEE operations in every lane and give the same
//! bits (tested): a run does not depend on the machine's vector width.

use super::SharedSums;
use super::clusters::{CLUSTER, ClusterPairs, ClusterSet, NO_SLOT};
use super::column_schedule::ColumnSchedule;
use crate::kernel::QuinticKernel;
use crate::particles::FieldView;
use bevy_ecs::prelude::*;
use rayon::prelude::*;

/// Lanes of one kernel call: four particles against four.
pub const LANES: usize = CLUSTER * CLUSTER;

/// The instruction set the lanes are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LaneTarget {
    /// x86-64 with AVX-512 (F, DQ, VL): a lane array in one register.
    Avx512,
    /// x86-64 with AVX2 and FMA: two registers.
    Avx2,
    /// Whatever the build's target has.
    Portable,
}

impl LaneTarget {
    /// The widest the running CPU has.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let avx2 = std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma");
            if avx2
                && std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512vl")
            {
                return Self::Avx512;
            }
            if avx2 {
                return Self::Avx2;
            }
        }
        Self::Portable
    }

    /// Every target the running CPU can execute, widest first (for the tests).
    pub fn available() -> Vec<Self> {
        let best = Self::detect();
        [Self::Avx512, Self::Avx2, Self::Portable]
            .into_iter()
            .skip_while(|t| *t != best)
            .collect()
    }
}

/// Four particles' fields as the lanes read them: positions relative to the cluster's
/// anchor, velocities, and the sides of the rates' pair term (p/ρ², m/ρ).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(16))]
pub struct Packed {
    x: [f32; CLUSTER],
    z: [f32; CLUSTER],
    u: [f32; CLUSTER],
    w: [f32; CLUSTER],
    rho: [f32; CLUSTER],
    c: [f32; CLUSTER],
    pressure_term: [f32; CLUSTER],
    mass: [f32; CLUSTER],
    volume: [f32; CLUSTER],
}

/// A cluster's fields spread over the lanes: for the own cluster each member four times
/// (lane 4m + n: member m), for a partner its four members repeated (member n).
pub struct LaneFields {
    /// x relative to the cluster's anchor \[m\].
    pub x: [f32; LANES],
    /// z relative to the cluster's anchor \[m\].
    pub z: [f32; LANES],
    /// Velocity, x [m/s].
    pub u: [f32; LANES],
    /// Velocity, z [m/s].
    pub w: [f32; LANES],
    /// Density [kg/m³].
    pub rho: [f32; LANES],
    /// Sound speed [m/s].
    pub c: [f32; LANES],
    /// p/ρ², the pressure term of Eq. 6.
    pub pressure_term: [f32; LANES],
    /// Mass [kg/m].
    pub mass: [f32; LANES],
    /// m/ρ \[m²\].
    pub volume: [f32; LANES],
}

impl LaneFields {
    #[inline(always)]
    fn spread(p: &Packed, lane: impl Fn(usize) -> usize + Copy) -> Self {
        let f = |v: &[f32; CLUSTER]| std::array::from_fn(|l| v[lane(l)]);
        Self {
            x: f(&p.x),
            z: f(&p.z),
            u: f(&p.u),
            w: f(&p.w),
            rho: f(&p.rho),
            c: f(&p.c),
            pressure_term: f(&p.pressure_term),
            mass: f(&p.mass),
            volume: f(&p.volume),
        }
    }

    /// The own cluster: lane 4m + n holds member m.
    #[inline(always)]
    fn members(p: &Packed) -> Self {
        Self::spread(p, |l| l / CLUSTER)
    }

    /// A partner: lane 4m + n holds member n (one 128-bit broadcast per field).
    #[inline(always)]
    fn partners(p: &Packed) -> Self {
        Self::spread(p, |l| l % CLUSTER)
    }
}

/// One field of the own cluster's four members spread over the lanes as [`LaneFields`]
/// spreads them (lane 4m + n: member m), for a law's fields of its own
/// ([`ClusterPair`]).
#[inline(always)]
pub fn spread_members(v: &[f32; CLUSTER]) -> [f32; LANES] {
    std::array::from_fn(|l| v[l / CLUSTER])
}

/// One field of a partner's four members spread over the lanes (lane 4m + n: member n).
#[inline(always)]
pub fn spread_partners(v: &[f32; CLUSTER]) -> [f32; LANES] {
    std::array::from_fn(|l| v[l % CLUSTER])
}

/// The two clusters of a kernel call ([`PairLaw::add`]), for a law with fields of its own
/// beside [`LaneFields`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClusterPair {
    /// The own fluid cluster, an index of [`ClusterPairs::fluid`].
    pub own: usize,
    /// The cluster whose members fill the partner lanes.
    pub partner: Partner,
}

/// The partner cluster of a kernel call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Partner {
    /// Fluid cluster `b` of [`ClusterPairs::fluid`] (the own cluster itself included).
    Fluid(usize),
    /// Ghost cluster `b` of [`ClusterPairs::ghosts`].
    Ghost(usize),
}

/// The lanes' separations rᵢ − rⱼ and distances. Where a pair is outside the support or at
/// r = 0 (a particle against itself, padding) `inside` is false and r² stands in as the
/// support², so that every lane's arithmetic stays finite; a law zeroes those lanes' terms.
pub struct Separations {
    /// x of rᵢ − rⱼ \[m\].
    pub dx: [f32; LANES],
    /// z of rᵢ − rⱼ \[m\].
    pub dz: [f32; LANES],
    /// r² (the stand-in where not inside) \[m²\].
    pub r2: [f32; LANES],
    /// r = √r² \[m\].
    pub r: [f32; LANES],
    /// Within the support and not at r = 0 (`NeighbourGrid::in_support`'s test).
    pub inside: [bool; LANES],
}

impl Separations {
    #[inline(always)]
    fn of(dx: [f32; LANES], dz: [f32; LANES], support2: f32) -> Self {
        let r2: [f32; LANES] = std::array::from_fn(|l| dx[l] * dx[l] + dz[l] * dz[l]);
        let inside = std::array::from_fn(|l| r2[l] < support2 && r2[l] > 0.0);
        let r2 = std::array::from_fn(|l| if inside[l] { r2[l] } else { support2 });
        let r = std::array::from_fn(|l: usize| r2[l].sqrt());
        Self {
            dx,
            dz,
            r2,
            r,
            inside,
        }
    }
}

/// Which fields of [`LaneFields`] a law reads beside the positions: the pack fills only
/// those (it reads the store's f64 fields, often last written by the other core, and so
/// costs about its bytes; the count reads a quarter of the rates').
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reads {
    /// `u`, `w`.
    pub velocity: bool,
    /// `rho`, `c`, `pressure_term`.
    pub pressure: bool,
    /// `mass`, `volume`.
    pub mass: bool,
}

impl Reads {
    /// The positions only.
    pub const POSITIONS: Self = Self {
        velocity: false,
        pressure: false,
        mass: false,
    };
    /// Every field.
    pub const EVERYTHING: Self = Self {
        velocity: true,
        pressure: true,
        mass: true,
    };
}

/// What a pass sums in lanes: `N` sums per particle.
pub trait PairLaw<const N: usize>: Copy + Send + Sync {
    /// The fields [`PairLaw::add`] reads of `i` and `j` beside `x` and `z`; the others are
    /// NaN (finite on padding members). Every field unless a law says less.
    const READS: Reads = Reads::EVERYTHING;

    /// Adds what the pairs of the lanes contribute: to `own` the own cluster's members'
    /// terms (`i`), and, when `MUTUAL`, to `theirs` the partner's (`j`; then `s` are the
    /// separations rᵢ − rⱼ as for `own`). A lane not `inside` must add zero; written without
    /// branches (`MUTUAL` is a constant), the loop vectorises. `pair` names the two clusters,
    /// for a law with per-cluster fields of its own (packed by its pass in the clusters'
    /// order, [`ClusterPairs::fluid`] and [`ClusterPairs::ghosts`]); the others ignore it.
    #[allow(clippy::too_many_arguments)]
    fn add<const MUTUAL: bool>(
        &self,
        pair: ClusterPair,
        i: &LaneFields,
        j: &LaneFields,
        s: &Separations,
        own: &mut LaneSums<N>,
        theirs: &mut LaneSums<N>,
    );
}

/// `N` sums in each of the 16 lanes.
pub type LaneSums<const N: usize> = [[f32; LANES]; N];

/// Lanes of a cluster's sums: a pair's 16 lanes for the partner folded in half.
const FOLDED: usize = LANES / 2;

/// A fluid cluster's `N` sums in eight lanes, what [`PairLanes::sum`] gives: lane q holds
/// terms for member q mod 4, which [`by_slot`] adds up in f64.
pub type ClusterSums<const N: usize> = [[f32; FOLDED]; N];

/// The lanes' instruction set, the clusters packed for the running pass, its sums and the
/// groups' schedule, shared by the passes in lanes (no allocation once grown; one buffer of
/// sums for all, as large as the pass with the most needs): present when
/// `scheme.pair_kernels: Lanes`.
#[derive(Resource, Debug)]
pub struct PairLanes {
    target: LaneTarget,
    fluid: Vec<Packed>,
    ghosts: Vec<Packed>,
    /// The running pass's sums, `N` rows per fluid cluster.
    sums: Vec<[f32; FOLDED]>,
    /// Rows per cluster of the last pass's sums.
    rows: usize,
    /// Passes summed so far.
    passes: u64,
    schedule: ColumnSchedule,
}

impl PairLanes {
    /// Lanes compiled for `target`, nothing packed yet. Panics if the running CPU lacks
    /// `target`'s instructions (see [`LaneTarget::available`]): running them would be
    /// undefined behaviour.
    pub fn new(target: LaneTarget) -> Self {
        assert!(
            LaneTarget::available().contains(&target),
            "this CPU has no {target:?} instructions"
        );
        Self {
            target,
            fluid: Vec::new(),
            ghosts: Vec::new(),
            sums: Vec::new(),
            rows: 0,
            passes: 0,
            schedule: ColumnSchedule::new(0),
        }
    }

    /// Packs both sets of `clusters` from the fields now, then sums `law` over every pair
    /// of every fluid cluster: one entry per fluid cluster, valid until the next pass
    /// ([`ClusterPairs::position_of_slot`] maps a store slot to its member, [`by_slot`]
    /// reads them).
    pub fn sum<L: PairLaw<N>, const N: usize>(
        &mut self,
        clusters: &ClusterPairs,
        fluid: &FieldView<'_>,
        ghosts: &FieldView<'_>,
        law: L,
    ) -> &[ClusterSums<N>] {
        pack(&clusters.fluid, fluid, L::READS, &mut self.fluid);
        pack(&clusters.ghosts, ghosts, L::READS, &mut self.ghosts);
        self.sums.clear();
        self.sums.resize(clusters.fluid.len() * N, [0.0; FOLDED]);
        (self.rows, self.passes) = (N, self.passes + 1);
        let (out, _) = self.sums.as_chunks_mut::<N>();
        let support = crate::math::wide(clusters.support);
        let pass = Pass {
            support2: (support * support) as f32,
            clusters,
            fluid: &self.fluid,
            ghosts: &self.ghosts,
            law,
        };
        if self.schedule.columns() != clusters.groups() {
            self.schedule.resize(clusters.groups());
        }
        let target = self.target;
        let sums = SharedSums(out.as_mut_ptr());
        // SAFETY (of the tasks' access through `sums`): group g's task touches the entries
        // of groups g and g + 1 only (`ClusterPairs::group_clusters`), and the schedule never
        // runs two tasks less than three groups apart at once.
        self.schedule.run(|g| pass.run(target, g, &sums));
        self.sums.as_chunks::<N>().0
    }

    /// Passes summed so far: a system that reads a pass's sums later, with
    /// [`Self::last_sums`], checks that no other pass ran in between.
    pub fn passes(&self) -> u64 {
        self.passes
    }

    /// The last pass's sums, as [`Self::sum`] returned them (it had `N` sums per cluster).
    pub fn last_sums<const N: usize>(&self) -> &[ClusterSums<N>] {
        assert_eq!(
            self.rows, N,
            "the last pass had {} sums per cluster",
            self.rows
        );
        self.sums.as_chunks::<N>().0
    }
}

/// A cluster's padding member: far from every real particle (so outside every support of
/// one), massless. Two padding members of different clusters may come within a support of
/// each other; what they add goes to padding's own sums, which nobody reads.
const PAD_OFFSET: f32 = 1.0e3;

/// Packs every cluster of `set` from `view`: the positions and the fields of `reads`.
fn pack(set: &ClusterSet, view: &FieldView<'_>, reads: Reads, out: &mut Vec<Packed>) {
    out.resize(set.len(), Packed::default());
    out.par_iter_mut()
        .enumerate()
        .with_min_len(64)
        .for_each(|(a, p)| {
            let anchor = set.anchor[a];
            for (m, &slot) in set.members(a).iter().enumerate() {
                if slot == NO_SLOT {
                    (p.x[m], p.z[m]) = (PAD_OFFSET, PAD_OFFSET);
                    (p.u[m], p.w[m], p.c[m], p.rho[m]) = (0.0, 0.0, 0.0, 1.0);
                    (p.pressure_term[m], p.mass[m], p.volume[m]) = (0.0, 0.0, 0.0);
                    continue;
                }
                let k = slot as usize;
                let r = view.pos[k] - anchor;
                (p.x[m], p.z[m]) = (r.x as f32, r.y as f32);
                // A field the law does not read is NaN, so that a law that reads one it did
                // not declare fails its tests instead of reading an earlier pass's value.
                let nan = f32::NAN;
                (p.u[m], p.w[m]) = if reads.velocity {
                    (view.vel[k].x as f32, view.vel[k].y as f32)
                } else {
                    (nan, nan)
                };
                (p.rho[m], p.c[m], p.pressure_term[m]) = if reads.pressure {
                    let rho = view.rho[k];
                    let pressure_term = view.pressure[k] / (rho * rho);
                    (rho as f32, view.sound_speed[k] as f32, pressure_term as f32)
                } else {
                    (nan, nan, nan)
                };
                (p.mass[m], p.volume[m]) = if reads.mass {
                    let (mass, rho) = (view.mass[k], view.rho[k]);
                    (mass as f32, (mass / rho) as f32)
                } else {
                    (nan, nan)
                };
            }
        });
}

/// Writes each store slot's entry of `sums` (per cluster, as [`PairLanes::sum`] leaves
/// them) into `out` (slot order) through `f(slot, sums)`.
pub fn by_slot<T: Send, const N: usize>(
    clusters: &ClusterPairs,
    sums: &[ClusterSums<N>],
    out: &mut [T],
    f: impl Fn(usize, [f64; N]) -> T + Sync,
) {
    for_each_slot(clusters, sums, out.par_iter_mut(), |slot, s, o| {
        *o = f(slot, s)
    });
}

/// Calls `f(slot, sums, item)` for each store slot with its entry of `sums` and the slot's
/// item of `out` (one item per slot, in slot order: several outputs zipped, written in one
/// pass).
pub fn for_each_slot<O: Send, const N: usize>(
    clusters: &ClusterPairs,
    sums: &[ClusterSums<N>],
    out: impl IndexedParallelIterator<Item = O>,
    f: impl Fn(usize, [f64; N], O) + Sync,
) {
    assert_eq!(
        out.len(),
        clusters.position_of_slot.len(),
        "the clusters were built for another store"
    );
    out.zip(clusters.position_of_slot.par_iter())
        .enumerate()
        .with_min_len(512)
        .for_each(|(slot, (o, &k))| {
            let (a, n) = (k as usize / CLUSTER, k as usize % CLUSTER);
            f(
                slot,
                std::array::from_fn(|s| sums[a][s][n] as f64 + sums[a][s][n + CLUSTER] as f64),
                o,
            );
        });
}

/// Adds a pair's lanes for the partner into its entry: lane 4m + n is member n's, and lanes q
/// and q + 8 fold into the entry's lane q.
///
/// Written out sum by sum, not looped: over a loop of the sums, LLVM vectorises across them
/// (one sum per vector lane, gathered) instead of across the lanes.
#[inline(always)]
fn fold_into<const N: usize>(entry: &mut ClusterSums<N>, lanes: &LaneSums<N>) {
    const { assert!(N <= 8, "fold_into writes out eight sums at most") };
    #[inline(always)]
    fn fold(total: &mut [f32; FOLDED], lanes: &[f32; LANES]) {
        for q in 0..FOLDED {
            total[q] += lanes[q] + lanes[q + FOLDED];
        }
    }
    macro_rules! sum {
        ($($k:literal)*) => {$(
            if $k < N {
                fold(&mut entry[$k], &lanes[$k]);
            }
        )*};
    }
    sum!(0 1 2 3 4 5 6 7);
}

/// The quintic kernel (`kernel.rs`) in f32, for the pair laws: W and W′ at a distance r from
/// the clamped terms (3 − q)₊, (2 − q)₊, (1 − q)₊ at q = r/h, their fifth and fourth powers
/// weighted 1, −6, 15, with the kernel's constants narrowed once.
#[derive(Clone, Copy, Debug)]
pub struct LaneKernel {
    inv_h: f32,
    /// σ, W's normalisation.
    sigma: f32,
    /// −5σ/h, W′'s normalisation.
    derivative_scale: f32,
}

impl LaneKernel {
    /// `kernel` in f32.
    pub fn of(kernel: &QuinticKernel) -> Self {
        let h = crate::math::wide(kernel.h());
        Self {
            inv_h: (1.0 / h) as f32,
            sigma: kernel.normalisation() as f32,
            derivative_scale: (-5.0 * crate::math::wide(kernel.normalisation()) / h) as f32,
        }
    }

    #[inline(always)]
    fn terms(&self, r: f32) -> [f32; 3] {
        let q = r * self.inv_h;
        [(3.0 - q).max(0.0), (2.0 - q).max(0.0), (1.0 - q).max(0.0)]
    }

    /// W(r).
    #[inline(always)]
    pub fn value(&self, r: f32) -> f32 {
        let pow5 = |t: f32| {
            let t2 = t * t;
            t2 * t2 * t
        };
        let [t3, t2, t1] = self.terms(r);
        self.sigma * (pow5(t3) - 6.0 * pow5(t2) + 15.0 * pow5(t1))
    }

    /// W′(r).
    #[inline(always)]
    pub fn derivative(&self, r: f32) -> f32 {
        let pow4 = |t: f32| {
            let t2 = t * t;
            t2 * t2
        };
        let [t3, t2, t1] = self.terms(r);
        self.derivative_scale * (pow4(t3) - 6.0 * pow4(t2) + 15.0 * pow4(t1))
    }
}

/// One pass's inputs.
#[derive(Clone, Copy)]
struct Pass<'a, L> {
    support2: f32,
    clusters: &'a ClusterPairs,
    fluid: &'a [Packed],
    ghosts: &'a [Packed],
    law: L,
}

impl<L> Pass<'_, L> {
    /// The terms of the pairs of schedule group `g`'s clusters, added to `sums`, on
    /// `target`.
    fn run<const N: usize>(self, target: LaneTarget, g: usize, sums: &SharedSums<ClusterSums<N>>)
    where
        L: PairLaw<N>,
    {
        match target {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `LaneTarget::detect` found these features on the running CPU.
            LaneTarget::Avx512 => unsafe { self.run_avx512(g, sums) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            LaneTarget::Avx2 => unsafe { self.run_avx2(g, sums) },
            _ => self.run_lanes(g, sums),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
    unsafe fn run_avx512<const N: usize>(self, g: usize, sums: &SharedSums<ClusterSums<N>>)
    where
        L: PairLaw<N>,
    {
        self.run_lanes(g, sums)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_avx2<const N: usize>(self, g: usize, sums: &SharedSums<ClusterSums<N>>)
    where
        L: PairLaw<N>,
    {
        self.run_lanes(g, sums)
    }

    /// The separations of the lanes of `i` against `j`, whose anchor is `offset` from `i`'s.
    #[inline(always)]
    fn separations(
        &self,
        i: &LaneFields,
        j: &LaneFields,
        offset: crate::math::Point,
    ) -> Separations {
        let (ox, oz) = (offset.x as f32, offset.y as f32);
        let dx = std::array::from_fn(|l| (i.x[l] - j.x[l]) + ox);
        let dz = std::array::from_fn(|l| (i.z[l] - j.z[l]) + oz);
        Separations::of(dx, dz, self.support2)
    }

    /// The driver itself, inlined into each target's function.
    #[inline(always)]
    fn run_lanes<const N: usize>(self, g: usize, sums: &SharedSums<ClusterSums<N>>)
    where
        L: PairLaw<N>,
    {
        // What a pass without a partner's share leaves untouched.
        let mut none = [[0.0_f32; LANES]; N];
        for a in self.clusters.group_clusters(g) {
            let (fluid_partners, ghost_partners) = self.clusters.partners(a);
            let anchor = self.clusters.fluid.anchor[a];
            let i = LaneFields::members(&self.fluid[a]);
            let mut own = [[0.0_f32; LANES]; N];
            // The cluster against itself: both members of a pair are its own, every lane
            // one side of a pair.
            let itself = LaneFields::partners(&self.fluid[a]);
            let s = self.separations(&i, &itself, Default::default());
            let pair = |partner| ClusterPair { own: a, partner };
            let law = &self.law;
            law.add::<false>(
                pair(Partner::Fluid(a)),
                &i,
                &itself,
                &s,
                &mut own,
                &mut none,
            );
            for &b in fluid_partners {
                let b = b as usize;
                let j = LaneFields::partners(&self.fluid[b]);
                let s = self.separations(&i, &j, anchor - self.clusters.fluid.anchor[b]);
                let mut theirs = [[0.0_f32; LANES]; N];
                law.add::<true>(pair(Partner::Fluid(b)), &i, &j, &s, &mut own, &mut theirs);
                // SAFETY: b is in this task's group or the next (see `PairLanes::sum`), and
                // no other reference to its entry is alive.
                let entry = unsafe { sums.get(b) };
                fold_into(entry, &theirs);
            }
            for &b in ghost_partners {
                let b = b as usize;
                let j = LaneFields::partners(&self.ghosts[b]);
                let s = self.separations(&i, &j, anchor - self.clusters.ghosts.anchor[b]);
                law.add::<false>(pair(Partner::Ghost(b)), &i, &j, &s, &mut own, &mut none);
            }
            // SAFETY: a is in this task's group.
            let cluster = unsafe { sums.get(a) };
            // The own lanes hold member m's terms in lanes 4m .. 4m + 4: into the entry's
            // lanes m and m + 4, two each.
            for (total, lanes) in cluster.iter_mut().zip(&own) {
                for (q, t) in total.iter_mut().enumerate() {
                    let (m, n) = (q % CLUSTER, q / CLUSTER);
                    *t += lanes[CLUSTER * m + n] + lanes[CLUSTER * m + n + 2];
                }
            }
        }
    }
}
