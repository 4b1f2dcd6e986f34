//! Running a scene for a case: the simulation with a sampler called after every step, its
//! wall time, and a failure reported as a value, not a panic (a diverged variant is a result).

use crate::diagnostics::Diagnosis;
use crate::scene::Scene;
use crate::simulation::Simulation;
use std::time::Instant;

/// A finished (or failed) run.
pub struct SceneRun {
    /// The simulation in its final state.
    pub sim: Simulation,
    /// The engine's diagnosis, if the run failed before `end`.
    pub failure: Option<Diagnosis>,
    /// Wall time \[s\].
    pub wall_s: f64,
}

/// Runs `scene` to `end` seconds, calling `sample` once after initialisation and after every
/// step, and stops at the first failure.
pub fn run_scene(scene: &Scene, end: f64, mut sample: impl FnMut(&Simulation)) -> SceneRun {
    let start = Instant::now();
    let mut sim = Simulation::from_scene(scene);
    let mut failure = sim.initialise().err();
    if failure.is_none() {
        sample(&sim);
        while sim.clock().time < end - 0.5 * sim.clock().dt {
            if let Err(d) = sim.step() {
                failure = Some(d);
                break;
            }
            sample(&sim);
        }
    }
    SceneRun {
        sim,
        failure,
        wall_s: start.elapsed().as_secs_f64(),
    }
}
