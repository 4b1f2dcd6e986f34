//! A connected probe reads what the paper's does while no particle is detached: in the
//! first sway periods of Case 1, with a window one spacing wide (where a row of the window
//! is often empty, so the column is found through the band around it), both probes agree
//! at every step.

use slosh_ecs::prelude::*;
use slosh_ecs::systems::elevation_probe::ProbeReadings;

mod common;

#[test]
fn connected_and_paper_probes_agree_on_an_unbroken_surface() {
    let scene = common::coarse_case1(&["probes=[(name: \"paper\", x: -0.815, width: 0.03), \
         (name: \"column\", x: -0.815, width: 0.03, surface: Connected(gap: 2.0))]"]);
    let mut sim = Simulation::from_scene(&scene);
    let (mut steps, mut counted) = (0, 0);
    common::run_until(&mut sim, 1.0, |sim| {
        let readings = &sim.world.resource::<ProbeReadings>().readings;
        let (paper, column) = (readings[0], readings[1]);
        assert_eq!(
            paper,
            column,
            "t = {:.4} s: the paper's probe {paper:?}, the connected one {column:?}",
            sim.clock().time
        );
        steps += 1;
        counted += usize::from(column.surface_particles > 0);
    });
    assert!(steps > 2000, "{steps} steps");
    // Most steps find a surface particle in the window (the rest read the column's top).
    assert!(counted > steps / 2, "{counted} of {steps}");
}
