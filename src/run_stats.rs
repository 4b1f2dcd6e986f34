//! Run statistics: the numbers `/stats` carries and the command line summarises.

use crate::clock::SimClock;
use crate::fluid::Fluid;
use crate::math::{wide, wide2};
use crate::particles::{ParticleStore, Phase};
use crate::tank::Tank;
use serde::Serialize;

/// Whole-fluid statistics at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RunStats {
    /// Simulated time \[s\].
    pub time: f64,
    /// Steps completed.
    pub step: u64,
    /// Time step \[s\].
    pub dt: f64,
    /// Fluid particle count.
    pub particles: u64,
    /// Ghost particle count.
    pub ghosts: u64,
    /// Free-surface particle count.
    pub free_surface_particles: u64,
    /// Fluid volume Σ mᵢ/ρᵢ [m² per metre of breadth].
    pub volume: f64,
    /// Settled-level estimate: volume / tank width \[m\].
    pub settled_level: f64,
    /// Kinetic energy Σ ½ mᵢ|uᵢ|², tank frame [J/m].
    pub kinetic_energy: f64,
    /// Potential energy Σ mᵢ g zᵢ [J/m].
    pub potential_energy: f64,
    /// max |ρᵢ/ρ₀ − 1|.
    pub max_density_deviation: f64,
    /// Horizontal centre of mass, tank frame \[m\]: its oscillation is the sloshing mode's,
    /// and M ẍ_cm the horizontal sloshing force.
    pub centre_of_mass_x: f64,
    /// Vertical centre of mass \[m\].
    pub centre_of_mass_z: f64,
    /// Particles reflected back from a wall since the start (free-slip contact).
    pub wall_reflections: u64,
}

impl RunStats {
    /// Statistics of the store's state at `clock`'s time, with `wall_reflections` wall
    /// contacts so far.
    pub fn measure(
        store: &ParticleStore,
        ghosts: usize,
        fluid: &Fluid,
        tank: &Tank,
        clock: &SimClock,
        wall_reflections: u64,
    ) -> Self {
        let mut s = Self {
            time: clock.time,
            step: clock.step,
            dt: clock.dt,
            particles: store.len() as u64,
            ghosts: ghosts as u64,
            wall_reflections,
            ..Self::default()
        };
        let mut total_mass = 0.0;
        let mut moment = glam::DVec2::ZERO;
        let (gravity, rest_density) = (wide(fluid.gravity), wide(fluid.rest_density));
        for k in 0..store.len() {
            let (m, rho) = (wide(store.mass[k]), wide(store.rho[k]));
            let (pos, vel) = (store.pos[k], wide2(store.vel[k]));
            total_mass += m;
            moment += pos * m;
            s.volume += m / rho;
            s.kinetic_energy += 0.5 * m * vel.length_squared();
            s.potential_energy += m * gravity * pos.y;
            s.max_density_deviation = s
                .max_density_deviation
                .max((rho / rest_density - 1.0).abs());
            if store.phase[k] == Phase::FreeSurface {
                s.free_surface_particles += 1;
            }
        }
        s.settled_level = s.volume / wide(tank.length);
        if total_mass > 0.0 {
            s.centre_of_mass_x = moment.x / total_mass;
            s.centre_of_mass_z = moment.y / total_mass;
        }
        s
    }
}
