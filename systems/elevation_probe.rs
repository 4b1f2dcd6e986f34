//! Free-surface elevation probes, the paper's definition: the mean elevation of the
//! free-surface particles whose x lies in a window around the probe (paper: x = −0.815 m,
//! window −0.825…−0.805 m), reported above the still-water level.
//!
//! A particle's centre sits half a spacing below the surface it represents, so the mean
//! centre height is raised by `surface_offset`·Δx (0.5 by default; 0 gives the paper's raw
//! mean). With no free-surface particle in the window (a dry or fully submerged window), the
//! highest particle in the window stands in; with no particle at all, the elevation is −D.
//! Probes read the components: they are ordinary ECS systems. Each probe publishes the
//! topic `/probes/<name>` (JSON `slosh.ElevationProbe`: `elevation`, `x`,
//! `surface_particles`, `time`) through the engine's [`ProbeTopics`].

use crate::fluid::Fluid;
use crate::math::wide;
use crate::output::{ProbeTopicId, ProbeTopics, ProbeValue};
use crate::particles::{Phase, Position};
use crate::prelude::*;
use crate::scene::ProbeSpec;

/// The elevation probes of a scene.
pub struct ElevationProbePlugin {
    /// The probes.
    pub probes: Vec<ProbeSpec>,
    /// Still-water level the elevation is measured from \[m\].
    pub still_level: f64,
}

/// One probe's latest reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeReading {
    /// Elevation above the still-water level \[m\].
    pub elevation: f64,
    /// Free-surface particles averaged.
    pub surface_particles: u32,
}

/// The probes and their latest readings (updated every step).
#[derive(Resource, Clone, Debug, Default)]
pub struct ProbeReadings {
    /// Probe definitions.
    pub probes: Vec<ProbeSpec>,
    /// Still-water level \[m\].
    pub still_level: f64,
    /// Latest readings, one per probe, in the order of `probes`.
    pub readings: Vec<ProbeReading>,
    /// Each probe's output topic, in the order of `probes`.
    topics: Vec<ProbeTopicId>,
}

/// The JSON schema of one probe's message.
const PROBE_SCHEMA: &str = r#"{
  "title": "slosh.ElevationProbe",
  "type": "object",
  "properties": {
    "time": {"type": "number", "description": "simulated time [s]"},
    "elevation": {"type": "number", "description": "free-surface elevation above the still-water level [m]"},
    "x": {"type": "number", "description": "probe centre, tank frame [m]"},
    "surface_particles": {"type": "integer", "description": "free-surface particles averaged"}
  },
  "required": ["time", "elevation", "x", "surface_particles"]
}"#;

/// Field indices of a probe's topic, in the order [`ElevationProbePlugin`] declares them.
const ELEVATION: usize = 0;
const SURFACE_PARTICLES: usize = 2;

impl Plugin for ElevationProbePlugin {
    fn build(&self, sim: &mut Simulation) {
        let mut topics = sim.world.resource_mut::<ProbeTopics>();
        let topics = self
            .probes
            .iter()
            .map(|spec| {
                topics.declare(
                    format!("/probes/{}", spec.name),
                    "slosh.ElevationProbe",
                    PROBE_SCHEMA,
                    &[
                        ("elevation", ProbeValue::Number(0.0)),
                        ("x", ProbeValue::Number(spec.x)),
                        ("surface_particles", ProbeValue::Count(0)),
                    ],
                )
            })
            .collect();
        sim.insert_resource(ProbeReadings {
            probes: self.probes.clone(),
            still_level: self.still_level,
            readings: Vec::with_capacity(self.probes.len()),
            topics,
        });
        sim.add_systems(Step, read_elevation_probes.in_set(StepSet::Probes));
    }
}

/// Reads every probe from the particle components, and sets its topic's fields.
pub fn read_elevation_probes(
    mut probes: ResMut<ProbeReadings>,
    topics: Res<ProbeTopics>,
    particles: Query<(&Position, &Phase)>,
    fluid: Res<Fluid>,
) {
    let probes = &mut *probes;
    probes.readings.clear();
    for (spec, &topic) in probes.probes.iter().zip(&probes.topics) {
        let half = 0.5 * spec.width;
        let (mut sum, mut count) = (0.0, 0u32);
        let mut highest = f64::NEG_INFINITY;
        for (pos, phase) in &particles {
            if (pos.0.x - spec.x).abs() <= half {
                highest = highest.max(pos.0.y);
                if *phase == Phase::FreeSurface {
                    sum += pos.0.y;
                    count += 1;
                }
            }
        }
        let centre = if count > 0 {
            sum / f64::from(count)
        } else {
            highest
        };
        let elevation = if centre.is_finite() {
            centre + spec.surface_offset * wide(fluid.spacing) - probes.still_level
        } else {
            -probes.still_level
        };
        probes.readings.push(ProbeReading {
            elevation,
            surface_particles: count,
        });
        topics.set(topic, ELEVATION, ProbeValue::Number(elevation));
        topics.set(
            topic,
            SURFACE_PARTICLES,
            ProbeValue::Count(u64::from(count)),
        );
    }
}
