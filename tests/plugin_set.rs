//! The stock plugin set of a scene, changed by type before it is built
//! (`Simulation::from_scene_with`, `PluginSet`): one plugin left out, or replaced by a
//! user's, without touching the others.

mod common;

use slosh_ecs::prelude::*;
use slosh_ecs::systems::free_slip_walls::WallPressure;
use slosh_ecs::systems::{ApdPlugin, FreeSlipWallsPlugin, VxsphPlugin};

fn scene() -> Scene {
    common::coarse_case1(&[])
}

fn run(mut sim: Simulation) -> u64 {
    sim.run_steps(30).unwrap();
    sim.state_hash()
}

#[test]
fn a_disabled_plugin_is_not_built_and_the_rest_are() {
    let scene = scene();
    let full = Simulation::from_scene(&scene);
    let without = Simulation::from_scene_with(&scene, |set| {
        assert!(set.contains::<ApdPlugin>());
        set.disable::<ApdPlugin>();
        assert!(!set.contains::<ApdPlugin>());
    });
    let mut expected: Vec<_> = full.plugins().to_vec();
    expected.retain(|name| *name != "ApdPlugin");
    assert_eq!(without.plugins(), &expected[..]);
    // It made a difference: no shifting, another state after 30 steps.
    assert_ne!(run(full), run(without));
}

/// A user's walls: the stock ones with the mirrored ghost pressure.
struct MirrorWalls;

impl Plugin for MirrorWalls {
    fn build(&self, sim: &mut Simulation) {
        FreeSlipWallsPlugin {
            pressure: WallPressure::Mirror,
        }
        .build(sim);
    }
}

#[test]
fn a_replaced_plugin_is_built_in_its_place() {
    let scene = scene();
    let stock = Simulation::from_scene(&scene);
    let replaced = Simulation::from_scene_with(&scene, |set| {
        set.replace::<FreeSlipWallsPlugin>(MirrorWalls);
    });
    let position = |sim: &Simulation, name: &str| sim.plugins().iter().position(|p| *p == name);
    assert_eq!(
        position(&replaced, "MirrorWalls"),
        position(&stock, "FreeSlipWallsPlugin")
    );
    assert_eq!(position(&replaced, "FreeSlipWallsPlugin"), None);
    assert_eq!(
        *replaced.world.resource::<WallPressure>(),
        WallPressure::Mirror
    );
    // The same as the scene with that setting.
    let mirrored = common::coarse_case1(&["scheme.wall_pressure=Mirror"]);
    assert_eq!(run(replaced), run(Simulation::from_scene(&mirrored)));
}

#[test]
#[should_panic(expected = "no slosh_ecs::systems::vxsph::VxsphPlugin to replace")]
fn replacing_a_plugin_the_scene_does_not_switch_on_is_refused() {
    let scene = common::coarse_case1(&["scheme.vxsph=None"]);
    Simulation::from_scene_with(&scene, |set| {
        set.replace::<VxsphPlugin>(MirrorWalls);
    });
}

#[test]
fn the_core_alone_runs_steps_and_moves_nothing() {
    // No plugin: no integrator, no equation of state, no grid re-sort. The engine still
    // gathers, steps its clock and writes back; the fluid stays as spawned, at ρ₀ with its
    // hydrostatic pressure.
    let scene = scene();
    let mut sim = Simulation::core(&scene);
    assert!(sim.plugins().is_empty());
    let state = |sim: &mut Simulation| {
        let mut q = sim
            .world
            .query::<(&ParticleId, &Position, &Velocity, &Density, &Pressure)>();
        let mut rows: Vec<_> = q
            .iter(&sim.world)
            .map(|(id, x, u, rho, p)| (id.0, x.0, u.0, rho.0, p.0))
            .collect();
        rows.sort_by_key(|row| row.0);
        rows
    };
    let spawned = state(&mut sim);
    sim.run_steps(5).unwrap();
    assert_eq!(state(&mut sim), spawned);
    assert_eq!(sim.clock().step, 5);
    let store = sim.world.resource::<slosh_ecs::particles::ParticleStore>();
    assert!(store.rho.iter().all(|&rho| rho == 1000.0));
    assert!(store.pressure.iter().any(|&p| p > 1000.0));
    assert_eq!(store.start_pos, store.pos);
}
