//! A short Case 1 run at a coarse spacing: every particle stays in the tank, none is lost,
//! and the probe reads finite values.

use slosh_ecs::prelude::*;
use slosh_ecs::systems::elevation_probe::ProbeReadings;

mod common;

#[test]
fn short_case1_keeps_particles_inside_and_probes_finite() {
    let scene = common::scene(
        "case1.ron",
        &["fluid.spacing=0.02", "scheme.time_step=3e-4"],
    );
    let mut sim = Simulation::from_scene(&scene);
    let n0 = sim.particle_count();
    let tank = *sim.world.resource::<Tank>();
    let mut readings = Vec::new();
    let mut k = 0;
    common::run_until(&mut sim, 1.5, |sim| {
        if k % 50 == 0 {
            let probes = sim.world.resource::<ProbeReadings>();
            readings.push(probes.readings[0].elevation);
        }
        k += 1;
    });
    assert_eq!(sim.particle_count(), n0);
    let mut query = sim.world.query::<&Position>();
    assert_eq!(query.iter(&sim.world).count(), n0);
    for pos in query.iter(&sim.world) {
        assert!(
            tank.contains(pos.0),
            "particle at {} outside the tank",
            pos.0
        );
    }
    assert!(readings.iter().all(|e| e.is_finite()));
    // The forced wave has started: the probe left the still level by a few centimetres.
    let max = readings.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    assert!(max > 0.01 && max < 0.5, "max |elevation| = {max}");
}
