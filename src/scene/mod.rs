//! Scenes: everything a run needs, read from a RON file.
//!
//! A scene holds the tank, the fluid body, the tank motion, the numerical scheme, the probes,
//! the output settings and the end time. The optional blocks decide which systems run (see
//! `systems/mod.rs`): a scene without `motion` has no tank-motion system, one without
//! `shifting` no APD, and so on, so a scene models no more than it needs.
//!
//! Unknown fields are errors. Every error names the file, line, column and field path; see
//! [`load`].

mod bundled;
mod check;
mod error;
mod load;
mod scheme_file;
mod text;

pub use bundled::{BUNDLED, bundled, bundled_scheme, use_scheme_for_bundled};
pub use check::{Finding, MAX_ITEMS, Severity, check, lattice_neighbour_counts};
pub use error::SceneError;
pub use load::{
    LoadedScene, check_motion_tables, load, load_str, load_str_with_scheme, load_with_scheme,
};
pub use scheme_file::SchemeFile;
pub use text::{Location, locate, set_value};

use serde::{Deserialize, Serialize};

/// A complete scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free-text name shown in the output metadata.
    #[serde(default)]
    pub name: String,
    /// Tank geometry.
    pub tank: TankSpec,
    /// The fluid and its initial shape.
    pub fluid: FluidSpec,
    /// Prescribed tank motion; `None` keeps the tank at rest (no motion system runs).
    #[serde(default)]
    pub motion: Option<Motion>,
    /// The numerical scheme.
    pub scheme: Scheme,
    /// Free-surface elevation probes.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Pressure sensors on the walls, each logged on `/sensors/<name>`
    /// (`systems/pressure_sensors.rs`).
    #[serde(default)]
    pub sensors: Vec<SensorSpec>,
    /// Log the fluid's force on each wall, on the whole tank and its moment about the pivot
    /// on `/loads` (`systems/wall_loads.rs`).
    #[serde(default)]
    pub loads: bool,
    /// Output settings.
    #[serde(default)]
    pub output: OutputSpec,
    /// Simulated end time \[s\].
    pub end_time: f64,
}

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

/// The numerical scheme. Optional blocks switch systems on; `None` leaves them out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scheme {
    /// h / Δx (paper: 1.33).
    #[serde(default = "default_smoothing_ratio")]
    pub smoothing_ratio: f64,
    /// Reference speed of sound c₀ [m/s] (paper: 40).
    #[serde(default = "default_sound_speed")]
    pub sound_speed: f64,
    /// Tait exponent γ (paper: 7).
    #[serde(default = "default_gamma")]
    pub gamma: f64,
    /// Gravitational acceleration g [m/s²].
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Fixed time step Δt \[s\] (paper: 1.5e-4).
    pub time_step: f64,
    /// How the wall ghosts' pressure follows from their sources'.
    #[serde(default)]
    pub wall_pressure: WallPressure,
    /// Monaghan artificial viscosity (Eqs. 8–9); `None` for none.
    #[serde(default)]
    pub viscosity: Option<ArtificialViscosity>,
    /// Free-surface detection and the zero-pressure condition; `None` for none.
    #[serde(default)]
    pub free_surface: Option<FreeSurface>,
    /// Periodic density re-initialisation; `None` for none.
    #[serde(default)]
    pub density_correction: Option<DensityCorrection>,
    /// δ-SPH density diffusion in the continuity equation (`systems/density_diffusion.rs`);
    /// `None` for none (the paper's scheme).
    #[serde(default)]
    pub density_diffusion: Option<DensityDiffusion>,
    /// VXSPH in the free-surface layer; `None` for none.
    #[serde(default)]
    pub vxsph: Option<Vxsph>,
    /// APD particle shifting in the interior (Eqs. 10–11); `None` for none.
    #[serde(default)]
    pub shifting: Option<Shifting>,
    /// A run stops when max |ρ/ρ₀ − 1| exceeds this bound (default 0.2: twice the 10 %
    /// compressibility WCSPH is designed for; a wall impact legitimately compresses the
    /// impacting particles by the water-hammer u/c₀, about 0.1 at the c₀ = 10 u_max rule).
    #[serde(default = "default_density_bound")]
    pub density_bound: f64,
}

fn default_smoothing_ratio() -> f64 {
    1.33
}
fn default_sound_speed() -> f64 {
    40.0
}
fn default_gamma() -> f64 {
    7.0
}
fn default_gravity() -> f64 {
    9.81
}
fn default_density_bound() -> f64 {
    0.2
}

/// Pressure of a wall ghost (the paper leaves it open; see `systems/free_slip_walls.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum WallPressure {
    /// The source's pressure plus ρ f·(r_ghost − r_source) where positive: ∂p/∂n = ρ f·n at
    /// the walls the body force presses the fluid onto.
    #[default]
    BodyForce,
    /// The source's pressure: ∂p/∂n = 0 at the wall.
    Mirror,
}

/// Monaghan artificial viscosity Πᵢⱼ (paper Eqs. 8–9).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtificialViscosity {
    /// α (paper: 0.06).
    pub alpha: f64,
    /// θ in the denominator r² + θh² (paper: 0.05).
    pub theta: f64,
}

/// Free-surface detection by neighbour count.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeSurface {
    /// A particle with fewer neighbours (fluid and ghost, self excluded) is on the free
    /// surface. See `docs/scheme.md` for why the scenes use 31, not the paper's 25.
    pub neighbour_threshold: u32,
    /// The pressure of free-surface particles.
    #[serde(default)]
    pub pressure: SurfacePressure,
}

/// Pressure on the free-surface particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SurfacePressure {
    /// The paper's dynamic condition: ρ = ρ₀ and p = 0 on free-surface particles.
    #[default]
    Zero,
    /// Detection only (for VXSPH, APD and the probes); the pressure follows from the
    /// equation of state as in the interior.
    EquationOfState,
}

/// Density re-initialisation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum DensityCorrection {
    /// Shepard filter ρᵢ = Σ mⱼWᵢⱼ / Σ (mⱼ/ρⱼ)Wᵢⱼ every `every` steps (Colagrossi & Landrini 2003).
    Shepard {
        /// Steps between two filters.
        every: u32,
    },
}

/// δ-SPH density diffusion (Molteni & Colagrossi 2009, Fourtakas et al. 2019's form).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DensityDiffusion {
    /// δ (0.1 is the usual choice).
    pub delta: f64,
}

/// Velocity-updated XSPH in the free-surface layer.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vxsph {
    /// ε in uᵢ ← uᵢ + ε Σ (mⱼ/ρ̄ᵢⱼ)(uⱼ − uᵢ)Wᵢⱼ, applied every step (the scenes use 0.02; see
    /// `docs/scheme.md` for the damping measured against ε).
    pub epsilon: f64,
}

/// The APD velocity coefficient of Eq. 10.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ApdVelocity {
    /// The paper's local velocity variance u_c = |Σ(uᵢ − uⱼ)Wᵢⱼ / ΣWᵢⱼ| (Eq. 11).
    Local,
    /// The global maximum speed u_max over the fluid (Eq. 10 as first published).
    Global,
}

/// Artificial particle displacement (Shadloo et al. 2011) in the interior.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shifting {
    /// Which velocity scales the displacement.
    pub velocity: ApdVelocity,
    /// β of Eq. 10 (0.01–0.05 with the global speed; the local form needs none, so 1).
    pub beta: f64,
    /// Largest displacement per step, as a fraction of Δx (not in the paper: a safety bound
    /// against the 1/r² term where neighbours crowd; 0 for none).
    #[serde(default = "default_max_shift")]
    pub max_shift: f64,
    /// Which pair pass takes the sums of Eqs. 10 and 11, and so which velocities Eq. 11 reads
    /// (the paper does not say in which order VXSPH and APD act).
    #[serde(default)]
    pub pass: ShiftingPass,
}

/// Where APD's pair sums are taken (`systems/apd.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ShiftingPass {
    /// A pass of their own after VXSPH: the local velocity variance (Eq. 11) reads the
    /// velocities VXSPH has just smoothed in the free-surface layer.
    #[default]
    AfterVxsph,
    /// The free-surface count's pass, on the corrected state before VXSPH: both corrections
    /// then read the same state, and the step walks its pairs once fewer (the count is one
    /// of APD's sums). With the global speed (Eq. 10) the results are those of `AfterVxsph`
    /// to the last bit; with the local one, Eq. 11 reads the velocities before VXSPH.
    WithFreeSurface,
}

fn default_max_shift() -> f64 {
    0.05
}

/// A free-surface elevation probe (the paper's definition, unless `surface` says otherwise).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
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

/// A pressure sensor flush with a wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
