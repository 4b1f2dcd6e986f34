//! Measurements of the particle state that the validation cases compare with references:
//! the dam-break surge front, the settled free-surface level, the pressure at a wall sensor
//! and the hydrostatic errors. Each reads the cell-sorted [`ParticleStore`] after a step.

use crate::fluid::Fluid;
use crate::math::{Real, wide};
use crate::particles::{ParticleStore, Phase};
use crate::tank::Tank;

/// Surge-front distance from the left wall \[m\]: the largest particle x plus half a spacing
/// (so it equals the column width a at t = 0, as Z = x/a = 1 in Martin & Moyce).
pub fn surge_front(store: &ParticleStore, tank: &Tank, spacing: f64) -> f64 {
    let front = store.pos.iter().fold(f64::NEG_INFINITY, |m, p| m.max(p.x));
    front + 0.5 * spacing - wide(tank.left())
}

/// Free-surface level \[m\]: the mean height of the free-surface particles farther than
/// `margin` from either wall, plus half a spacing (a particle's centre sits half a spacing
/// below the surface it represents). `None` when no such particle exists.
pub fn surface_level(store: &ParticleStore, tank: &Tank, spacing: f64, margin: f64) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    let (left, right) = (wide(tank.left()), wide(tank.right()));
    for (p, phase) in store.pos.iter().zip(&store.phase) {
        if *phase == Phase::FreeSurface && p.x > left + margin && p.x < right - margin {
            sum += p.y;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64 + 0.5 * spacing)
}

/// Pressure at a point \[Pa\]: the Shepard-normalised kernel interpolation of the fluid
/// particles' pressures, Σ pⱼ Wⱼ Vⱼ / Σ Wⱼ Vⱼ. Normalising makes it consistent at a wall,
/// where half the support lies outside the fluid. `None` with no particle in reach.
pub fn pressure_at(store: &ParticleStore, fluid: &Fluid, point: glam::DVec2) -> Option<f64> {
    let reach2 = wide(fluid.kernel.support()).powi(2);
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..store.len() {
        let d2 = (store.pos[k] - point).length_squared();
        if d2 < reach2 {
            let w = wide(fluid.kernel.value(d2.sqrt() as Real) * store.mass[k] / store.rho[k]);
            num += w * wide(store.pressure[k]);
            den += w;
        }
    }
    (den > 0.0).then(|| num / den)
}

/// Relative L2 error of the particle pressures against the hydrostatic ρ₀ g (D − z):
/// √(Σ (pᵢ − p_exact)² / Σ p_exact²).
pub fn hydrostatic_pressure_error(store: &ParticleStore, fluid: &Fluid, depth: f64) -> f64 {
    let (mut err, mut norm) = (0.0, 0.0);
    let weight = wide(fluid.rest_density * fluid.gravity);
    for (p, pressure) in store.pos.iter().zip(&store.pressure) {
        let exact = weight * (depth - p.y);
        err += (wide(*pressure) - exact).powi(2);
        norm += exact * exact;
    }
    (err / norm).sqrt()
}

/// The largest particle speed [m/s].
pub fn max_speed(store: &ParticleStore) -> f64 {
    store
        .vel
        .iter()
        .fold(0.0f64, |m, v| m.max(wide(v.length())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;
    use crate::simulation::Simulation;

    fn hydrostatic() -> Simulation {
        let text = include_str!("../../scenes/hydrostatic.ron");
        let loaded = scene::load_str(text, "hydrostatic.ron", &["fluid.spacing=0.05".into()])
            .expect("scene");
        let mut sim = Simulation::from_scene(&loaded.scene);
        sim.initialise().expect("initialise");
        sim
    }

    #[test]
    fn the_initial_lattice_measures_as_built() {
        let sim = hydrostatic();
        let store = sim.world.resource::<ParticleStore>();
        let tank = sim.world.resource::<Tank>();
        let fluid = sim.world.resource::<Fluid>();
        // The lattice spacing across is 1.73/35, not 0.05: the front is good to half the
        // difference.
        assert!((surge_front(store, tank, 0.05) - wide(tank.length)).abs() < 1e-3);
        let level = surface_level(store, tank, 0.05, 0.1).unwrap();
        // To the rounding of the stored positions and pressures (f32: ~1e-7 relative).
        assert!((level - 0.30).abs() < 1e-6, "{level}");
        assert!(hydrostatic_pressure_error(store, fluid, 0.30) < 1e-6);
        assert_eq!(max_speed(store), 0.0);
        // Mid-depth pressure, away from the walls: the linear profile is interpolated
        // exactly up to the kernel's second moment.
        let p = pressure_at(store, fluid, glam::DVec2::new(0.0, 0.15)).unwrap();
        let exact = 1000.0 * 9.81 * 0.15;
        assert!((p / exact - 1.0).abs() < 0.02, "{p} {exact}");
    }
}
