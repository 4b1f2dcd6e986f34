//! A custom probe in one file, touching no engine file: the pressure on the left wall at a
//! given height, interpolated from the particles with the SPH kernel (Shepard-normalised),
//! added to the engine's `StepSet::Probes` set.
//!
//! ```text
//! cargo run --release --example wall_pressure_probe -- scenes/case1.ron 0.1 2.0
//! ```
//! prints `time,pressure` rows for the wall point (x = −L/2, z = 0.1 m) up to t = 2 s.

use slosh_ecs::fluid::Fluid;
use slosh_ecs::prelude::*;

/// The plugin: one resource and one system.
struct WallPressureProbe {
    height: Real,
}

/// The probe's latest reading.
#[derive(Resource)]
struct WallPressure {
    height: Real,
    pressure: Real,
}

impl Plugin for WallPressureProbe {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(WallPressure {
            height: self.height,
            pressure: 0.0,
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
    sim.add_plugin(WallPressureProbe { height });
    println!("time,pressure");
    let mut step = 0u64;
    while sim.clock().time < end {
        if let Err(d) = sim.step() {
            eprintln!("error: {d}");
            std::process::exit(1);
        }
        step += 1;
        if step.is_multiple_of(100) {
            let p = sim.world.resource::<WallPressure>().pressure;
            println!("{:.4},{:.2}", sim.clock().time, p);
        }
    }
}
