//! A custom probe in one file, touching no engine file: the pressure on the left wall at a
//! given height, interpolated from the particles with the SPH kernel (Shepard-normalised),
//! added to the engine's `StepSet::Probes` set, and published as the MCAP topic
//! `/probes/wall_pressure` through the engine's `ProbeTopics`.
//!
//! Its settings are a scene block of its own, `wall_pressure_probe: (height: 0.1)` at the
//! scene's top level: one type that is read from the scene file, checked with the scene (a
//! height off the wall is a `file:line:column` error, exit 2) and builds the plugin. One
//! line, `register_block::<WallPressureProbe>()`, makes scenes read it; `Simulation::from_scene`
//! then builds the probe wherever a scene has the block.
//!
//! ```text
//! cargo run --release --example wall_pressure_probe -- scenes/case1.ron 0.1 2.0
//! ```
//! prints `time,pressure` rows for the wall point (x = −L/2, z = 0.1 m) up to t = 2 s, and
//! writes the run, the new topic with it, to `out/wall_pressure_probe.mcap` (Foxglove plots
//! `/probes/wall_pressure.pressure`). The height is handed to the scene as
//! `--set wall_pressure_probe=(height: 0.1)` would be; a scene file may hold the block itself.

use slosh_ecs::fluid::Fluid;
use slosh_ecs::output::{McapOutputPlugin, RunMetadata, close_output};
use slosh_ecs::prelude::*;
use slosh_ecs::scene::{Findings, Form, SceneBlock, Section, register_block};

/// The probe's scene block, and its plugin: one resource, one topic and one system.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct WallPressureProbe {
    /// Height of the wall point above the bottom [m].
    height: f64,
}

impl SceneBlock for WallPressureProbe {
    const NAME: &'static str = "wall_pressure_probe";
    const SECTION: Section = Section::Scene;
    const FORM: Form = Form::Plain;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        if !(self.height >= 0.0 && self.height <= scene.tank.height) {
            findings.error(
                Self::path("height"),
                format!(
                    "{} m is off the left wall (0 to {} m)",
                    self.height, scene.tank.height
                ),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(self.clone()))
    }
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
                ("height", ProbeValue::Number(self.height)),
            ],
        );
        sim.insert_resource(WallPressure {
            height: self.height as Real,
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
    let height = args.get(2).map_or("0.1", String::as_str);
    let end: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1.0);
    register_block::<WallPressureProbe>();
    let block = format!("wall_pressure_probe=(height: {height})");
    let loaded = match slosh_ecs::scene::load(std::path::Path::new(scene_path), &[block]) {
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
