//! Continuity and momentum in one pair loop (they read the same neighbours):
//!
//! * momentum, paper Eq. 6 with the masses: Duᵢ/Dt = −Σⱼ mⱼ (pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ) ∇ᵢWᵢⱼ
//! * continuity, paper Eq. 7: Dρᵢ/Dt = ρᵢ Σⱼ (mⱼ/ρⱼ) (uᵢ − uⱼ)·∇ᵢWᵢⱼ
//! * Monaghan artificial viscosity, Eqs. 8–9: Πᵢⱼ = −α μᵢⱼ (cᵢ + cⱼ)/(ρᵢ + ρⱼ) when
//!   uᵢⱼ·rᵢⱼ < 0, with μᵢⱼ = h uᵢⱼ·rᵢⱼ / (rᵢⱼ² + θh²);
//! * with `scheme.laminar_viscosity`, Morris et al.'s laminar term
//!   (`systems/laminar_viscosity.rs`), from the same pairs and ∇ᵢWᵢⱼ;
//! * with `scheme.riemann_solver`, the pair's pressure and continuity velocity from a
//!   Riemann problem in place of the averages (`systems/riemann_solver.rs`, Zhang et al.
//!   2017): −2 Σⱼ mⱼ P*/(ρᵢρⱼ) ∇ᵢWᵢⱼ and 2ρᵢ Σⱼ (mⱼ/ρⱼ)(uᵢ − u*)·∇ᵢWᵢⱼ, Π still added
//!   where the scene has it.
//!
//! Each fluid pair is evaluated once for both particles (`NeighbourGrid::for_each_pair`);
//! with `scheme.pair_kernels: Lanes` the same law (the paper's or the Riemann solver's;
//! with the laminar term the reference loop) runs in f32 lanes, each pair once too
//! (`continuity_momentum/lanes.rs`, `systems/pair_kernels.rs`).
//! Neighbours are fluid particles and wall ghosts alike. Body forces are added afterwards, in
//! `EvalSet::Forces`.

use super::laminar_viscosity::{
    LaminarViscosity, ViscousWalls, pair_factor as laminar_pair_factor,
};
use super::riemann_solver::{RiemannContinuity, RiemannSolver, SurfacePairs};
use crate::fluid::Fluid;
use crate::neighbours::ClusterPairs;
use crate::neighbours::lanes::{PairLanes, by_slot};
use crate::particles::{ParticleStore, Phase, Rates, SlotScratch};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};
use crate::tank::BodyForceField;
use rayon::prelude::*;

mod lanes;

/// The pair loop of the right-hand side.
pub struct ContinuityMomentumPlugin {
    /// Artificial viscosity; `None` for none.
    pub viscosity: Option<ArtificialViscosity>,
}

/// Monaghan artificial viscosity Πᵢⱼ (paper Eqs. 8–9), `scheme.viscosity`; `None` for none.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtificialViscosity {
    /// α (paper: 0.06).
    pub alpha: f64,
    /// θ in the denominator r² + θh² (paper: 0.05).
    pub theta: f64,
}

impl SceneBlock for ArtificialViscosity {
    const NAME: &'static str = "viscosity";
    const SECTION: Section = Section::Scheme;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            findings.error(
                Self::path("alpha"),
                format!("must be zero or positive, got {}", self.alpha),
            );
        }
        if !(self.theta.is_finite() && self.theta > 0.0) {
            findings.error(
                Self::path("theta"),
                format!("must be positive, got {}", self.theta),
            );
        }
        // Artificial viscosity acts like ν = α h c₀ / 8 (Monaghan 2005); explicit limit
        // Δt ≤ 0.125 h²/ν.
        let (h, dt) = (scene.smoothing_length(), scene.scheme.time_step);
        let nu = self.alpha * h * scene.scheme.sound_speed / 8.0;
        if nu > 0.0 && dt > 0.125 * h * h / nu {
            findings.warn(
                "scheme.time_step",
                format!(
                    "Δt = {dt} s exceeds the viscous limit 0.125 h²/ν = {:.2e} s (ν = αhc₀/8)",
                    0.125 * h * h / nu
                ),
            );
        }
    }
}

/// Artificial-viscosity coefficients as a resource (α = 0 when the scene has none).
#[derive(Resource, Clone, Copy, Debug)]
pub struct Viscosity {
    /// α.
    pub alpha: Real,
    /// θ.
    pub theta: Real,
}

impl Plugin for ContinuityMomentumPlugin {
    fn build(&self, sim: &mut Simulation) {
        let v = self.viscosity.unwrap_or(ArtificialViscosity {
            alpha: 0.0,
            theta: 0.05,
        });
        sim.insert_resource(Viscosity {
            alpha: v.alpha as Real,
            theta: v.theta as Real,
        });
        sim.add_systems(Evaluation, continuity_momentum.in_set(EvalSet::Rates));
    }
}

/// What one pair contributes, for both of its particles: ∇ᵢWᵢⱼ, the momentum factor
/// pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ and the continuity factor uᵢⱼ·∇ᵢWᵢⱼ (with the Riemann solver
/// 2P*/(ρᵢρⱼ) + Πᵢⱼ, and per side 2(U_L − U*) eᵢⱼ·∇ᵢWᵢⱼ). Each particle weights them with
/// the other's mass and volume.
#[derive(Clone, Copy)]
struct PairTerm {
    grad: Vec2,
    momentum: Real,
    /// Particle i's continuity factor.
    continuity_i: Real,
    /// Particle j's (the same as i's without the Riemann solver's pressure jump).
    continuity_j: Real,
}

/// What one side of a pair contributes, packed per particle before the pair loop, with
/// its pressure term pᵢ/ρᵢ² and volume mᵢ/ρᵢ (two divisions per particle instead of per
/// pair): a neighbour's fields are then one array entry, one bounds check
/// (docs/notes/performance-journal.md, "Pair bodies by value").
#[derive(Clone, Copy, Debug, Default, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C)]
struct Side {
    vel: Vec2,
    rho: Real,
    c: Real,
    pressure_term: Real,
    mass: Real,
    volume: Real,
}

impl Side {
    #[inline(always)]
    fn of(view: &crate::particles::FieldView<'_>, k: usize) -> Self {
        let (rho, mass) = (view.rho[k], view.mass[k]);
        Self {
            vel: view.vel[k],
            rho,
            c: view.sound_speed[k],
            pressure_term: view.pressure[k] / (rho * rho),
            mass,
            volume: mass / rho,
        }
    }

    /// The pressure, from the packed pressure term.
    #[inline(always)]
    fn pressure(&self) -> Real {
        self.pressure_term * self.rho * self.rho
    }

    /// Packs every particle of `view` into `out`, one entry per particle.
    fn pack(view: &crate::particles::FieldView<'_>, out: &mut [Self]) {
        let view = view.trimmed();
        assert_eq!(out.len(), view.pos.len());
        out.par_iter_mut()
            .enumerate()
            .with_min_len(512)
            .for_each(|(k, side)| *side = Self::of(&view, k));
    }
}

/// The scheme's constants for [`PairTerm::of`].
#[derive(Clone, Copy)]
struct Constants {
    kernel: crate::kernel::QuinticKernel,
    h: Real,
    theta_h2: Real,
    alpha: Real,
    /// Read only by the Riemann-solver form.
    riemann: RiemannSolver,
    /// The body force at this instant, for the Riemann solver's dynamic pressure jump.
    body_force: BodyForceField,
}

impl Constants {
    fn new(
        fluid: &Fluid,
        viscosity: &Viscosity,
        riemann: Option<&RiemannSolver>,
        tank: &TankKinematics,
    ) -> Self {
        let kernel = fluid.kernel;
        Self {
            kernel,
            h: kernel.h(),
            theta_h2: viscosity.theta * kernel.h() * kernel.h(),
            alpha: viscosity.alpha,
            riemann: riemann.copied().unwrap_or(RiemannSolver {
                limiter: 0.0,
                continuity: RiemannContinuity::Plain,
                surface_pairs: SurfacePairs::Dissipate,
            }),
            body_force: tank.body_force_field(fluid.gravity),
        }
    }
}

/// What the Riemann solver's continuity takes its pressure jump against: the other
/// particle's pressure, rᵢ minus its position, and their midpoint (where the hydrostatic
/// part's body force is taken).
#[derive(Clone, Copy)]
struct JumpReference {
    pressure: Real,
    r: Vec2,
    mid: Point,
}

impl JumpReference {
    /// Particle `j` (pressure `p_j`) seen from particle `i` at `p_i`, rᵢ − rⱼ = `r_ij`.
    #[inline(always)]
    fn of(p_j: Real, p_i: Point, r_ij: Vec2) -> Self {
        Self {
            pressure: p_j,
            r: r_ij,
            mid: p_i - wide2(r_ij) * 0.5,
        }
    }
}

/// The momentum equation's pair term at one instant, exactly as [`continuity_momentum`]
/// sums it, for passes that need single pair forces (the wall loads, `wall_loads.rs`).
pub struct PairForces {
    k: Constants,
    riemann: bool,
}

impl PairForces {
    /// The pair law of the scheme's Π and Riemann solver under the tank's body force now.
    pub fn new(
        fluid: &Fluid,
        viscosity: &Viscosity,
        riemann: Option<&RiemannSolver>,
        tank: &TankKinematics,
    ) -> Self {
        Self {
            k: Constants::new(fluid, viscosity, riemann, tank),
            riemann: riemann.is_some(),
        }
    }

    /// The acceleration of particle `i` of `a` by particle `j` of `b` (fluid or ghost) at
    /// separation rᵢⱼ = rᵢ − rⱼ, r = |rᵢⱼ|: −mⱼ (pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ) ∇ᵢWᵢⱼ (with the
    /// Riemann solver −mⱼ (2P*/(ρᵢρⱼ) + Πᵢⱼ) ∇ᵢWᵢⱼ).
    pub fn acceleration(
        &self,
        a: &crate::particles::FieldView<'_>,
        i: usize,
        b: &crate::particles::FieldView<'_>,
        j: usize,
        r_ij: Vec2,
        r: Real,
    ) -> Vec2 {
        let (a, b) = (Side::of(a, i), Side::of(b, j));
        // Only the momentum term is read, which the density dissipation does not touch.
        let t = if self.riemann {
            PairTerm::of::<true>(&self.k, a, b, r_ij, r, None)
        } else {
            PairTerm::of::<false>(&self.k, a, b, r_ij, r, None)
        };
        -t.grad * (b.mass * t.momentum)
    }
}

impl PairTerm {
    /// The pair's terms, with the Riemann solver's P* and u* when `RIEMANN`; `jump`, what
    /// u*'s pressure jump is taken against (`None`: no jump), is read only there.
    #[inline(always)]
    fn of<const RIEMANN: bool>(
        k: &Constants,
        a: Side,
        b: Side,
        r_ij: Vec2,
        r: Real,
        jump: Option<JumpReference>,
    ) -> Self {
        // Π's denominator uses r² as computed, not r·r after the square root: the loop
        // runs at the latency of its longest chain (docs/notes/performance-journal.md).
        let r2 = r_ij.length_squared();
        let grad = k.kernel.gradient(r_ij, r);
        let u_ij = a.vel - b.vel;
        let dot = u_ij.dot(r_ij);
        // Πᵢⱼ = −α μᵢⱼ (cᵢ + cⱼ)/(ρᵢ + ρⱼ), μᵢⱼ = h uᵢⱼ·rᵢⱼ/(r² + θh²), one division; zero
        // for receding pairs through min(uᵢⱼ·rᵢⱼ, 0), without a branch: whether a pair
        // approaches is a coin toss in a moving flow, and a mispredicted branch costs more
        // than the division (docs/notes/performance-journal.md, "Pair bodies by value").
        let pi_ij =
            || -k.alpha * k.h * dot.min(0.0) * (a.c + b.c) / ((r2 + k.theta_h2) * (a.rho + b.rho));
        if RIEMANN {
            let (rho_bar, c_bar) = (0.5 * (a.rho + b.rho), 0.5 * (a.c + b.c));
            // One division for 1/r², 1/(ρ̄c̄) and 1/(ρᵢρⱼ), off the square root's chain: the
            // loop runs at the latency of its longest chain.
            let (impedance, rho_rho) = (rho_bar * c_bar, a.rho * b.rho);
            let inv = 1.0 / (r2 * impedance * rho_rho);
            let (inv_r2, inv_impedance, inv_rho_rho) = (
                inv * impedance * rho_rho,
                inv * r2 * rho_rho,
                inv * r2 * impedance,
            );
            // Along eᵢⱼ = −rᵢⱼ/r: U_L − U_R = −uᵢⱼ·rᵢⱼ/r, and eᵢⱼ·∇ᵢWᵢⱼ = −rᵢⱼ·∇ᵢWᵢⱼ/r ≥ 0.
            let approach = -dot * r * inv_r2;
            let grad_along = -r_ij.dot(grad) * r * inv_r2;
            let p_a = a.pressure();
            let s = &k.riemann;
            let p_star = s.interface_pressure(p_a, b.pressure(), rho_bar, c_bar, approach);
            let jump = jump.map_or(0.0, |j| {
                let body_force = || k.body_force.at(j.mid, Vec2::ZERO);
                s.pressure_jump(p_a, j.pressure, rho_bar, body_force, j.r)
            });
            // 2(U_L − U*) eᵢⱼ·∇ᵢWᵢⱼ = uᵢⱼ·∇ᵢWᵢⱼ ∓ 2 (jump velocity) eᵢⱼ·∇ᵢWᵢⱼ: seen from j the
            // left state is j's, the approach speed the same and the jump reversed.
            let dissipation = 2.0 * s.jump_velocity(jump, inv_impedance) * grad_along;
            let continuity = u_ij.dot(grad);
            // Π only where the scene keeps it (the low-dissipation scheme does not): its
            // division is the one the paper's loop cannot avoid.
            let pi_ij = if k.alpha > 0.0 { pi_ij() } else { 0.0 };
            Self {
                grad,
                momentum: 2.0 * p_star * inv_rho_rho + pi_ij,
                continuity_i: continuity - dissipation,
                continuity_j: continuity + dissipation,
            }
        } else {
            let continuity = u_ij.dot(grad);
            Self {
                grad,
                momentum: a.pressure_term + b.pressure_term + pi_ij(),
                continuity_i: continuity,
                continuity_j: continuity,
            }
        }
    }
}

/// Writes Duᵢ/Dt (without body forces) and Dρᵢ/Dt for every particle. Each fluid pair is
/// evaluated once, for both particles ([`NeighbourGrid::for_each_pair`]): the momentum term
/// is antisymmetric (∇ⱼWⱼᵢ = −∇ᵢWᵢⱼ) and the continuity term symmetric (the Riemann
/// solver's pressure jump, antisymmetric, aside).
#[allow(clippy::too_many_arguments)]
pub fn continuity_momentum(
    mut store: ResMut<ParticleStore>,
    neighbourhood: Neighbourhood,
    viscosity: Res<Viscosity>,
    laminar: Option<Res<LaminarViscosity>>,
    riemann: Option<Res<RiemannSolver>>,
    tank: Res<TankKinematics>,
    mut scratch: ResMut<SlotScratch>,
    pair_lanes: Option<(ResMut<PairLanes>, Res<ClusterPairs>)>,
) {
    let Neighbourhood {
        grid,
        ghosts,
        fluid,
    } = neighbourhood;
    // `scheme.pair_kernels: Lanes`: the paper's law or the Riemann solver's, without the
    // laminar term (the scene check warns).
    let pair_lanes = pair_lanes.filter(|_| laminar.is_none());
    if let Some((mut pair_lanes, clusters)) = pair_lanes {
        let (view, out) = store.split();
        let lane_sums = match riemann.as_deref() {
            None => {
                let law = lanes::RatesLaw::new(&fluid, &viscosity);
                pair_lanes.sum(&clusters, &view, &ghosts.fields(), law)
            }
            Some(solver) => {
                let jumps = scratch.parts::<(lanes::JumpSide, lanes::JumpSide)>((
                    clusters.fluid.len(),
                    clusters.ghosts.len(),
                ));
                let body_force = tank.body_force_field(fluid.gravity);
                lanes::JumpSide::pack_both(
                    &clusters,
                    solver,
                    &body_force,
                    &view,
                    out.phase,
                    &ghosts,
                    (&mut *jumps.0, &mut *jumps.1),
                );
                let law = lanes::RiemannLaw::new(&fluid, &viscosity, solver, (jumps.0, jumps.1));
                pair_lanes.sum(&clusters, &view, &ghosts.fields(), law)
            }
        };
        by_slot(
            &clusters,
            lane_sums,
            out.rates,
            |_, [ax, az, continuity]| Rates {
                acc: Vec2::new(ax as Real, az as Real),
                drho: continuity as Real,
            },
        );
        times_density(out.rates, view.rho);
        return;
    }
    let k = Constants::new(&fluid, &viscosity, riemann.as_deref(), &tank);
    // Both sets of packed sides, from the passes' shared scratch.
    let (fluid_sides, ghost_sides) = scratch.parts::<(Side, Side)>((store.len(), ghosts.len()));
    Side::pack(&store.fields(), fluid_sides);
    Side::pack(&ghosts.fields(), ghost_sides);
    let (fluid_sides, ghost_sides) = (&*fluid_sides, &*ghost_sides);
    // The pairs sum straight into the store's rates; `drho` holds the continuity sum
    // Σⱼ (mⱼ/ρⱼ) uᵢⱼ·∇ᵢWᵢⱼ (with the Riemann solver 2(U_L − U*) eᵢⱼ·∇ᵢWᵢⱼ in place of
    // uᵢⱼ·∇ᵢWᵢⱼ) until the factor ρᵢ below.
    let (view, out) = store.split();
    out.rates.fill(Rates::default());
    // Which particles the Riemann solver's density dissipation leaves out (the free-surface
    // particles, with `surface_pairs: NoJump`).
    let plain_at_surface = riemann
        .as_deref()
        .is_some_and(|r| r.surface_pairs == SurfacePairs::NoJump);
    let surface = SurfaceRule {
        phase: &*out.phase,
        plain_at_surface,
    };
    let sides = (fluid_sides, ghost_sides, &ghosts.source[..]);
    // The laminar term and the Riemann solver, where the scene has them, in the same pair
    // loop (they read the same pairs and their ∇ᵢWᵢⱼ); the loop is compiled for each
    // combination, without what the scene lacks.
    let laminar = laminar.map(|l| (l.nu, 0.01 * k.h * k.h, l.walls == ViscousWalls::NoSlip));
    let rates = out.rates;
    let (pos, ghost_pos) = (view.pos, &ghosts.pos[..]);
    match (laminar.is_some(), riemann.is_some()) {
        (false, false) => {
            pair_loop::<false, false>(&grid, pos, ghost_pos, rates, &k, sides, surface, None)
        }
        (true, false) => {
            pair_loop::<true, false>(&grid, pos, ghost_pos, rates, &k, sides, surface, laminar)
        }
        (false, true) => {
            pair_loop::<false, true>(&grid, pos, ghost_pos, rates, &k, sides, surface, None)
        }
        (true, true) => {
            pair_loop::<true, true>(&grid, pos, ghost_pos, rates, &k, sides, surface, laminar)
        }
    }
    times_density(rates, view.rho);
}

/// Dρᵢ/Dt = ρᵢ × the continuity sum (Eq. 7's factor ρᵢ, taken out of the pair sum).
fn times_density(rates: &mut [Rates], rho: &[Real]) {
    rates
        .par_iter_mut()
        .zip(rho.par_iter())
        .with_min_len(512)
        .for_each(|(rates, rho)| rates.drho *= rho);
}

/// The fluid sides, the ghost sides and each ghost's source slot.
type Sides<'a> = (&'a [Side], &'a [Side], &'a [u32]);

/// Where the Riemann solver's density dissipation acts: everywhere, or (`plain_at_surface`)
/// only in pairs without a free-surface particle (a ghost counts as its source).
#[derive(Clone, Copy)]
struct SurfaceRule<'a> {
    phase: &'a [Phase],
    plain_at_surface: bool,
}

impl SurfaceRule<'_> {
    /// Whether the pair of particles `i` and `j` takes the dissipation.
    #[inline(always)]
    fn dissipates(&self, i: usize, j: usize) -> bool {
        !(self.plain_at_surface
            && (self.phase[i] == Phase::FreeSurface || self.phase[j] == Phase::FreeSurface))
    }
}

/// Sums Eqs. 6–7 (with `RIEMANN` in the Riemann solver's form, its density dissipation
/// where `surface` says; with `LAMINAR` the laminar term of `laminar`: ν, η², no-slip walls)
/// over every listed pair into `rates`.
#[allow(clippy::too_many_arguments)]
fn pair_loop<const LAMINAR: bool, const RIEMANN: bool>(
    grid: &NeighbourGrid,
    pos: &[Point],
    ghost_pos: &[Point],
    rates: &mut [Rates],
    k: &Constants,
    (fluid_sides, ghost_sides, source): Sides<'_>,
    surface: SurfaceRule<'_>,
    laminar: Option<(Real, Real, bool)>,
) {
    let k = *k;
    let (nu, eta2, no_slip) = laminar.unwrap_or((0.0, 0.0, false));
    // The dynamic jump of a ghost's pair is its source's: the ghost's own pressure is the
    // hydrostatic continuation only where the wall condition makes it so.
    let against_source = k.riemann.continuity == RiemannContinuity::Dynamic;
    grid.for_each_pair(
        pos,
        ghost_pos,
        rates,
        move |s_i, s_j, i, j, r_ij, r| {
            let (a, b) = (fluid_sides[i], fluid_sides[j]);
            let jump = (RIEMANN && surface.dissipates(i, j))
                .then(|| JumpReference::of(b.pressure(), pos[i], r_ij));
            let t = PairTerm::of::<RIEMANN>(&k, a, b, r_ij, r, jump);
            s_i.acc -= t.grad * (b.mass * t.momentum);
            s_j.acc += t.grad * (a.mass * t.momentum);
            s_i.drho += b.volume * t.continuity_i;
            s_j.drho += a.volume * t.continuity_j;
            if LAMINAR {
                let f = laminar_pair_factor(nu, a.rho, b.rho, r_ij.dot(t.grad), r * r, eta2);
                let u_ij = a.vel - b.vel;
                s_i.acc += u_ij * (b.mass * f);
                s_j.acc -= u_ij * (a.mass * f);
            }
        },
        move |s_i, i, j, r_ij, r| {
            let (a, b) = (fluid_sides[i], ghost_sides[j]);
            let s = source[j] as usize;
            let jump = (RIEMANN && surface.dissipates(i, s)).then(|| {
                if against_source {
                    JumpReference::of(fluid_sides[s].pressure(), pos[i], narrow2(pos[i] - pos[s]))
                } else {
                    JumpReference::of(b.pressure(), pos[i], r_ij)
                }
            });
            let t = PairTerm::of::<RIEMANN>(&k, a, b, r_ij, r, jump);
            s_i.acc -= t.grad * (b.mass * t.momentum);
            s_i.drho += b.volume * t.continuity_i;
            if LAMINAR {
                let f = laminar_pair_factor(nu, a.rho, b.rho, r_ij.dot(t.grad), r * r, eta2);
                let u_g = if no_slip {
                    -fluid_sides[source[j] as usize].vel
                } else {
                    b.vel
                };
                s_i.acc += (a.vel - u_g) * (b.mass * f);
            }
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::FreeSlipWallsPlugin;
    use crate::systems::test_cloud::{self, Snapshot, in_first_evaluation};

    /// The rates right after this pass, on a displaced, moving, uneven cloud with a strong
    /// Π (α = 0.5, so that its share is well above round-off), with or without the walls,
    /// with the scheme `overrides` on top.
    fn rates(walls: bool, overrides: &[&str]) -> (Snapshot, Fluid, Viscosity) {
        let mut all = vec!["scheme.viscosity=Some((alpha: 0.5, theta: 0.05))"];
        all.extend(overrides);
        let scene = test_cloud::scene(&all);
        let mut sim = Simulation::from_scene_with(&scene, |set| {
            if !walls {
                set.disable::<FreeSlipWallsPlugin>();
            }
        });
        test_cloud::perturb(&mut sim, 0.2, 0.3, 0.5);
        let (mut snapshots, sim) = test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Evaluation,
                in_first_evaluation::<0>
                    .after(continuity_momentum)
                    .in_set(EvalSet::Rates),
            );
        });
        let fluid = *sim.world.resource::<Fluid>();
        let viscosity = *sim.world.resource::<Viscosity>();
        (snapshots.remove(0), fluid, viscosity)
    }

    /// Every other particle and every ghost of particle `i`: position, velocity, density,
    /// mass, pressure, sound speed, and the fluid particle it is (for a ghost: its source).
    fn everyone_but(
        s: &Snapshot,
        i: usize,
    ) -> impl Iterator<Item = (Point, Vec2, Real, Real, Real, Real, usize)> + '_ {
        let fluid = (0..s.store.pos.len())
            .filter(move |&j| j != i)
            .map(move |j| {
                (
                    s.store.pos[j],
                    s.store.vel[j],
                    s.store.rho[j],
                    s.store.mass[j],
                    s.store.pressure[j],
                    s.store.sound_speed[j],
                    j,
                )
            });
        let ghosts = (0..s.ghosts.pos.len()).map(move |g| {
            let (pos, vel, rho) = (s.ghosts.pos[g], s.ghosts.vel[g], s.ghosts.rho[g]);
            (
                pos,
                vel,
                rho,
                s.ghosts.mass[g],
                s.ghosts.pressure[g],
                s.ghosts.sound_speed[g],
                s.ghosts.source[g] as usize,
            )
        });
        fluid.chain(ghosts)
    }

    /// Monaghan's Πᵢⱼ as Eqs. 8–9 write it: only for approaching pairs.
    #[allow(clippy::too_many_arguments)]
    fn monaghan_pi(
        viscosity: &Viscosity,
        h: Real,
        u_ij: Vec2,
        r_ij: Vec2,
        c_i: Real,
        c_j: Real,
        rho_i: Real,
        rho_j: Real,
    ) -> Real {
        if u_ij.dot(r_ij) < 0.0 {
            let r2 = r_ij.length_squared();
            let mu = h * u_ij.dot(r_ij) / (r2 + viscosity.theta * h * h);
            -viscosity.alpha * mu * 0.5 * (c_i + c_j) / (0.5 * (rho_i + rho_j))
        } else {
            0.0
        }
    }

    /// Eqs. 6–9 summed over every other particle and every ghost, from the formulas as the
    /// paper writes them.
    fn brute_force(s: &Snapshot, fluid: &Fluid, viscosity: &Viscosity) -> Vec<(Vec2, Real)> {
        let kernel = fluid.kernel;
        let h = kernel.h();
        (0..s.store.pos.len())
            .map(|i| {
                let (rho_i, p_i, c_i, u_i) = (
                    s.store.rho[i],
                    s.store.pressure[i],
                    s.store.sound_speed[i],
                    s.store.vel[i],
                );
                let (mut acc, mut drho) = (Vec2::ZERO, 0.0);
                for (pos, u_j, rho_j, m_j, p_j, c_j, _) in everyone_but(s, i) {
                    let r_ij = narrow2(s.store.pos[i] - pos);
                    let r = r_ij.length();
                    if r >= kernel.support() {
                        continue;
                    }
                    let grad = kernel.gradient(r_ij, r);
                    let u_ij = u_i - u_j;
                    let pi = monaghan_pi(viscosity, h, u_ij, r_ij, c_i, c_j, rho_i, rho_j);
                    acc -= grad * (m_j * (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j) + pi));
                    drho += rho_i * m_j / rho_j * u_ij.dot(grad);
                }
                (acc, drho)
            })
            .collect()
    }

    #[test]
    fn the_rates_equal_eqs_6_to_9_summed_over_every_pair() {
        let (s, fluid, viscosity) = rates(true, &[]);
        assert!(!s.ghosts.pos.is_empty());
        let exact = brute_force(&s, &fluid, &viscosity);
        assert_rates_match(&s, &exact);
    }

    /// The lanes (`scheme.pair_kernels: Lanes`) sum the same law in f32: equal to f32's
    /// precision (a few 10⁻⁷ per term, summed over ~50 neighbours with cancellation), and
    /// not to the reference's 1e-9.
    #[test]
    fn the_rates_in_lanes_equal_eqs_6_to_9_to_f32_precision() {
        let (s, fluid, viscosity) = rates(true, &["scheme.pair_kernels=Lanes"]);
        assert!(!s.ghosts.pos.is_empty());
        let exact = brute_force(&s, &fluid, &viscosity);
        assert_rates_within(&s, &exact, 2e-6);
        let off = std::panic::catch_unwind(|| assert_rates_within(&s, &exact, 1e-9));
        assert!(
            off.is_err(),
            "the lanes agree to 1e-9: are they in lanes at all?"
        );
    }

    /// The continuity's pressure jump in [`brute_force_riemann`].
    #[derive(Clone, Copy)]
    enum Jump {
        /// None (`continuity: Plain`).
        None,
        /// pᵢ − pⱼ (`Interface`).
        Full,
        /// pᵢ − pₛ − ρ̄ f·(rᵢ − rₛ), s the fluid particle or the ghost's source (`Dynamic`).
        Dynamic(Vec2),
    }

    /// Zhang, Hu & Adams 2017 (Eqs. 10–15) summed over every other particle and every ghost
    /// in their vector form (u* with its tangential part), the limiter η = `limiter`, Π
    /// added as the paper writes it; u*'s pressure jump as `jump` says, and with
    /// `plain_at_surface` none in pairs with a free-surface particle.
    fn brute_force_riemann(
        s: &Snapshot,
        fluid: &Fluid,
        viscosity: &Viscosity,
        limiter: Real,
        jump: Jump,
        plain_at_surface: bool,
    ) -> Vec<(Vec2, Real)> {
        let kernel = fluid.kernel;
        (0..s.store.pos.len())
            .map(|i| {
                let (rho_i, p_i, c_i, u_i) = (
                    s.store.rho[i],
                    s.store.pressure[i],
                    s.store.sound_speed[i],
                    s.store.vel[i],
                );
                let (mut acc, mut drho) = (Vec2::ZERO, 0.0);
                let surface_i = s.store.phase[i] == Phase::FreeSurface;
                for (pos, u_j, rho_j, m_j, p_j, c_j, source) in everyone_but(s, i) {
                    let r_ij = narrow2(s.store.pos[i] - pos);
                    let r = r_ij.length();
                    if r >= kernel.support() {
                        continue;
                    }
                    let grad = kernel.gradient(r_ij, r);
                    let e = -r_ij / r;
                    let (u_l, u_r) = (u_i.dot(e), u_j.dot(e));
                    let (rho_bar, c_bar) = (0.5 * (rho_i + rho_j), 0.5 * (c_i + c_j));
                    let beta = (limiter * (u_l - u_r).max(0.0)).min(c_bar);
                    let p_star = 0.5 * (p_i + p_j) + 0.5 * beta * rho_bar * (u_l - u_r);
                    // The dynamic jump of a ghost's pair is taken against its source.
                    let jump = match jump {
                        Jump::None => 0.0,
                        Jump::Full => p_i - p_j,
                        Jump::Dynamic(f) => {
                            let r_is = narrow2(s.store.pos[i] - s.store.pos[source]);
                            p_i - s.store.pressure[source] - rho_bar * f.dot(r_is)
                        }
                    };
                    let surface_j = s.store.phase[source] == Phase::FreeSurface;
                    let plain = plain_at_surface && (surface_i || surface_j);
                    let jump = if plain { 0.0 } else { jump };
                    let u_star_normal = 0.5 * (u_l + u_r) + 0.5 * jump / (rho_bar * c_bar);
                    let mean = 0.5 * (u_i + u_j);
                    let u_star = e * u_star_normal + (mean - e * mean.dot(e));
                    let pi = monaghan_pi(
                        viscosity,
                        kernel.h(),
                        u_i - u_j,
                        r_ij,
                        c_i,
                        c_j,
                        rho_i,
                        rho_j,
                    );
                    acc -= grad * (m_j * (2.0 * p_star / (rho_i * rho_j) + pi));
                    drho += 2.0 * rho_i * m_j / rho_j * (u_i - u_star).dot(grad);
                }
                (acc, drho)
            })
            .collect()
    }

    /// `rates` against `exact` particle by particle, to 1e-9 of the largest of each.
    fn assert_rates_match(s: &Snapshot, exact: &[(Vec2, Real)]) {
        assert_rates_within(s, exact, 1e-9);
    }

    /// `rates` against `exact` particle by particle, to `tolerance` of the largest of each.
    fn assert_rates_within(s: &Snapshot, exact: &[(Vec2, Real)], tolerance: Real) {
        let acc_scale = exact.iter().fold(0.0, |m: Real, e| m.max(e.0.length()));
        let drho_scale = exact.iter().fold(0.0, |m: Real, e| m.max(e.1.abs()));
        assert!(
            acc_scale > 1.0 && drho_scale > 1.0,
            "{acc_scale} {drho_scale}"
        );
        for (i, ((acc, drho), rates)) in exact.iter().zip(&s.store.rates).enumerate() {
            assert!(
                (rates.acc - *acc).length() < tolerance * acc_scale,
                "particle {i}: Du/Dt {} against {acc}",
                rates.acc
            );
            assert!(
                (rates.drho - drho).abs() < tolerance * drho_scale,
                "particle {i}: Dρ/Dt {} against {drho}",
                rates.drho
            );
        }
    }

    /// Every continuity form and surface rule: the scene's options, the jump and whether
    /// the surface pairs leave it out, with `gravity` the dynamic jump's body force.
    fn riemann_forms(gravity: Jump) -> [(&'static str, Jump, bool); 4] {
        [
            (
                ", continuity: Interface, surface_pairs: Dissipate",
                Jump::Full,
                false,
            ),
            ("", gravity, true),
            (", surface_pairs: Dissipate", gravity, false),
            (", continuity: Plain", Jump::None, false),
        ]
    }

    #[test]
    fn the_riemann_rates_equal_zhang_et_al_summed_over_every_pair() {
        let solver = |options: &str| format!("scheme.riemann_solver=Some((limiter: 3.0{options}))");
        let (s, fluid, viscosity) = rates(true, &[]);
        let gravity = Jump::Dynamic(Vec2::new(0.0, -fluid.gravity));
        let surface = s.store.phase.iter().filter(|p| **p == Phase::FreeSurface);
        assert!(surface.count() > 3);
        let paper = brute_force(&s, &fluid, &viscosity);
        for (options, jump, plain_at_surface) in riemann_forms(gravity) {
            let (s, ..) = rates(true, &[&solver(options)]);
            let exact = brute_force_riemann(&s, &fluid, &viscosity, 3.0, jump, plain_at_surface);
            assert_rates_match(&s, &exact);
            // And they differ from the paper's form by far more than the tolerance.
            let moved = paper
                .iter()
                .zip(&exact)
                .fold(0.0, |m: Real, (p, e)| m.max((p.0 - e.0).length()));
            assert!(moved > 1e-3, "{options}: {moved}");
        }
        // The surface rule leaves out a measurable share.
        let (s, ..) = rates(true, &[&solver("")]);
        let everywhere = brute_force_riemann(&s, &fluid, &viscosity, 3.0, gravity, false);
        let rule = brute_force_riemann(&s, &fluid, &viscosity, 3.0, gravity, true);
        assert!(
            rule.iter()
                .zip(&everywhere)
                .any(|(a, b)| (a.1 - b.1).abs() > 1e-3)
        );
    }

    /// The Riemann solver's rates in lanes: Zhang et al.'s sums to f32's precision, for every
    /// continuity form and surface rule.
    #[test]
    fn the_riemann_rates_in_lanes_equal_zhang_et_al_to_f32_precision() {
        let solver = |options: &str| format!("scheme.riemann_solver=Some((limiter: 3.0{options}))");
        let (_, fluid, viscosity) = rates(true, &[]);
        let gravity = Jump::Dynamic(Vec2::new(0.0, -fluid.gravity));
        for (options, jump, plain_at_surface) in riemann_forms(gravity) {
            let (s, ..) = rates(true, &[&solver(options), "scheme.pair_kernels=Lanes"]);
            assert!(!s.ghosts.pos.is_empty());
            let exact = brute_force_riemann(&s, &fluid, &viscosity, 3.0, jump, plain_at_surface);
            assert_rates_within(&s, &exact, 2e-6);
            let off = std::panic::catch_unwind(|| assert_rates_within(&s, &exact, 1e-9));
            assert!(off.is_err(), "{options}: the lanes agree to 1e-9");
        }
    }

    /// In a turning tank the dynamic jump's body force varies across the pair (Euler and
    /// centrifugal terms): the lanes take it at the two ends, the reference at the midpoint,
    /// the same for a force affine in the position.
    #[test]
    fn the_riemann_rates_in_lanes_take_a_turning_tanks_body_force_as_the_reference() {
        let roll = "motion=Some(Rigid(pivot: (0.0, 0.0), roll: Some(Harmonic(amplitude: 0.4, \
                    frequency: 6.0, phase: 1.0))))";
        let solver = "scheme.riemann_solver=Some((limiter: 3.0, surface_pairs: Dissipate))";
        let (reference, ..) = rates(true, &[roll, solver]);
        let (lanes, ..) = rates(true, &[roll, solver, "scheme.pair_kernels=Lanes"]);
        let exact: Vec<(Vec2, Real)> = reference
            .store
            .rates
            .iter()
            .map(|r| (r.acc, r.drho))
            .collect();
        assert_rates_within(&lanes, &exact, 2e-6);
        // The turning matters: the rates differ from the tank at rest's by far more.
        let (still, ..) = rates(true, &[solver]);
        let moved = still
            .store
            .rates
            .iter()
            .zip(&exact)
            .fold(0.0, |m: Real, (a, e)| m.max((a.drho - e.1).abs()));
        assert!(moved > 1e-2, "{moved}");
    }

    /// The laminar term adds the same to the Riemann solver's rates as to the paper's.
    #[test]
    fn the_laminar_term_adds_the_same_with_the_riemann_solver() {
        let laminar = "scheme.laminar_viscosity=Some((nu: 1.0e-3))";
        let riemann = "scheme.riemann_solver=Some((limiter: 3.0))";
        let share = |base: &[&str]| {
            let with: Vec<&str> = base.iter().copied().chain([laminar]).collect();
            let (without, ..) = rates(true, base);
            let (with, ..) = rates(true, &with);
            with.store
                .rates
                .iter()
                .zip(&without.store.rates)
                .map(|(a, b)| a.acc - b.acc)
                .collect::<Vec<_>>()
        };
        let (paper, low) = (share(&[]), share(&[riemann]));
        let scale = paper.iter().fold(0.0, |m: Real, a| m.max(a.length()));
        assert!(scale > 1e-3, "{scale}");
        for (a, b) in paper.iter().zip(&low) {
            assert!((*a - *b).length() < 1e-9 * scale, "{a} against {b}");
        }
    }

    #[test]
    fn the_pair_forces_conserve_momentum_and_angular_momentum() {
        for scheme in [&[][..], &["scheme.riemann_solver=Some((limiter: 3.0))"][..]] {
            let (s, ..) = rates(false, scheme);
            let (mut momentum, mut angular, mut scale, mut angular_scale) =
                (Vec2::ZERO, 0.0, 0.0, 0.0);
            for (i, rates) in s.store.rates.iter().enumerate() {
                let force = rates.acc * s.store.mass[i];
                let r = narrow2(s.store.pos[i]);
                momentum += force;
                angular += r.perp_dot(force);
                scale += force.length();
                angular_scale += r.length() * force.length();
            }
            assert!(scale > 0.0);
            assert!(
                momentum.length() < 1e-12 * scale,
                "{momentum} against {scale}"
            );
            assert!(
                angular.abs() < 1e-12 * angular_scale,
                "{angular} against {angular_scale}"
            );
        }
    }
}
