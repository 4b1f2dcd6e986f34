//! Scenes: everything a run needs, read from a RON file.
//!
//! A scene holds the tank, the fluid body, the tank motion, the numerical scheme, the probes,
//! the output settings and the end time. The optional blocks decide which systems run (see
//! `systems/mod.rs`): a scene without `motion` has no tank-motion system, one without
//! `shifting` no APD, and so on, so a scene models no more than it needs.
//!
//! Unknown fields are errors. Every error names the file, line, column and field path; see
//! [`load`].

pub mod blocks;
mod bundled;
mod check;
mod error;
mod load;
mod scheme_file;
mod text;

pub use blocks::{Blocks, Findings, Form, SceneBlock, Section, register_block};
pub use bundled::{
    BUNDLED, SCHEMES, bundled, bundled_scheme, scheme_flag, shipped_scheme,
    use_overrides_for_bundled, use_scheme_for_bundled,
};
pub use check::{Finding, MAX_ITEMS, Severity, check, check_name, lattice_neighbour_counts};
pub use error::SceneError;
pub use load::{
    LoadedScene, check_motion_tables, load, load_str, load_str_with_scheme, load_with_scheme,
};
pub use scheme_file::SchemeFile;
pub use text::{Location, locate, set_value};

use serde::{Deserialize, Serialize};

/// A complete scene: the engine's own fields, and the blocks of the plugins it switches on
/// (`probes`, `sensors`, `loads`, ...; see [`blocks`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Free-text name shown in the output metadata.
    pub name: String,
    /// Tank geometry.
    pub tank: TankSpec,
    /// The fluid and its initial shape.
    pub fluid: FluidSpec,
    /// Prescribed tank motion; `None` keeps the tank at rest (no motion system runs).
    pub motion: Option<Motion>,
    /// The numerical scheme.
    pub scheme: Scheme,
    /// Output settings.
    pub output: OutputSpec,
    /// Simulated end time \[s\].
    pub end_time: f64,
    /// The plugins' blocks written at the scene's top level, by name.
    pub blocks: Blocks,
}

const SCENE_FIELDS: &[&str] = &[
    "name", "tank", "fluid", "motion", "scheme", "output", "end_time",
];

impl<'de> Deserialize<'de> for Scene {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Fields;
        impl<'de> serde::de::Visitor<'de> for Fields {
            type Value = Scene;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a scene")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Scene, A::Error> {
                use serde::de::Error;
                let (mut name, mut tank, mut fluid, mut motion) = (None, None, None, None);
                let (mut scheme, mut output, mut end_time) = (None, None, None);
                let blocks =
                    blocks::read_section(map, Section::Scene, SCENE_FIELDS, |key, map| {
                        match key {
                            "name" => name = Some(map.next_value()?),
                            "tank" => tank = Some(map.next_value()?),
                            "fluid" => fluid = Some(map.next_value()?),
                            "motion" => motion = Some(map.next_value()?),
                            "scheme" => scheme = Some(map.next_value()?),
                            "output" => output = Some(map.next_value()?),
                            "end_time" => end_time = Some(map.next_value()?),
                            _ => return Ok(false),
                        }
                        Ok(true)
                    })?;
                Ok(Scene {
                    name: name.unwrap_or_default(),
                    tank: tank.ok_or_else(|| A::Error::missing_field("tank"))?,
                    fluid: fluid.ok_or_else(|| A::Error::missing_field("fluid"))?,
                    motion: motion.unwrap_or_default(),
                    scheme: scheme.ok_or_else(|| A::Error::missing_field("scheme"))?,
                    output: output.unwrap_or_default(),
                    end_time: end_time.ok_or_else(|| A::Error::missing_field("end_time"))?,
                    blocks,
                })
            }
        }
        d.deserialize_struct("Scene", SCENE_FIELDS, Fields)
    }
}

/// The scene a simulation was built from, as a resource for systems that need its settings
/// (a plugin reads its block from it: `sim.world.resource::<SceneResource>().0.get::<T>()`).
#[derive(bevy_ecs::resource::Resource, Clone, Debug)]
pub struct SceneResource(pub Scene);

/// The closed rectangular tank.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Width L between the side walls \[m\].
    pub length: f64,
    /// Height H to the roof \[m\].
    pub height: f64,
}

/// The fluid: its lattice spacing, reference density and initial body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Initial particle spacing Δx \[m\]; h, the particle count and the masses follow it.
    pub spacing: f64,
    /// Reference density ρ₀ [kg/m³].
    #[serde(default = "default_density")]
    pub density: f64,
    /// The initial shape of the fluid.
    pub body: FluidBody,
    /// Each initial position displaced by up to this distance \[m\] along each axis, by a
    /// fixed pseudo-random field (default 0: the lattice itself). With a round-off-sized
    /// value (1e-12) two runs show how far each result moves for round-off alone: the
    /// spread within which two builds or two pair kernels count as equal.
    #[serde(default)]
    pub perturbation: f64,
}

fn default_density() -> f64 {
    1000.0
}

/// Initial shape of the fluid, at rest with hydrostatic pressure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum FluidBody {
    /// A layer across the whole tank width, of still depth `depth` \[m\], with an optional
    /// first-mode initial surface D + a·cos(π s / L), s = distance from the left wall.
    Layer {
        /// Still-water depth D \[m\].
        depth: f64,
        /// Amplitude a of the first-mode initial surface \[m\]; 0 for a flat surface.
        #[serde(default)]
        first_mode_amplitude: f64,
    },
    /// A rectangular column against the left wall (dam break).
    Column {
        /// Base width a \[m\].
        width: f64,
        /// Height \[m\].
        height: f64,
    },
}

/// Prescribed tank motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Motion {
    /// Horizontal sway x_T(t) = A sin(ωt + φ) (the paper's; the same as `Rigid` with a
    /// harmonic `surge` alone).
    Sway {
        /// Amplitude A \[m\].
        amplitude: f64,
        /// Angular frequency ω [rad/s].
        frequency: f64,
        /// Phase φ \[rad\].
        #[serde(default)]
        phase: f64,
    },
    /// Any planar rigid motion: the pivot translates by (surge, heave) and the tank turns
    /// about it by the roll angle (counter-clockwise positive, seen with x to the right and
    /// z up: a positive roll lowers the left wall). A degree of freedom left `None` stays 0.
    Rigid {
        /// The pivot, a point fixed in the tank, in tank coordinates (x from the tank's
        /// centre, z from its bottom) \[m\]; default the centre of the bottom.
        #[serde(default)]
        pivot: (f64, f64),
        /// Horizontal displacement of the pivot \[m\].
        #[serde(default)]
        surge: Option<MotionSignal>,
        /// Vertical displacement of the pivot \[m\].
        #[serde(default)]
        heave: Option<MotionSignal>,
        /// Roll angle about the pivot \[rad\] (a table in degrees takes
        /// `scale: 0.017453292519943295`).
        #[serde(default)]
        roll: Option<MotionSignal>,
    },
}

/// One degree of freedom of a [`Motion::Rigid`] as a function of time (`src/motion.rs`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MotionSignal {
    /// Held at this value (a tank tilted at rest).
    Constant(f64),
    /// a sin(ωt + φ).
    Harmonic {
        /// Amplitude a (m, or rad for roll).
        amplitude: f64,
        /// Angular frequency ω [rad/s].
        frequency: f64,
        /// Phase φ \[rad\].
        #[serde(default)]
        phase: f64,
    },
    /// Recorded samples: a CSV file of `time, value` rows (header and `#` comments
    /// allowed), sorted in time, covering the run; a relative path is taken from the scene
    /// file's folder.
    Table {
        /// The CSV file.
        file: String,
        /// How values between the samples follow.
        #[serde(default)]
        interpolation: Interpolation,
        /// Each value is multiplied by this (e.g. degrees to radians); default 1.
        #[serde(default = "default_scale")]
        scale: f64,
    },
}

fn default_scale() -> f64 {
    1.0
}

/// Interpolation between a motion table's samples (`src/motion.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Interpolation {
    /// Natural cubic spline: continuous acceleration.
    #[default]
    Cubic,
    /// Straight lines; velocity and acceleration from central differences at the samples.
    Linear,
}

impl Motion {
    /// The (surge, heave, roll) signals and the pivot of this motion: `Sway` is a harmonic
    /// surge about the bottom's centre.
    pub fn rigid(&self) -> RigidMotionSpec<'_> {
        match self {
            Self::Sway {
                amplitude,
                frequency,
                phase,
            } => RigidMotionSpec {
                pivot: (0.0, 0.0),
                surge: Some(std::borrow::Cow::Owned(MotionSignal::Harmonic {
                    amplitude: *amplitude,
                    frequency: *frequency,
                    phase: *phase,
                })),
                heave: None,
                roll: None,
            },
            Self::Rigid {
                pivot,
                surge,
                heave,
                roll,
            } => RigidMotionSpec {
                pivot: *pivot,
                surge: surge.as_ref().map(std::borrow::Cow::Borrowed),
                heave: heave.as_ref().map(std::borrow::Cow::Borrowed),
                roll: roll.as_ref().map(std::borrow::Cow::Borrowed),
            },
        }
    }

    /// Every signal of the motion with its field path (`motion.surge`, ...), for checks.
    pub fn signals_mut(&mut self) -> Vec<(&'static str, &mut MotionSignal)> {
        match self {
            Self::Sway { .. } => Vec::new(),
            Self::Rigid {
                surge, heave, roll, ..
            } => [
                ("motion.surge", surge),
                ("motion.heave", heave),
                ("motion.roll", roll),
            ]
            .into_iter()
            .filter_map(|(path, s)| s.as_mut().map(|s| (path, s)))
            .collect(),
        }
    }
}

/// A motion as pivot and signals (see [`Motion::rigid`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RigidMotionSpec<'a> {
    /// Pivot in tank coordinates \[m\].
    pub pivot: (f64, f64),
    /// Surge of the pivot.
    pub surge: Option<std::borrow::Cow<'a, MotionSignal>>,
    /// Heave of the pivot.
    pub heave: Option<std::borrow::Cow<'a, MotionSignal>>,
    /// Roll about the pivot.
    pub roll: Option<std::borrow::Cow<'a, MotionSignal>>,
}

impl MotionSignal {
    /// The largest |value|, |rate| and |second derivative| of a harmonic or constant
    /// signal, for the scene's sanity warnings; `None` for a table (known once read).
    pub fn peaks(&self) -> Option<[f64; 3]> {
        match *self {
            Self::Constant(v) => Some([v.abs(), 0.0, 0.0]),
            Self::Harmonic {
                amplitude,
                frequency,
                ..
            } => {
                let (a, w) = (amplitude.abs(), frequency.abs());
                Some([a, a * w, a * w * w])
            }
            Self::Table { .. } => None,
        }
    }
}

/// The numerical scheme: the engine's own numbers, and the blocks of the scheme's plugins
/// (`viscosity`, `free_surface`, `shifting`, ...; an optional block left `None` leaves its
/// system out).
#[derive(Clone, Debug, PartialEq)]
pub struct Scheme {
    /// h / Δx (paper: 1.33).
    pub smoothing_ratio: f64,
    /// Reference speed of sound c₀ [m/s] (paper: 40).
    pub sound_speed: f64,
    /// Tait exponent γ (paper: 7).
    pub gamma: f64,
    /// Gravitational acceleration g [m/s²].
    pub gravity: f64,
    /// Fixed time step Δt \[s\] (paper: 1.5e-4).
    pub time_step: f64,
    /// A run stops when max |ρ/ρ₀ − 1| exceeds this bound (default 0.2: twice the 10 %
    /// compressibility WCSPH is designed for; a wall impact legitimately compresses the
    /// impacting particles by the water-hammer u/c₀, about 0.1 at the c₀ = 10 u_max rule).
    pub density_bound: f64,
    /// The scheme's plugin blocks, by name.
    pub blocks: Blocks,
}

const SCHEME_FIELDS: &[&str] = &[
    "smoothing_ratio",
    "sound_speed",
    "gamma",
    "gravity",
    "time_step",
    "density_bound",
];

impl<'de> Deserialize<'de> for Scheme {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Fields;
        impl<'de> serde::de::Visitor<'de> for Fields {
            type Value = Scheme;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a scheme")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Scheme, A::Error> {
                let mut numbers = [None::<f64>; SCHEME_FIELDS.len()];
                let blocks =
                    blocks::read_section(map, Section::Scheme, SCHEME_FIELDS, |key, map| {
                        match SCHEME_FIELDS.iter().position(|n| *n == key) {
                            Some(i) => numbers[i] = Some(map.next_value()?),
                            None => return Ok(false),
                        }
                        Ok(true)
                    })?;
                let [
                    smoothing_ratio,
                    sound_speed,
                    gamma,
                    gravity,
                    time_step,
                    density_bound,
                ] = numbers;
                Ok(Scheme {
                    smoothing_ratio: smoothing_ratio.unwrap_or(1.33),
                    sound_speed: sound_speed.unwrap_or(40.0),
                    gamma: gamma.unwrap_or(7.0),
                    gravity: gravity.unwrap_or(9.81),
                    time_step: time_step
                        .ok_or_else(|| serde::de::Error::missing_field("time_step"))?,
                    density_bound: density_bound.unwrap_or(0.2),
                    blocks,
                })
            }
        }
        d.deserialize_struct("Scheme", SCHEME_FIELDS, Fields)
    }
}

/// A wall of the tank.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Wall {
    /// The side wall at x = −L/2.
    Left,
    /// The side wall at x = +L/2.
    Right,
    /// The bottom, z = 0.
    Bottom,
    /// The roof, z = H.
    Roof,
}

/// How often the sensors and the loads are logged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum LoadRate {
    /// With every output frame (`output.rate`).
    #[default]
    Output,
    /// After every time step: impacts last milliseconds.
    EveryStep,
}

/// Output settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output rate \[Hz\] (paper: 11.11), independent of Δt.
    #[serde(default = "default_rate")]
    pub rate: f64,
    /// Write the particles every k-th output (probes and stats keep the full rate).
    #[serde(default = "default_one")]
    pub particle_every: u32,
    /// Finish the MCAP chunk every N outputs, so a killed run loses at most N frames.
    #[serde(default = "default_flush_every")]
    pub flush_every: u32,
    /// How often `/sensors/<name>` and `/loads` are logged.
    #[serde(default)]
    pub load_rate: LoadRate,
}

fn default_rate() -> f64 {
    11.11
}
fn default_one() -> u32 {
    1
}
fn default_flush_every() -> u32 {
    10
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            rate: default_rate(),
            particle_every: 1,
            flush_every: default_flush_every(),
            load_rate: LoadRate::Output,
        }
    }
}

impl Scene {
    /// The block of type `T`, in whichever section it is written.
    pub fn get<T: SceneBlock>(&self) -> Option<&T> {
        self.blocks_of::<T>().get()
    }

    /// The block of type `T`, to change in place.
    pub fn get_mut<T: SceneBlock>(&mut self) -> Option<&mut T> {
        self.blocks_of_mut::<T>().get_mut()
    }

    /// Sets (`Some`) or removes (`None`) the block of type `T`.
    pub fn set<T: SceneBlock>(&mut self, block: Option<T>) {
        self.blocks_of_mut::<T>().set(block);
    }

    fn blocks_of<T: SceneBlock>(&self) -> &Blocks {
        match T::SECTION {
            Section::Scheme => &self.scheme.blocks,
            Section::Scene => &self.blocks,
        }
    }

    fn blocks_of_mut<T: SceneBlock>(&mut self) -> &mut Blocks {
        match T::SECTION {
            Section::Scheme => &mut self.scheme.blocks,
            Section::Scene => &mut self.blocks,
        }
    }

    /// Smoothing length h = ratio · Δx.
    pub fn smoothing_length(&self) -> f64 {
        self.scheme.smoothing_ratio * self.fluid.spacing
    }

    /// The still-water level: fluid area divided by the tank width \[m\].
    pub fn still_level(&self) -> f64 {
        match self.fluid.body {
            FluidBody::Layer { depth, .. } => depth,
            FluidBody::Column { width, height } => width * height / self.tank.length,
        }
    }

    /// Number of whole steps to reach `end_time`.
    pub fn step_count(&self) -> u64 {
        (self.end_time / self.scheme.time_step).round().max(0.0) as u64
    }
}
