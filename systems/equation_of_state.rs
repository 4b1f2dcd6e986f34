//! Tait equation of state (paper Eq. 4) and the local speed of sound, for every particle.
//!
//! Free-surface particles get zero pressure: the paper's dynamic free-surface condition.

use crate::fluid::Fluid;
use crate::particles::{ParticleStore, Phase};
use crate::prelude::*;
use crate::schedule::Evaluation;
use rayon::prelude::*;

/// Pressure and sound speed from density.
pub struct TaitEquationOfStatePlugin;

impl Plugin for TaitEquationOfStatePlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.add_systems(
            Evaluation,
            equation_of_state.in_set(EvalSet::EquationOfState),
        );
    }
}

/// pᵢ = (ρ₀c₀²/γ)[(ρᵢ/ρ₀)^γ − 1] (zero on the free surface), cᵢ = c₀(ρᵢ/ρ₀)^((γ−1)/2).
pub fn equation_of_state(mut store: ResMut<ParticleStore>, fluid: Res<Fluid>) {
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
            *c = fluid.local_sound_speed(rho);
            *p = match phase {
                Phase::FreeSurface => 0.0,
                Phase::Interior => fluid.pressure(rho),
            };
        });
}
