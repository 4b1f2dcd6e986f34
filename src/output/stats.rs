//! Run statistics: the numbers `/stats` carries and the command line summarises.

use crate::fluid::Fluid;
use crate::math::Real;
use crate::particles::{ParticleStore, Phase};
use crate::tank::Tank;
use serde::Serialize;

/// Whole-fluid statistics at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RunStats {
    /// Simulated time [s].
    pub time: Real,
    /// Steps completed.
    pub step: u64,
    /// Time step [s].
    pub dt: Real,
    /// Fluid particle count.
    pub particles: u64,
    /// Ghost particle count.
    pub ghosts: u64,
    /// Free-surface particle count.
    pub free_surface_particles: u64,
    /// Fluid volume Σ mᵢ/ρᵢ [m² per metre of breadth].
    pub volume: Real,
    /// Settled-level estimate: volume / tank width [m].
    pub settled_level: Real,
    /// Kinetic energy Σ ½ mᵢ|uᵢ|², tank frame [J/m].
    pub kinetic_energy: Real,
    /// Potential energy Σ mᵢ g zᵢ [J/m].
    pub potential_energy: Real,
    /// max |ρᵢ/ρ₀ − 1|.
    pub max_density_deviation: Real,
}

impl RunStats {
    /// Statistics of the store's state.
    pub fn measure(
        store: &ParticleStore,
        ghosts: usize,
        fluid: &Fluid,
        tank: &Tank,
        time: Real,
        step: u64,
        dt: Real,
    ) -> Self {
        let mut s = Self {
            time,
            step,
            dt,
            particles: store.len() as u64,
            ghosts: ghosts as u64,
            ..Self::default()
        };
        for k in 0..store.len() {
            let (m, rho) = (store.mass[k], store.rho[k]);
            s.volume += m / rho;
            s.kinetic_energy += 0.5 * m * store.vel[k].length_squared();
            s.potential_energy += m * fluid.gravity * store.pos[k].y;
            s.max_density_deviation = s
                .max_density_deviation
                .max((rho / fluid.rest_density - 1.0).abs());
            if store.phase[k] == Phase::FreeSurface {
                s.free_surface_particles += 1;
            }
        }
        s.settled_level = s.volume / tank.length;
        s
    }
}
