//! δ-SPH density diffusion in the continuity equation (Molteni & Colagrossi 2009), in the
//! form of Fourtakas et al. 2019 that diffuses only the dynamic part of the density:
//!
//! Dρᵢ/Dt += δ h c₀ Σⱼ 2 (ρⱼᵢ − ρⱼᵢᴴ) (−rᵢⱼ·∇ᵢWᵢⱼ)/(rᵢⱼ² + η²) Vⱼ,  Vⱼ = mⱼ/ρⱼ,
//!
//! with ρⱼᵢ = ρⱼ − ρᵢ and ρⱼᵢᴴ = (ρᵢ/cᵢ²) f·(rⱼ − rᵢ) the hydrostatic density difference
//! under the body force f at particle i ([`TankKinematics::body_force_at`]: gravity and the tank's
//! fictitious forces), η² = 0.01h². Since −rᵢⱼ·∇ᵢWᵢⱼ ≥ 0, a neighbour denser than the
//! hydrostatic field makes a particle denser: the term smooths the density's acoustic
//! noise, and a fluid at rest in hydrostatic balance (ρⱼᵢ = ρⱼᵢᴴ to first order) feels none,
//! which Molteni & Colagrossi's plain ρⱼ − ρᵢ would turn into a spurious flow towards the
//! free surface. It acts between fluid particles only: the wall ghosts carry their sources'
//! density, not its hydrostatic continuation, and would diffuse the bottom layer's density
//! upwards (as DualSPHysics, which applies it to fluid pairs only).
//!
//! Its own pair pass after the rates (`EvalSet::Rates`): a scene without it pays nothing.

use crate::fluid::Fluid;
use crate::particles::{ParticleStore, Rates};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};

/// δ-SPH density diffusion, `scheme.density_diffusion`; `None` for none (the paper's
/// scheme).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DensityDiffusionSpec {
    /// δ (0.1 is the usual choice).
    pub delta: f64,
}

impl SceneBlock for DensityDiffusionSpec {
    const NAME: &'static str = "density_diffusion";
    const SECTION: Section = Section::Scheme;

    fn check(&self, _scene: &Scene, findings: &mut Findings) {
        if !(self.delta.is_finite() && (0.0..=1.0).contains(&self.delta)) {
            findings.error(
                Self::path("delta"),
                format!("must be in [0, 1] (0.1 is usual), got {}", self.delta),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(DensityDiffusionPlugin {
            delta: self.delta as Real,
        }))
    }
}

/// Adds the δ-SPH diffusion to the continuity equation.
pub struct DensityDiffusionPlugin {
    /// δ (0.1 in Molteni & Colagrossi and most δ-SPH work).
    pub delta: Real,
}

/// δ as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct DensityDiffusion {
    /// δ.
    pub delta: Real,
}

impl Plugin for DensityDiffusionPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(DensityDiffusion { delta: self.delta });
        sim.add_systems(
            Evaluation,
            diffuse_density
                .after(super::continuity_momentum::continuity_momentum)
                .in_set(EvalSet::Rates),
        );
    }
}

/// The diffusion term of one pair for particle i, 2 (ρⱼᵢ − ρⱼᵢᴴ) a/(r² + η²) with
/// a = −rᵢⱼ·∇ᵢWᵢⱼ ≥ 0, to be weighted by δ h c₀ Vⱼ.
#[inline(always)]
pub fn pair_term(rho_ji: Real, hydrostatic_ji: Real, along: Real, r: Real, eta2: Real) -> Real {
    2.0 * (rho_ji - hydrostatic_ji) * along / (r * r + eta2)
}

/// Adds δ h c₀ Σⱼ … to every particle's Dρ/Dt (see the module doc); each fluid pair once.
/// The hydrostatic density difference is taken at each particle's own state,
/// ρⱼᵢᴴ = (ρᵢ/cᵢ²) f·(rⱼ − rᵢ) (dρ/dp = 1/cᵢ² for the Tait equation, dp = ρᵢ f·dr), so that
/// the Tait lattice at rest is hydrostatic to second order in the pair's height difference.
pub fn diffuse_density(
    mut store: ResMut<ParticleStore>,
    grid: Res<NeighbourGrid>,
    ghosts: Res<crate::particles::GhostParticles>,
    fluid: Res<Fluid>,
    tank: Res<TankKinematics>,
    diffusion: Res<DensityDiffusion>,
) {
    let kernel = fluid.kernel;
    let h = kernel.h();
    let scale = diffusion.delta * h * fluid.sound_speed;
    let eta2 = 0.01 * h * h;
    let field = tank.body_force_field(fluid.gravity);
    let (view, out) = store.split();
    let (rho, mass, pos, vel, c) = (view.rho, view.mass, view.pos, view.vel, view.sound_speed);
    let force = move |k: usize| field.at(pos[k], vel[k]);
    grid.for_each_pair(
        view.pos,
        &ghosts.pos,
        out.rates,
        move |s_i: &mut Rates, s_j: &mut Rates, i, j, r_ij, r| {
            let along = -r_ij.dot(kernel.gradient(r_ij, r));
            // rⱼ − rᵢ = −rᵢⱼ.
            let hydro_ji = -rho[i] / (c[i] * c[i]) * force(i).dot(r_ij);
            let hydro_ij = rho[j] / (c[j] * c[j]) * force(j).dot(r_ij);
            let rho_ji = rho[j] - rho[i];
            s_i.drho += scale * pair_term(rho_ji, hydro_ji, along, r, eta2) * mass[j] / rho[j];
            s_j.drho += scale * pair_term(-rho_ji, hydro_ij, along, r, eta2) * mass[i] / rho[i];
        },
        |_, _, _, _, _| {},
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_term_is_diffusive_and_vanishes_in_hydrostatic_balance() {
        let (along, r, eta2) = (50.0, 0.01, 1e-6);
        // A denser neighbour makes i denser, a lighter one lighter.
        assert!(pair_term(1.0, 0.0, along, r, eta2) > 0.0);
        assert!(pair_term(-1.0, 0.0, along, r, eta2) < 0.0);
        // The neighbour above is lighter by the hydrostatic difference: no diffusion.
        assert_eq!(pair_term(-0.06, -0.06, along, r, eta2), 0.0);
    }
}
