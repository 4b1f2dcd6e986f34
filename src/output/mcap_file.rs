//! The MCAP file, written with the official `foxglove` SDK: well-known protobuf schemas for
//! the particles and the tank frame, explicit JSON schemas for the probes and statistics.
//!
//! Topics:
//! * `/particles` — `foxglove.PointCloud` in frame `tank`: packed little-endian `x`, `y`,
//!   `vx`, `vy`, `pressure`, `density` (float32) and `phase` (uint8, 0 interior, 1 free surface).
//! * `/tf` — `foxglove.FrameTransform` `world` → `tank`, translation = tank displacement.
//! * `/tank/walls` — `foxglove.SceneUpdate`: the tank outline (floor, walls, roof) in frame
//!   `tank`, frame-locked, re-sent with every frame so that seeking always finds it.
//! * every topic the probes declare in [`ProbeTopics`], with the schema they give: the stock
//!   elevation probes' `/probes/<name>` — JSON `slosh.ElevationProbe`: `elevation` [m above
//!   the still level], `x`, `surface_particles`, `time`.
//! * `/stats` — JSON `slosh.RunStats`: see [`RunStats`].
//!
//! Log time is simulated time, in nanoseconds from an epoch at t = 0 (a run has no
//! meaningful wall-clock epoch, and playback then shows simulated seconds directly).
//!
//! With a live address the same channels are also served by the SDK's Foxglove WebSocket
//! server (protocol `foxglove.sdk.v1`) while the run goes on.

use super::{OutputClock, ProbeTopics, RunStats, output_due};
use crate::clock::SimClock;
use crate::fluid::Fluid;
use crate::math::{Real, wide};
use crate::particles::{
    Density, GhostParticles, ParticleId, ParticleStore, Phase, Position, Pressure, Velocity,
};
use crate::prelude::{Plugin, Simulation, StepSet};
use crate::schedule::Step;
use crate::tank::{Tank, TankKinematics, WallContacts};
use bevy_ecs::prelude::*;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{
    Color, FrameTransform, LinePrimitive, PackedElementField, Point3, PointCloud, Pose, Quaternion,
    SceneEntity, SceneUpdate, Vector3,
};
use foxglove::{
    Channel, ChannelBuilder, Context, McapWriteOptions, McapWriter, McapWriterHandle,
    PartialMetadata, RawChannel, Schema, WebSocketServerHandle,
};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Key/value facts about the run, stored as the MCAP metadata record `run`.
pub type RunMetadata = BTreeMap<String, String>;

const STATS_SCHEMA: &str = r#"{
  "title": "slosh.RunStats",
  "type": "object",
  "properties": {
    "time": {"type": "number", "description": "simulated time [s]"},
    "step": {"type": "integer"},
    "dt": {"type": "number", "description": "time step [s]"},
    "particles": {"type": "integer", "description": "fluid particle count"},
    "ghosts": {"type": "integer", "description": "ghost particle count"},
    "free_surface_particles": {"type": "integer"},
    "volume": {"type": "number", "description": "sum of m/rho [m^2 per m breadth]"},
    "settled_level": {"type": "number", "description": "volume / tank width [m]"},
    "kinetic_energy": {"type": "number", "description": "tank frame [J/m]"},
    "potential_energy": {"type": "number", "description": "[J/m]"},
    "max_density_deviation": {"type": "number", "description": "max |rho/rho0 - 1|"},
    "centre_of_mass_x": {"type": "number", "description": "horizontal centre of mass, tank frame [m]"},
    "centre_of_mass_z": {"type": "number", "description": "vertical centre of mass [m]"},
    "wall_reflections": {"type": "integer", "description": "particles reflected back from a wall since the start"}
  },
  "required": ["time", "step", "dt", "particles", "volume", "settled_level", "kinetic_energy", "potential_energy", "max_density_deviation"]
}"#;

/// Logs the run to an MCAP file.
pub struct McapOutputPlugin {
    writer: std::sync::Mutex<Option<McapOutput>>,
}

impl McapOutputPlugin {
    /// Creates (or truncates) `path` and writes the run metadata. The directory is created
    /// if missing.
    pub fn create(path: &Path, metadata: RunMetadata) -> std::io::Result<Self> {
        Self::create_with_live(path, metadata, None)
    }

    /// As [`Self::create`], and serves the channels live on `live` (`host:port`) with the
    /// Foxglove WebSocket server.
    pub fn create_with_live(
        path: &Path,
        metadata: RunMetadata,
        live: Option<&str>,
    ) -> std::io::Result<Self> {
        let output = McapOutput::create(path, metadata, live)?;
        Ok(Self {
            writer: std::sync::Mutex::new(Some(output)),
        })
    }
}

impl Plugin for McapOutputPlugin {
    fn build(&self, sim: &mut Simulation) {
        let output = self
            .writer
            .lock()
            .expect("the output plugin is built once")
            .take()
            .expect("the output plugin is built once");
        let spec = sim.world.resource::<crate::scene::SceneResource>().0.output;
        sim.insert_resource(output);
        sim.insert_resource(OutputClock {
            period: 1.0 / spec.rate,
            frames: 0,
        });
        sim.add_systems(
            Step,
            (write_step_topics, write_frame.run_if(output_due))
                .chain()
                .in_set(StepSet::Output),
        );
    }
}

/// The open file and its channels.
#[derive(Resource)]
pub struct McapOutput {
    path: PathBuf,
    handle: Option<McapWriterHandle<BufWriter<File>>>,
    particles: Channel<PointCloud>,
    tf: Channel<FrameTransform>,
    walls: Channel<SceneUpdate>,
    stats: Arc<RawChannel>,
    /// The channel of each declared probe topic, by its index in [`ProbeTopics`] (`None`
    /// where it could not be opened).
    probes: Vec<Option<Arc<RawChannel>>>,
    context: Arc<Context>,
    buffer: Vec<u8>,
    /// Wall time spent in output so far [s].
    seconds: f64,
    live: Option<WebSocketServerHandle>,
}

impl McapOutput {
    /// Starts the live server on `live`, then creates the file. Each error names what
    /// failed (`--live ADDR: ...`, `PATH: cannot create the output file: ...`); the server
    /// comes first, so that a bad address or a busy port leaves an existing file as it was.
    fn create(path: &Path, metadata: RunMetadata, live: Option<&str>) -> std::io::Result<Self> {
        let context = Context::new();
        let live = live.map(|addr| start_live(&context, addr)).transpose()?;
        let named = |e: std::io::Error| {
            std::io::Error::new(
                e.kind(),
                format!("{}: cannot create the output file: {e}", path.display()),
            )
        };
        if let Some(dir) = path.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir).map_err(named)?;
        }
        let file = BufWriter::new(File::create(path).map_err(named)?);
        let options = McapWriteOptions::new().compression(Some(foxglove::McapCompression::Zstd));
        let handle = McapWriter::with_options(options)
            .context(&context)
            .create(file)
            .map_err(|e| named(std::io::Error::other(e)))?;
        handle
            .write_metadata("run", metadata)
            .map_err(|e| named(std::io::Error::other(e)))?;
        let particles = ChannelBuilder::new("/particles")
            .context(&context)
            .build::<PointCloud>();
        let tf = ChannelBuilder::new("/tf")
            .context(&context)
            .build::<FrameTransform>();
        let walls = ChannelBuilder::new("/tank/walls")
            .context(&context)
            .build::<SceneUpdate>();
        let stats = json_channel(&context, "/stats", "slosh.RunStats", STATS_SCHEMA)?;
        Ok(Self {
            path: path.to_path_buf(),
            handle: Some(handle),
            particles,
            tf,
            walls,
            stats,
            probes: Vec::new(),
            context,
            buffer: Vec::new(),
            seconds: 0.0,
            live,
        })
    }

    /// Finishes the file: last chunk, summary, footer; stops the live server. Idempotent.
    pub fn close(&mut self) -> std::io::Result<()> {
        if let Some(server) = self.live.take() {
            server.stop().wait_blocking();
        }
        match self.handle.take() {
            Some(h) => h.close().map(|_| ()).map_err(std::io::Error::other),
            None => Ok(()),
        }
    }
}

/// The Foxglove WebSocket server of `--live ADDR` (`host:port`), on the run's channels.
fn start_live(context: &Arc<Context>, addr: &str) -> std::io::Result<WebSocketServerHandle> {
    let invalid = |why: String| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("--live {addr}: {why}"),
        )
    };
    let (host, port) = addr
        .rsplit_once(':')
        .and_then(|(h, p)| Some((h, p.parse::<u16>().ok()?)))
        .ok_or_else(|| invalid("expected HOST:PORT".into()))?;
    context
        .websocket_server()
        .name("slosh-ecs")
        .bind(host, port)
        .start_blocking()
        .map_err(|e| invalid(e.to_string()))
}

fn json_channel(
    context: &Arc<Context>,
    topic: &str,
    name: &str,
    schema: &str,
) -> std::io::Result<Arc<RawChannel>> {
    ChannelBuilder::new(topic)
        .context(context)
        .message_encoding("json")
        .schema(Schema::new(name, "jsonschema", schema.as_bytes().to_vec()))
        .build_raw()
        .map_err(std::io::Error::other)
}

/// Closes the run's MCAP file, if the simulation has one, and returns the wall time spent
/// writing output \[s\] (0 without a file).
pub fn close_output(world: &mut World) -> std::io::Result<f64> {
    match world.get_resource_mut::<McapOutput>() {
        Some(mut out) => {
            let started = std::time::Instant::now();
            out.close()?;
            out.seconds += started.elapsed().as_secs_f64();
            Ok(out.seconds)
        }
        None => Ok(0.0),
    }
}

fn identity_pose() -> Pose {
    Pose {
        position: Some(Vector3::default()),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    }
}

fn timestamp(log_time: u64) -> foxglove::messages::Timestamp {
    foxglove::messages::Timestamp::new(
        (log_time / 1_000_000_000) as u32,
        (log_time % 1_000_000_000) as u32,
    )
}

/// The tank outline as one closed line in the tank frame (x horizontal, y vertical).
fn tank_outline(tank: &Tank, stamp: foxglove::messages::Timestamp) -> SceneUpdate {
    let corner = |x: Real, y: Real| Point3 {
        x: wide(x),
        y: wide(y),
        z: 0.0,
    };
    let (l, r, h) = (tank.left(), tank.right(), tank.height);
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(stamp),
            frame_id: "tank".to_string(),
            id: "tank".to_string(),
            frame_locked: true,
            lines: vec![LinePrimitive {
                r#type: foxglove::messages::line_primitive::Type::LineLoop as i32,
                pose: Some(identity_pose()),
                thickness: 3.0,
                scale_invariant: true,
                points: vec![corner(l, 0.0), corner(r, 0.0), corner(r, h), corner(l, h)],
                color: Some(Color {
                    r: 0.85,
                    g: 0.85,
                    b: 0.85,
                    a: 1.0,
                }),
                ..LinePrimitive::default()
            }],
            ..SceneEntity::default()
        }],
    }
}

fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

impl McapOutput {
    /// Logs the probe topics of the frame (`every_step` false) or of the step (true) at
    /// simulated time `t`, opening the channels of topics declared since the last call.
    fn log_probe_topics(&mut self, probes: &ProbeTopics, t: f64, every_step: bool) {
        for declared in &probes.topics()[self.probes.len()..] {
            let channel = json_channel(
                &self.context,
                &declared.topic,
                &declared.schema_name,
                &declared.schema,
            );
            if let Err(e) = &channel {
                eprintln!("warning: cannot create {}: {e}", declared.topic);
            }
            self.probes.push(channel.ok());
        }
        for (index, channel) in self.probes.iter().enumerate() {
            if let Some(channel) = channel
                && probes.topics()[index].every_step == every_step
            {
                channel.log_with_meta(
                    probes.message(index, t).to_string().as_bytes(),
                    PartialMetadata {
                        log_time: Some(nanos(t)),
                    },
                );
            }
        }
    }
}

/// Logs the topics marked [`ProbeTopics::log_every_step`], after every step.
pub fn write_step_topics(
    mut out: ResMut<McapOutput>,
    clock: Res<SimClock>,
    probes: Res<ProbeTopics>,
) {
    if probes.topics().iter().any(|p| p.every_step) {
        let started = std::time::Instant::now();
        out.log_probe_topics(&probes, clock.time, true);
        out.seconds += started.elapsed().as_secs_f64();
    }
}

/// Writes one output frame: particles (every k-th frame), transform, probes and stats.
#[allow(clippy::too_many_arguments)]
pub fn write_frame(
    mut out: ResMut<McapOutput>,
    mut clock_out: ResMut<OutputClock>,
    clock: Res<SimClock>,
    scene: Res<crate::scene::SceneResource>,
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    fluid: Res<Fluid>,
    tank: Res<Tank>,
    kinematics: Res<TankKinematics>,
    probes: Res<ProbeTopics>,
    contacts: Res<WallContacts>,
    particles: Query<(
        &ParticleId,
        &Position,
        &Velocity,
        &Pressure,
        &Density,
        &Phase,
    )>,
) {
    let started = std::time::Instant::now();
    let out = &mut *out;
    let t = clock.time;
    let log_time = nanos(t);
    let spec = scene.0.output;
    if clock_out
        .frames
        .is_multiple_of(u64::from(spec.particle_every))
    {
        const STRIDE: u32 = 25;
        out.buffer.clear();
        for (_, pos, vel, p, rho, phase) in &particles {
            for v in [
                pos.0.x as Real,
                pos.0.y as Real,
                vel.0.x,
                vel.0.y,
                p.0,
                rho.0,
            ] {
                out.buffer.extend_from_slice(&(v as f32).to_le_bytes());
            }
            out.buffer.push(*phase as u8);
        }
        let field = |name: &str, offset: u32, ty: NumericType| PackedElementField {
            name: name.to_string(),
            offset,
            r#type: ty as i32,
        };
        let cloud = PointCloud {
            timestamp: Some(timestamp(log_time)),
            frame_id: "tank".to_string(),
            pose: Some(identity_pose()),
            point_stride: STRIDE,
            fields: vec![
                field("x", 0, NumericType::Float32),
                field("y", 4, NumericType::Float32),
                field("vx", 8, NumericType::Float32),
                field("vy", 12, NumericType::Float32),
                field("pressure", 16, NumericType::Float32),
                field("density", 20, NumericType::Float32),
                field("phase", 24, NumericType::Uint8),
            ],
            data: out.buffer.clone().into(),
        };
        out.particles.log_with_time(&cloud, log_time);
    }
    let origin = kinematics.tank_origin();
    let transform = FrameTransform {
        timestamp: Some(timestamp(log_time)),
        parent_frame_id: "world".to_string(),
        child_frame_id: "tank".to_string(),
        translation: Some(Vector3 {
            x: origin.x,
            y: origin.y,
            z: 0.0,
        }),
        // The roll about the axis normal to the (x, y) plane the particles are drawn in.
        rotation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: (0.5 * kinematics.angle).sin(),
            w: (0.5 * kinematics.angle).cos(),
        }),
    };
    out.tf.log_with_time(&transform, log_time);
    if let Some(server) = &out.live {
        server.broadcast_time(log_time);
    }
    out.walls
        .log_with_time(&tank_outline(&tank, timestamp(log_time)), log_time);
    out.log_probe_topics(&probes, t, false);
    let stats = RunStats::measure(&store, ghosts.len(), &fluid, &tank, &clock, contacts.total);
    if let Ok(json) = serde_json::to_vec(&stats) {
        out.stats.log_with_meta(
            &json,
            PartialMetadata {
                log_time: Some(log_time),
            },
        );
    }
    clock_out.frames += 1;
    if clock_out.frames.is_multiple_of(u64::from(spec.flush_every))
        && let Some(h) = &out.handle
        && let Err(e) = h.flush()
    {
        eprintln!("warning: flushing {}: {e}", out.path.display());
    }
    out.seconds += started.elapsed().as_secs_f64();
}
