//! Continuity and momentum in one pair loop (they read the same neighbours):
//!
//! * momentum, paper Eq. 6 with the masses: Duᵢ/Dt = −Σⱼ mⱼ (pᵢ/ρᵢ² + pⱼ/ρⱼ² + Πᵢⱼ) ∇ᵢWᵢⱼ
//! * continuity, paper Eq. 7: Dρᵢ/Dt = ρᵢ Σⱼ (mⱼ/ρⱼ) (uᵢ − uⱼ)·∇ᵢWᵢⱼ
//! * Monaghan artificial viscosity, Eqs. 8–9: Πᵢⱼ = −α μᵢⱼ (cᵢ + cⱼ)/(ρᵢ + ρⱼ) when
//!   uᵢⱼ·rᵢⱼ < 0, with μᵢⱼ = h uᵢⱼ·rᵢⱼ / (rᵢⱼ² + θh²).
//!
//! Neighbours are fluid particles and wall ghosts alike. Body forces are added afterwards, in
//! `EvalSet::Forces`.

use crate::fluid::Fluid;
use crate::neighbours::NeighbourGrid;
use crate::particles::{GhostParticles, ParticleStore};
use crate::prelude::*;
use crate::scene::ArtificialViscosity;
use crate::schedule::Evaluation;
use rayon::prelude::*;

/// The pair loop of the right-hand side.
pub struct ContinuityMomentumPlugin {
    /// Artificial viscosity; `None` for none.
    pub viscosity: Option<ArtificialViscosity>,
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
            alpha: v.alpha,
            theta: v.theta,
        });
        sim.add_systems(Evaluation, continuity_momentum.in_set(EvalSet::Rates));
    }
}

/// Writes Duᵢ/Dt (without body forces) and Dρᵢ/Dt for every particle.
pub fn continuity_momentum(
    mut store: ResMut<ParticleStore>,
    ghosts: Res<GhostParticles>,
    grid: Res<NeighbourGrid>,
    fluid: Res<Fluid>,
    viscosity: Res<Viscosity>,
) {
    let kernel = fluid.kernel;
    let h = kernel.h();
    let theta_h2 = viscosity.theta * h * h;
    let alpha = viscosity.alpha;
    let (view, out) = store.split();
    let ghost_view = ghosts.fields();
    out.acc
        .par_iter_mut()
        .zip(out.drho.par_iter_mut())
        .enumerate()
        .with_min_len(64)
        .for_each(|(i, (acc_i, drho_i))| {
            let (pos_i, vel_i, rho_i) = (view.pos[i], view.vel[i], view.rho[i]);
            let p_term_i = view.pressure_term[i];
            let c_i = view.sound_speed[i];
            let mut a = Vec2::ZERO;
            let mut div = 0.0;
            grid.for_each_neighbour(i, pos_i, &view, &ghost_view, |nb, j, r_ij, r| {
                // Π's denominator uses r² as computed, not r·r after the square root: the
                // loop runs at the latency of its longest chain (docs/performance.md).
                let r2 = r_ij.length_squared();
                let grad = kernel.gradient(r_ij, r);
                let u_ij = vel_i - nb.vel[j];
                let dot = u_ij.dot(r_ij);
                // Πᵢⱼ = −α μᵢⱼ (cᵢ + cⱼ)/(ρᵢ + ρⱼ), μᵢⱼ = h uᵢⱼ·rᵢⱼ/(r² + θh²), one division.
                let pi_ij = if dot < 0.0 && alpha > 0.0 {
                    -alpha * h * dot * (c_i + nb.sound_speed[j])
                        / ((r2 + theta_h2) * (rho_i + nb.rho[j]))
                } else {
                    0.0
                };
                a -= grad * (nb.mass[j] * (p_term_i + nb.pressure_term[j] + pi_ij));
                div += nb.volume[j] * u_ij.dot(grad);
            });
            *acc_i = a;
            *drho_i = rho_i * div;
        });
}
