//! The rates' pair laws in f32 lanes (`scheme.pair_kernels: Lanes`, the driver
//! `src/neighbours/lanes.rs`): the paper's (Eqs. 6–9) and Zhang, Hu & Adams's Riemann-solver
//! form (`systems/riemann_solver.rs`), the same terms as the reference loop's
//! [`super::PairTerm::of`], each pair once for both particles.

use super::Viscosity;
use crate::fluid::Fluid;
use crate::neighbours::ClusterPairs;
use crate::neighbours::clusters::{CLUSTER, ClusterSet, NO_SLOT};
use crate::neighbours::lanes::{
    ClusterPair, LANES, LaneFields, LaneKernel, LaneSums, PairLaw, Partner, Separations,
    spread_members, spread_partners,
};
use crate::particles::{FieldView, GhostParticles, Phase};
use crate::prelude::*;
use crate::systems::riemann_solver::{RiemannContinuity, RiemannSolver, SurfacePairs};
use crate::tank::BodyForceField;
use rayon::prelude::*;

/// Monaghan's Πᵢⱼ (Eqs. 8–9) in a lane: −αh min(uᵢⱼ·rᵢⱼ, 0)(cᵢ + cⱼ)/((r² + θh²)(ρᵢ + ρⱼ)),
/// zero for receding pairs without a branch.
#[derive(Clone, Copy)]
struct LanePi {
    /// −αh (Π's numerator factor).
    alpha_h: f32,
    theta_h2: f32,
}

impl LanePi {
    fn new(fluid: &Fluid, viscosity: &Viscosity) -> Self {
        let h = wide(fluid.kernel.h());
        Self {
            alpha_h: (-wide(viscosity.alpha) * h) as f32,
            theta_h2: (wide(viscosity.theta) * h * h) as f32,
        }
    }

    /// Πᵢⱼ of lane `l`, with `dot` = uᵢⱼ·rᵢⱼ.
    #[inline(always)]
    fn at(&self, i: &LaneFields, j: &LaneFields, l: usize, dot: f32, r2: f32) -> f32 {
        self.alpha_h * dot.min(0.0) * (i.c[l] + j.c[l])
            / ((r2 + self.theta_h2) * (i.rho[l] + j.rho[l]))
    }
}

/// Adds lane `l`'s pair force `force` (the momentum factor times rᵢⱼ, before the masses)
/// and continuity factors to the sums: −mⱼ `force` and (mⱼ/ρⱼ) `continuity_i` to i's, and,
/// when `MUTUAL`, +mᵢ `force` and (mᵢ/ρᵢ) `continuity_j` to j's.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn add_rates<const MUTUAL: bool>(
    l: usize,
    i: &LaneFields,
    j: &LaneFields,
    (fx, fz): (f32, f32),
    (continuity_i, continuity_j): (f32, f32),
    own: &mut LaneSums<3>,
    theirs: &mut LaneSums<3>,
) {
    own[0][l] -= fx * j.mass[l];
    own[1][l] -= fz * j.mass[l];
    own[2][l] += j.volume[l] * continuity_i;
    if MUTUAL {
        theirs[0][l] += fx * i.mass[l];
        theirs[1][l] += fz * i.mass[l];
        theirs[2][l] += i.volume[l] * continuity_j;
    }
}

/// Lane `l`'s W′(r)/r (∇ᵢWᵢⱼ = rᵢⱼ W′(r)/r; zero outside the support) and uᵢⱼ·rᵢⱼ, what
/// both rates' laws start from.
#[inline(always)]
fn gradient_and_dot(
    kernel: &LaneKernel,
    i: &LaneFields,
    j: &LaneFields,
    s: &Separations,
    l: usize,
) -> (f32, f32) {
    let gradient = if s.inside[l] {
        kernel.derivative(s.r[l]) / s.r[l]
    } else {
        0.0
    };
    let (du, dw) = (i.u[l] - j.u[l], i.w[l] - j.w[l]);
    (gradient, du * s.dx[l] + dw * s.dz[l])
}

/// The paper's pair term of [`super::PairTerm::of`] (without the Riemann solver).
#[derive(Clone, Copy)]
pub(super) struct RatesLaw {
    kernel: LaneKernel,
    pi: LanePi,
}

impl RatesLaw {
    pub(super) fn new(fluid: &Fluid, viscosity: &Viscosity) -> Self {
        Self {
            kernel: LaneKernel::of(&fluid.kernel),
            pi: LanePi::new(fluid, viscosity),
        }
    }
}

impl PairLaw<3> for RatesLaw {
    /// Duᵢ/Dt (x, z) and Σⱼ (mⱼ/ρⱼ) uᵢⱼ·∇ᵢWᵢⱼ: −mⱼ (pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ) ∇ᵢWᵢⱼ and
    /// (mⱼ/ρⱼ) uᵢⱼ·∇ᵢWᵢⱼ per lane; for j the same with mᵢ, ∇ⱼWⱼᵢ = −∇ᵢWᵢⱼ and uⱼᵢ = −uᵢⱼ.
    #[inline(always)]
    fn add<const MUTUAL: bool>(
        &self,
        _: ClusterPair,
        i: &LaneFields,
        j: &LaneFields,
        s: &Separations,
        own: &mut LaneSums<3>,
        theirs: &mut LaneSums<3>,
    ) {
        for l in 0..LANES {
            let (dx, dz, r2) = (s.dx[l], s.dz[l], s.r2[l]);
            let (gradient, dot) = gradient_and_dot(&self.kernel, i, j, s, l);
            let pi = self.pi.at(i, j, l, dot, r2);
            let momentum = gradient * (i.pressure_term[l] + j.pressure_term[l] + pi);
            let (fx, fz, continuity) = (dx * momentum, dz * momentum, gradient * dot);
            let continuity = (continuity, continuity);
            add_rates::<MUTUAL>(l, i, j, (fx, fz), continuity, own, theirs);
        }
    }
}

/// What the continuity's pressure jump of a pair is taken against, for the four members of
/// a cluster (padding: zero): the member itself, or for a wall ghost under
/// [`RiemannContinuity::Dynamic`] its source (as the reference loop's `JumpReference`).
#[derive(Clone, Copy, Debug, Default, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C)]
pub(super) struct JumpSide {
    /// The member's position less its reference's, x (zero but for a ghost under
    /// [`RiemannContinuity::Dynamic`]) \[m\].
    dx: [f32; CLUSTER],
    /// The same, z \[m\].
    dz: [f32; CLUSTER],
    /// The reference's pressure \[Pa\].
    pressure: [f32; CLUSTER],
    /// Half the body force at the reference, x (zero unless `Dynamic`) [m/s²].
    half_fx: [f32; CLUSTER],
    /// The same, z [m/s²].
    half_fz: [f32; CLUSTER],
    /// 1 where the member's pairs take the density dissipation, 0 where not (a free-surface
    /// particle under [`SurfacePairs::NoJump`], a ghost as its source, padding).
    weight: [f32; CLUSTER],
}

/// One member's entry of [`JumpSide`].
struct Jump {
    d: Vec2,
    pressure: Real,
    half_force: Vec2,
    weight: bool,
}

impl JumpSide {
    /// Fills `out` (one entry per cluster of `set`) from `jump(slot)`.
    fn pack(set: &ClusterSet, out: &mut [JumpSide], jump: impl Fn(usize) -> Jump + Sync) {
        assert_eq!(out.len(), set.len());
        out.par_iter_mut()
            .enumerate()
            .with_min_len(64)
            .for_each(|(a, side)| {
                *side = JumpSide::default();
                for (m, &slot) in set.members(a).iter().enumerate() {
                    if slot == NO_SLOT {
                        continue;
                    }
                    let j = jump(slot as usize);
                    (side.dx[m], side.dz[m]) = (j.d.x as f32, j.d.y as f32);
                    side.pressure[m] = j.pressure as f32;
                    (side.half_fx[m], side.half_fz[m]) =
                        (j.half_force.x as f32, j.half_force.y as f32);
                    side.weight[m] = if j.weight { 1.0 } else { 0.0 };
                }
            });
    }

    /// Both sets of `clusters`' entries for `solver` under the body force `body_force` now.
    pub(super) fn pack_both(
        clusters: &ClusterPairs,
        solver: &RiemannSolver,
        body_force: &BodyForceField,
        fluid: &FieldView<'_>,
        phase: &[Phase],
        ghosts: &GhostParticles,
        (fluid_out, ghost_out): (&mut [JumpSide], &mut [JumpSide]),
    ) {
        let dynamic = solver.continuity == RiemannContinuity::Dynamic;
        let plain_at_surface = solver.surface_pairs == SurfacePairs::NoJump;
        let weight = |k: usize| !(plain_at_surface && phase[k] == Phase::FreeSurface);
        // f is affine in the position (the Coriolis term left out), so the midpoint's
        // f·rᵢⱼ is the two ends' mean: ½(fᵢ + fⱼ)·rᵢⱼ.
        let half_force = |k: usize| {
            if dynamic {
                body_force.at(fluid.pos[k], Vec2::ZERO) * 0.5
            } else {
                Vec2::ZERO
            }
        };
        Self::pack(&clusters.fluid, fluid_out, |k| Jump {
            d: Vec2::ZERO,
            pressure: fluid.pressure[k],
            half_force: half_force(k),
            weight: weight(k),
        });
        Self::pack(&clusters.ghosts, ghost_out, |g| {
            let s = ghosts.source[g] as usize;
            if dynamic {
                Jump {
                    d: narrow2(ghosts.pos[g] - fluid.pos[s]),
                    pressure: fluid.pressure[s],
                    half_force: half_force(s),
                    weight: weight(s),
                }
            } else {
                Jump {
                    d: Vec2::ZERO,
                    pressure: ghosts.pressure[g],
                    half_force: Vec2::ZERO,
                    weight: weight(s),
                }
            }
        });
    }
}

/// Zhang, Hu & Adams's pair term of [`super::PairTerm::of`] with the Riemann solver: P*
/// with the limiter in the momentum equation, u*'s normal part in the continuity equation
/// with its pressure jump against the pair's [`JumpSide`].
#[derive(Clone, Copy)]
pub(super) struct RiemannLaw<'a> {
    kernel: LaneKernel,
    pi: LanePi,
    /// η of the limiter.
    limiter: f32,
    /// 1 where u* carries its pressure jump, 0 for [`RiemannContinuity::Plain`].
    jumps: f32,
    fluid: &'a [JumpSide],
    ghosts: &'a [JumpSide],
}

impl<'a> RiemannLaw<'a> {
    pub(super) fn new(
        fluid: &Fluid,
        viscosity: &Viscosity,
        solver: &RiemannSolver,
        (fluid_jumps, ghost_jumps): (&'a [JumpSide], &'a [JumpSide]),
    ) -> Self {
        Self {
            kernel: LaneKernel::of(&fluid.kernel),
            pi: LanePi::new(fluid, viscosity),
            limiter: solver.limiter as f32,
            jumps: if solver.continuity == RiemannContinuity::Plain {
                0.0
            } else {
                1.0
            },
            fluid: fluid_jumps,
            ghosts: ghost_jumps,
        }
    }
}

impl PairLaw<3> for RiemannLaw<'_> {
    /// Duᵢ/Dt (x, z) and Σⱼ (mⱼ/ρⱼ) 2(U_L − U*) eᵢⱼ·∇ᵢWᵢⱼ per lane: −mⱼ (2P*/(ρᵢρⱼ) + Πᵢⱼ)
    /// ∇ᵢWᵢⱼ and (mⱼ/ρⱼ) (uᵢⱼ·∇ᵢWᵢⱼ − 2 U_jump eᵢⱼ·∇ᵢWᵢⱼ); for j the same with mᵢ, the
    /// momentum term reversed and the jump's sign (seen from j the jump is reversed).
    #[inline(always)]
    fn add<const MUTUAL: bool>(
        &self,
        pair: ClusterPair,
        i: &LaneFields,
        j: &LaneFields,
        s: &Separations,
        own: &mut LaneSums<3>,
        theirs: &mut LaneSums<3>,
    ) {
        let ji = &self.fluid[pair.own];
        let jj = match pair.partner {
            Partner::Fluid(b) => &self.fluid[b],
            Partner::Ghost(b) => &self.ghosts[b],
        };
        let (pressure_i, half_fx_i, half_fz_i, weight_i) = (
            spread_members(&ji.pressure),
            spread_members(&ji.half_fx),
            spread_members(&ji.half_fz),
            spread_members(&ji.weight),
        );
        let (ref_dx, ref_dz, pressure_j, half_fx_j, half_fz_j, weight_j) = (
            spread_partners(&jj.dx),
            spread_partners(&jj.dz),
            spread_partners(&jj.pressure),
            spread_partners(&jj.half_fx),
            spread_partners(&jj.half_fz),
            spread_partners(&jj.weight),
        );
        for l in 0..LANES {
            let (dx, dz, r2, r) = (s.dx[l], s.dz[l], s.r2[l], s.r[l]);
            let (gradient, dot) = gradient_and_dot(&self.kernel, i, j, s, l);
            let (rho_i, rho_j) = (i.rho[l], j.rho[l]);
            let (rho_bar, c_bar) = (0.5 * (rho_i + rho_j), 0.5 * (i.c[l] + j.c[l]));
            // Along eᵢⱼ = −rᵢⱼ/r: U_L − U_R = −uᵢⱼ·rᵢⱼ/r and eᵢⱼ·∇ᵢWᵢⱼ = −r W′(r)/r.
            let approach = -dot / r;
            let beta = (self.limiter * approach.max(0.0)).min(c_bar);
            let (p_i, p_j) = (
                i.pressure_term[l] * rho_i * rho_i,
                j.pressure_term[l] * rho_j * rho_j,
            );
            let p_star = 0.5 * (p_i + p_j) + 0.5 * beta * rho_bar * approach;
            let pi = self.pi.at(i, j, l, dot, r2);
            let momentum = gradient * (2.0 * p_star / (rho_i * rho_j) + pi);
            // The jump pᵢ − p_ref − ρ̄ ½(fᵢ + f_ref)·(rᵢ − r_ref), rᵢ − r_ref = rᵢⱼ plus the
            // partner's offset from its reference; 2 U_jump eᵢⱼ·∇ᵢWᵢⱼ = jump (−r ∇W/r)/(ρ̄c̄).
            // A pair of two padding members has c̄ = 0: the floor keeps its zero terms finite.
            let (rx, rz) = (dx + ref_dx[l], dz + ref_dz[l]);
            let hydrostatic =
                rho_bar * ((half_fx_i[l] + half_fx_j[l]) * rx + (half_fz_i[l] + half_fz_j[l]) * rz);
            let jump = weight_i[l] * weight_j[l] * (pressure_i[l] - pressure_j[l] - hydrostatic);
            let impedance = (rho_bar * c_bar).max(f32::MIN_POSITIVE);
            let dissipation = self.jumps * jump * (-r * gradient) / impedance;
            let continuity = gradient * dot;
            let (fx, fz) = (dx * momentum, dz * momentum);
            let continuity = (continuity - dissipation, continuity + dissipation);
            add_rates::<MUTUAL>(l, i, j, (fx, fz), continuity, own, theirs);
        }
    }
}
