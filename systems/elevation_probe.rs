//! Free-surface elevation probes, the paper's definition: the mean elevation of the
//! free-surface particles whose x lies in a window around the probe (paper: x = −0.815 m,
//! window −0.825…−0.805 m), reported above the still-water level.
//!
//! A particle's centre sits half a spacing below the surface it represents, so the mean
//! centre height is raised by `surface_offset`·Δx (0.5 by default; 0 gives the paper's raw
//! mean). With no free-surface particle in the window (a dry or fully submerged window), the
//! highest particle in the window stands in; with no particle at all, the elevation is −D.
//! Probes read the components: they are ordinary ECS systems.

use crate::fluid::Fluid;
use crate::math::wide;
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
}

impl Plugin for ElevationProbePlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(ProbeReadings {
            probes: self.probes.clone(),
            still_level: self.still_level,
            readings: Vec::with_capacity(self.probes.len()),
        });
        sim.add_systems(Step, read_elevation_probes.in_set(StepSet::Probes));
    }
}

/// Reads every probe from the particle components.
pub fn read_elevation_probes(
    mut probes: ResMut<ProbeReadings>,
    particles: Query<(&Position, &Phase)>,
    fluid: Res<Fluid>,
) {
    let probes = &mut *probes;
    probes.readings.clear();
    for spec in &probes.probes {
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
    }
}
