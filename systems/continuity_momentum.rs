//! Continuity and momentum in one pair loop (they read the same neighbours):
//!
//! * momentum, paper Eq. 6 with the masses: Duᵢ/Dt = −Σⱼ mⱼ (pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ) ∇ᵢWᵢⱼ
//! * continuity, paper Eq. 7: Dρᵢ/Dt = ρᵢ Σⱼ (mⱼ/ρⱼ) (uᵢ − uⱼ)·∇ᵢWᵢⱼ
//! * Monaghan artificial viscosity, Eqs. 8–9: Πᵢⱼ = −α μᵢⱼ (cᵢ + cⱼ)/(ρᵢ + ρⱼ) when
//!   uᵢⱼ·rᵢⱼ < 0, with μᵢⱼ = h uᵢⱼ·rᵢⱼ / (rᵢⱼ² + θh²);
//! * with `scheme.laminar_viscosity`, Morris et al.'s laminar term
//!   (`systems/laminar_viscosity.rs`), from the same pairs and ∇ᵢWᵢⱼ.
//!
//! Each fluid pair is evaluated once for both particles (`NeighbourGrid::for_each_pair`).
//! Neighbours are fluid particles and wall ghosts alike. Body forces are added afterwards, in
//! `EvalSet::Forces`.

use super::laminar_viscosity::{
    LaminarViscosity, ViscousWalls, pair_factor as laminar_pair_factor,
};
use crate::fluid::Fluid;
use crate::particles::{ParticleStore, Rates, SlotScratch};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};
use rayon::prelude::*;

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
/// pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ and the continuity factor uᵢⱼ·∇ᵢWᵢⱼ. Each particle weights them
/// with the other's mass and volume.
#[derive(Clone, Copy)]
struct PairTerm {
    grad: Vec2,
    momentum: Real,
    continuity: Real,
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
}

impl Constants {
    fn new(fluid: &Fluid, viscosity: &Viscosity) -> Self {
        let kernel = fluid.kernel;
        Self {
            kernel,
            h: kernel.h(),
            theta_h2: viscosity.theta * kernel.h() * kernel.h(),
            alpha: viscosity.alpha,
        }
    }
}

/// The acceleration of particle `i` of `a` by particle `j` of `b` (fluid or ghost) at
/// separation rᵢⱼ = rᵢ − rⱼ, r = |rᵢⱼ|: −mⱼ (pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ) ∇ᵢWᵢⱼ, the momentum
/// equation's pair term exactly as [`continuity_momentum`] sums it, for passes that need
/// single pair forces (the wall loads, `wall_loads.rs`).
#[allow(clippy::too_many_arguments)]
pub fn pair_acceleration(
    fluid: &Fluid,
    viscosity: &Viscosity,
    a: &crate::particles::FieldView<'_>,
    i: usize,
    b: &crate::particles::FieldView<'_>,
    j: usize,
    r_ij: Vec2,
    r: Real,
) -> Vec2 {
    let (a, b) = (Side::of(a, i), Side::of(b, j));
    let t = PairTerm::of(&Constants::new(fluid, viscosity), a, b, r_ij, r);
    -t.grad * (b.mass * t.momentum)
}

impl PairTerm {
    #[inline(always)]
    fn of(k: &Constants, a: Side, b: Side, r_ij: Vec2, r: Real) -> Self {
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
            -k.alpha * k.h * dot.min(0.0) * (a.c + b.c) / ((r2 + k.theta_h2) * (a.rho + b.rho));
        Self {
            grad,
            momentum: a.pressure_term + b.pressure_term + pi_ij,
            continuity: u_ij.dot(grad),
        }
    }
}

/// Writes Duᵢ/Dt (without body forces) and Dρᵢ/Dt for every particle. Each fluid pair is
/// evaluated once, for both particles ([`NeighbourGrid::for_each_pair`]): the momentum term
/// is antisymmetric (∇ⱼWⱼᵢ = −∇ᵢWᵢⱼ) and the continuity term symmetric.
pub fn continuity_momentum(
    mut store: ResMut<ParticleStore>,
    neighbourhood: Neighbourhood,
    viscosity: Res<Viscosity>,
    laminar: Option<Res<LaminarViscosity>>,
    mut scratch: ResMut<SlotScratch>,
) {
    let Neighbourhood {
        grid,
        ghosts,
        fluid,
    } = neighbourhood;
    let k = Constants::new(&fluid, &viscosity);
    // Both sets of packed sides, from the passes' shared scratch.
    let (fluid_sides, ghost_sides) = scratch.parts::<(Side, Side)>((store.len(), ghosts.len()));
    Side::pack(&store.fields(), fluid_sides);
    Side::pack(&ghosts.fields(), ghost_sides);
    let (fluid_sides, ghost_sides) = (&*fluid_sides, &*ghost_sides);
    // The pairs sum straight into the store's rates; `drho` holds the continuity sum
    // Σⱼ (mⱼ/ρⱼ) uᵢⱼ·∇ᵢWᵢⱼ until the factor ρᵢ below.
    let (view, out) = store.split();
    out.rates.fill(Rates::default());
    let sides = (fluid_sides, ghost_sides, &ghosts.source[..]);
    // The laminar term, where the scene has it, in the same pair loop (it reads the same
    // pairs and their ∇ᵢWᵢⱼ); without it the loop is compiled without the term.
    match laminar {
        None => pair_loop::<false>(&grid, view.pos, &ghosts.pos, out.rates, &k, sides, None),
        Some(l) => {
            let eta2 = 0.01 * k.h * k.h;
            let term = (l.nu, eta2, l.walls == ViscousWalls::NoSlip);
            pair_loop::<true>(
                &grid,
                view.pos,
                &ghosts.pos,
                out.rates,
                &k,
                sides,
                Some(term),
            );
        }
    }
    out.rates
        .par_iter_mut()
        .zip(view.rho.par_iter())
        .with_min_len(512)
        .for_each(|(rates, rho)| rates.drho *= rho);
}

/// The fluid sides, the ghost sides and each ghost's source slot.
type Sides<'a> = (&'a [Side], &'a [Side], &'a [u32]);

/// Sums Eqs. 6–7 (and, with `LAMINAR`, the laminar term of `laminar`: ν, η², no-slip walls)
/// over every listed pair into `rates`.
fn pair_loop<const LAMINAR: bool>(
    grid: &NeighbourGrid,
    pos: &[Point],
    ghost_pos: &[Point],
    rates: &mut [Rates],
    k: &Constants,
    (fluid_sides, ghost_sides, source): Sides<'_>,
    laminar: Option<(Real, Real, bool)>,
) {
    let k = *k;
    let (nu, eta2, no_slip) = laminar.unwrap_or((0.0, 0.0, false));
    grid.for_each_pair(
        pos,
        ghost_pos,
        rates,
        move |s_i, s_j, i, j, r_ij, r| {
            let (a, b) = (fluid_sides[i], fluid_sides[j]);
            let t = PairTerm::of(&k, a, b, r_ij, r);
            s_i.acc -= t.grad * (b.mass * t.momentum);
            s_j.acc += t.grad * (a.mass * t.momentum);
            s_i.drho += b.volume * t.continuity;
            s_j.drho += a.volume * t.continuity;
            if LAMINAR {
                let f = laminar_pair_factor(nu, a.rho, b.rho, r_ij.dot(t.grad), r * r, eta2);
                let u_ij = a.vel - b.vel;
                s_i.acc += u_ij * (b.mass * f);
                s_j.acc -= u_ij * (a.mass * f);
            }
        },
        move |s_i, i, j, r_ij, r| {
            let (a, b) = (fluid_sides[i], ghost_sides[j]);
            let t = PairTerm::of(&k, a, b, r_ij, r);
            s_i.acc -= t.grad * (b.mass * t.momentum);
            s_i.drho += b.volume * t.continuity;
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
    /// Π (α = 0.5, so that its share is well above round-off), with or without the walls.
    fn rates(walls: bool) -> (Snapshot, Fluid, Viscosity) {
        let scene = test_cloud::scene(&["scheme.viscosity=Some((alpha: 0.5, theta: 0.05))"]);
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

    /// Eqs. 6–9 summed over every other particle and every ghost, from the formulas as the
    /// paper writes them.
    fn brute_force(s: &Snapshot, fluid: &Fluid, viscosity: &Viscosity) -> Vec<(Vec2, Real)> {
        let kernel = fluid.kernel;
        let h = kernel.h();
        let neighbours = |i: usize| {
            let fluid = (0..s.store.pos.len()).filter(move |&j| j != i).map(|j| {
                (
                    s.store.pos[j],
                    s.store.vel[j],
                    s.store.rho[j],
                    s.store.mass[j],
                    s.store.pressure[j],
                    s.store.sound_speed[j],
                )
            });
            let ghosts = (0..s.ghosts.pos.len()).map(|g| {
                let (pos, vel, rho) = (s.ghosts.pos[g], s.ghosts.vel[g], s.ghosts.rho[g]);
                (
                    pos,
                    vel,
                    rho,
                    s.ghosts.mass[g],
                    s.ghosts.pressure[g],
                    s.ghosts.sound_speed[g],
                )
            });
            fluid.chain(ghosts)
        };
        (0..s.store.pos.len())
            .map(|i| {
                let (rho_i, p_i, c_i, u_i) = (
                    s.store.rho[i],
                    s.store.pressure[i],
                    s.store.sound_speed[i],
                    s.store.vel[i],
                );
                let (mut acc, mut drho) = (Vec2::ZERO, 0.0);
                for (pos, u_j, rho_j, m_j, p_j, c_j) in neighbours(i) {
                    let r_ij = narrow2(s.store.pos[i] - pos);
                    let r = r_ij.length();
                    if r >= kernel.support() {
                        continue;
                    }
                    let grad = kernel.gradient(r_ij, r);
                    let u_ij = u_i - u_j;
                    // Eqs. 8–9: Π only for approaching pairs.
                    let pi = if u_ij.dot(r_ij) < 0.0 {
                        let mu = h * u_ij.dot(r_ij) / (r * r + viscosity.theta * h * h);
                        -viscosity.alpha * mu * 0.5 * (c_i + c_j) / (0.5 * (rho_i + rho_j))
                    } else {
                        0.0
                    };
                    acc -= grad * (m_j * (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j) + pi));
                    drho += rho_i * m_j / rho_j * u_ij.dot(grad);
                }
                (acc, drho)
            })
            .collect()
    }

    #[test]
    fn the_rates_equal_eqs_6_to_9_summed_over_every_pair() {
        let (s, fluid, viscosity) = rates(true);
        assert!(!s.ghosts.pos.is_empty());
        let exact = brute_force(&s, &fluid, &viscosity);
        let acc_scale = exact.iter().fold(0.0, |m: Real, e| m.max(e.0.length()));
        let drho_scale = exact.iter().fold(0.0, |m: Real, e| m.max(e.1.abs()));
        assert!(
            acc_scale > 1.0 && drho_scale > 1.0,
            "{acc_scale} {drho_scale}"
        );
        for (i, ((acc, drho), rates)) in exact.iter().zip(&s.store.rates).enumerate() {
            assert!(
                (rates.acc - *acc).length() < 1e-9 * acc_scale,
                "particle {i}: Du/Dt {} against {acc}",
                rates.acc
            );
            assert!(
                (rates.drho - drho).abs() < 1e-9 * drho_scale,
                "particle {i}: Dρ/Dt {} against {drho}",
                rates.drho
            );
        }
    }

    #[test]
    fn the_pair_forces_conserve_momentum_and_angular_momentum() {
        let (s, ..) = rates(false);
        let (mut momentum, mut angular, mut scale, mut angular_scale) = (Vec2::ZERO, 0.0, 0.0, 0.0);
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
