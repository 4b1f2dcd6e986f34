//! Reading a run's file for pictures: the times of its particle frames, the chosen frames'
//! particles, the tank's pose at every frame and its outline.

use foxglove::messages::{FrameTransform, PointCloud, SceneUpdate};
use prost::Message as _;
use std::path::Path;

/// The particles of one `/particles` message, tank frame.
#[derive(Clone, Debug, Default)]
pub struct ParticleFrame {
    /// Simulated time \[s\].
    pub time: f64,
    /// Horizontal position \[m\].
    pub x: Vec<f32>,
    /// Vertical position \[m\].
    pub z: Vec<f32>,
    /// Horizontal velocity relative to the tank [m/s].
    pub vx: Vec<f32>,
    /// Vertical velocity relative to the tank [m/s].
    pub vz: Vec<f32>,
    /// Pressure \[Pa\].
    pub pressure: Vec<f32>,
    /// Density [kg/m³].
    pub density: Vec<f32>,
    /// 0 interior, 1 free surface.
    pub phase: Vec<u8>,
}

impl ParticleFrame {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True for a frame without particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Where the tank is in the world: the tank frame's origin and its roll.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TankPose {
    /// Origin of the tank frame in the world \[m\].
    pub translation: (f64, f64),
    /// Roll, counter-clockwise \[rad\].
    pub angle: f64,
}

impl TankPose {
    /// A tank-frame point in the world.
    pub fn to_world(&self, (x, z): (f64, f64)) -> (f64, f64) {
        let (s, c) = self.angle.sin_cos();
        (
            self.translation.0 + c * x - s * z,
            self.translation.1 + s * x + c * z,
        )
    }
}

/// What a picture needs from one run's file.
#[derive(Clone, Debug, Default)]
pub struct RunFile {
    /// The chosen particle frames, in time order.
    pub frames: Vec<ParticleFrame>,
    /// The tank's pose at each `/tf` message, in time order.
    pub poses: Vec<(f64, TankPose)>,
    /// The tank outline's corners, tank frame.
    pub outline: Vec<(f64, f64)>,
    spacing: f64,
}

const NS: f64 = 1e-9;

impl RunFile {
    /// Reads `path`: `choose` gets the times of every particle frame and returns the indices
    /// of those to keep. A file cut short (a killed run) is read up to the damage.
    pub fn read(
        path: &Path,
        choose: impl FnOnce(&[f64]) -> Result<Vec<usize>, String>,
    ) -> Result<Self, String> {
        let name = path.display();
        let bytes = std::fs::read(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
        let messages = || -> Result<_, String> {
            Ok(mcap::MessageStream::new(&bytes)
                .map_err(|e| format!("{name}: not an MCAP file: {e}"))?
                .map_while(Result::ok))
        };
        let mut times = Vec::new();
        let mut file = Self::default();
        for m in messages()? {
            let time = m.log_time as f64 * NS;
            match m.channel.topic.as_str() {
                "/particles" => times.push(time),
                "/tf" => {
                    let tf = FrameTransform::decode(&*m.data)
                        .map_err(|e| format!("{name}: /tf at t = {time} s: {e}"))?;
                    let t = tf.translation.unwrap_or_default();
                    let q = tf.rotation.unwrap_or_default();
                    let angle = 2.0 * q.z.atan2(q.w);
                    file.poses.push((
                        time,
                        TankPose {
                            translation: (t.x, t.y),
                            angle,
                        },
                    ));
                }
                "/tank/walls" if file.outline.is_empty() => {
                    let update = SceneUpdate::decode(&*m.data)
                        .map_err(|e| format!("{name}: /tank/walls: {e}"))?;
                    file.outline = update
                        .entities
                        .iter()
                        .flat_map(|e| &e.lines)
                        .flat_map(|l| &l.points)
                        .map(|p| (p.x, p.y))
                        .collect();
                }
                _ => {}
            }
        }
        if file.outline.len() < 3 {
            return Err(format!(
                "{name}: no tank outline (/tank/walls): not a slosh-ecs run?"
            ));
        }
        let chosen = choose(&times)?;
        let mut index = 0usize;
        for m in messages()? {
            if m.channel.topic != "/particles" {
                continue;
            }
            if chosen.contains(&index) {
                let time = m.log_time as f64 * NS;
                let cloud = PointCloud::decode(&*m.data)
                    .map_err(|e| format!("{name}: /particles at t = {time} s: {e}"))?;
                file.frames
                    .push(decode(&cloud, time).map_err(|e| format!("{name}: {e}"))?);
            }
            index += 1;
        }
        // The particle spacing, for the markers' size: the outline's area shared by the
        // particles at rest would overstate it for a part-filled tank, so the densest frame's
        // bounding box is used.
        file.spacing = file
            .frames
            .iter()
            .filter(|f| f.len() > 1)
            .map(|f| {
                let span = |v: &[f32]| {
                    let (lo, hi) = v
                        .iter()
                        .fold((f32::MAX, f32::MIN), |(a, b), &x| (a.min(x), b.max(x)));
                    f64::from(hi - lo)
                };
                (span(&f.x) * span(&f.z) / f.len() as f64).sqrt()
            })
            .fold(f64::MAX, f64::min);
        if !file.spacing.is_finite() || file.spacing <= 0.0 {
            file.spacing = 0.01;
        }
        Ok(file)
    }

    /// The pose of the last `/tf` message at or before `time` (the first if none).
    pub fn pose_at(&self, time: f64) -> TankPose {
        let k = self.poses.partition_point(|(t, _)| *t <= time + 1e-12);
        self.poses
            .get(k.saturating_sub(1))
            .map(|(_, p)| *p)
            .unwrap_or_default()
    }

    /// The outline's corners, tank frame.
    pub fn outline_corners(&self) -> &[(f64, f64)] {
        &self.outline
    }

    /// The estimated particle spacing \[m\].
    pub fn spacing(&self) -> f64 {
        self.spacing
    }
}

/// The particles of one point cloud, by the field names and types `/particles` declares.
fn decode(cloud: &PointCloud, time: f64) -> Result<ParticleFrame, String> {
    let stride = cloud.point_stride as usize;
    let data = &cloud.data;
    if stride == 0 || !data.len().is_multiple_of(stride) {
        return Err(format!(
            "/particles at t = {time} s: data not a whole number of points"
        ));
    }
    let n = data.len() / stride;
    let offset = |name: &str| {
        cloud
            .fields
            .iter()
            .find(|f| f.name == name)
            .map(|f| f.offset as usize)
            .ok_or_else(|| format!("/particles at t = {time} s: no field `{name}`"))
    };
    let floats = |name: &str| -> Result<Vec<f32>, String> {
        let at = offset(name)?;
        (0..n)
            .map(|k| {
                let b = data
                    .get(k * stride + at..k * stride + at + 4)
                    .ok_or_else(|| format!("/particles: field `{name}` outside the point"))?;
                Ok(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            })
            .collect()
    };
    let phase_at = offset("phase")?;
    Ok(ParticleFrame {
        time,
        x: floats("x")?,
        z: floats("y")?,
        vx: floats("vx")?,
        vz: floats("vy")?,
        pressure: floats("pressure")?,
        density: floats("density")?,
        phase: (0..n)
            .map(|k| data.get(k * stride + phase_at).copied().unwrap_or(0))
            .collect(),
    })
}
