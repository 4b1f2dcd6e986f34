//! Pictures of a run without a viewer: `slosh-ecs render RUN.mcap` draws the particles of
//! chosen frames, coloured by a field with its colour bar and units, inside the tank outline
//! in its moved position, with the time, as PNG files, and joins them into a GIF movie.
//!
//! Everything comes from the run's own file: `/particles` (the `foxglove.PointCloud` in frame
//! `tank`), `/tf` (the tank's displacement and roll in the world) and `/tank/walls` (its
//! outline), so a file from any scene renders. The picture is of the world frame, the frame
//! a person watching the tank sees: the tank moves and turns in it, and every frame of one
//! call shares one view and one colour scale, so that a movie does not jump.

mod frames;

pub use frames::{ParticleFrame, RunFile, TankPose};

use plotters::prelude::*;
use std::path::PathBuf;

/// The quantity the particles are coloured by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Field {
    /// Pressure p \[Pa\].
    Pressure,
    /// Speed |u| relative to the tank [m/s].
    Velocity,
    /// Density ρ [kg/m³].
    Density,
    /// Phase: interior or free surface.
    Phase,
}

impl Field {
    /// The colour bar's label.
    pub fn label(self) -> &'static str {
        match self {
            Self::Pressure => "pressure [Pa]",
            Self::Velocity => "speed relative to the tank [m/s]",
            Self::Density => "density [kg/m³]",
            Self::Phase => "phase: interior (0), free surface (1)",
        }
    }

    fn value(self, frame: &ParticleFrame, k: usize) -> f64 {
        match self {
            Self::Pressure => f64::from(frame.pressure[k]),
            Self::Velocity => f64::from(frame.vx[k]).hypot(f64::from(frame.vz[k])),
            Self::Density => f64::from(frame.density[k]),
            Self::Phase => f64::from(frame.phase[k]),
        }
    }
}

/// What to draw and where.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// The colouring field.
    pub field: Field,
    /// Image width in pixels (the height follows the view's shape).
    pub width: u32,
    /// Folder for the PNG frames.
    pub out: PathBuf,
    /// A GIF movie of the frames, if wanted.
    pub movie: Option<PathBuf>,
}

/// The frames to draw: the particle frame nearest each time of `at`, and one every `every`
/// seconds from the first frame; the last frame when neither is given. An instant outside
/// the run is an error that says the run's span.
pub fn select(times: &[f64], at: &[f64], every: Option<f64>) -> Result<Vec<usize>, String> {
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
        return Err("the file has no /particles frames to draw".to_string());
    };
    let nearest = |t: f64| {
        (0..times.len())
            .min_by(|&a, &b| (times[a] - t).abs().total_cmp(&(times[b] - t).abs()))
            .expect("at least one frame")
    };
    let mut chosen = Vec::new();
    for &t in at {
        if !t.is_finite() || t < first - 1e-9 || t > last + 1e-9 {
            return Err(format!(
                "--at {t}: the run's particle frames span t = {first} to {last} s"
            ));
        }
        chosen.push(nearest(t));
    }
    if let Some(every) = every {
        if !(every.is_finite() && every > 0.0) {
            return Err(format!(
                "--every {every}: must be a positive number of seconds"
            ));
        }
        let mut t = first;
        while t <= last + 1e-9 {
            chosen.push(nearest(t));
            t += every;
        }
    }
    if at.is_empty() && every.is_none() {
        chosen.push(times.len() - 1);
    }
    chosen.sort_unstable();
    chosen.dedup();
    Ok(chosen)
}

/// A colour on a perceptually ordered map (dark blue, blue, teal, green, yellow) for
/// s in [0, 1], close to viridis.
fn colour(s: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = s * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// One view for every frame drawn: the world box that holds the tank in all its positions.
#[derive(Clone, Copy, Debug)]
struct View {
    min: (f64, f64),
    max: (f64, f64),
}

impl View {
    fn around(file: &RunFile, frames: &[&ParticleFrame]) -> Self {
        let (mut min, mut max) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
        for frame in frames {
            let pose = file.pose_at(frame.time);
            for corner in file.outline_corners() {
                let (x, z) = pose.to_world(*corner);
                min = (min.0.min(x), min.1.min(z));
                max = (max.0.max(x), max.1.max(z));
            }
        }
        let margin = 0.04 * (max.0 - min.0).max(max.1 - min.1);
        Self {
            min: (min.0 - margin, min.1 - margin),
            max: (max.0 + margin, max.1 + margin),
        }
    }
}

const BAR: u32 = 90;
const TOP: u32 = 40;

/// Draws the frames of `file` as PNG files in `options.out` (and the movie), returns the
/// paths written. The colour scale spans the drawn frames' values (the phase: 0 to 1).
pub fn render(file: &RunFile, options: &RenderOptions) -> Result<Vec<PathBuf>, String> {
    let frames: Vec<&ParticleFrame> = file.frames.iter().collect();
    let view = View::around(file, &frames);
    let range = match options.field {
        Field::Phase => (0.0, 1.0),
        field => {
            let (mut lo, mut hi) = (f64::MAX, f64::MIN);
            for frame in &frames {
                for k in 0..frame.len() {
                    let v = field.value(frame, k);
                    if v.is_finite() {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                }
            }
            if lo > hi {
                (0.0, 1.0)
            } else {
                (lo, hi.max(lo + 1e-12))
            }
        }
    };
    let width = options.width.max(200);
    let scale = f64::from(width) / (view.max.0 - view.min.0);
    let height = ((view.max.1 - view.min.1) * scale).ceil() as u32 + TOP + BAR;
    std::fs::create_dir_all(&options.out).map_err(|e| {
        format!(
            "--out {}: cannot create the folder: {e}",
            options.out.display()
        )
    })?;
    crate::plot::register_font();
    let mut written = Vec::new();
    for frame in &frames {
        let path = options.out.join(format!("frame_{:08.3}.png", frame.time));
        {
            let root = BitMapBackend::new(&path, (width, height)).into_drawing_area();
            draw(file, frame, options.field, range, view, scale, &root)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            root.present()
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
        written.push(path);
    }
    if let Some(movie) = &options.movie {
        if let Some(parent) = movie.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| {
                format!("--movie {}: cannot create its folder: {e}", movie.display())
            })?;
        }
        // The frames' own spacing in simulated time, played at real speed (at least 20 ms,
        // GIF's smallest common delay).
        let dt = if frames.len() > 1 {
            (frames[frames.len() - 1].time - frames[0].time) / (frames.len() - 1) as f64
        } else {
            0.1
        };
        let delay = ((dt * 1000.0).round() as u32).clamp(20, 2000);
        let root = BitMapBackend::gif(movie, (width, height), delay)
            .map_err(|e| format!("--movie {}: {e}", movie.display()))?
            .into_drawing_area();
        for frame in &frames {
            draw(file, frame, options.field, range, view, scale, &root)
                .map_err(|e| format!("{}: {e}", movie.display()))?;
            root.present()
                .map_err(|e| format!("{}: {e}", movie.display()))?;
        }
        written.push(movie.clone());
    }
    Ok(written)
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw(
    file: &RunFile,
    frame: &ParticleFrame,
    field: Field,
    (lo, hi): (f64, f64),
    view: View,
    scale: f64,
    root: &Area<'_>,
) -> Result<(), Box<dyn std::error::Error>> {
    root.fill(&WHITE)?;
    let to_px = |(x, z): (f64, f64)| {
        (
            ((x - view.min.0) * scale).round() as i32,
            (f64::from(TOP) + (view.max.1 - z) * scale).round() as i32,
        )
    };
    let pose = file.pose_at(frame.time);
    let radius = ((0.5 * file.spacing() * scale).round() as i32).max(1);
    for k in 0..frame.len() {
        let at = to_px(pose.to_world((f64::from(frame.x[k]), f64::from(frame.z[k]))));
        let c = colour((field.value(frame, k) - lo) / (hi - lo));
        root.draw(&Circle::new(at, radius, c.filled()))?;
    }
    let outline: Vec<(i32, i32)> = file
        .outline_corners()
        .iter()
        .chain(file.outline_corners().first())
        .map(|&c| to_px(pose.to_world(c)))
        .collect();
    root.draw(&PathElement::new(outline, BLACK.stroke_width(3)))?;
    let font = (crate::plot::FONT, 20).into_font();
    root.draw(&Text::new(
        format!(
            "t = {:.3} s   tank x = {:+.3} m, z = {:+.3} m, roll = {:+.2}°",
            frame.time,
            // + 0.0 prints a negative zero as 0.
            pose.translation.0 + 0.0,
            pose.translation.1 + 0.0,
            pose.angle.to_degrees() + 0.0
        ),
        (10, 10),
        font.clone(),
    ))?;
    // The colour bar along the bottom, with its range and label.
    let (w, h) = root.dim_in_pixel();
    let (bar_left, bar_right) = (60_i32, w as i32 - 60);
    let bar_top = h as i32 - BAR as i32 + 18;
    for px in bar_left..bar_right {
        let s = f64::from(px - bar_left) / f64::from(bar_right - bar_left - 1);
        root.draw(&Rectangle::new(
            [(px, bar_top), (px + 1, bar_top + 18)],
            colour(s).filled(),
        ))?;
    }
    let number = |v: f64| {
        if field == Field::Phase {
            format!("{v:.0}")
        } else if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-2) {
            format!("{v:.3e}")
        } else {
            format!("{v:.3}")
        }
    };
    let small = (crate::plot::FONT, 16).into_font();
    root.draw(&Text::new(
        number(lo),
        (bar_left, bar_top + 24),
        small.clone(),
    ))?;
    let hi_text = number(hi);
    root.draw(&Text::new(
        hi_text.clone(),
        (bar_right - 9 * hi_text.len() as i32, bar_top + 24),
        small.clone(),
    ))?;
    root.draw(&Text::new(
        field.label(),
        (
            (w as i32) / 2 - 5 * field.label().len() as i32,
            bar_top + 24,
        ),
        small,
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_chosen_by_time_and_every_and_refused_outside_the_run() {
        let times = [0.0, 0.09, 0.18, 0.27, 0.36];
        assert_eq!(select(&times, &[], None).unwrap(), vec![4]);
        assert_eq!(select(&times, &[0.2, 0.0], None).unwrap(), vec![0, 2]);
        assert_eq!(select(&times, &[], Some(0.18)).unwrap(), vec![0, 2, 4]);
        assert!(
            select(&times, &[0.5], None)
                .unwrap_err()
                .contains("0 to 0.36")
        );
        assert!(select(&times, &[], Some(0.0)).is_err());
        assert!(select(&[], &[], None).is_err());
    }

    #[test]
    fn the_colour_map_runs_from_dark_to_light() {
        let luminance =
            |c: RGBColor| 0.3 * f64::from(c.0) + 0.59 * f64::from(c.1) + 0.11 * f64::from(c.2);
        let mut last = -1.0;
        for k in 0..=20 {
            let l = luminance(colour(f64::from(k) / 20.0));
            assert!(l > last, "step {k}");
            last = l;
        }
        assert_eq!(colour(-1.0), colour(0.0));
        assert_eq!(colour(f64::NAN), colour(0.0));
    }
}
