//! Harmonic sway of the tank, x_T(t) = A sin(ωt + φ) (paper: φ = 0, Table 1).
//!
//! The solver works in the tank frame, so the motion enters only through the inertial force
//! −ẍ_T (see `body_force.rs`); the walls stay fixed in that frame. The fluid starts at rest
//! relative to the tank, i.e. moving rigidly with the tank's initial velocity Aω cos φ.

use crate::clock::SimClock;
use crate::prelude::*;

/// Sways the tank.
pub struct SwayMotionPlugin {
    /// Amplitude A \[m\].
    pub amplitude: f64,
    /// Angular frequency ω [rad/s].
    pub frequency: f64,
    /// Phase φ \[rad\].
    pub phase: f64,
}

/// The sway parameters, as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct Sway {
    /// Amplitude A \[m\].
    pub amplitude: f64,
    /// Angular frequency ω [rad/s].
    pub frequency: f64,
    /// Phase φ \[rad\].
    pub phase: f64,
}

impl Sway {
    /// Displacement, velocity and acceleration at time t.
    pub fn at(&self, t: f64) -> TankKinematics {
        let (a, w) = (self.amplitude, self.frequency);
        let arg = w * t + self.phase;
        TankKinematics {
            displacement: a * arg.sin(),
            velocity: a * w * arg.cos(),
            acceleration: -a * w * w * arg.sin(),
        }
    }
}

impl Plugin for SwayMotionPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(Sway {
            amplitude: self.amplitude,
            frequency: self.frequency,
            phase: self.phase,
        });
        sim.add_systems(Evaluation, sway.in_set(EvalSet::TankMotion));
        // The end-of-step kinematics, for probes and output.
        sim.add_systems(Step, sway.in_set(StepSet::Probes));
    }
}

/// Sets the tank kinematics to the time of the running evaluation (or, after the step, to
/// the end-of-step time).
pub fn sway(motion: Res<Sway>, clock: Res<SimClock>, mut kinematics: ResMut<TankKinematics>) {
    *kinematics = motion.at(clock.stage_time());
}
