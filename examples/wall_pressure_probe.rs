//! A custom probe in one file, touching no engine file: the pressure on the left wall at a
//! given height, interpolated from the particles with the SPH kernel (Shepard-normalised),
//! added to the engine's `StepSet::Probes` set, and published as the MCAP topic
//! `/probes/wall_pressure` through the engine's `ProbeTopics`.
//!
//! ```text
//! cargo run --release --example wall_pressure_probe -- scenes/case1.ron 0.1 2.0
//! ```
//! prints `time,pressure` rows for the wall point (x = −L/2, z = 0.1 m) up to t = 2 s, and
//! writes the run, the new topic with it, to `out/wall_pressure_probe.mcap` (Foxglove plots
//! `/probes/wall_pressure.pressure`).

use slosh_ecs::fluid::Fluid;
use slosh_ecs::output::{McapOutputPlugin, RunMetadata, close_output};
use slosh_ecs::prelude::*;

/// The plugin: one resource, one topic and one system.
struct WallPressureProbe {
    height: Real,
}

/// The probe's latest reading, and its topic.
#[derive(Resource)]
struct WallPressure {
    height: Real,
    pressure: Real,
    topic: ProbeTopicId,
}

const SCHEMA: &str = r#"{
  "title": "example.WallPressure",
  "type": "object",
  "properties": {
    "time": {"type": "number", "description": "simulated time [s]"},
    "pressure": {"type": "number", "description": "pressure on the left wall [Pa]"},
    "height": {"type": "number", "description": "height of the wall point [m]"}
  }
}"#;

impl Plugin for WallPressureProbe {
    fn build(&self, sim: &mut Simulation) {
        let topic = sim.world.resource_mut::<ProbeTopics>().declare(
            "/probes/wall_pressure",
            "example.WallPressure",
            SCHEMA,
            &[
                ("pressure", ProbeValue::Number(0.0)),
                ("height", ProbeValue::Number(wide(self.height))),
            ],
        );
        sim.insert_resource(WallPressure {
            height: self.height,
            pressure: 0.0,
            topic,
        });
        sim.add_systems(Step, read_wall_pressure.in_set(StepSet::Probes));
    }
}

/// p(r_w) = Σ pⱼ (mⱼ/ρⱼ) W(r_w − rⱼ) / Σ (mⱼ/ρⱼ) W(r_w − rⱼ) over the fluid particles.
fn read_wall_pressure(
    store: Res<ParticleStore>,
    fluid: Res<Fluid>,
    tank: Res<Tank>,
    mut probe: ResMut<WallPressure>,
    topics: Res<ProbeTopics>,
) {
    let point = Point::new(wide(tank.left()), wide(probe.height));
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..store.len() {
        let r = narrow2(point - store.pos[k]).length();
        if r < fluid.kernel.support() {
            let w = fluid.kernel.value(r) * store.mass[k] / store.rho[k];
            num += store.pressure[k] * w;
            den += w;
        }
    }
    probe.pressure = if den > 0.0 { num / den } else { 0.0 };
    topics.set(probe.topic, 0, ProbeValue::Number(wide(probe.pressure)));
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene_path = args.get(1).map_or("scenes/case1.ron", String::as_str);
    let height: Real = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.1);
    let end: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let loaded = match slosh_ecs::scene::load(std::path::Path::new(scene_path), &[]) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let mut sim = Simulation::from_scene(&loaded.scene);
    let file = std::path::Path::new("out/wall_pressure_probe.mcap");
    match McapOutputPlugin::create(file, RunMetadata::new()) {
        Ok(output) => sim.add_plugin(output),
        Err(e) => {
            eprintln!("error: cannot create {}: {e}", file.display());
            std::process::exit(2);
        }
    };
    sim.add_plugin(WallPressureProbe { height });
    println!("time,pressure");
    let mut step = 0u64;
    let mut failed = false;
    while sim.clock().time < end {
        if let Err(d) = sim.step() {
            // The file is closed below: what was written up to the failure stays readable.
            eprintln!("error: {d}");
            failed = true;
            break;
        }
        step += 1;
        if step.is_multiple_of(100) {
            let p = sim.world.resource::<WallPressure>().pressure;
            println!("{:.4},{:.2}", sim.clock().time, p);
        }
    }
    if let Err(e) = close_output(&mut sim.world) {
        eprintln!("error: closing {}: {e}", file.display());
        failed = true;
    }
    if failed {
        std::process::exit(1);
    }
}
