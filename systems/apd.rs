//! Artificial particle displacement (APD, Shadloo et al. 2011) in the interior, paper Eq. 10:
//!
//! δrᵢ = β Σⱼ (rᵢⱼ / rᵢⱼ³) r₀ᵢ² u_c Δt,  r₀ᵢ = Σⱼ rᵢⱼ / Nᵢ (mean neighbour distance),
//!
//! with the velocity scale u_c either the global maximum speed (Eq. 10 as first published)
//! or the paper's local velocity variance, Eq. 11:
//!
//! δuᵢ = Σⱼ (uᵢ − uⱼ)Wᵢⱼ / Σⱼ Wᵢⱼ,  u_c = |δuᵢ|,
//!
//! which keeps the volume constant over long runs where the global one makes it grow. The
//! displacement moves the particle only (no state is re-interpolated), and acts on interior
//! particles only, as in the paper, whose free-surface layer has VXSPH instead (see
//! `surface: Tangent` below). Velocities are relative to the tank, so u_max is
//! Galilean-invariant under the sway.
//!
//! Not in the paper: each displacement is capped at `max_shift` (5 % of Δx by default).
//! Where a splash crowds particles, the 1/r² sum and the local u_c (metres per second there)
//! give displacements near half a spacing per step with β = 1; uncapped, they overlap
//! particles and a coarse Case 1 run blew up at its first wall impact.
//!
//! Not in the paper either, and opt-in (`surface: Tangent`): the free-surface layer is shifted
//! too, along the surface only (Lind et al. 2012): its displacement loses the component along
//! the layer's normal nᵢ = −Σⱼ Vⱼ∇ᵢWᵢⱼ / |…| (the gradient of the fluid's concentration), so
//! the layer is ordered without being pushed out of the fluid, where its truncated
//! neighbourhood makes Σ rᵢⱼ/rᵢⱼ³ point outward. A layer move that would leave the tank is
//! not made.
//!
//! Two systems: [`apd_sums`] walks the pairs, [`apd_shift`] moves the particles in
//! `StepSet::Shifting`. Where the sums are taken is a scene choice ([`ShiftingPass`]; the
//! paper does not order VXSPH and APD): by default in a pass of their own just before the
//! shift, after VXSPH, so that Eq. 11 reads the smoothed velocities; or, with
//! `pass: WithFreeSurface`, in `StepSet::FreeSurface` in place of the detection's count, from
//! the corrected state before VXSPH, since the count Nᵢ is one of these sums: the step then
//! walks its pairs once fewer (docs/notes/performance-journal.md).

use crate::clock::SimClock;
use crate::neighbours::lanes::{
    ClusterPair, LANES, LaneFields, LaneKernel, LaneSums, PairLanes, PairLaw, Reads, Separations,
    for_each_slot,
};
use crate::neighbours::{ClusterPairs, NeighbourGrid};
use crate::particles::{ParticleShifts, ParticleStore, Phase, SlotScratch};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};
use crate::systems::free_surface::{
    FreeSurfaceDetection, NeighbourCountProvided, classify_free_surface, count_neighbours,
};
use crate::tank::Tank;
use rayon::prelude::*;

/// Artificial particle displacement in the interior (and optionally along the surface),
/// `scheme.shifting` (Eqs. 10–11); `None` for none.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shifting {
    /// Which velocity scales the displacement.
    pub velocity: ApdVelocity,
    /// β of Eq. 10 (0.01–0.05 with the global speed; the local form needs none, so 1).
    pub beta: f64,
    /// Largest displacement per step, as a fraction of Δx (not in the paper: a safety bound
    /// against the 1/r² term where neighbours crowd; 0 for none).
    #[serde(default = "default_max_shift")]
    pub max_shift: f64,
    /// Which pair pass takes the sums of Eqs. 10 and 11, and so which velocities Eq. 11 reads
    /// (the paper does not say in which order VXSPH and APD act).
    #[serde(default)]
    pub pass: ShiftingPass,
    /// Whether the free-surface layer is shifted too, along the surface (not in the paper).
    #[serde(default)]
    pub surface: SurfaceShifting,
}

/// Whether APD moves the free-surface layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum SurfaceShifting {
    /// Not moved: the paper's, VXSPH acts there instead.
    #[default]
    Fixed,
    /// Moved along the surface only: Eq. 10's displacement less its component along the
    /// layer's normal (Lind et al. 2012).
    Tangent,
}

fn default_max_shift() -> f64 {
    0.05
}

/// The APD velocity coefficient of Eq. 10.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
pub enum ApdVelocity {
    /// The paper's local velocity variance u_c = |Σ(uᵢ − uⱼ)Wᵢⱼ / ΣWᵢⱼ| (Eq. 11).
    Local,
    /// The global maximum speed u_max over the fluid (Eq. 10 as first published).
    Global,
}

/// Where APD's pair sums are taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum ShiftingPass {
    /// A pass of their own after VXSPH: the local velocity variance (Eq. 11) reads the
    /// velocities VXSPH has just smoothed in the free-surface layer (with `vxsph.update:
    /// Advection` VXSPH has changed nothing yet: its moves come after APD's).
    #[default]
    AfterVxsph,
    /// The free-surface count's pass, on the corrected state before VXSPH: both corrections
    /// then read the same state, and the step walks its pairs once fewer (the count is one
    /// of APD's sums). With the global speed (Eq. 10) the results are those of `AfterVxsph`
    /// to the last bit; with the local one, Eq. 11 reads the velocities before VXSPH.
    WithFreeSurface,
}

impl SceneBlock for Shifting {
    const NAME: &'static str = "shifting";
    const SECTION: Section = Section::Scheme;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        if self.surface == SurfaceShifting::Tangent && scene.get::<FreeSurfaceDetection>().is_none()
        {
            findings.warn(
                Self::path("surface"),
                "Tangent moves the free-surface layer, but scheme.free_surface is None: no layer \
                 is detected, so only the interior is shifted",
            );
        }
        if !(self.beta.is_finite() && self.beta >= 0.0) {
            findings.error(
                Self::path("beta"),
                format!("must be zero or positive, got {}", self.beta),
            );
        }
        if !(self.max_shift.is_finite() && (0.0..=1.0).contains(&self.max_shift)) {
            findings.error(
                Self::path("max_shift"),
                format!(
                    "must be in [0, 1] (a fraction of Δx), got {}",
                    self.max_shift
                ),
            );
        }
    }

    fn plugin(&self, scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(ApdPlugin {
            velocity: self.velocity,
            beta: self.beta as Real,
            max_shift: (self.max_shift * scene.fluid.spacing) as Real,
            pass: self.pass,
            surface: self.surface,
        }))
    }
}

/// APD shifting.
pub struct ApdPlugin {
    /// Local (Eq. 11) or global velocity scale.
    pub velocity: ApdVelocity,
    /// β.
    pub beta: Real,
    /// Largest displacement per step \[m\]; 0 for no cap.
    pub max_shift: Real,
    /// Where the pair sums are taken: their own pass after VXSPH, or the free-surface count's.
    pub pass: ShiftingPass,
    /// Whether the free-surface layer is shifted too.
    pub surface: SurfaceShifting,
}

/// Parameters, and each slot's shift factors from the last [`apd_sums`].
#[derive(Resource, Debug)]
pub struct Apd {
    /// Local or global velocity scale.
    pub velocity: ApdVelocity,
    /// β.
    pub beta: Real,
    /// Largest displacement per step \[m\]; 0 for no cap.
    pub max_shift: Real,
    /// Whether the free-surface layer is shifted too.
    pub surface: SurfaceShifting,
    factors: Vec<ShiftFactors>,
    /// With the lanes and the sums in a pass of their own, the [`PairLanes`] pass (its
    /// number) whose sums [`apd_shift`] reads the factors from, instead of `factors` (24
    /// bytes per particle fewer: no pass runs in between).
    lanes_pass: Option<u64>,
    /// With [`SurfaceShifting::Tangent`], −Σⱼ Vⱼ∇ᵢWᵢⱼ of each free-surface slot (others
    /// unset), taken from the state the sums saw; empty otherwise.
    normals: Vec<Vec2>,
}

/// One particle's sums over its neighbours: Σⱼ rᵢⱼ/rᵢⱼ³, Σⱼ (uᵢ − uⱼ)Wᵢⱼ, Σⱼ rᵢⱼ, Σⱼ Wᵢⱼ and
/// Nᵢ (the W sums for the local coefficient only); a single pair's terms in the same form.
/// Nᵢ is a `Real` (exact for any neighbour count), so that the sums are plain words in the
/// passes' shared scratch.
#[derive(Clone, Copy, Debug, Default, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C)]
struct ApdSum {
    push: Vec2,
    du: Vec2,
    dist: Real,
    w: Real,
    count: Real,
}

/// What the shift of Eq. 10 needs from a particle's sums, kept from [`apd_sums`] to
/// [`apd_shift`] (the reference loop's per-slot sums live in the shared scratch, which VXSPH
/// may use in between; the lanes' go from their clusters' sums straight to these): Σⱼ
/// rᵢⱼ/rᵢⱼ³, and r₀ᵢ² times the local u_c of Eq. 11 (r₀ᵢ² alone with the global velocity
/// scale, which is known only after VXSPH). Both zero for a particle without
/// neighbours.
#[derive(Clone, Copy, Debug, Default)]
struct ShiftFactors {
    push: Vec2,
    weight: Real,
}

impl ShiftFactors {
    #[inline]
    fn of(s: &ApdSum, local: bool) -> Self {
        if s.count == 0.0 {
            return Self::default();
        }
        let r0 = s.dist / s.count;
        let r0_squared = r0 * r0;
        let weight = if local {
            let u_c = if s.w > 0.0 {
                (s.du / s.w).length()
            } else {
                0.0
            };
            r0_squared * u_c
        } else {
            r0_squared
        };
        Self {
            push: s.push,
            weight,
        }
    }
}

impl ApdSum {
    /// A slot's sums as [`ApdLaw`] gives them from the lanes.
    #[inline]
    fn of_lanes([px, pz, ux, uz, dist, w, count]: [f64; 7]) -> Self {
        Self {
            push: Vec2::new(px as Real, pz as Real),
            du: Vec2::new(ux as Real, uz as Real),
            dist: dist as Real,
            w: w as Real,
            count: count as Real,
        }
    }

    /// The terms of the pair (i, j) for particle i; `kernel` for the local coefficient.
    #[inline(always)]
    fn pair(
        v_i: Vec2,
        v_j: Vec2,
        r_ij: Vec2,
        r: Real,
        kernel: Option<&crate::kernel::QuinticKernel>,
    ) -> Self {
        let w = kernel.map_or(0.0, |k| k.value(r));
        Self {
            push: r_ij / (r * r * r),
            du: (v_i - v_j) * w,
            dist: r,
            w,
            count: 1.0,
        }
    }

    #[inline(always)]
    fn add(&mut self, t: &Self) {
        self.push += t.push;
        self.du += t.du;
        self.dist += t.dist;
        self.w += t.w;
        self.count += t.count;
    }

    /// Adds the pair's terms for the other particle, j: the antisymmetric ones negated.
    #[inline(always)]
    fn add_mirrored(&mut self, t: &Self) {
        self.push -= t.push;
        self.du -= t.du;
        self.dist += t.dist;
        self.w += t.w;
        self.count += t.count;
    }
}

/// [`ApdSum::pair`] in f32 lanes (`scheme.pair_kernels: Lanes`, `src/neighbours/lanes.rs`):
/// Σ rᵢⱼ/r³, Σ (uᵢ − uⱼ)W, Σ r, Σ W and the count, over the pairs inside the support.
#[derive(Clone, Copy)]
struct ApdLaw {
    kernel: LaneKernel,
    /// With the local coefficient: without it there are no W sums, as in the reference.
    local: bool,
}

impl ApdLaw {
    fn new(kernel: &crate::kernel::QuinticKernel, local: bool) -> Self {
        Self {
            kernel: LaneKernel::of(kernel),
            local,
        }
    }
}

impl PairLaw<7> for ApdLaw {
    const READS: Reads = Reads {
        velocity: true,
        ..Reads::POSITIONS
    };

    /// Per lane, for i: rᵢⱼ/r³, (uᵢ − uⱼ)W, r, W and 1; for j the antisymmetric two negated.
    #[inline(always)]
    fn add<const MUTUAL: bool>(
        &self,
        _: ClusterPair,
        i: &LaneFields,
        j: &LaneFields,
        s: &Separations,
        own: &mut LaneSums<7>,
        theirs: &mut LaneSums<7>,
    ) {
        for l in 0..LANES {
            let (dx, dz, r) = (s.dx[l], s.dz[l], s.r[l]);
            let on = if s.inside[l] { 1.0 } else { 0.0 };
            let w = if self.local {
                on * self.kernel.value(r)
            } else {
                0.0
            };
            // Floored so that a particle a round-off away from its own ghost (r³ below
            // f32's range) stays finite, as in f64; the shift cap bounds it.
            let inverse_cube = on / (r * r * r).max(f32::MIN_POSITIVE);
            let terms = [
                dx * inverse_cube,
                dz * inverse_cube,
                (i.u[l] - j.u[l]) * w,
                (i.w[l] - j.w[l]) * w,
                on * r,
                w,
                on,
            ];
            for (k, t) in terms.into_iter().enumerate() {
                own[k][l] += t;
                if MUTUAL {
                    theirs[k][l] += if k < 4 { -t } else { t };
                }
            }
        }
    }
}

impl Plugin for ApdPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(Apd {
            velocity: self.velocity,
            beta: self.beta,
            max_shift: self.max_shift,
            surface: self.surface,
            factors: Vec::new(),
            lanes_pass: None,
            normals: Vec::new(),
        });
        // A shift is a jump beyond the motion with the velocity: the kept neighbour lists
        // must allow for the largest (uncapped: any, so rebuild every step).
        let mut grid = sim.world.resource_mut::<NeighbourGrid>();
        grid.jump_margin = if self.max_shift > 0.0 {
            grid.jump_margin.max(self.max_shift)
        } else {
            Real::INFINITY
        };
        match self.pass {
            ShiftingPass::AfterVxsph => {
                sim.add_systems(
                    Step,
                    (apd_sums, apd_shift).chain().in_set(StepSet::Shifting),
                );
            }
            ShiftingPass::WithFreeSurface => {
                sim.insert_resource(NeighbourCountProvided);
                sim.add_systems(
                    Step,
                    apd_sums
                        .after(count_neighbours)
                        .before(classify_free_surface)
                        .in_set(StepSet::FreeSurface),
                );
                sim.add_systems(Step, apd_shift.in_set(StepSet::Shifting));
                // The layer is known only once the count is classified; same state.
                if self.surface == SurfaceShifting::Tangent {
                    sim.add_systems(
                        Step,
                        apd_surface_normals
                            .after(classify_free_surface)
                            .in_set(StepSet::FreeSurface),
                    );
                }
            }
        }
    }
}

/// The pair sums of Eqs. 10 and 11 from the current positions and velocities (before the
/// shift), kept as each slot's shift factors. Taken in the free-surface count's pass
/// (`pass: WithFreeSurface`), they also give the neighbour count, which is their `count`:
/// the same pairs inside the support.
#[allow(clippy::too_many_arguments)]
pub fn apd_sums(
    mut store: ResMut<ParticleStore>,
    neighbourhood: Neighbourhood,
    count_provided: Option<Res<NeighbourCountProvided>>,
    mut params: ResMut<Apd>,
    mut scratch: ResMut<SlotScratch>,
    lanes: Option<(ResMut<PairLanes>, Res<ClusterPairs>)>,
) {
    let Neighbourhood {
        grid,
        ghosts,
        fluid,
    } = &neighbourhood;
    let kernel = fluid.kernel;
    let local = params.velocity == ApdVelocity::Local;
    // The neighbour counts too, where these sums stand in for the free-surface count's.
    let counting = count_provided.is_some();
    let n = store.len();
    let (view, out) = store.split();
    let view = view.trimmed();
    let ghost_view = ghosts.fields().trimmed();
    params.lanes_pass = None;
    match lanes {
        Some((mut lanes, clusters)) if !counting => {
            // `scheme.pair_kernels: Lanes`, in a pass of their own: the sums stay in the
            // lanes until the shift, the next system, reads them (no per-slot sums in the
            // scratch, no factors kept: 80 bytes per particle less at the peak).
            lanes.sum(&clusters, &view, &ghost_view, ApdLaw::new(&kernel, local));
            params.lanes_pass = Some(lanes.passes());
            params.factors = Vec::new();
        }
        lanes => {
            params.factors.resize(n, ShiftFactors::default());
            // One pass over the sums: the shift factors and the counts.
            let finish = |s: &ApdSum, (factors, count): (&mut ShiftFactors, &mut u16)| {
                *factors = ShiftFactors::of(s, local);
                if counting {
                    *count = s.count as u16;
                }
            };
            let outputs = params
                .factors
                .par_iter_mut()
                .zip(out.neighbour_count.par_iter_mut());
            if let Some((mut lanes, clusters)) = lanes {
                // `scheme.pair_kernels: Lanes` in the free-surface count's pass: each
                // slot's sums, read from its cluster's lanes, go straight to its shift
                // factors and its count.
                let law = ApdLaw::new(&kernel, local);
                let lane_sums = lanes.sum(&clusters, &view, &ghost_view, law);
                for_each_slot(&clusters, lane_sums, outputs, |_, s, slot| {
                    finish(&ApdSum::of_lanes(s), slot)
                });
            } else {
                let sums = scratch.slice::<ApdSum>(n);
                sums.fill(ApdSum::default());
                // Every sum of Eq. 10 and Eq. 11 is symmetric (Σr, N, ΣW) or antisymmetric
                // (Σrᵢⱼ/r³, Σ(uᵢ − uⱼ)W) in the pair: each fluid pair is evaluated once, for
                // both particles.
                grid.for_each_pair(
                    view.pos,
                    ghost_view.pos,
                    sums,
                    move |s_i, s_j, i, j, r_ij, r| {
                        let kernel = local.then_some(&kernel);
                        let t = ApdSum::pair(view.vel[i], view.vel[j], r_ij, r, kernel);
                        s_i.add(&t);
                        s_j.add_mirrored(&t);
                    },
                    move |s_i, i, j, r_ij, r| {
                        let kernel = local.then_some(&kernel);
                        let t = ApdSum::pair(view.vel[i], ghost_view.vel[j], r_ij, r, kernel);
                        s_i.add(&t);
                    },
                );
                outputs
                    .zip(sums.par_iter())
                    .with_min_len(512)
                    .for_each(|(slot, s)| finish(s, slot));
            }
        }
    }
    // In their own pass the layer is known: its normals from the same state as the sums.
    if params.surface == SurfaceShifting::Tangent && !counting {
        surface_normals(&store, &neighbourhood, &mut params.normals);
    }
}

/// Computes every interior particle's displacement from [`apd_sums`] (and, with
/// [`SurfaceShifting::Tangent`], the free-surface layer's along the surface) and moves it;
/// the displacements are added to [`ParticleShifts`] (moves after the step's last pair pass).
pub fn apd_shift(
    mut store: ResMut<ParticleStore>,
    clock: Res<SimClock>,
    tank: Res<Tank>,
    params: Res<Apd>,
    mut shifts: ResMut<ParticleShifts>,
    lanes: Option<(Res<PairLanes>, Res<ClusterPairs>)>,
) {
    let scale = params.beta * clock.dt as Real;
    // The factors hold r₀ᵢ² u_c with the local scale; the global one multiplies them here.
    let u_scale = match params.velocity {
        ApdVelocity::Global => store
            .vel
            .par_iter()
            .map(|v| v.length())
            .reduce(|| 0.0, Real::max),
        ApdVelocity::Local => 1.0,
    };
    let local = params.velocity == ApdVelocity::Local;
    let tangent = params.surface == SurfaceShifting::Tangent;
    let normals = &params.normals;
    let cap = params.max_shift;
    shifts.by_slot.resize(store.len(), Vec2::ZERO);
    let ParticleStore { pos, phase, .. } = &mut *store;
    let tank = &*tank;
    let shift_one = |i: usize, f: &ShiftFactors, (p, moved): (&mut Point, &mut Vec2)| {
        let surface = match phase[i] {
            Phase::Interior => false,
            Phase::FreeSurface if tangent => true,
            _ => return,
        };
        if f.weight == 0.0 {
            return;
        }
        // δrᵢ = Σⱼ rᵢⱼ/rᵢⱼ³ · r₀ᵢ² u_c β Δt (Eq. 10); a zero weight moves nothing.
        let mut shift = f.push * (f.weight * u_scale * scale);
        if surface {
            let n = normals[i];
            let n_squared = n.length_squared();
            if n_squared == 0.0 {
                return;
            }
            shift -= n * (shift.dot(n) / n_squared);
        }
        let length = shift.length();
        let shift = if cap > 0.0 && length > cap {
            shift * (cap / length)
        } else {
            shift
        };
        let to = *p + wide2(shift);
        // The walls' reflection has run; the interior has the ghosts' push, the layer's
        // tangent may point into a wall.
        if surface && !tank.contains(to) {
            return;
        }
        *p = to;
        *moved += shift;
    };
    let slots = pos.par_iter_mut().zip(shifts.by_slot.par_iter_mut());
    match (params.lanes_pass, lanes) {
        (Some(pass), Some((lanes, clusters))) => {
            assert_eq!(
                lanes.passes(),
                pass,
                "a pass in lanes ran between APD's sums and its shift, whose sums it replaced"
            );
            for_each_slot(&clusters, lanes.last_sums::<7>(), slots, |i, s, slot| {
                shift_one(i, &ShiftFactors::of(&ApdSum::of_lanes(s), local), slot)
            });
        }
        _ => slots
            .zip(params.factors.par_iter())
            .enumerate()
            .with_min_len(512)
            .for_each(|(i, (slot, f))| shift_one(i, f, slot)),
    }
}

/// The free-surface layer's normals for [`SurfaceShifting::Tangent`] when the sums are taken
/// in the free-surface count's pass, before the layer is classified: run right after the
/// classification, on the same state.
pub fn apd_surface_normals(
    store: Res<ParticleStore>,
    neighbourhood: Neighbourhood,
    mut params: ResMut<Apd>,
) {
    surface_normals(&store, &neighbourhood, &mut params.normals);
}

/// −Σⱼ Vⱼ∇ᵢWᵢⱼ (Vⱼ = mⱼ/ρⱼ, fluid and ghosts) of every free-surface particle, the outward
/// normal of the layer up to its length, into `normals` (sized to the store; other slots
/// zero). Only the layer's neighbourhoods are walked.
fn surface_normals(store: &ParticleStore, neighbourhood: &Neighbourhood, normals: &mut Vec<Vec2>) {
    let Neighbourhood {
        grid,
        ghosts,
        fluid,
    } = neighbourhood;
    let kernel = fluid.kernel;
    let view = store.fields();
    let ghost_view = ghosts.fields();
    normals.resize(store.len(), Vec2::ZERO);
    normals
        .par_iter_mut()
        .zip(store.phase.par_iter())
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, (out, phase))| {
            if *phase != Phase::FreeSurface {
                *out = Vec2::ZERO;
                return;
            }
            let mut sum = Vec2::ZERO;
            grid.for_each_neighbour(i, view.pos[i], &view, &ghost_view, |nb, j, r_ij, r| {
                sum -= kernel.gradient(r_ij, r) * (nb.mass[j] / nb.rho[j]);
            });
            *out = sum;
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud::{self, in_first_step};

    const SPACING: f64 = 0.05;
    const MAX_SHIFT: f64 = 0.002;

    /// The snapshots around APD in the first step of the perturbed test cloud, with `surface`.
    fn around_apd(surface: &str, max_shift: f64) -> (Vec<test_cloud::Snapshot>, Simulation) {
        around_apd_with(surface, max_shift, &[])
    }

    /// [`around_apd`] with `overrides` besides.
    fn around_apd_with(
        surface: &str,
        max_shift: f64,
        overrides: &[&str],
    ) -> (Vec<test_cloud::Snapshot>, Simulation) {
        let shifting = format!(
            "scheme.shifting=Some((velocity: Local, beta: 1.0, max_shift: {}, surface: {surface}))",
            max_shift / SPACING
        );
        let mut all = vec![shifting.as_str()];
        all.extend_from_slice(overrides);
        let scene = test_cloud::scene(&all);
        let mut sim = Simulation::from_scene(&scene);
        test_cloud::perturb(&mut sim, 0.2, 0.3, 0.0);
        test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Step,
                (
                    in_first_step.before(apd_sums),
                    in_first_step.after(apd_shift),
                )
                    .in_set(StepSet::Shifting),
            );
        })
    }

    /// Eq. 10's displacement of particle `i` with Eq. 11's coefficient, uncapped, and
    /// −Σⱼ Vⱼ∇ᵢWᵢⱼ, both summed over every fluid particle and ghost of the snapshot.
    fn brute_force(
        snapshot: &test_cloud::Snapshot,
        kernel: QuinticKernel,
        dt: f64,
        i: usize,
    ) -> (Point, Point) {
        let (s, ghosts) = (&snapshot.store, &snapshot.ghosts);
        let support = wide(kernel.support());
        let neighbours = (0..s.pos.len())
            .filter(|&j| j != i)
            .map(|j| (s.pos[j], s.vel[j], s.rho[j], s.mass[j]))
            .chain(
                (0..ghosts.len())
                    .map(|g| (ghosts.pos[g], ghosts.vel[g], ghosts.rho[g], ghosts.mass[g])),
            );
        let (mut push, mut du, mut w_sum, mut dist, mut n) =
            (Point::ZERO, Point::ZERO, 0.0, 0.0, 0.0);
        let mut normal = Point::ZERO;
        for (p, v, rho, m) in neighbours {
            let r_ij = s.pos[i] - p;
            let r = r_ij.length();
            if r >= support {
                continue;
            }
            let w = wide(kernel.value(r as Real));
            push += r_ij / (r * r * r);
            du += wide2(s.vel[i] - v) * w;
            w_sum += w;
            dist += r;
            n += 1.0;
            normal -= r_ij / r * wide(kernel.derivative(r as Real) * m / rho);
        }
        // Eq. 11: u_c = |Σ(uᵢ − uⱼ)W / ΣW|; Eq. 10: δr = β Σ rᵢⱼ/r³ · r₀² u_c Δt.
        let r0 = dist / n;
        (push * (r0 * r0 * (du / w_sum).length() * dt), normal)
    }

    fn capped(shift: Point, cap: f64) -> (Point, bool) {
        if shift.length() > cap {
            (shift * (cap / shift.length()), true)
        } else {
            (shift, false)
        }
    }

    #[test]
    fn the_shift_is_eq_10_with_eq_11s_coefficient_summed_over_every_pair() {
        interior_shifts_match(&[], 1e-9);
    }

    /// With `scheme.pair_kernels: Lanes` the sums are f32's: equal to its precision (a few
    /// 10⁻⁶ of the move here, where the interior's Σ rᵢⱼ/r³ cancels terms larger than
    /// itself), not to 1e-9.
    #[test]
    fn the_shift_in_lanes_is_eq_10_to_f32_precision() {
        let lanes = ["scheme.pair_kernels=Lanes"];
        interior_shifts_match(&lanes, 1e-5);
        let tight = std::panic::catch_unwind(|| interior_shifts_match(&lanes, 1e-9));
        assert!(
            tight.is_err(),
            "the lanes agree to 1e-9: are they in lanes at all?"
        );
    }

    /// Every interior particle moved by Eq. 10 as [`brute_force`] sums it, capped, to
    /// `tolerance` of its move; the layer not moved.
    fn interior_shifts_match(overrides: &[&str], tolerance: f64) {
        let (snapshots, sim) = around_apd_with("Fixed", MAX_SHIFT, overrides);
        let kernel = sim.world.resource::<crate::fluid::Fluid>().kernel;
        let dt = sim.clock().dt;
        let (s, shifted) = (&snapshots[0].store, &snapshots[1].store.pos);
        let (mut capped_count, mut free, mut surface) = (0, 0, 0);
        for (i, after) in shifted.iter().enumerate() {
            let moved = *after - s.pos[i];
            if s.phase[i] != Phase::Interior {
                assert_eq!(moved, Point::ZERO, "surface particle {i}");
                surface += 1;
                continue;
            }
            let (exact, was_capped) =
                capped(brute_force(&snapshots[0], kernel, dt, i).0, MAX_SHIFT);
            if was_capped {
                capped_count += 1;
            } else {
                free += 1;
            }
            assert!(
                (moved - exact).length() < tolerance * exact.length() + 1e-15,
                "particle {i}: moved {moved} against {exact}"
            );
        }
        assert!(
            capped_count > 0 && free > 0 && surface > 0,
            "{capped_count} {free} {surface}"
        );
    }

    #[test]
    fn the_tangent_option_moves_the_surface_layer_along_the_surface_only() {
        // A smaller cap than the interior test's: the layer's tangential moves are smaller.
        let cap = MAX_SHIFT / 8.0;
        let (snapshots, sim) = around_apd("Tangent", cap);
        let kernel = sim.world.resource::<crate::fluid::Fluid>().kernel;
        let dt = sim.clock().dt;
        let (s, shifted) = (&snapshots[0].store, &snapshots[1].store.pos);
        let (mut surface, mut surface_capped) = (0, 0);
        for (i, after) in shifted.iter().enumerate() {
            let moved = *after - s.pos[i];
            let (shift, normal) = brute_force(&snapshots[0], kernel, dt, i);
            let exact = match s.phase[i] {
                Phase::Interior => capped(shift, cap).0,
                Phase::FreeSurface => {
                    surface += 1;
                    let n = normal.normalize();
                    // Projected first, then capped.
                    let (along, was_capped) = capped(shift - n * shift.dot(n), cap);
                    surface_capped += usize::from(was_capped);
                    assert!(
                        moved.dot(n).abs() < 1e-9 * moved.length() + 1e-15,
                        "particle {i} moved {moved} across the surface (normal {n})"
                    );
                    assert_ne!(moved, Point::ZERO, "surface particle {i} not moved");
                    along
                }
            };
            assert!(
                (moved - exact).length() < 1e-9 * exact.length() + 1e-15,
                "particle {i}: moved {moved} against {exact}"
            );
        }
        assert!(
            surface > 20 && surface_capped > 0 && surface_capped < surface,
            "{surface} surface particles, {surface_capped} capped"
        );
    }
}
