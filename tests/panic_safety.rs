//! A panic inside a system still leaves a closed, readable MCAP file: the output resource
//! finishes the file when the world is dropped during unwinding.

use slosh_ecs::output::{McapOutputPlugin, RunMetadata};
use slosh_ecs::prelude::*;

mod common;

fn explode(clock: Res<SimClock>) {
    if clock.step == 30 {
        panic!("injected fault");
    }
}

struct Explode;

impl Plugin for Explode {
    fn build(&self, sim: &mut Simulation) {
        sim.add_systems(Step, explode.in_set(StepSet::Last));
    }
}

#[test]
fn a_panicking_system_leaves_a_readable_file() {
    let scene = common::coarse_case1(&["output.rate=250.0"]);
    let dir = common::temp_dir("panic_safety");
    let file = dir.join("p.mcap");
    let path = file.clone();
    let result = std::panic::catch_unwind(move || {
        let mut sim = Simulation::from_scene(&scene);
        sim.add_plugin(McapOutputPlugin::create(&path, RunMetadata::new()).unwrap());
        sim.add_plugin(Explode);
        sim.run_steps(100)
    });
    assert!(result.is_err(), "the injected panic did not happen");
    let bytes = std::fs::read(&file).unwrap();
    assert!(
        mcap::Summary::read(&bytes).unwrap().is_some(),
        "file not closed"
    );
    let stats = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/stats")
        .count();
    // Outputs at 250 Hz with Δt = 4e-4 s: every 10 steps, t = 0 included, up to step 30.
    assert!(stats >= 3, "{stats} stats messages");
}
