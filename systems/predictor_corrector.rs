//! Predictor-corrector time integration (Monaghan 1989), two evaluations per step:
//!
//! * predict:  φⁿ⁺¹ᐟ² = φⁿ + (Δt/2) Fⁿ for u and ρ, rⁿ⁺¹ᐟ² = rⁿ + (Δt/2) uⁿ;
//! * correct:  φⁿ⁺¹ᐟ² = φⁿ + (Δt/2) Fⁿ⁺¹ᐟ² with the midpoint rates, rⁿ⁺¹ᐟ² = rⁿ + (Δt/2) uⁿ⁺¹ᐟ²;
//! * final:    φⁿ⁺¹ = 2φⁿ⁺¹ᐟ² − φⁿ.
//!
//! So uⁿ⁺¹ = uⁿ + Δt Fⁿ⁺¹ᐟ², ρⁿ⁺¹ = ρⁿ + Δt Dρⁿ⁺¹ᐟ², rⁿ⁺¹ = rⁿ + Δt uⁿ⁺¹ᐟ²: second order.

use crate::clock::SimClock;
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

/// The velocity and density at the start of the step, kept for the corrector (the positions
/// are the engine's [`ParticleStore::start_pos`], kept before any system of the step moved a
/// particle: not copied a second time).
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
pub fn correct(mut store: ResMut<ParticleStore>, start: Res<StepStart>, clock: Res<SimClock>) {
    let dt = clock.dt as Real;
    let ParticleStore {
        pos,
        start_pos: pos0,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::Rates;
    use crate::systems::test_cloud;
    use crate::systems::{BodyForcePlugin, ContinuityMomentumPlugin, FreeSlipWallsPlugin};
    use std::f64::consts::PI;

    const OMEGA: f64 = 2.0 * PI;
    const CENTRE: Point = Point::new(0.0, 0.15);
    const DECAY: f64 = 2.0;
    const REST: f64 = 1000.0;

    /// Rates of a smooth problem in place of the pair loop: every particle a harmonic
    /// oscillator about `CENTRE`, every density relaxing to `REST`.
    struct Oscillators;

    fn oscillator_rates(mut store: ResMut<ParticleStore>) {
        let ParticleStore {
            pos, rho, rates, ..
        } = &mut *store;
        for ((p, r), rate) in pos.iter().zip(rho.iter()).zip(rates.iter_mut()) {
            *rate = Rates {
                acc: narrow2((*p - CENTRE) * -(OMEGA * OMEGA)),
                drho: (-DECAY * (wide(*r) - REST)) as Real,
            };
        }
    }

    impl Plugin for Oscillators {
        fn build(&self, sim: &mut Simulation) {
            sim.add_systems(Evaluation, oscillator_rates.in_set(EvalSet::Rates));
        }
    }

    /// The largest position and density errors against the exact solution at t = 0.3 s
    /// (not a turning point of the oscillators, where the phase error would not show),
    /// stepping with `dt`.
    fn errors(dt: f64) -> (f64, f64) {
        let time_step = format!("scheme.time_step={dt}");
        let scene = test_cloud::scene(&[&time_step, "scheme.density_correction=None"]);
        let mut sim = Simulation::from_scene_with(&scene, |set| {
            set.replace::<ContinuityMomentumPlugin>(Oscillators)
                .disable::<BodyForcePlugin>()
                .disable::<FreeSlipWallsPlugin>();
        });
        sim.initialise().unwrap_or_else(|d| panic!("{d}"));
        let start: Vec<(Point, f64)> = {
            let store = sim.world.resource::<ParticleStore>();
            let ids = &store.id;
            let mut by_id = vec![(Point::ZERO, 0.0); ids.len()];
            for (k, &id) in ids.iter().enumerate() {
                by_id[id as usize] = (store.pos[k], wide(store.rho[k]) + 5.0);
            }
            by_id
        };
        // Densities off rest by 5 kg/m³, so that their relaxation shows.
        {
            let mut q = sim.world.query::<&mut Density>();
            for mut rho in q.iter_mut(&mut sim.world) {
                rho.0 += 5.0;
            }
        }
        let steps = (0.3 / dt).round() as usize;
        for _ in 0..steps {
            sim.step().unwrap_or_else(|d| panic!("{d}"));
        }
        let t = sim.clock().time;
        let store = sim.world.resource::<ParticleStore>();
        let (mut pos_error, mut rho_error) = (0.0f64, 0.0f64);
        for (k, &id) in store.id.iter().enumerate() {
            let (p0, rho0) = start[id as usize];
            // From rest: r(t) = c + (r₀ − c) cos ωt; ρ(t) = ρ_rest + (ρ₀ − ρ_rest) e^(−λt).
            let exact = CENTRE + (p0 - CENTRE) * (OMEGA * t).cos();
            let exact_rho = REST + (rho0 - REST) * (-DECAY * t).exp();
            pos_error = pos_error.max((store.pos[k] - exact).length());
            rho_error = rho_error.max((wide(store.rho[k]) - exact_rho).abs());
        }
        (pos_error, rho_error)
    }

    #[test]
    fn the_integration_is_second_order_on_a_smooth_problem() {
        let (coarse, fine) = (errors(1.5e-3), errors(7.5e-4));
        let position_order = (coarse.0 / fine.0).log2();
        let density_order = (coarse.1 / fine.1).log2();
        assert!(coarse.0 > 1e-6 && coarse.1 > 1e-9, "{coarse:?} {fine:?}");
        assert!(
            (1.9..2.1).contains(&position_order),
            "position order {position_order}: {coarse:?} {fine:?}"
        );
        assert!(
            (1.9..2.1).contains(&density_order),
            "density order {density_order}: {coarse:?} {fine:?}"
        );
    }
}
