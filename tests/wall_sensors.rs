//! The wall sensors' reading against a brute-force sum: the grid walk finds exactly the
//! fluid particles and ghosts within the support of each face point, so the Shepard
//! interpolation equals the O(N) sum over every particle to round-off; a point above the
//! water is dry and reads 0.

mod common;

use slosh_ecs::particles::{GhostParticles, ParticleStore};
use slosh_ecs::prelude::*;
use slosh_ecs::systems::pressure_sensors::{WET_COVERAGE, pressure_at, read};

/// Σ pⱼVⱼW / Σ VⱼW over all fluid particles and ghosts, and Σ VⱼW over the fluid.
fn brute_force(sim: &Simulation, x: Point) -> (f64, f64) {
    let store = sim.world.resource::<ParticleStore>();
    let ghosts = sim.world.resource::<GhostParticles>();
    let kernel = sim.world.resource::<slosh_ecs::fluid::Fluid>().kernel;
    let (mut num, mut den, mut fluid) = (0.0, 0.0, 0.0);
    for (view, is_fluid) in [(store.fields(), true), (ghosts.fields(), false)] {
        for k in 0..view.pos.len() {
            let r = narrow2(view.pos[k] - x).length();
            if r < kernel.support() {
                let w = wide(kernel.value(r) * view.mass[k] / view.rho[k]);
                num += w * wide(view.pressure[k]);
                den += w;
                if is_fluid {
                    fluid += w;
                }
            }
        }
    }
    (if den > 0.0 { num / den } else { 0.0 }, fluid)
}

#[test]
fn sensor_readings_equal_the_brute_force_sum_and_a_dry_point_reads_zero() {
    let scene = common::coarse_case1(&["motion.amplitude=0.05"]);
    let mut sim = Simulation::from_scene(&scene);
    common::on_one_worker(|| {
        common::run_until(&mut sim, 1.5, |_| {});
    });
    let (l, h) = (scene.tank.length, scene.tank.height);
    let points = [
        Point::new(-0.5 * l, 0.05),
        Point::new(-0.5 * l, 0.2),
        Point::new(0.5 * l, 0.1),
        Point::new(0.0, 0.0),
        Point::new(0.5 * l, 0.0),
        Point::new(-0.3, h),
    ];
    let store = sim.world.resource::<ParticleStore>();
    let ghosts = sim.world.resource::<GhostParticles>();
    let grid = sim.world.resource::<NeighbourGrid>();
    let kernel = sim.world.resource::<slosh_ecs::fluid::Fluid>().kernel;
    let mut wet = 0;
    for x in points {
        let (p, coverage) = pressure_at(store, ghosts, grid, &kernel, x);
        let (p_ref, coverage_ref) = brute_force(&sim, x);
        assert!(
            (p - p_ref).abs() <= 1e-9 * p_ref.abs().max(1.0),
            "{x}: {p} against {p_ref}"
        );
        assert!((coverage - coverage_ref).abs() < 1e-12, "{x}");
        wet += usize::from(coverage >= WET_COVERAGE);
    }
    assert!(wet >= 4, "the wall points under water are wet");
    // The roof, 0.75 m above the water: dry, 0 Pa.
    let roof = [Point::new(-0.3, h), Point::new(-0.25, h)];
    assert_eq!(read(&roof, store, ghosts, grid, &kernel), (0.0, 0.0));
}
