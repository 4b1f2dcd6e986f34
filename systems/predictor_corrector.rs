//! Predictor-corrector time integration (Monaghan 1989), two evaluations per step:
//!
//! * predict:  φⁿ⁺¹ᐟ² = φⁿ + (Δt/2) Fⁿ for u and ρ, rⁿ⁺¹ᐟ² = rⁿ + (Δt/2) uⁿ;
//! * correct:  φⁿ⁺¹ᐟ² = φⁿ + (Δt/2) Fⁿ⁺¹ᐟ² with the midpoint rates, rⁿ⁺¹ᐟ² = rⁿ + (Δt/2) uⁿ⁺¹ᐟ²;
//! * final:    φⁿ⁺¹ = 2φⁿ⁺¹ᐟ² − φⁿ.
//!
//! So uⁿ⁺¹ = uⁿ + Δt Fⁿ⁺¹ᐟ², ρⁿ⁺¹ = ρⁿ + Δt Dρⁿ⁺¹ᐟ², rⁿ⁺¹ = rⁿ + Δt uⁿ⁺¹ᐟ²: second order.

use crate::clock::SimClock;
use crate::neighbours::NeighbourGrid;
use crate::particles::ParticleStore;
use crate::prelude::*;
use rayon::prelude::*;

/// The predictor-corrector integrator.
pub struct PredictorCorrectorPlugin;

impl Plugin for PredictorCorrectorPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(StepStart::default());
        sim.add_systems(
            Step,
            (
                predict.in_set(StepSet::Predict),
                correct.in_set(StepSet::Correct),
            ),
        );
    }
}

/// The velocity and density at the start of the step, kept for the corrector. The positions
/// at the start of the step are the neighbour grid's gather of them
/// ([`NeighbourGrid::gathered_pos`], by slot), which this step's `StepSet::NeighbourGrid`
/// took before any system of the step moved a particle: not copied a second time.
#[derive(Resource, Default, Debug)]
pub struct StepStart {
    vel: Vec<Vec2>,
    rho: Vec<Real>,
}

/// Saves the step-start state and advances a half step with the rates at tⁿ.
pub fn predict(
    mut store: ResMut<ParticleStore>,
    mut start: ResMut<StepStart>,
    clock: Res<SimClock>,
) {
    // Positions advance in f64 (`Point`), everything else in `Real`.
    let half_step = 0.5 * clock.dt;
    let half = half_step as Real;
    let n = store.len();
    let StepStart {
        vel: vel0,
        rho: rho0,
    } = &mut *start;
    vel0.resize(n, Vec2::ZERO);
    rho0.resize(n, 0.0);
    let ParticleStore {
        pos,
        vel,
        rho,
        rates,
        ..
    } = &mut *store;
    // The step-start copy is taken in the same parallel loop.
    let start = vel0.par_iter_mut().zip(rho0.par_iter_mut());
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(rho.par_iter_mut())
        .zip(rates.par_iter())
        .zip(start)
        .with_min_len(256)
        .for_each(|((((p, v), r), f), (v0, r0))| {
            (*v0, *r0) = (*v, *r);
            *p += wide2(*v) * half_step;
            *v += f.acc * half;
            *r += f.drho * half;
        });
}

/// The corrector and the final extrapolation to tⁿ⁺¹.
pub fn correct(
    mut store: ResMut<ParticleStore>,
    start: Res<StepStart>,
    grid: Res<NeighbourGrid>,
    clock: Res<SimClock>,
) {
    let dt = clock.dt as Real;
    let pos0 = &grid.gathered_pos;
    let ParticleStore {
        pos,
        vel,
        rho,
        rates,
        ..
    } = &mut *store;
    pos.par_iter_mut()
        .zip(vel.par_iter_mut())
        .zip(rho.par_iter_mut())
        .zip(rates.par_iter())
        .enumerate()
        .with_min_len(256)
        .for_each(|(k, (((p, v), r), f))| {
            let v_half = start.vel[k] + f.acc * (0.5 * dt);
            *p = pos0[k] + wide2(v_half) * clock.dt;
            *v = start.vel[k] + f.acc * dt;
            *r = start.rho[k] + f.drho * dt;
        });
}
