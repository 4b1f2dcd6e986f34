//! The stock systems: the physics of the paper's scheme and the probes, one file per system,
//! each a [`Plugin`] built only on the engine's public API, the same API a
//! user's plugin has. What they hand back to the engine goes through engine resources a
//! user's plugin can fill as well: the wall contacts ([`crate::tank::WallContacts`]), the
//! moves made after the pair passes ([`crate::particles::ParticleShifts`]) and the probes'
//! MCAP topics ([`crate::probe_topics::ProbeTopics`]); the engine names no stock system
//! (`tests/layering.rs`). A system with settings declares them beside itself as its scene
//! block ([`crate::scene::SceneBlock`]: the field's type, its checks, the plugin it switches
//! on), listed once in [`stock_blocks`]; the "on when" column names the block.
//!
//! | file                     | plugin                     | set(s)                                | on when            |
//! |--------------------------|----------------------------|---------------------------------------|--------------------|
//! | `neighbour_grid.rs`      | [`NeighbourGridPlugin`]    | `SearchSet::Sort`, `Lists`            | always             |
//! | `free_slip_walls.rs`     | [`FreeSlipWallsPlugin`]    | `SearchSet::Ghosts`, `EvalSet::Ghosts`, `StepSet::Boundary` | always |
//! | `tank_motion.rs`         | [`TankMotionPlugin`]       | `EvalSet::TankMotion`, `StepSet::Probes` | `motion`        |
//! | `equation_of_state.rs`   | [`TaitEquationOfStatePlugin`] | `EvalSet::EquationOfState`         | always             |
//! | `continuity_momentum.rs` | [`ContinuityMomentumPlugin`] | `EvalSet::Rates`                    | always (Π with `viscosity`) |
//! | `body_force.rs`          | [`BodyForcePlugin`]        | `EvalSet::Forces`                     | always             |
//! | `pair_kernels.rs`        | [`PairLanesPlugin`]        | `SearchSet::Lists` (the rates and APD then sum in lanes) | `pair_kernels: Lanes` |
//! | `laminar_viscosity.rs`   | [`LaminarViscosityPlugin`] | (in the rates' pair loop)            | `laminar_viscosity` |
//! | `riemann_solver.rs`      | [`RiemannSolverPlugin`]    | (in the rates' pair loop)             | `riemann_solver`   |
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
pub mod laminar_viscosity;
pub mod neighbour_grid;
pub mod pair_kernels;
pub mod predictor_corrector;
pub mod pressure_sensors;
pub mod riemann_solver;
pub mod tank_motion;
#[cfg(test)]
pub mod test_cloud;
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
pub use laminar_viscosity::LaminarViscosityPlugin;
pub use neighbour_grid::NeighbourGridPlugin;
pub use pair_kernels::PairLanesPlugin;
pub use predictor_corrector::PredictorCorrectorPlugin;
pub use pressure_sensors::PressureSensorsPlugin;
pub use riemann_solver::RiemannSolverPlugin;
pub use tank_motion::{RigidMotion, TankMotionPlugin};
pub use vxsph::VxsphPlugin;
pub use wall_loads::WallLoadsPlugin;

use crate::Plugin;
use crate::scene::Scene;
use crate::scene::blocks::{BlockEntry, scene_blocks};

/// The stock systems' scene blocks, in plugin build order: each is read from the scene
/// under its name, checked by its own `check`, and switches its plugin on. A new stock
/// system with settings adds its line here.
pub fn stock_blocks() -> Vec<BlockEntry> {
    vec![
        BlockEntry::of::<free_slip_walls::WallPressure>(),
        BlockEntry::of::<continuity_momentum::ArtificialViscosity>(),
        BlockEntry::of::<pair_kernels::PairKernels>(),
        BlockEntry::of::<free_surface::FreeSurfaceDetection>(),
        BlockEntry::of::<density_diffusion::DensityDiffusionSpec>(),
        BlockEntry::of::<laminar_viscosity::LaminarViscositySpec>(),
        BlockEntry::of::<riemann_solver::RiemannSolverSpec>(),
        BlockEntry::of::<density_correction::DensityCorrection>(),
        BlockEntry::of::<vxsph::VxsphSpec>(),
        BlockEntry::of::<apd::Shifting>(),
        BlockEntry::of::<pressure_sensors::SensorSpecs>(),
        BlockEntry::of::<wall_loads::Loads>(),
        BlockEntry::of::<elevation_probe::Probes>(),
    ]
}

/// The stock plugins a scene switches on, in build order: the scheme's always-present
/// core (configured by its blocks where it has any), the tank motion, then the plugins of
/// the scene's blocks in registration order (a user's registered blocks included).
pub fn plugins_for(scene: &Scene) -> Vec<Box<dyn Plugin>> {
    let mut plugins: Vec<Box<dyn Plugin>> = vec![
        Box::new(NeighbourGridPlugin),
        Box::new(FreeSlipWallsPlugin {
            pressure: scene.get().copied().unwrap_or_default(),
        }),
        Box::new(TaitEquationOfStatePlugin {
            zero_surface_pressure: scene
                .get::<free_surface::FreeSurfaceDetection>()
                .is_some_and(|f| f.pressure == free_surface::SurfacePressure::Zero),
        }),
        Box::new(ContinuityMomentumPlugin {
            viscosity: scene.get().copied(),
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
    plugins.extend(scene_blocks(scene).iter().filter_map(|b| b.plugin(scene)));
    plugins
}
