//! The pair's pressure and velocity from a linearised Riemann problem, Zhang, Hu & Adams
//! 2017 (JCP 335, "A weakly compressible SPH method based on a low-dissipation Riemann
//! solver", their Eqs. 10–15), in place of the averages of the paper's Eqs. 6–7:
//!
//! * momentum: Duᵢ/Dt = −2 Σⱼ mⱼ P*/(ρᵢ ρⱼ) ∇ᵢWᵢⱼ
//! * continuity: Dρᵢ/Dt = 2 ρᵢ Σⱼ (mⱼ/ρⱼ) (uᵢ − u*)·∇ᵢWᵢⱼ
//!
//! Along eᵢⱼ = (rⱼ − rᵢ)/rᵢⱼ, with the left state i and the right state j, U_L = uᵢ·eᵢⱼ,
//! U_R = uⱼ·eᵢⱼ, ρ̄ = ½(ρᵢ + ρⱼ), c̄ = ½(cᵢ + cⱼ):
//!
//! * P* = ½(pᵢ + pⱼ) + ½ β ρ̄ (U_L − U_R), with the low-dissipation limiter
//!   β = min(η max(U_L − U_R, 0), c̄) (η = 3 in Zhang et al.): no dissipation where the
//!   pair separates, and one quadratic in the approach speed (a von Neumann–Richtmyer
//!   viscosity) until it reaches the acoustic solver's ρ̄c̄ at U_L − U_R = c̄/η;
//! * u* = U* eᵢⱼ + (ūᵢⱼ − (ūᵢⱼ·eᵢⱼ) eᵢⱼ), U* = ½(U_L + U_R) + (pᵢ − pⱼ)/(2ρ̄c̄): only its
//!   eᵢⱼ part meets ∇ᵢWᵢⱼ, which lies along eᵢⱼ. Its pressure jump is a density diffusion
//!   (a particle at higher pressure than its neighbour gives up density to it) that acts
//!   where Monaghan's Π damps: at the particle scale.
//!
//! With P* = ½(pᵢ + pⱼ) and U* = ½(U_L + U_R) the two are the symmetric forms
//! −Σⱼ mⱼ (pᵢ + pⱼ)/(ρᵢρⱼ) ∇ᵢWᵢⱼ and Eq. 7. `scheme.riemann_solver: Some((limiter: 3.0))`
//! switches it on; the rates' pair loop (`systems/continuity_momentum.rs`, in f32 lanes
//! with `scheme.pair_kernels: Lanes`) sums it, and the wall loads read the same P*. Monaghan's Π stays the scene's `viscosity` (the
//! low-dissipation scheme turns it off).

use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};

/// `scheme.riemann_solver`: the limiter and what the continuity equation takes.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RiemannSolverSpec {
    /// η of the limiter β = min(η max(U_L − U_R, 0), c̄) (Zhang et al.: 3; 0 for no
    /// dissipation in the momentum equation).
    pub limiter: f64,
    /// The continuity equation's velocity.
    #[serde(default)]
    pub continuity: RiemannContinuity,
    /// Whether the pairs with a free-surface particle take the density dissipation.
    #[serde(default)]
    pub surface_pairs: SurfacePairs,
}

/// The density dissipation in the pairs with a free-surface particle (a wall ghost counts
/// as its source), as the free-surface detection flags them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum SurfacePairs {
    /// The pair's u* without its pressure jump (Eq. 7 in the continuity equation). The
    /// settled WCSPH surface layer is not hydrostatic: the top row stands on a pressure
    /// about twice ρ₀gΔx/2 (the momentum equation where the surface cuts the kernel), and
    /// dissipating that jump moves density out of the layer for as long as the momentum
    /// equation re-makes it: the surface sinks, steadily, in a tank at rest.
    #[default]
    NoJump,
    /// Everywhere, as Zhang et al. write it.
    Dissipate,
}

/// Which velocity the continuity equation differences against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum RiemannContinuity {
    /// The interface velocity u*, with its pressure jump pᵢ − pⱼ (Zhang et al.). Its
    /// density dissipation acts on the hydrostatic jump too: in a tank at rest it moves
    /// density from the deep particles to the shallow ones where the free surface cuts
    /// the kernel (as Molteni & Colagrossi's plain δ-SPH does).
    Interface,
    /// u* with the jump less its hydrostatic part, pᵢ − pⱼ − ρ̄ f·rᵢⱼ, f the body force
    /// at the pair's midpoint ([`crate::tank::BodyForceField`] without the Coriolis term):
    /// the dissipation acts on the dynamic pressure only (Fourtakas et al. 2019's idea for
    /// δ-SPH, here in the Riemann solver's velocity). A wall ghost's pair takes the jump
    /// against the ghost's source, so that no density crosses a wall where the ghost's
    /// pressure is not the hydrostatic continuation (`wall_pressure: Mirror`, the roof, the
    /// trailing wall).
    #[default]
    Dynamic,
    /// The pair's mean velocity: the paper's Eq. 7, no density dissipation.
    Plain,
}

impl SceneBlock for RiemannSolverSpec {
    const NAME: &'static str = "riemann_solver";
    const SECTION: Section = Section::Scheme;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        let detects = scene
            .get::<super::free_surface::FreeSurfaceDetection>()
            .is_some();
        let jumps = self.continuity != RiemannContinuity::Plain;
        if self.surface_pairs == SurfacePairs::NoJump && jumps && !detects {
            findings.error(
                // The field may be left at its default: name the block, which the file has.
                Self::path(""),
                "surface_pairs: NoJump (the default) needs scheme.free_surface, which flags the \
                 surface particles; add the detection or set surface_pairs: Dissipate"
                    .to_string(),
            );
        }
        if !(self.limiter.is_finite() && self.limiter >= 0.0) {
            findings.error(
                Self::path("limiter"),
                format!(
                    "must be zero or positive (Zhang et al.: 3), got {}",
                    self.limiter
                ),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(RiemannSolverPlugin(RiemannSolver {
            limiter: self.limiter as Real,
            continuity: self.continuity,
            surface_pairs: self.surface_pairs,
        })))
    }
}

/// Switches the Riemann-solver form on: its settings become a resource that the rates'
/// pair loop and the wall loads read (they sum it from the pair's ∇ᵢWᵢⱼ they already form).
pub struct RiemannSolverPlugin(pub RiemannSolver);

/// The limiter and the continuity rules, as a resource.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct RiemannSolver {
    /// η of the limiter.
    pub limiter: Real,
    /// The continuity equation's velocity.
    pub continuity: RiemannContinuity,
    /// The density dissipation in the pairs with a free-surface particle.
    pub surface_pairs: SurfacePairs,
}

impl Plugin for RiemannSolverPlugin {
    fn build(&self, sim: &mut Simulation) {
        // The rates sum P* and u* in lanes too (`scheme.pair_kernels: Lanes`), so the
        // neighbour lists are kept only as the paper's rates keep them.
        sim.insert_resource(self.0);
    }
}

impl RiemannSolver {
    /// P*, from the two pressures, ρ̄, c̄ and the approach speed U_L − U_R.
    #[inline(always)]
    pub fn interface_pressure(
        &self,
        p_i: Real,
        p_j: Real,
        rho_bar: Real,
        c_bar: Real,
        approach: Real,
    ) -> Real {
        let beta = (self.limiter * approach.max(0.0)).min(c_bar);
        0.5 * (p_i + p_j) + 0.5 * beta * rho_bar * approach
    }

    /// The pressure jump's share of U* = ½(U_L + U_R) + ½ Δp/(ρ̄c̄), from the jump `jump`
    /// (pᵢ − pⱼ, less its hydrostatic part for [`RiemannContinuity::Dynamic`]) and
    /// 1/(ρ̄c̄); zero for [`RiemannContinuity::Plain`].
    #[inline(always)]
    pub fn jump_velocity(&self, jump: Real, inv_impedance: Real) -> Real {
        match self.continuity {
            RiemannContinuity::Interface | RiemannContinuity::Dynamic => 0.5 * jump * inv_impedance,
            RiemannContinuity::Plain => 0.0,
        }
    }

    /// The pressure jump pᵢ − pⱼ of the continuity equation's interface velocity: less
    /// ρ̄ f·rᵢⱼ, the hydrostatic difference under the body force f at the pair's midpoint,
    /// for [`RiemannContinuity::Dynamic`].
    #[inline(always)]
    pub fn pressure_jump(
        &self,
        p_i: Real,
        p_j: Real,
        rho_bar: Real,
        body_force: impl FnOnce() -> Vec2,
        r_ij: Vec2,
    ) -> Real {
        match self.continuity {
            RiemannContinuity::Dynamic => p_i - p_j - rho_bar * body_force().dot(r_ij),
            _ => p_i - p_j,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOLVER: RiemannSolver = RiemannSolver {
        limiter: 3.0,
        continuity: RiemannContinuity::Interface,
        surface_pairs: SurfacePairs::Dissipate,
    };

    #[test]
    fn a_separating_pair_sees_the_mean_pressure_and_an_approaching_one_more() {
        let p = |approach| SOLVER.interface_pressure(100.0, 300.0, 1000.0, 40.0, approach);
        assert_eq!(p(-0.5), 200.0);
        assert_eq!(p(0.0), 200.0);
        // Below c̄/η the dissipation is ½ η ρ̄ ΔU² (quadratic in the approach speed).
        assert!((p(0.1) - (200.0 + 0.5 * 3.0 * 1000.0 * 0.01)).abs() < 1e-9);
        // Above it, the acoustic solver's ½ ρ̄ c̄ ΔU.
        assert!((p(20.0) - (200.0 + 0.5 * 1000.0 * 40.0 * 20.0)).abs() < 1e-6);
        let off = RiemannSolver {
            limiter: 0.0,
            ..SOLVER
        };
        assert_eq!(
            off.interface_pressure(100.0, 300.0, 1000.0, 40.0, 5.0),
            200.0
        );
    }

    /// The linearised solution satisfies both jump conditions of an acoustic wave across
    /// the interface: P* − p_L = −ρ̄c̄ (U* − U_L) and P* − p_R = ρ̄c̄ (U* − U_R), when the
    /// limiter gives the full acoustic β = c̄.
    #[test]
    fn the_acoustic_limit_satisfies_both_wave_jump_conditions() {
        let s = RiemannSolver {
            limiter: 1e9,
            ..SOLVER
        };
        let (p_l, p_r, u_l, u_r, rho, c) = (250.0, 90.0, 0.7, 0.2, 1002.0, 40.5);
        let p_star = s.interface_pressure(p_l, p_r, rho, c, u_l - u_r);
        let u_star = 0.5 * (u_l + u_r) + s.jump_velocity(p_l - p_r, 1.0 / (rho * c));
        assert!((p_star - p_l + rho * c * (u_star - u_l)).abs() < 1e-9);
        assert!((p_star - p_r - rho * c * (u_star - u_r)).abs() < 1e-9);
    }

    #[test]
    fn the_plain_continuity_has_no_pressure_jump() {
        let plain = RiemannSolver {
            continuity: RiemannContinuity::Plain,
            ..SOLVER
        };
        assert_eq!(plain.jump_velocity(500.0, 1.0 / 40000.0), 0.0);
        assert_eq!(SOLVER.jump_velocity(500.0, 1.0 / 40000.0), 0.00625);
    }

    /// The dynamic jump of a hydrostatic column, p = ρg(D − z), is zero; the full one is
    /// the hydrostatic difference.
    #[test]
    fn a_hydrostatic_column_has_no_dynamic_pressure_jump() {
        let (rho, g, depth) = (1000.0, 9.81, 0.3);
        let p = |z: Real| rho * g * (depth - z);
        let (r_i, r_j) = (Vec2::new(0.01, 0.12), Vec2::new(-0.005, 0.135));
        let f = || Vec2::new(0.0, -g);
        let dynamic = RiemannSolver {
            continuity: RiemannContinuity::Dynamic,
            ..SOLVER
        };
        let jump = dynamic.pressure_jump(p(r_i.y), p(r_j.y), rho, f, r_i - r_j);
        assert!(jump.abs() < 1e-9, "{jump}");
        let full = SOLVER.pressure_jump(p(r_i.y), p(r_j.y), rho, f, r_i - r_j);
        assert!((full - rho * g * 0.015).abs() < 1e-9, "{full}");
    }
}
