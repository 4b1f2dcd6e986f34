//! Pressure sensors flush with the tank walls, as an experiment's transducers: each reads
//! the fluid's pressure averaged over its face, logged on `/sensors/<name>`.
//!
//! The reading at a point of the face is the Shepard-normalised kernel interpolation of the
//! pressures of the fluid particles and of the wall's ghosts around it,
//! p(x) = Σ pⱼ Vⱼ W(x − rⱼ) / Σ Vⱼ W(x − rⱼ), Vⱼ = mⱼ/ρⱼ. With the ghosts the support is
//! whole on both sides of the wall, and their pressure continues the fluid's into the wall
//! with the gradient the body force sets (`free_slip_walls.rs`), so a pressure field linear
//! across the wall, the hydrostatic one, is read exactly at the wall; over the fluid alone
//! the interpolation would read the pressure a third of the support inside (−6 % on the
//! bottom of a 15 cm layer at Δx = 1 cm). The point is *wet* when the fluid alone fills at
//! least [`WET_COVERAGE`] of the support around it (Σ_fluid Vⱼ W ≥ 0.1; a point on a wall
//! under still water has about 0.5), else it reads 0 Pa, the air's gauge pressure. The
//! face is sampled at points at most half a particle spacing apart across its diameter (one
//! point for a point sensor) and the reading is their mean, dry points counting 0, as a
//! transducer integrates its membrane; `wetted` is the share of wet points.
//!
//! The readings are taken after each step on its final state (`StepSet::Probes`), with the
//! pressures of the step's last evaluation.

use crate::particles::{GhostParticles, ParticleStore};
use crate::prelude::*;
use crate::scene::{Findings, Form, LoadRate, SceneBlock, Section, Wall, check_name};

/// Σ Vⱼ W below which a face point is dry.
pub const WET_COVERAGE: f64 = 0.1;

/// The scene's wall pressure sensors as written, `sensors: [...]`; none, no sensor system.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(transparent)]
pub struct SensorSpecs(pub Vec<SensorSpec>);

/// A pressure sensor flush with a wall.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Name; the sensor is logged on `/sensors/<name>`.
    pub name: String,
    /// The wall it sits on.
    pub wall: Wall,
    /// Where along the wall its centre is \[m\]: the height above the bottom on a side
    /// wall, x (tank centre 0) on the bottom or the roof.
    pub position: f64,
    /// Diameter of its face \[m\]: the reading averages the pressure over it (0: a point).
    #[serde(default)]
    pub diameter: f64,
}

impl SceneBlock for SensorSpecs {
    const NAME: &'static str = "sensors";
    const SECTION: Section = Section::Scene;
    const FORM: Form = Form::Plain;

    /// Names unique and usable in a topic, each sensor on its wall.
    fn check(&self, scene: &Scene, findings: &mut Findings) {
        let mut names = std::collections::HashSet::new();
        let (l, h) = (scene.tank.length, scene.tank.height);
        for (k, sensor) in self.0.iter().enumerate() {
            let field = |f: &str| Self::path(&format!("[{k}].{f}"));
            check_name("sensor", &field("name"), &sensor.name, &mut names, findings);
            let (lo, hi, along) = match sensor.wall {
                Wall::Left | Wall::Right => (0.0, h, "the height above the bottom"),
                Wall::Bottom | Wall::Roof => (-0.5 * l, 0.5 * l, "x (tank centre 0)"),
            };
            if !(sensor.position.is_finite() && sensor.position >= lo && sensor.position <= hi) {
                findings.error(
                    field("position"),
                    format!(
                        "{} is off the {:?} wall: the position is {along}, in [{lo}, {hi}] m",
                        sensor.position, sensor.wall
                    ),
                );
            }
            if !(sensor.diameter.is_finite()
                && sensor.diameter >= 0.0
                && sensor.diameter <= hi - lo)
            {
                findings.error(
                    field("diameter"),
                    format!(
                        "must be zero or positive and fit on the wall ({} m), got {}",
                        hi - lo,
                        sensor.diameter
                    ),
                );
            }
        }
    }

    fn plugin(&self, scene: &Scene) -> Option<Box<dyn Plugin>> {
        (!self.0.is_empty()).then(|| {
            Box::new(PressureSensorsPlugin {
                sensors: self.0.clone(),
                every_step: scene.output.load_rate == LoadRate::EveryStep,
            }) as Box<dyn Plugin>
        })
    }
}

/// The wall sensors of a scene.
pub struct PressureSensorsPlugin {
    /// The sensors.
    pub sensors: Vec<SensorSpec>,
    /// Log after every step (else with each output frame).
    pub every_step: bool,
}

/// One sensor: its face points (tank frame) and its topic.
#[derive(Clone, Debug)]
pub struct Sensor {
    /// Points sampling its face, on the wall.
    pub face: Vec<Point>,
    /// `/sensors/<name>`.
    pub topic: ProbeTopicId,
}

/// Every sensor, as a resource.
#[derive(Resource, Clone, Debug)]
pub struct Sensors(pub Vec<Sensor>);

const SCHEMA: &str = r#"{
  "title": "slosh.PressureSensor",
  "type": "object",
  "properties": {
    "time": {"type": "number", "description": "simulated time [s]"},
    "pressure": {"type": "number", "description": "pressure averaged over the sensor's face (gauge, 0 where dry) [Pa]"},
    "wetted": {"type": "number", "description": "share of the face in the fluid, 0 to 1"}
  },
  "required": ["time", "pressure", "wetted"]
}"#;

/// The points sampling a sensor's face: on its wall, across its diameter, at most half a
/// spacing apart (the centre alone for a point sensor).
pub fn face_points(spec: &SensorSpec, tank: &Tank, spacing: Real) -> Vec<Point> {
    let d = spec.diameter;
    let n = if d > 0.0 {
        1 + (d / (0.5 * wide(spacing))).ceil() as usize
    } else {
        1
    };
    (0..n)
        .map(|k| {
            let along = if n == 1 {
                spec.position
            } else {
                spec.position + d * (k as f64 / (n - 1) as f64 - 0.5)
            };
            match spec.wall {
                Wall::Left => Point::new(wide(tank.left()), along),
                Wall::Right => Point::new(wide(tank.right()), along),
                Wall::Bottom => Point::new(along, 0.0),
                Wall::Roof => Point::new(along, wide(tank.height)),
            }
        })
        .collect()
}

/// The pressure at `point` and the fluid's coverage there: the Shepard interpolation over
/// the fluid particles and the wall ghosts within the support (found through the grid's
/// cells), and Σ Vⱼ W over the fluid particles alone.
pub fn pressure_at(
    store: &ParticleStore,
    ghosts: &GhostParticles,
    grid: &NeighbourGrid,
    kernel: &QuinticKernel,
    point: Point,
) -> (f64, f64) {
    let (fluid, ghost) = (store.fields(), ghosts.fields());
    let (mut num, mut den, mut coverage) = (0.0, 0.0, 0.0);
    let slots = grid
        .fluid_slots_near(point)
        .map(|k| (&fluid, k, true))
        .chain(grid.ghost_slots_near(point).map(|k| (&ghost, k, false)));
    for (view, k, is_fluid) in slots {
        let r2 = narrow2(view.pos[k] - point).length_squared();
        if grid.in_support(r2) {
            let w = wide(kernel.value(r2.sqrt()) * view.mass[k] / view.rho[k]);
            num += w * wide(view.pressure[k]);
            den += w;
            if is_fluid {
                coverage += w;
            }
        }
    }
    (if den > 0.0 { num / den } else { 0.0 }, coverage)
}

/// A sensor's reading: the mean over its face of the wet points' pressures (dry: 0), and
/// the share of wet points.
pub fn read(
    face: &[Point],
    store: &ParticleStore,
    ghosts: &GhostParticles,
    grid: &NeighbourGrid,
    kernel: &QuinticKernel,
) -> (f64, f64) {
    let (mut sum, mut wet) = (0.0, 0usize);
    for &x in face {
        let (p, coverage) = pressure_at(store, ghosts, grid, kernel, x);
        if coverage >= WET_COVERAGE {
            sum += p;
            wet += 1;
        }
    }
    let n = face.len() as f64;
    (sum / n, wet as f64 / n)
}

impl Plugin for PressureSensorsPlugin {
    fn build(&self, sim: &mut Simulation) {
        let tank = *sim.world.resource::<Tank>();
        let spacing = sim.world.resource::<crate::fluid::Fluid>().spacing;
        let mut sensors = Vec::new();
        for spec in &self.sensors {
            let mut topics = sim.world.resource_mut::<ProbeTopics>();
            let topic = topics.declare(
                format!("/sensors/{}", spec.name),
                "slosh.PressureSensor",
                SCHEMA,
                &[
                    ("pressure", ProbeValue::Number(0.0)),
                    ("wetted", ProbeValue::Number(0.0)),
                ],
            );
            if self.every_step {
                topics.log_every_step(topic);
            }
            sensors.push(Sensor {
                face: face_points(spec, &tank, spacing),
                topic,
            });
        }
        sim.insert_resource(Sensors(sensors));
        sim.add_systems(Step, read_sensors.in_set(StepSet::Probes));
    }
}

/// Reads every sensor into its topic.
pub fn read_sensors(
    sensors: Res<Sensors>,
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    grid: Res<NeighbourGrid>,
    fluid: Res<crate::fluid::Fluid>,
    topics: Res<ProbeTopics>,
) {
    for sensor in &sensors.0 {
        let (p, wetted) = read(&sensor.face, &store, &ghosts, &grid, &fluid.kernel);
        topics.set(sensor.topic, 0, ProbeValue::Number(p));
        topics.set(sensor.topic, 1, ProbeValue::Number(wetted));
    }
}
