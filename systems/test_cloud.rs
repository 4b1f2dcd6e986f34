//! Small particle clouds for the systems' unit tests: a coarse tank of fluid, its particles
//! displaced and set moving by a fixed pseudo-random field, and what the store and the
//! ghosts hold at one point of the first predictor evaluation, to check a system against
//! its formula summed by brute force.

use crate::particles::{GhostParticles, ParticleStore, Rates};
use crate::prelude::*;
use crate::scene::{self, Scene};

/// A copy of the fields a pair system reads and writes, fluid and ghosts.
#[derive(Resource, Default, Clone, Debug)]
pub struct Snapshot {
    /// Fluid positions.
    pub pos: Vec<Point>,
    /// Fluid velocities.
    pub vel: Vec<Vec2>,
    /// Fluid densities.
    pub rho: Vec<Real>,
    /// Fluid masses.
    pub mass: Vec<Real>,
    /// Fluid pressures.
    pub pressure: Vec<Real>,
    /// Fluid sound speeds.
    pub sound_speed: Vec<Real>,
    /// Fluid rates.
    pub rates: Vec<Rates>,
    /// Ghost positions.
    pub ghost_pos: Vec<Point>,
    /// Ghost velocities.
    pub ghost_vel: Vec<Vec2>,
    /// Ghost densities.
    pub ghost_rho: Vec<Real>,
    /// Ghost masses.
    pub ghost_mass: Vec<Real>,
    /// Ghost pressures.
    pub ghost_pressure: Vec<Real>,
    /// Ghost sound speeds.
    pub ghost_sound_speed: Vec<Real>,
    /// Each ghost's source slot.
    pub ghost_source: Vec<u32>,
    /// The wall(s) each ghost mirrors across.
    pub ghost_mirror: Vec<crate::tank::Mirror>,
}

/// Takes the [`Snapshot`] in the first predictor evaluation (once).
pub fn take_snapshot(
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    clock: Res<SimClock>,
    mut snapshot: ResMut<Snapshot>,
) {
    if clock.step != 0 || clock.stage != Stage::Predictor || !snapshot.pos.is_empty() {
        return;
    }
    *snapshot = Snapshot {
        pos: store.pos.clone(),
        vel: store.vel.clone(),
        rho: store.rho.clone(),
        mass: store.mass.clone(),
        pressure: store.pressure.clone(),
        sound_speed: store.sound_speed.clone(),
        rates: store.rates.clone(),
        ghost_pos: ghosts.pos.clone(),
        ghost_vel: ghosts.vel.clone(),
        ghost_rho: ghosts.rho.clone(),
        ghost_mass: ghosts.mass.clone(),
        ghost_pressure: ghosts.pressure.clone(),
        ghost_sound_speed: ghosts.sound_speed.clone(),
        ghost_source: ghosts.source.clone(),
        ghost_mirror: ghosts.mirror.clone(),
    };
}

/// The hydrostatic tank at Δx = 5 cm (about 100 particles) with `overrides`.
pub fn scene(overrides: &[&str]) -> Scene {
    let text = include_str!("../scenes/hydrostatic.ron");
    let mut all = vec![
        "fluid.spacing=0.05".to_string(),
        "scheme.time_step=5e-4".into(),
    ];
    all.extend(overrides.iter().map(|s| s.to_string()));
    scene::load_str(text, "hydrostatic.ron", &all)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// A fixed pseudo-random number in [−1, 1) for particle `k` and draw `d`.
pub fn noise(k: usize, d: u64) -> f64 {
    let mut x =
        (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ d.wrapping_mul(0xD1B5_4A32_D192_ED03);
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Initialises `sim`, then displaces every particle by up to `shift` spacings and gives it
/// a velocity of up to `speed` in each component, and densities up to `density` from the
/// lattice's, all from [`noise`].
pub fn perturb(sim: &mut Simulation, spacing: f64, shift: f64, speed: f64, density: f64) {
    sim.initialise().unwrap_or_else(|d| panic!("{d}"));
    let mut q = sim
        .world
        .query::<(&mut Position, &mut Velocity, &mut Density)>();
    for (k, (mut p, mut v, mut rho)) in q.iter_mut(&mut sim.world).enumerate() {
        p.0 += Point::new(noise(k, 1), noise(k, 2)) * (shift * spacing);
        v.0 = Vec2::new(noise(k, 3) as Real, noise(k, 4) as Real) * speed as Real;
        rho.0 += (noise(k, 5) * density) as Real;
    }
}

/// Runs `sim` one step with [`take_snapshot`] placed by `place` and returns the snapshot.
pub fn first_evaluation(
    mut sim: Simulation,
    place: impl FnOnce(&mut Simulation),
) -> (Snapshot, Simulation) {
    sim.insert_resource(Snapshot::default());
    place(&mut sim);
    sim.step().unwrap_or_else(|d| panic!("{d}"));
    let snapshot = sim.world.remove_resource::<Snapshot>().unwrap();
    assert!(!snapshot.pos.is_empty(), "no snapshot taken");
    (snapshot, sim)
}
