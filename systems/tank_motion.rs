//! The tank's prescribed rigid motion: surge and heave of a pivot fixed in the tank and roll
//! about it, each a constant, a harmonic or a recorded table (`src/motion.rs`); the paper's
//! sway x_T(t) = A sin(ωt + φ) is a harmonic surge alone.
//!
//! The solver works in the tank frame, so the motion enters only through the fictitious
//! body force ([`TankKinematics::body_force_at`], `body_force.rs`); the walls stay fixed in
//! that frame. The fluid starts at rest relative to the tank, i.e. moving rigidly with the
//! tank's initial velocity, its surface level in the world (`src/particles/spawn.rs`).

use crate::clock::SimClock;
use crate::motion::Signal;
use crate::prelude::*;

/// Moves the tank.
pub struct TankMotionPlugin {
    /// The motion.
    pub motion: RigidMotion,
}

/// The motion's signals and pivot, as a resource.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct RigidMotion {
    /// Horizontal displacement of the pivot \[m\].
    pub surge: Signal,
    /// Vertical displacement of the pivot \[m\].
    pub heave: Signal,
    /// Roll angle about the pivot \[rad\].
    pub roll: Signal,
    /// The pivot in tank coordinates \[m\].
    pub pivot: glam::DVec2,
}

impl RigidMotion {
    /// The scene's motion, with its tables read from their files.
    pub fn from_scene(motion: &crate::scene::Motion) -> Result<Self, crate::motion::TableError> {
        let spec = motion.rigid();
        let signal = |s: &Option<std::borrow::Cow<'_, crate::scene::MotionSignal>>| {
            s.as_deref()
                .map_or(Ok(Signal::Constant(0.0)), Signal::from_scene)
        };
        Ok(Self {
            surge: signal(&spec.surge)?,
            heave: signal(&spec.heave)?,
            roll: signal(&spec.roll)?,
            pivot: glam::DVec2::new(spec.pivot.0, spec.pivot.1),
        })
    }

    /// The kinematics at time t (the world frame is the tank frame at zero displacement
    /// and angle; a signal not zero at t = 0 starts the tank displaced or tilted).
    pub fn at(&self, t: f64) -> TankKinematics {
        let [x, vx, ax] = self.surge.at(t);
        let [z, vz, az] = self.heave.at(t);
        let [th, w, dw] = self.roll.at(t);
        TankKinematics {
            displacement: glam::DVec2::new(x, z),
            velocity: glam::DVec2::new(vx, vz),
            acceleration: glam::DVec2::new(ax, az),
            angle: th,
            angular_velocity: w,
            angular_acceleration: dw,
            pivot: self.pivot,
        }
    }
}

impl Plugin for TankMotionPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(self.motion.clone());
        sim.add_systems(Evaluation, move_tank.in_set(EvalSet::TankMotion));
        // The end-of-step kinematics, for probes and output.
        sim.add_systems(Step, move_tank.in_set(StepSet::Probes));
    }
}

/// Sets the tank kinematics to the time of the running evaluation (or, after the step, to
/// the end-of-step time).
pub fn move_tank(
    motion: Res<RigidMotion>,
    clock: Res<SimClock>,
    mut kinematics: ResMut<TankKinematics>,
) {
    *kinematics = motion.at(clock.stage_time());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Motion, MotionSignal};

    #[test]
    fn sway_is_a_harmonic_surge_of_the_bottom_centre() {
        let sway = Motion::Sway {
            amplitude: 0.08,
            frequency: 3.488,
            phase: 0.2,
        };
        let rigid = Motion::Rigid {
            pivot: (0.0, 0.0),
            surge: Some(MotionSignal::Harmonic {
                amplitude: 0.08,
                frequency: 3.488,
                phase: 0.2,
            }),
            heave: None,
            roll: None,
        };
        let (a, b) = (
            RigidMotion::from_scene(&sway).unwrap(),
            RigidMotion::from_scene(&rigid).unwrap(),
        );
        assert_eq!(a, b);
        let k = a.at(0.7);
        let arg: f64 = 3.488 * 0.7 + 0.2;
        assert_eq!(k.displacement.x, 0.08 * arg.sin());
        assert_eq!(k.acceleration.x, -0.08 * 3.488 * 3.488 * arg.sin());
        assert!(!k.rotates());
    }
}
