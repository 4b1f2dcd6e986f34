//! Free-surface elevation probes, the paper's definition: the mean elevation of the
//! free-surface particles whose x lies in a window around the probe (paper: x = −0.815 m,
//! window −0.825…−0.805 m), reported above the still-water level.
//!
//! A particle's centre sits half a spacing below the surface it represents, so the mean
//! centre height is raised by `surface_offset`·Δx (0.5 by default; 0 gives the paper's raw
//! mean). With no free-surface particle in the window (a dry or fully submerged window), the
//! highest particle in the window stands in; with no particle at all, the elevation is −D.
//!
//! Not in the paper: `surface: Connected(gap)` counts only the water column standing on the
//! bottom, as a wave gauge sees it (the paper's reading counts a droplet or a film left on
//! the roof above the window as surface: docs/validation.md, Case 2). See
//! [`ProbeSurface`] and `connected_surface`.
//!
//! Probes read the components: they are ordinary ECS systems. Each probe publishes the
//! topic `/probes/<name>` (JSON `slosh.ElevationProbe`: `elevation`, `x`,
//! `surface_particles`, `time`) through the engine's [`ProbeTopics`].

use crate::fluid::Fluid;
use crate::math::wide;
use crate::particles::{Phase, Position};
use crate::prelude::*;
use crate::probe_topics::{ProbeTopicId, ProbeTopics, ProbeValue};
use crate::scene::{Findings, Form, SceneBlock, Section, check_name};

/// The scene's elevation probes, `probes: [...]`; none, no probe system.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(transparent)]
pub struct Probes(pub Vec<ProbeSpec>);

/// A free-surface elevation probe (the paper's definition, unless `surface` says otherwise).
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Name; the probe is logged on `/probes/<name>`.
    pub name: String,
    /// Probe centre x \[m\], tank frame (centre at 0).
    pub x: f64,
    /// Window width \[m\]: free-surface particles with |x − centre| ≤ width/2 are averaged.
    #[serde(default = "default_probe_width")]
    pub width: f64,
    /// The surface lies this many spacings above the mean centre of the surface particles
    /// (0.5: a particle's area extends half a spacing above its centre; 0: the paper's raw mean).
    #[serde(default = "default_surface_offset")]
    pub surface_offset: f64,
    /// Which free-surface particles of the window count (default: all, the paper's).
    #[serde(default)]
    pub surface: ProbeSurface,
}

/// Which free-surface particles in a probe's window make its reading.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Deserialize)]
pub enum ProbeSurface {
    /// Every free-surface particle in the window (the paper's definition). A detached
    /// particle (a droplet, a film left on the roof) in the window counts too.
    #[default]
    All,
    /// Only those of the water column standing on the tank bottom, as a wave gauge sees it:
    /// the particles of a band around the window (`gap` spacings wider on each side, so
    /// that a window one spacing wide still sees an unbroken column) taken upwards from the
    /// bottom, the column ending at the first vertical gap wider than `gap` spacings;
    /// droplets and roof films above the gap do not count, and with no surface particle of
    /// the column in the window its highest particle there (else its top) stands in.
    Connected {
        /// Widest vertical gap inside the column, in particle spacings (above 1: the rows
        /// of a settled column lie one spacing apart).
        gap: f64,
    },
}

fn default_probe_width() -> f64 {
    0.02
}
fn default_surface_offset() -> f64 {
    0.5
}

impl SceneBlock for Probes {
    const NAME: &'static str = "probes";
    const SECTION: Section = Section::Scene;
    const FORM: Form = Form::Plain;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        let l = scene.tank.length;
        let mut names = std::collections::HashSet::new();
        for (k, p) in self.0.iter().enumerate() {
            let field = |f: &str| Self::path(&format!("[{k}].{f}"));
            check_name("probe", &field("name"), &p.name, &mut names, findings);
            if !(p.x.is_finite() && p.x > -0.5 * l && p.x < 0.5 * l) {
                findings.error(
                    field("x"),
                    format!("{} m is outside the tank (walls at ±{} m)", p.x, 0.5 * l),
                );
            }
            if !(p.width.is_finite() && p.width > 0.0) {
                findings.error(field("width"), format!("must be positive, got {}", p.width));
            }
            if !p.surface_offset.is_finite() {
                findings.error(field("surface_offset"), "must be finite");
            }
            if let ProbeSurface::Connected { gap } = p.surface
                && !(gap.is_finite() && gap > 1.0)
            {
                findings.error(
                    field("surface.gap"),
                    format!(
                        "must be above 1 spacing (the rows of a settled column lie one apart), got {gap}"
                    ),
                );
            }
        }
    }

    fn plugin(&self, scene: &Scene) -> Option<Box<dyn Plugin>> {
        (!self.0.is_empty()).then(|| {
            Box::new(ElevationProbePlugin {
                probes: self.0.clone(),
                still_level: scene.still_level(),
            }) as Box<dyn Plugin>
        })
    }
}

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

/// The probes and their latest readings (updated every step). The probes are fixed when
/// the plugin is built (their topics are declared then).
#[derive(Resource, Clone, Debug, Default)]
pub struct ProbeReadings {
    /// Probe definitions.
    probes: Vec<ProbeSpec>,
    /// Still-water level \[m\].
    still_level: f64,
    /// Latest readings, one per probe, in the order of [`Self::probes`].
    pub readings: Vec<ProbeReading>,
    /// Each probe's output topic, in the order of `probes`.
    topics: Vec<ProbeTopicId>,
    /// Scratch of a connected probe: the particles of its band.
    band: Vec<BandParticle>,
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

/// Index of the `elevation` field of a probe's topic (the fields in the order
/// [`ElevationProbePlugin`] declares them: `elevation`, `x`, `surface_particles`).
const ELEVATION: usize = 0;
/// Index of the `surface_particles` field (`x`, index 1, is set once, at the declaration).
const SURFACE_PARTICLES: usize = 2;

impl ProbeReadings {
    /// The probe definitions, in the order of [`Self::readings`].
    pub fn probes(&self) -> &[ProbeSpec] {
        &self.probes
    }
}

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
        // A connected probe's scratch, sized for twice the particles its band holds at rest
        // spacing over the tank's height (never more than all the particles), so that the
        // step does not allocate.
        let spacing = wide(sim.world.resource::<Fluid>().spacing);
        let height = wide(sim.world.resource::<Tank>().height);
        let particles = sim.world.resource::<ParticleStore>().len();
        let band = self
            .probes
            .iter()
            .filter_map(|spec| match spec.surface {
                ProbeSurface::Connected { gap } => {
                    let across = spec.width / spacing + 2.0 * gap + 2.0;
                    let band = 2.0 * across * (height / spacing + 2.0);
                    Some(band.min(particles as f64) as usize)
                }
                ProbeSurface::All => None,
            })
            .max()
            .unwrap_or(0);
        sim.insert_resource(ProbeReadings {
            probes: self.probes.clone(),
            still_level: self.still_level,
            readings: Vec::with_capacity(self.probes.len()),
            topics,
            band: Vec::with_capacity(band),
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
    let spacing = wide(fluid.spacing);
    probes.readings.clear();
    for (spec, &topic) in probes.probes.iter().zip(&probes.topics) {
        let half = 0.5 * spec.width;
        let (centre, count) = match spec.surface {
            ProbeSurface::All => all_surface(
                particles
                    .iter()
                    .filter(|(pos, _)| (pos.0.x - spec.x).abs() <= half)
                    .map(|(pos, phase)| (pos.0.y, *phase == Phase::FreeSurface)),
            ),
            ProbeSurface::Connected { gap } => {
                let gap = gap * spacing;
                probes.band.clear();
                probes
                    .band
                    .extend(particles.iter().filter_map(|(pos, phase)| {
                        let dx = (pos.0.x - spec.x).abs();
                        (dx <= half + gap).then_some(BandParticle {
                            z: pos.0.y,
                            in_window: dx <= half,
                            surface: *phase == Phase::FreeSurface,
                        })
                    }));
                connected_surface(&mut probes.band, gap)
            }
        };
        let elevation = match centre {
            Some(z) => z + spec.surface_offset * spacing - probes.still_level,
            None => -probes.still_level,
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

/// The paper's reading of a window's particles (height, free surface or not): the mean
/// height of its free-surface particles and their count; with none, the highest particle's
/// height; `None` for an empty window.
fn all_surface(window: impl Iterator<Item = (f64, bool)>) -> (Option<f64>, u32) {
    let (mut sum, mut count) = (0.0, 0u32);
    let mut highest = f64::NEG_INFINITY;
    for (z, surface) in window {
        highest = highest.max(z);
        if surface {
            sum += z;
            count += 1;
        }
    }
    let centre = if count > 0 {
        sum / f64::from(count)
    } else {
        highest
    };
    (centre.is_finite().then_some(centre), count)
}

/// One particle of a connected probe's band: its height, whether it lies in the probe's
/// window (the band is wider) and whether it is on the free surface.
#[derive(Clone, Copy, Debug, PartialEq)]
struct BandParticle {
    z: f64,
    in_window: bool,
    surface: bool,
}

/// The reading of the water column standing on the bottom. The band's particles (the window
/// widened by `gap` on each side, so that a window one spacing wide still sees an unbroken
/// column) are sorted upwards from the bottom (z = 0); the column ends at the first vertical
/// gap wider than `gap` \[m\]. The reading is the mean height of the column's free-surface
/// particles in the window and their count; with none, the highest of its particles in the
/// window, else the column's top; `None` when no particle lies within `gap` of the bottom.
fn connected_surface(band: &mut [BandParticle], gap: f64) -> (Option<f64>, u32) {
    band.sort_unstable_by(|a, b| a.z.total_cmp(&b.z));
    let (mut sum, mut count) = (0.0, 0u32);
    let (mut top, mut highest_in_window) = (None, None);
    for p in band.iter() {
        if p.z - top.unwrap_or(0.0) > gap {
            break;
        }
        top = Some(p.z);
        if p.in_window {
            highest_in_window = Some(p.z);
            if p.surface {
                sum += p.z;
                count += 1;
            }
        }
    }
    if count > 0 {
        (Some(sum / f64::from(count)), count)
    } else {
        (highest_in_window.or(top), 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A column of rows 0.01 m apart from z = 0.005 to 0.095 m, its top row free surface,
    /// with a droplet at 0.5 m, flagged free surface too; every other row lies just
    /// outside the window (in the band only).
    fn column_with_droplet() -> Vec<BandParticle> {
        let mut band: Vec<BandParticle> = (0..10)
            .map(|row| BandParticle {
                z: 0.005 + 0.01 * f64::from(row),
                in_window: row % 2 == 1,
                surface: row == 9,
            })
            .collect();
        band.insert(
            3,
            BandParticle {
                z: 0.5,
                in_window: true,
                surface: true,
            },
        );
        band
    }

    fn in_window(band: &[BandParticle]) -> impl Iterator<Item = (f64, bool)> + '_ {
        band.iter()
            .filter(|p| p.in_window)
            .map(|p| (p.z, p.surface))
    }

    #[test]
    fn the_paper_s_reading_counts_a_droplet_and_the_connected_one_does_not() {
        let mut band = column_with_droplet();
        let (all, n_all) = all_surface(in_window(&band));
        assert_eq!(n_all, 2);
        assert!((all.unwrap() - 0.5 * (0.095 + 0.5)).abs() < 1e-12);
        // The window's own rows lie 0.02 m apart: the band's rows between them keep the
        // column whole for a gap of 0.015 m.
        let (connected, n) = connected_surface(&mut band, 0.015);
        assert_eq!(n, 1);
        assert!((connected.unwrap() - 0.095).abs() < 1e-12);
    }

    #[test]
    fn a_column_without_surface_particles_reads_its_top_and_a_dry_window_nothing() {
        let mut band: Vec<BandParticle> = column_with_droplet()
            .into_iter()
            .map(|p| BandParticle {
                surface: false,
                ..p
            })
            .collect();
        assert_eq!(all_surface(in_window(&band)), (Some(0.5), 0));
        let (top, n) = connected_surface(&mut band, 0.015);
        assert_eq!(n, 0);
        assert!((top.unwrap() - 0.095).abs() < 1e-12);
        // Only a droplet, far above the bottom: no column.
        let mut droplet = [BandParticle {
            z: 0.5,
            in_window: true,
            surface: true,
        }];
        assert_eq!(connected_surface(&mut droplet, 0.015), (None, 0));
        assert_eq!(all_surface(std::iter::empty()), (None, 0));
    }
}
