//! Physical sanity checks, run before the first step: an impossible scene is an error, a
//! doubtful one a warning that names the number and why.

use super::blocks::{Findings, scene_blocks};
use super::{FluidBody, Motion, MotionSignal, Scene, SceneError, locate, text::Location};
use crate::kernel::QuinticKernel;
use crate::math::wide;
use std::fmt;

/// How bad a finding is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The scene cannot run.
    Error,
    /// The scene runs, but a number is doubtful.
    Warning,
}

/// One problem with one field.
#[derive(Clone, Debug, PartialEq)]
pub struct Finding {
    /// Error or warning.
    pub severity: Severity,
    /// Field path.
    pub field: String,
    /// What is wrong and why.
    pub message: String,
}

impl Finding {
    /// True for an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The finding as a located [`SceneError`]: the field's line and column in `text`, or the
    /// `--set` override that set it.
    pub fn to_error(&self, origin: &str, text: &str, overrides: &[String]) -> SceneError {
        if let Some(arg) = overrides.iter().rev().find(|a| {
            a.split_once('=')
                .is_some_and(|(p, _)| field_within(&self.field, p.trim()))
        }) {
            return SceneError::new(format!("--set {arg}"), &self.message).field(&self.field);
        }
        let error = SceneError::new(origin, &self.message).field(&self.field);
        match locate(text, &self.field) {
            Ok(Location::Value(r)) => error.at_offset(text, r.start),
            _ => error,
        }
    }
}

/// True if `field` is `path` or lies inside it (`scheme.shifting.beta` in `scheme.shifting`,
/// `probes[0].x` in `probes`): an override of `path` set it.
pub(super) fn field_within(field: &str, path: &str) -> bool {
    field
        .strip_prefix(path)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with('.') || rest.starts_with('['))
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(f, "{kind}: {} (field `{}`)", self.message, self.field)
    }
}

/// The most particles, or neighbour cells, a scene may need: 10⁸ (ids are 32-bit, and
/// 10⁸ particles need about 80 GB).
pub const MAX_ITEMS: f64 = 1e8;

/// Neighbour counts on a flat-surfaced square lattice with support `ratio`·3 spacings:
/// (particles in the top row, particles in the interior), self excluded.
pub fn lattice_neighbour_counts(smoothing_ratio: f64) -> (u32, u32) {
    let reach = wide(QuinticKernel::SUPPORT_RATIO) * smoothing_ratio;
    let n = reach.ceil() as i32;
    let (mut top, mut interior) = (0, 0);
    for i in -n..=n {
        for j in -n..=n {
            let r2 = f64::from(i * i + j * j);
            if (i, j) != (0, 0) && r2 < reach * reach {
                interior += 1;
                if j <= 0 {
                    top += 1;
                }
            }
        }
    }
    (top, interior)
}

/// All findings for a scene, errors first.
pub fn check(scene: &Scene) -> Vec<Finding> {
    let mut out = Vec::new();
    let mut error = |field: &str, message: String| {
        out.push(Finding {
            severity: Severity::Error,
            field: field.to_string(),
            message,
        })
    };
    let positive = |v: f64| v.is_finite() && v > 0.0;

    let (l, hgt) = (scene.tank.length, scene.tank.height);
    if !positive(l) {
        error("tank.length", format!("must be positive, got {l}"));
    }
    if !positive(hgt) {
        error("tank.height", format!("must be positive, got {hgt}"));
    }
    let dx = scene.fluid.spacing;
    if !positive(dx) {
        error("fluid.spacing", format!("must be positive, got {dx}"));
    } else if positive(l) && positive(hgt) && dx > 0.25 * l.min(hgt) {
        error(
            "fluid.spacing",
            format!("{dx} m is more than a quarter of the tank's smaller side"),
        );
    }
    let jiggle = scene.fluid.perturbation;
    if !(jiggle.is_finite() && jiggle >= 0.0 && jiggle <= 0.1 * dx.abs()) {
        error(
            "fluid.perturbation",
            format!("must be between 0 and a tenth of the spacing, got {jiggle}"),
        );
    }
    if !positive(scene.fluid.density) {
        error(
            "fluid.density",
            format!("must be positive, got {}", scene.fluid.density),
        );
    }
    match scene.fluid.body {
        FluidBody::Layer {
            depth,
            first_mode_amplitude: a,
        } => {
            if !positive(depth) {
                error("fluid.body.depth", format!("must be positive, got {depth}"));
            } else if depth + a.abs() > hgt {
                error(
                    "fluid.body.depth",
                    format!(
                        "the fluid (depth {depth} m + surface amplitude {a} m) does not fit under the roof at {hgt} m"
                    ),
                );
            }
            if !a.is_finite() || a.abs() >= depth {
                error(
                    "fluid.body.first_mode_amplitude",
                    format!("|{a}| must be below the depth {depth} m"),
                );
            }
        }
        FluidBody::Column { width, height } => {
            if !positive(width) || width > l {
                error(
                    "fluid.body.width",
                    format!("must be positive and at most the tank length {l} m, got {width}"),
                );
            }
            if !positive(height) || height > hgt {
                error(
                    "fluid.body.height",
                    format!("must be positive and at most the tank height {hgt} m, got {height}"),
                );
            }
        }
    }

    let s = &scene.scheme;
    if !positive(s.smoothing_ratio) || s.smoothing_ratio > 4.0 {
        error(
            "scheme.smoothing_ratio",
            format!("h/Δx must be in (0, 4], got {}", s.smoothing_ratio),
        );
    }
    if positive(dx) && positive(l) && positive(hgt) {
        // Sizes the engine could not hold, refused here rather than by running out of
        // memory: the tank full of particles bounds the fluid, and the neighbour grid has
        // one cell per support + starting skin over the tank and one around it.
        let particles = l * hgt / (dx * dx);
        if particles > MAX_ITEMS {
            error(
                "fluid.spacing",
                format!(
                    "Δx = {dx} m would give up to {particles:.2e} particles in the tank; at most \
                     {MAX_ITEMS:.0e} (about 800 bytes each)"
                ),
            );
        } else if positive(s.smoothing_ratio) {
            let cell = (1.0 + wide(crate::neighbours::SKIN_FRACTION))
                * wide(QuinticKernel::SUPPORT_RATIO)
                * s.smoothing_ratio
                * dx;
            let cells = (l / cell + 2.0) * (hgt / cell + 2.0);
            if cells > MAX_ITEMS {
                error(
                    "scheme.smoothing_ratio",
                    format!(
                        "h/Δx = {} makes {cells:.2e} neighbour cells; at most {MAX_ITEMS:.0e}",
                        s.smoothing_ratio
                    ),
                );
            }
        }
    }
    if !positive(s.sound_speed) {
        error(
            "scheme.sound_speed",
            format!("must be positive, got {}", s.sound_speed),
        );
    }
    if !(s.gamma.is_finite() && s.gamma >= 1.0) {
        error(
            "scheme.gamma",
            format!("must be at least 1, got {}", s.gamma),
        );
    }
    if !(s.gravity.is_finite() && s.gravity >= 0.0) {
        error(
            "scheme.gravity",
            format!("must be zero or positive, got {}", s.gravity),
        );
    }
    if !positive(s.time_step) {
        error(
            "scheme.time_step",
            format!("must be positive, got {}", s.time_step),
        );
    }
    if !positive(s.density_bound) {
        error(
            "scheme.density_bound",
            format!("must be positive, got {}", s.density_bound),
        );
    }
    if let Some(motion) = &scene.motion {
        check_motion(motion, &mut error);
    }
    let o = &scene.output;
    if !positive(o.rate) {
        error("output.rate", format!("must be positive, got {}", o.rate));
    } else if positive(s.time_step) && o.rate > 1.0 / s.time_step {
        error(
            "output.rate",
            format!(
                "{} Hz is above the step rate 1/Δt = {:.1} Hz",
                o.rate,
                1.0 / s.time_step
            ),
        );
    }
    if o.particle_every == 0 {
        error("output.particle_every", "must be at least 1".to_string());
    }
    if o.flush_every == 0 {
        error("output.flush_every", "must be at least 1".to_string());
    }
    if !(scene.end_time.is_finite() && scene.end_time >= 0.0) {
        error(
            "end_time",
            format!("must be zero or positive, got {}", scene.end_time),
        );
    }
    if positive(s.time_step)
        && positive(s.sound_speed)
        && positive(s.smoothing_ratio)
        && positive(dx)
    {
        let cfl = s.sound_speed * s.time_step / scene.smoothing_length();
        if cfl > 1.0 {
            error(
                "scheme.time_step",
                format!(
                    "Δt = {} s gives c₀Δt/h = {cfl:.2} > 1: the acoustic CFL limit is Δt ≤ {:.2e} s",
                    s.time_step,
                    scene.smoothing_length() / s.sound_speed
                ),
            );
        }
    }
    let mut blocks = Findings::default();
    for block in scene_blocks(scene) {
        block.check(scene, &mut blocks);
    }
    let (block_errors, block_warnings): (Vec<_>, Vec<_>) =
        blocks.0.into_iter().partition(Finding::is_error);
    out.extend(block_errors);
    if out.iter().any(Finding::is_error) {
        return out;
    }
    warnings(scene, &mut out);
    out.extend(block_warnings);
    out
}

/// Doubtful but runnable settings.
fn warnings(scene: &Scene, out: &mut Vec<Finding>) {
    let mut warn = |field: &str, message: String| {
        out.push(Finding {
            severity: Severity::Warning,
            field: field.to_string(),
            message,
        })
    };
    let s = &scene.scheme;
    let h = scene.smoothing_length();
    let g = s.gravity;
    let (tank_speed, tank_accel) = motion_peaks(scene);
    let fall_height = match scene.fluid.body {
        FluidBody::Layer { depth, .. } => depth,
        FluidBody::Column { height, .. } => height,
    };
    let expected_speed = (2.0 * g * fall_height).sqrt() + tank_speed;
    if s.sound_speed < 10.0 * expected_speed {
        warn(
            "scheme.sound_speed",
            format!(
                "c₀ = {} m/s is below 10 × the expected maximum speed √(2gD) + Aω = {:.2} m/s: density errors may exceed 1 %",
                s.sound_speed, expected_speed
            ),
        );
    }
    let cfl = (s.sound_speed + expected_speed) * s.time_step / h;
    if cfl > 0.5 {
        warn(
            "scheme.time_step",
            format!(
                "Δt (c₀ + u)/h = {cfl:.2} exceeds 0.5: the predictor-corrector may be unstable"
            ),
        );
    }
    let accel = g + tank_accel;
    if accel > 0.0 && s.time_step > 0.25 * (h / accel).sqrt() {
        warn(
            "scheme.time_step",
            format!(
                "Δt = {} s exceeds the force limit 0.25 √(h/|f|) = {:.2e} s",
                s.time_step,
                0.25 * (h / accel).sqrt()
            ),
        );
    }
    if !(1.0..=2.0).contains(&s.smoothing_ratio) {
        warn(
            "scheme.smoothing_ratio",
            format!("h/Δx = {} is outside the usual 1.0–2.0", s.smoothing_ratio),
        );
    }
}

/// Errors in a motion's numbers (its tables are read and checked by the loader).
fn check_motion(motion: &Motion, error: &mut impl FnMut(&str, String)) {
    let signal = |path: &str, s: &MotionSignal, error: &mut dyn FnMut(&str, String)| match *s {
        MotionSignal::Constant(v) => {
            if !v.is_finite() {
                error(path, format!("must be finite, got {v}"));
            }
        }
        MotionSignal::Harmonic {
            amplitude,
            frequency,
            phase,
        } => {
            let (a, w, p) = (
                format!("{path}.amplitude"),
                format!("{path}.frequency"),
                format!("{path}.phase"),
            );
            if !(amplitude.is_finite() && amplitude >= 0.0) {
                error(&a, format!("must be zero or positive, got {amplitude}"));
            }
            if !(frequency.is_finite() && frequency >= 0.0) {
                error(&w, format!("must be zero or positive, got {frequency}"));
            }
            if !phase.is_finite() {
                error(&p, format!("must be finite, got {phase}"));
            }
        }
        MotionSignal::Table {
            ref file, scale, ..
        } => {
            if file.trim().is_empty() {
                error(&format!("{path}.file"), "names no file".to_string());
            }
            if !(scale.is_finite() && scale != 0.0) {
                error(
                    &format!("{path}.scale"),
                    format!("must be finite and not zero, got {scale}"),
                );
            }
        }
    };
    match motion {
        Motion::Sway { .. } => {
            let spec = motion.rigid();
            if let Some(surge) = spec.surge {
                signal("motion", &surge, error);
            }
        }
        Motion::Rigid {
            pivot,
            surge,
            heave,
            roll,
        } => {
            if !(pivot.0.is_finite() && pivot.1.is_finite()) {
                error("motion.pivot", format!("must be finite, got {pivot:?}"));
            }
            for (path, s) in [
                ("motion.surge", surge),
                ("motion.heave", heave),
                ("motion.roll", roll),
            ] {
                if let Some(s) = s {
                    signal(path, s, error);
                }
            }
        }
    }
}

/// The largest wall speed and acceleration the motion gives a point of the tank, for the
/// time-step and sound-speed warnings (harmonic and constant signals; a table adds none).
fn motion_peaks(scene: &Scene) -> (f64, f64) {
    let Some(motion) = &scene.motion else {
        return (0.0, 0.0);
    };
    let spec = motion.rigid();
    let peaks = |s: &Option<std::borrow::Cow<'_, MotionSignal>>| {
        s.as_ref().and_then(|s| s.peaks()).unwrap_or([0.0; 3])
    };
    let ([_, vx, ax], [_, vz, az], [th, w, dw]) =
        (peaks(&spec.surge), peaks(&spec.heave), peaks(&spec.roll));
    // The farthest corner from the pivot sets the largest rotational speed.
    let (l, h) = (scene.tank.length, scene.tank.height);
    let arm = [(-0.5 * l, 0.0), (0.5 * l, 0.0), (-0.5 * l, h), (0.5 * l, h)]
        .iter()
        .map(|&(x, z)| (x - spec.pivot.0).hypot(z - spec.pivot.1))
        .fold(0.0, f64::max);
    (
        vx.hypot(vz) + w * arm,
        ax.hypot(az) + (dw + w * w) * arm + scene.scheme.gravity * th.min(1.0),
    )
}

/// A probe's or sensor's name: usable in a topic (`/probes/<name>`, `/sensors/<name>`) and
/// not taken by another of its kind.
pub fn check_name(
    kind: &str,
    field: &str,
    name: &str,
    taken: &mut std::collections::HashSet<String>,
    findings: &mut Findings,
) {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        findings.error(
            field,
            format!("`{name}` is not a {kind} name: use letters, digits, `_` or `-`"),
        );
    } else if !taken.insert(name.to_string()) {
        findings.error(field, format!("a {kind} named `{name}` already exists"));
    }
}
