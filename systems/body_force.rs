//! Body forces per unit mass: gravity and the fictitious forces of the tank frame
//! ([`TankKinematics::body_force_at`]): for a tank that only translates,
//! f = (−ẍ, −g − z̈), the same everywhere; a rolling tank adds the Euler, centrifugal and
//! Coriolis terms, which depend on each particle's position and velocity.

use crate::particles::ParticleStore;
use crate::prelude::*;

/// Adds gravity and the tank-frame fictitious forces to every particle's acceleration.
pub struct BodyForcePlugin;

impl Plugin for BodyForcePlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.add_systems(Evaluation, body_force.in_set(EvalSet::Forces));
    }
}

/// acc += f. A sequential loop: on two threads rayon's split of this one-add-per-particle
/// loop cost more in task hand-offs than the adds (`bench --profile`).
pub fn body_force(
    mut store: ResMut<ParticleStore>,
    fluid: Res<crate::fluid::Fluid>,
    tank: Res<TankKinematics>,
) {
    let field = tank.body_force_field(fluid.gravity);
    if let Some(f) = field.uniform() {
        for r in &mut store.rates {
            r.acc += f;
        }
        return;
    }
    let ParticleStore {
        pos, vel, rates, ..
    } = &mut *store;
    for ((r, &p), &v) in rates.iter_mut().zip(pos.iter()).zip(vel.iter()) {
        r.acc += field.at(p, v);
    }
}
