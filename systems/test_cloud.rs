//! Small particle clouds for the systems' unit tests: a coarse tank of fluid, its particles
//! displaced and set moving by a fixed pseudo-random field, and what the store and the
//! ghosts hold where a test places a snapshot (in the first predictor evaluation or the
//! first step), to check a system against its formula summed by brute force.

use crate::particles::{GhostParticles, ParticleStore};
use crate::prelude::*;
use crate::scene::{self, Scene};

/// The store and the ghosts as a system left them.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// The fluid particles, by slot.
    pub store: ParticleStore,
    /// The wall ghosts.
    pub ghosts: GhostParticles,
}

/// The snapshots taken, in order.
#[derive(Resource, Default)]
pub struct Snapshots(pub Vec<Snapshot>);

fn push(store: &ParticleStore, ghosts: &GhostParticles, snapshots: &mut Snapshots) {
    snapshots.0.push(Snapshot {
        store: store.clone(),
        ghosts: ghosts.clone(),
    });
}

/// Takes a snapshot in the first predictor evaluation (once), where it is scheduled in the
/// [`Evaluation`] schedule: `in_first_evaluation::<0>` the first, `::<1>` one more after it
/// (a pass's output against its input: one before the pass, one after).
pub fn in_first_evaluation<const TAKEN: usize>(
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    clock: Res<SimClock>,
    mut snapshots: ResMut<Snapshots>,
) {
    if clock.step == 0 && clock.stage == Stage::Predictor && snapshots.0.len() == TAKEN {
        push(&store, &ghosts, &mut snapshots);
    }
}

/// Takes a snapshot in the first step, each time it runs: where it is scheduled in the
/// [`Step`] schedule, before `StepSet::WriteBack` (which advances the clock).
pub fn in_first_step(
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    clock: Res<SimClock>,
    mut snapshots: ResMut<Snapshots>,
) {
    if clock.step == 0 {
        push(&store, &ghosts, &mut snapshots);
    }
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
pub fn perturb(sim: &mut Simulation, shift: f64, speed: f64, density: f64) {
    sim.initialise().unwrap_or_else(|d| panic!("{d}"));
    let spacing = sim.world.resource::<scene::SceneResource>().0.fluid.spacing;
    let mut q = sim
        .world
        .query::<(&mut Position, &mut Velocity, &mut Density)>();
    for (k, (mut p, mut v, mut rho)) in q.iter_mut(&mut sim.world).enumerate() {
        p.0 += Point::new(noise(k, 1), noise(k, 2)) * (shift * spacing);
        v.0 = Vec2::new(noise(k, 3) as Real, noise(k, 4) as Real) * speed as Real;
        rho.0 += (noise(k, 5) * density) as Real;
    }
}

/// Runs `sim` one step with the snapshot systems placed by `place`, and returns the
/// snapshots they took and the simulation.
pub fn first_step(
    mut sim: Simulation,
    place: impl FnOnce(&mut Simulation),
) -> (Vec<Snapshot>, Simulation) {
    sim.insert_resource(Snapshots::default());
    place(&mut sim);
    sim.step().unwrap_or_else(|d| panic!("{d}"));
    let snapshots = sim.world.remove_resource::<Snapshots>().unwrap().0;
    assert!(!snapshots.is_empty(), "no snapshot taken");
    (snapshots, sim)
}
