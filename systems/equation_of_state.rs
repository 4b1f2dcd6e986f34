//! Tait equation of state (paper Eq. 4) and the local speed of sound, for every particle.
//!
//! With the zero-pressure condition on (the paper's dynamic free-surface condition),
//! free-surface particles get p = 0.

use crate::fluid::Fluid;
use crate::particles::{ParticleStore, Phase};
use crate::prelude::*;
use rayon::prelude::*;

/// Pressure and sound speed from density.
pub struct TaitEquationOfStatePlugin {
    /// p = 0 on free-surface particles.
    pub zero_surface_pressure: bool,
}

/// Whether free-surface particles get zero pressure, as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct ZeroSurfacePressure(pub bool);

impl Plugin for TaitEquationOfStatePlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(ZeroSurfacePressure(self.zero_surface_pressure));
        sim.add_systems(
            Evaluation,
            equation_of_state.in_set(EvalSet::EquationOfState),
        );
    }
}

/// pᵢ = (ρ₀c₀²/γ)[(ρᵢ/ρ₀)^γ − 1] (zero on the free surface if so set),
/// cᵢ = c₀(ρᵢ/ρ₀)^((γ−1)/2).
pub fn equation_of_state(
    mut store: ResMut<ParticleStore>,
    fluid: Res<Fluid>,
    zero_surface: Res<ZeroSurfacePressure>,
) {
    let zero_surface = zero_surface.0;
    let eos = fluid.equation_of_state();
    let ParticleStore {
        rho,
        phase,
        pressure,
        sound_speed,
        ..
    } = &mut *store;
    pressure
        .par_iter_mut()
        .zip(sound_speed.par_iter_mut())
        .zip(rho.par_iter().zip(phase.par_iter()))
        .with_min_len(256)
        .for_each(|((p, c), (&rho, &phase))| {
            *c = eos.sound_speed(rho);
            *p = if zero_surface && phase == Phase::FreeSurface {
                0.0
            } else {
                eos.pressure(rho)
            };
        });
}
