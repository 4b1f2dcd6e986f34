//! Body forces per unit mass: gravity and, in the tank frame, the inertial force of the
//! tank's acceleration: f = (−ẍ_T, −g).

use crate::particles::ParticleStore;
use crate::prelude::*;

/// Adds gravity and the tank-frame inertial force to every particle's acceleration.
pub struct BodyForcePlugin;

impl Plugin for BodyForcePlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.add_systems(Evaluation, body_force.in_set(EvalSet::Forces));
    }
}

/// acc += f, f = (−ẍ_T, −g) ([`TankKinematics::body_force`]). A sequential loop: on two
/// threads rayon's default split of this one-add-per-particle loop took 21–25 µs per step
/// against 5 µs on one (`bench --profile`), the task hand-offs costing more than the adds.
pub fn body_force(
    mut store: ResMut<ParticleStore>,
    fluid: Res<crate::fluid::Fluid>,
    tank: Res<TankKinematics>,
) {
    let f = tank.body_force(fluid.gravity);
    for r in &mut store.rates {
        r.acc += f;
    }
}
