//! The loads of the fluid on the tank: the force on each wall, on the whole tank and the
//! moment about the pivot, logged on `/loads` (per metre of breadth: N/m and N·m/m).
//!
//! The walls act on the fluid only through their ghosts, so the fluid's load on the tank is
//! minus the ghosts' pair forces on the fluid: F = −Σᵢ Σ_g mᵢ aᵢ_g, with aᵢ_g the momentum
//! equation's pair term between fluid particle i and ghost g
//! ([`PairForces`]: pressure and Π, or the Riemann solver's P* and Π,
//! the same term the rates sum). It is taken in the corrector's evaluation, whose rates
//! advance the step, so that the momentum balance of the fluid,
//! Σ mᵢ (uᵢⁿ⁺¹ − uᵢⁿ)/Δt = −F + Σ mᵢ fᵢ, holds to round-off (with no correction moving the
//! velocities after the corrector; with `scheme.pair_kernels: Lanes` the rates' wall forces
//! are f32 lanes and the balance holds to their precision). The pair forces lie along rᵢ − r_g, so their moment
//! about the pivot, M = Σ (rᵢ − r_P) × (−mᵢ aᵢ_g), does not depend on where along that line
//! each acts. A ghost mirrored across one wall loads that wall; a corner ghost loads the
//! side wall with its force's x part and the bottom or roof with its z part.
//!
//! Fields: `fx`, `fz` (tank axes: the world's for a tank that does not roll), `fx_world`,
//! `fz_world`, `moment` (counter-clockwise positive) and the outward normal force on
//! `left`, `right`, `bottom` and `roof`. At rest they are the hydrostatic thrusts: the
//! bottom carries the fluid's weight.

use super::continuity_momentum::{PairForces, Viscosity};
use super::riemann_solver::RiemannSolver;
use crate::fluid::Fluid;
use crate::particles::{GhostParticles, ParticleStore};
use crate::prelude::*;
use crate::scene::{Form, LoadRate, SceneBlock, Section};

/// `loads: true` logs the fluid's force on each wall, on the whole tank and its moment
/// about the pivot on `/loads`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(transparent)]
pub struct Loads(pub bool);

impl SceneBlock for Loads {
    const NAME: &'static str = "loads";
    const SECTION: Section = Section::Scene;
    const FORM: Form = Form::Plain;

    fn plugin(&self, scene: &Scene) -> Option<Box<dyn Plugin>> {
        self.0.then(|| {
            Box::new(WallLoadsPlugin {
                every_step: scene.output.load_rate == LoadRate::EveryStep,
            }) as Box<dyn Plugin>
        })
    }
}

/// Measures and logs the loads.
pub struct WallLoadsPlugin {
    /// Log after every step (else with each output frame).
    pub every_step: bool,
}

/// The latest loads \[N/m, N·m/m\].
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct WallLoads {
    /// Force on the tank, tank axes.
    pub force: glam::DVec2,
    /// The same, world axes (turned by the roll angle of the evaluation).
    pub force_world: glam::DVec2,
    /// Moment about the pivot, counter-clockwise positive.
    pub moment: f64,
    /// Outward normal force on the left, right, bottom and roof walls.
    pub walls: [f64; 4],
}

/// The topic of [`WallLoads`].
#[derive(Resource, Clone, Copy, Debug)]
pub struct LoadsTopic(pub ProbeTopicId);

const SCHEMA: &str = r#"{
  "title": "slosh.WallLoads",
  "type": "object",
  "properties": {
    "time": {"type": "number", "description": "simulated time [s]"},
    "fx": {"type": "number", "description": "force of the fluid on the tank along the tank's x axis [N/m]"},
    "fz": {"type": "number", "description": "force of the fluid on the tank along the tank's z axis [N/m]"},
    "fx_world": {"type": "number", "description": "the force, world horizontal [N/m]"},
    "fz_world": {"type": "number", "description": "the force, world vertical [N/m]"},
    "moment": {"type": "number", "description": "moment about the pivot, counter-clockwise positive [N m/m]"},
    "left": {"type": "number", "description": "outward normal force on the left wall [N/m]"},
    "right": {"type": "number", "description": "outward normal force on the right wall [N/m]"},
    "bottom": {"type": "number", "description": "outward normal force on the bottom [N/m]"},
    "roof": {"type": "number", "description": "outward normal force on the roof [N/m]"}
  },
  "required": ["time", "fx", "fz", "moment"]
}"#;

impl Plugin for WallLoadsPlugin {
    fn build(&self, sim: &mut Simulation) {
        let mut topics = sim.world.resource_mut::<ProbeTopics>();
        let topic = topics.declare(
            "/loads",
            "slosh.WallLoads",
            SCHEMA,
            &[
                ("fx", ProbeValue::Number(0.0)),
                ("fz", ProbeValue::Number(0.0)),
                ("fx_world", ProbeValue::Number(0.0)),
                ("fz_world", ProbeValue::Number(0.0)),
                ("moment", ProbeValue::Number(0.0)),
                ("left", ProbeValue::Number(0.0)),
                ("right", ProbeValue::Number(0.0)),
                ("bottom", ProbeValue::Number(0.0)),
                ("roof", ProbeValue::Number(0.0)),
            ],
        );
        if self.every_step {
            topics.log_every_step(topic);
        }
        sim.insert_resource(LoadsTopic(topic));
        sim.insert_resource(WallLoads::default());
        sim.add_systems(
            Evaluation,
            measure_loads
                .run_if(|clock: Res<SimClock>| clock.stage == Stage::Corrector)
                .in_set(EvalSet::Last),
        );
        // At t = 0 no evaluation runs: the loads of the initial state.
        sim.add_systems(
            Step,
            (
                measure_loads
                    .run_if(|clock: Res<SimClock>| clock.initialising)
                    .after(super::tank_motion::move_tank),
                publish_loads,
            )
                .chain()
                .in_set(StepSet::Probes),
        );
    }
}

/// The loads of the current state (see the module doc).
pub fn loads(
    store: &ParticleStore,
    ghosts: &GhostParticles,
    grid: &NeighbourGrid,
    forces: &PairForces,
    kinematics: &TankKinematics,
    tank: &Tank,
) -> WallLoads {
    let (fluid_view, ghost_view) = (store.fields(), ghosts.fields());
    let mut out = WallLoads::default();
    let left = tank.left();
    for i in 0..store.len() {
        let p = store.pos[i];
        let m = wide(store.mass[i]);
        grid.for_each_ghost_neighbour(i, p, &ghosts.pos, |g, r_ij, r| {
            let a = forces.acceleration(&fluid_view, i, &ghost_view, g, r_ij, r);
            let f = -m * wide2(a);
            out.force += f;
            let arm = p - kinematics.pivot;
            out.moment += arm.x * f.y - arm.y * f.x;
            let mirror = ghosts.mirror[g];
            if let Some(x) = mirror.across_x {
                if x == left {
                    out.walls[0] -= f.x;
                } else {
                    out.walls[1] += f.x;
                }
            }
            if let Some(z) = mirror.across_z {
                if z == 0.0 {
                    out.walls[2] -= f.y;
                } else {
                    out.walls[3] += f.y;
                }
            }
        });
    }
    out.force_world = kinematics.to_world_axes(out.force);
    out
}

/// Takes the loads of the running state into [`WallLoads`].
#[allow(clippy::too_many_arguments)]
pub fn measure_loads(
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    grid: Res<NeighbourGrid>,
    fluid: Res<Fluid>,
    viscosity: Res<Viscosity>,
    riemann: Option<Res<RiemannSolver>>,
    kinematics: Res<TankKinematics>,
    tank: Res<Tank>,
    mut out: ResMut<WallLoads>,
) {
    *out = loads(
        &store,
        &ghosts,
        &grid,
        &PairForces::new(&fluid, &viscosity, riemann.as_deref(), &kinematics),
        &kinematics,
        &tank,
    );
}

/// Sets the `/loads` fields from [`WallLoads`].
pub fn publish_loads(loads: Res<WallLoads>, topic: Res<LoadsTopic>, topics: Res<ProbeTopics>) {
    let values = [
        loads.force.x,
        loads.force.y,
        loads.force_world.x,
        loads.force_world.y,
        loads.moment,
        loads.walls[0],
        loads.walls[1],
        loads.walls[2],
        loads.walls[3],
    ];
    for (k, v) in values.into_iter().enumerate() {
        topics.set(topic.0, k, ProbeValue::Number(v));
    }
}
