//! Speed against accuracy: the first-mode free decay (D = 0.30 m) over a ladder of particle
//! spacings and scheme variants. Accuracy is the RMS difference between the fluid's
//! horizontal centre of mass and linear theory's undamped first mode, x₀ cos ω₁t (Eq. 12),
//! relative to x₀: it counts frequency and damping errors together. Cost is the wall time
//! per simulated second. The Pareto front is the set of
//! configurations no other one beats on both.
//!
//! The time integrator (predictor-corrector) and the kernel (quintic) have one implementation
//! each, and the precision is a build feature (`--features f32`), not a scene setting, so the
//! variants are the corrections, the pass APD's sums are taken in, and the surface condition.

use crate::plot::{Figure, Panel, Series};
use crate::scene::Scene;
use crate::systems::apd::{Shifting, ShiftingPass};
use crate::systems::density_correction::DensityCorrection;
use crate::systems::free_surface::{FreeSurfaceDetection, SurfacePressure};
use crate::systems::vxsph::VxsphSpec;
use crate::validation::Level;
use crate::validation::cases::free_decay;
use std::fmt::Write as _;
use std::path::Path;

/// A scheme variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// The shipped free-decay scheme: equation-of-state surface, Shepard filter, VXSPH,
    /// local APD.
    Recommended,
    /// As recommended, with the paper's zero-pressure surface condition.
    PaperSurface,
    /// As recommended, with APD's sums taken in the free-surface count's pass, before VXSPH
    /// (`shifting.pass: WithFreeSurface`: one pair pass fewer per step).
    SharedShiftingPass,
    /// As recommended, without APD shifting.
    NoShifting,
    /// No density filter, no VXSPH, no shifting: plain WCSPH with artificial viscosity.
    NoCorrections,
}

impl Variant {
    /// All variants.
    pub const ALL: [Variant; 5] = [
        Self::Recommended,
        Self::PaperSurface,
        Self::SharedShiftingPass,
        Self::NoShifting,
        Self::NoCorrections,
    ];

    /// Label for tables and legends.
    pub fn label(self) -> &'static str {
        match self {
            Self::Recommended => "recommended",
            Self::PaperSurface => "paper surface p = 0",
            Self::SharedShiftingPass => "APD in the free-surface pass",
            Self::NoShifting => "no shifting",
            Self::NoCorrections => "no corrections",
        }
    }

    fn apply(self, scene: &mut Scene) {
        let s = scene;
        match self {
            Self::Recommended => {}
            Self::PaperSurface => {
                if let Some(fs) = s.get_mut::<FreeSurfaceDetection>() {
                    fs.pressure = SurfacePressure::Zero;
                }
            }
            Self::SharedShiftingPass => {
                if let Some(sh) = s.get_mut::<Shifting>() {
                    sh.pass = ShiftingPass::WithFreeSurface;
                }
            }
            Self::NoShifting => s.set::<Shifting>(None),
            Self::NoCorrections => {
                s.set::<Shifting>(None);
                s.set::<VxsphSpec>(None);
                s.set::<DensityCorrection>(None);
            }
        }
    }
}

/// One measured configuration.
#[derive(Clone, Debug)]
pub struct Point {
    /// Scheme variant.
    pub variant: Variant,
    /// Particle spacing \[m\].
    pub spacing: f64,
    /// Fluid particles.
    pub particles: usize,
    /// RMS(x_cm − x₀ cos ω₁t)/|x₀| [%] (NaN if the run failed).
    pub error: f64,
    /// |ω/ω₁ − 1| [%].
    pub frequency_error: f64,
    /// Amplitude ratio per period.
    pub decay: f64,
    /// Wall seconds per simulated second.
    pub cost: f64,
    /// The failure, if the run failed.
    pub failure: Option<String>,
    /// On the Pareto front.
    pub pareto: bool,
}

/// Spacings and simulated time of a level.
fn ladder(level: Level) -> (&'static [f64], f64) {
    match level {
        Level::Quick => (&[0.04, 0.03], 4.5),
        Level::Full => (&[0.04, 0.03, 0.02, 0.015, 0.01], 7.0),
    }
}

/// Runs every configuration of `level`.
pub fn measure(level: Level) -> Vec<Point> {
    let (spacings, end) = ladder(level);
    let mut points = Vec::new();
    for &spacing in spacings {
        for variant in Variant::ALL {
            let mut scene = free_decay::scene(spacing, 0.30);
            variant.apply(&mut scene);
            let particles = crate::particles::FluidLattice::from_scene(&scene).len();
            let run = free_decay::measure(&scene, end);
            let x0 = run.cm.first().copied().unwrap_or(f64::NAN);
            let deviation: Vec<f64> = run
                .t
                .iter()
                .zip(&run.cm)
                .map(|(t, x)| x - x0 * (run.omega1 * t).cos())
                .collect();
            let error = if run.failure.is_some() {
                f64::NAN
            } else {
                100.0 * crate::validation::signal::rms(&deviation) / x0.abs()
            };
            points.push(Point {
                variant,
                spacing,
                particles,
                error,
                frequency_error: 100.0 * (run.omega / run.omega1 - 1.0).abs(),
                decay: run.decay,
                cost: run.wall_s / end,
                failure: run.failure.map(|d| d.to_string()),
                pareto: false,
            });
        }
    }
    mark_pareto(&mut points);
    points
}

/// Marks the points that no other point beats on both cost and error.
pub fn mark_pareto(points: &mut [Point]) {
    let snapshot: Vec<(f64, f64)> = points.iter().map(|p| (p.cost, p.error)).collect();
    for (k, p) in points.iter_mut().enumerate() {
        p.pareto = p.error.is_finite()
            && !snapshot.iter().enumerate().any(|(j, &(c, e))| {
                j != k
                    && e.is_finite()
                    && c <= p.cost
                    && e <= p.error
                    && (c < p.cost || e < p.error)
            });
    }
}

/// The cheapest configuration whose error is within `budget` [%].
pub fn cheapest_within(points: &[Point], budget: f64) -> Option<&Point> {
    points
        .iter()
        .filter(|p| p.error <= budget)
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
}

/// Runs the study and writes `speed_accuracy.csv`, `.png` and `.md` into `dir`.
pub fn run(level: Level, dir: &Path) -> std::io::Result<Vec<Point>> {
    let points = measure(level);
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|p| {
            vec![
                p.variant.label().to_string(),
                p.spacing.to_string(),
                p.particles.to_string(),
                format!("{:.4}", p.error),
                format!("{:.4}", p.frequency_error),
                format!("{:.4}", p.decay),
                format!("{:.3}", p.cost),
                p.pareto.to_string(),
                p.failure.is_some().to_string(),
            ]
        })
        .collect();
    crate::output::csv::write(
        &dir.join("speed_accuracy.csv"),
        &[
            "variant",
            "spacing_m",
            "particles",
            "cm_rms_error_percent",
            "omega1_error_percent",
            "decay_per_period",
            "wall_s_per_simulated_s",
            "pareto",
            "failed",
        ],
        &rows,
    )?;
    let mut panel = Panel {
        log_x: true,
        log_y: true,
        ..Panel::new(
            "Speed against accuracy: free decay D = 0.30 m, spacings and variants",
            "wall seconds per simulated second",
            "RMS(x_cm − x₀ cos ω₁t) / x₀ [%]",
        )
    };
    for v in Variant::ALL {
        let pts = points
            .iter()
            .filter(|p| p.variant == v)
            .map(|p| (p.cost, p.error))
            .collect();
        panel = panel.with(Series::points(v.label(), pts));
    }
    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.pareto)
        .map(|p| (p.cost, p.error))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    panel = panel.with(Series::line("Pareto front", front));
    crate::plot::render(&Figure::single(panel), &dir.join("speed_accuracy.png"))
        .map_err(std::io::Error::other)?;
    std::fs::write(dir.join("speed_accuracy.md"), summary(level, &points))?;
    Ok(points)
}

fn summary(level: Level, points: &[Point]) -> String {
    let mut md = String::new();
    let (_, end) = ladder(level);
    let _ = writeln!(
        md,
        "# Speed against accuracy ({:?})\n\nFirst-mode free decay, D = 0.30 m, {end} s \
         simulated per configuration. Error: RMS difference between the centre of mass \
         and the undamped linear first mode x₀ cos ω₁t, in % of x₀ (frequency and damping \
         errors together); the frequency error and the decay per period are listed too. Cost: \
         wall seconds per simulated second on {} threads. Regenerate: `slosh-ecs study \
         speed-accuracy{}`.\n\n![chart](speed_accuracy.png)\n",
        level,
        rayon::current_num_threads(),
        if level == Level::Quick {
            " --quick"
        } else {
            ""
        }
    );
    let _ = writeln!(
        md,
        "| variant | Δx [m] | particles | error [%] | ω error [%] | decay/period | cost [s/s] | Pareto |\n|---|---|---|---|---|---|---|---|"
    );
    for p in points {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.3} | {:.3} | {:.2} | {} |",
            p.variant.label(),
            p.spacing,
            p.particles,
            if p.failure.is_some() {
                "failed".to_string()
            } else {
                format!("{:.3}", p.error)
            },
            p.frequency_error,
            p.decay,
            p.cost,
            if p.pareto { "**yes**" } else { "" }
        );
    }
    let _ = writeln!(md, "\n## Recommended configuration for an error budget\n");
    for budget in [20.0, 10.0, 5.0, 2.0] {
        match cheapest_within(points, budget) {
            Some(p) => {
                let _ = writeln!(
                    md,
                    "- ≤ {budget} %: {} at Δx = {} m ({:.3} %, {:.2} s per simulated second)",
                    p.variant.label(),
                    p.spacing,
                    p.error,
                    p.cost
                );
            }
            None => {
                let _ = writeln!(
                    md,
                    "- ≤ {budget} %: none of the configurations measured reaches it"
                );
            }
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(cost: f64, error: f64) -> Point {
        Point {
            variant: Variant::Recommended,
            spacing: 0.02,
            particles: 1,
            error,
            frequency_error: 0.0,
            decay: 0.9,
            cost,
            failure: None,
            pareto: false,
        }
    }

    #[test]
    fn the_front_keeps_only_undominated_points() {
        let mut p = vec![
            point(1.0, 5.0),
            point(2.0, 1.0),
            point(3.0, 2.0),
            point(0.5, f64::NAN),
        ];
        mark_pareto(&mut p);
        let front: Vec<bool> = p.iter().map(|p| p.pareto).collect();
        assert_eq!(front, [true, true, false, false]);
        assert_eq!(cheapest_within(&p, 2.0).unwrap().cost, 2.0);
        assert!(cheapest_within(&p, 0.1).is_none());
    }
}
