//! The stock systems: the physics of the paper's scheme and the probes, one file per system,
//! each a [`Plugin`] built only on the engine's public API, the same API a
//! user's plugin has. What they hand back to the engine goes through engine resources a
//! user's plugin can fill as well: the wall contacts ([`crate::tank::WallContacts`]), the
//! moves made after the pair passes ([`crate::particles::ParticleShifts`]) and the probes'
//! MCAP topics ([`crate::output::ProbeTopics`]); the engine names no stock system
//! (`tests/layering.rs`).
//!
//! | file                     | plugin                     | set(s)                                | on when            |
//! |--------------------------|----------------------------|---------------------------------------|--------------------|
//! | `neighbour_grid.rs`      | [`NeighbourGridPlugin`]    | `SearchSet::Sort`, `Lists`            | always             |
//! | `free_slip_walls.rs`     | [`FreeSlipWallsPlugin`]    | `SearchSet::Ghosts`, `EvalSet::Ghosts`, `StepSet::Boundary` | always |
//! | `tank_motion.rs`         | [`TankMotionPlugin`]       | `EvalSet::TankMotion`, `StepSet::Probes` | `motion`        |
//! | `equation_of_state.rs`   | [`TaitEquationOfStatePlugin`] | `EvalSet::EquationOfState`         | always             |
//! | `continuity_momentum.rs` | [`ContinuityMomentumPlugin`] | `EvalSet::Rates`                    | always (Π with `viscosity`) |
//! | `body_force.rs`          | [`BodyForcePlugin`]        | `EvalSet::Forces`                     | always             |
//! | `predictor_corrector.rs` | [`PredictorCorrectorPlugin`] | `StepSet::Predict`, `Correct`       | always             |
//! | `free_surface.rs`        | [`FreeSurfacePlugin`]      | `StepSet::FreeSurface`                | `free_surface`     |
//! | `density_correction.rs`  | [`ShepardFilterPlugin`]    | `StepSet::DensityCorrection`          | `density_correction` |
//! | `density_diffusion.rs`   | [`DensityDiffusionPlugin`] | `EvalSet::Rates`                      | `density_diffusion` |
//! | `vxsph.rs`               | [`VxsphPlugin`]            | `StepSet::VelocitySmoothing`          | `vxsph`            |
//! | `apd.rs`                 | [`ApdPlugin`]              | `StepSet::Shifting` (and `FreeSurface`, `pass: WithFreeSurface`) | `shifting` |
//! | `elevation_probe.rs`     | [`ElevationProbePlugin`]   | `StepSet::Probes`                     | `probes` not empty |
//! | `pressure_sensors.rs`    | [`PressureSensorsPlugin`]  | `StepSet::Probes`                     | `sensors` not empty |
//! | `wall_loads.rs`          | [`WallLoadsPlugin`]        | `EvalSet::Last`, `StepSet::Probes`    | `loads: true`      |

pub mod apd;
pub mod body_force;
pub mod continuity_momentum;
pub mod density_correction;
pub mod density_diffusion;
pub mod elevation_probe;
pub mod equation_of_state;
pub mod free_slip_walls;
pub mod free_surface;
pub mod neighbour_grid;
pub mod predictor_corrector;
pub mod pressure_sensors;
pub mod tank_motion;
pub mod vxsph;
pub mod wall_loads;

pub use apd::ApdPlugin;
pub use body_force::BodyForcePlugin;
pub use continuity_momentum::ContinuityMomentumPlugin;
pub use density_correction::ShepardFilterPlugin;
pub use density_diffusion::DensityDiffusionPlugin;
pub use elevation_probe::ElevationProbePlugin;
pub use equation_of_state::TaitEquationOfStatePlugin;
pub use free_slip_walls::FreeSlipWallsPlugin;
pub use free_surface::FreeSurfacePlugin;
pub use neighbour_grid::NeighbourGridPlugin;
pub use predictor_corrector::PredictorCorrectorPlugin;
pub use pressure_sensors::PressureSensorsPlugin;
pub use tank_motion::{RigidMotion, TankMotionPlugin};
pub use vxsph::VxsphPlugin;
pub use wall_loads::WallLoadsPlugin;

use crate::Plugin;
use crate::math::Real;
use crate::scene::{DensityCorrection, LoadRate, Scene, SurfacePressure};

/// The stock plugins a scene switches on, in build order.
pub fn plugins_for(scene: &Scene) -> Vec<Box<dyn Plugin>> {
    let s = &scene.scheme;
    let mut plugins: Vec<Box<dyn Plugin>> = vec![
        Box::new(NeighbourGridPlugin),
        Box::new(FreeSlipWallsPlugin {
            pressure: s.wall_pressure,
        }),
        Box::new(TaitEquationOfStatePlugin {
            zero_surface_pressure: s
                .free_surface
                .is_some_and(|f| f.pressure == SurfacePressure::Zero),
        }),
        Box::new(ContinuityMomentumPlugin {
            viscosity: s.viscosity,
        }),
        Box::new(BodyForcePlugin),
        Box::new(PredictorCorrectorPlugin),
    ];
    if let Some(motion) = &scene.motion {
        // A scene loaded from its file has had its tables checked (`scene::load`).
        let motion = RigidMotion::from_scene(motion)
            .unwrap_or_else(|e| panic!("motion table: {}", e.message));
        plugins.push(Box::new(TankMotionPlugin { motion }));
    }
    if let Some(fs) = s.free_surface {
        plugins.push(Box::new(FreeSurfacePlugin {
            neighbour_threshold: fs.neighbour_threshold,
            pressure: fs.pressure,
        }));
    }
    if let Some(d) = s.density_diffusion {
        plugins.push(Box::new(DensityDiffusionPlugin {
            delta: d.delta as Real,
        }));
    }
    if let Some(DensityCorrection::Shepard { every }) = s.density_correction {
        plugins.push(Box::new(ShepardFilterPlugin { every }));
    }
    if let Some(v) = s.vxsph {
        plugins.push(Box::new(VxsphPlugin {
            epsilon: v.epsilon as Real,
        }));
    }
    if let Some(sh) = s.shifting {
        plugins.push(Box::new(ApdPlugin {
            velocity: sh.velocity,
            beta: sh.beta as Real,
            max_shift: (sh.max_shift * scene.fluid.spacing) as Real,
            pass: sh.pass,
        }));
    }
    let every_step = scene.output.load_rate == LoadRate::EveryStep;
    if !scene.sensors.is_empty() {
        plugins.push(Box::new(PressureSensorsPlugin {
            sensors: scene.sensors.clone(),
            every_step,
        }));
    }
    if scene.loads {
        plugins.push(Box::new(WallLoadsPlugin { every_step }));
    }
    if !scene.probes.is_empty() {
        plugins.push(Box::new(ElevationProbePlugin {
            probes: scene.probes.clone(),
            still_level: scene.still_level(),
        }));
    }
    plugins
}
