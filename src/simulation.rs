//! The simulation: a bevy_ecs [`World`] with the [`Step`], [`Evaluation`] and
//! [`NeighbourSearch`] schedules, built from a scene, and the [`Plugin`] trait through which
//! every system gets in.

use crate::clock::{SimClock, Stage};
use crate::diagnostics::{self, Diagnosis, RunStatus};
use crate::fluid::Fluid;
use crate::math::Real;
use crate::neighbours::NeighbourGrid;
use crate::particles::{
    FluidLattice, GhostParticles, ParticleShifts, ParticleStore, SlotScratch, clear_shifts,
    spawn_fluid, sync,
};
use crate::probe_topics::ProbeTopics;
use crate::scene::Scene;
use crate::schedule::{
    Evaluation, NeighbourSearch, SearchSet, Step, StepSet, evaluation_schedule,
    neighbour_search_schedule, step_schedule, stepping,
};
use crate::tank::{Tank, TankKinematics, WallContacts};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{IntoScheduleConfigs, ScheduleLabel};
use bevy_ecs::system::ScheduleSystem;

/// A unit of functionality: adds resources and systems to a simulation. Every stock system
/// (`systems/`) is one, and so is a user's extension.
pub trait Plugin: std::any::Any {
    /// Adds the plugin's resources and systems.
    fn build(&self, sim: &mut Simulation);

    /// A short name, listed in the run metadata.
    fn name(&self) -> &'static str {
        std::any::type_name::<Self>()
            .rsplit("::")
            .next()
            .unwrap_or("plugin")
    }
}

/// An ordered list of plugins to build, in which one plugin can be replaced or left out by
/// its type before anything is built (as Avian's plugin groups): the stock set of a scene is
/// [`Simulation::from_scene_with`]'s argument.
#[derive(Default)]
pub struct PluginSet(Vec<Box<dyn Plugin>>);

impl PluginSet {
    /// A set of these plugins, built in this order.
    pub fn new(plugins: Vec<Box<dyn Plugin>>) -> Self {
        Self(plugins)
    }

    /// True if a plugin of type `P` is in the set.
    pub fn contains<P: Plugin>(&self) -> bool {
        self.position::<P>().is_some()
    }

    /// Leaves the plugin of type `P` out; nothing happens if the set has none.
    pub fn disable<P: Plugin>(&mut self) -> &mut Self {
        if let Some(k) = self.position::<P>() {
            self.0.remove(k);
        }
        self
    }

    /// Builds `with` where the plugin of type `P` would have been built.
    ///
    /// # Panics
    /// If the set has no plugin of type `P` (the scene does not switch it on): a
    /// replacement that would silently not happen is a bug in the caller.
    pub fn replace<P: Plugin>(&mut self, with: impl Plugin) -> &mut Self {
        let k = self.position::<P>().unwrap_or_else(|| {
            panic!(
                "no {} to replace in this plugin set",
                std::any::type_name::<P>()
            )
        });
        self.0[k] = Box::new(with);
        self
    }

    /// Appends a plugin, built after the others.
    pub fn add(&mut self, plugin: impl Plugin) -> &mut Self {
        self.0.push(Box::new(plugin));
        self
    }

    /// The plugins' names, in build order.
    pub fn names(&self) -> Vec<&'static str> {
        self.0.iter().map(|p| p.name()).collect()
    }

    fn position<P: Plugin>(&self) -> Option<usize> {
        let id = std::any::TypeId::of::<P>();
        self.0
            .iter()
            .position(|p| (&**p as &dyn std::any::Any).type_id() == id)
    }
}

pub use crate::scene::SceneResource;

/// Entity indices kept free below the particles' for the resources added after them (by
/// the core and its plugins: about twenty in the stock scenes); more than the 128 freed
/// entities the allocator buffers before they can be reused.
pub const RESOURCE_INDICES: usize = 256;

/// A simulation: the world, its schedules and the list of plugins built into it.
pub struct Simulation {
    /// The ECS world: entities (particles), resources, schedules.
    pub world: World,
    plugins: Vec<&'static str>,
}

impl Simulation {
    /// The engine core for `scene` (particles, neighbour storage, clock, schedules, write
    /// back, diagnostics) with no physics: add plugins to it. Most callers want
    /// [`Simulation::from_scene`].
    pub fn core(scene: &Scene) -> Self {
        let mut world = World::new();
        let fluid = Fluid::from_scene(scene);
        let tank = Tank {
            length: scene.tank.length as Real,
            height: scene.tank.height as Real,
        };
        let lattice = FluidLattice::from_scene(scene);
        world.insert_resource(SceneResource(scene.clone()));
        world.insert_resource(SimClock::new(scene.scheme.time_step));
        world.insert_resource(fluid);
        world.insert_resource(tank);
        world.insert_resource(TankKinematics::default());
        world.insert_resource(ParticleStore::with_len(lattice.len()));
        world.insert_resource(GhostParticles::default());
        world.insert_resource(NeighbourGrid::new(&tank, fluid.kernel.support()));
        world.insert_resource(RunStatus::default());
        world.insert_resource(WallContacts::default());
        world.insert_resource(ParticleShifts::default());
        world.insert_resource(SlotScratch::default());
        world.insert_resource(sync::SyncTicks::default());
        world.insert_resource(ProbeTopics::default());
        world.insert_resource(lattice.spacing);
        // Resources are entities in bevy_ecs, each in a sparse set indexed by entity: one
        // spawned after the particles would cost 4 bytes per particle. Indices taken here
        // and freed to the allocator's shared list once the particles exist (more than its
        // local buffer holds, so that they are reused at once) are the next ones given out:
        // the resources and schedules that the core and the plugins add later take them.
        let low: Vec<Entity> = (0..RESOURCE_INDICES)
            .map(|_| world.spawn_empty().id())
            .collect();
        spawn_fluid(&mut world, &lattice);
        let low: Vec<Entity> = low
            .into_iter()
            .filter_map(|entity| world.despawn_no_free(entity))
            .collect();
        world.entity_allocator_mut().free_many(&low);
        world.add_schedule(step_schedule());
        world.add_schedule(evaluation_schedule());
        world.add_schedule(neighbour_search_schedule());
        let mut sim = Self {
            world,
            plugins: Vec::new(),
        };
        sim.add_systems(
            Step,
            (
                (clear_shifts, run_neighbour_search, sync::keep_step_start)
                    .chain()
                    .in_set(StepSet::NeighbourGrid),
                run_evaluation::<true>.in_set(StepSet::PredictorEvaluation),
                run_evaluation::<false>.in_set(StepSet::CorrectorEvaluation),
                (advance_clock.run_if(stepping), sync::write_back)
                    .chain()
                    .in_set(StepSet::WriteBack),
                diagnostics::check_state.in_set(StepSet::Diagnostics),
            ),
        );
        sim.add_systems(NeighbourSearch, sync::gather.in_set(SearchSet::Gather));
        sim
    }

    /// The full simulation of a scene: the core plus the stock plugins the scene switches on.
    pub fn from_scene(scene: &Scene) -> Self {
        Self::from_scene_with(scene, |_| {})
    }

    /// As [`Simulation::from_scene`], with the stock plugin set changed by `edit` before it
    /// is built: `|set| { set.replace::<FreeSlipWallsPlugin>(MyWalls).disable::<VxsphPlugin>(); }`.
    pub fn from_scene_with(scene: &Scene, edit: impl FnOnce(&mut PluginSet)) -> Self {
        let mut set = PluginSet::new(crate::systems::plugins_for(scene));
        edit(&mut set);
        let mut sim = Self::core(scene);
        for plugin in set.0 {
            sim.add_boxed_plugin(plugin);
        }
        sim
    }

    /// Builds a plugin into the simulation.
    pub fn add_plugin(&mut self, plugin: impl Plugin) -> &mut Self {
        self.plugins.push(plugin.name());
        plugin.build(self);
        self
    }

    /// Builds a boxed plugin into the simulation.
    pub fn add_boxed_plugin(&mut self, plugin: Box<dyn Plugin>) -> &mut Self {
        self.plugins.push(plugin.name());
        plugin.build(self);
        self
    }

    /// Names of the plugins built in, in order.
    pub fn plugins(&self) -> &[&'static str] {
        &self.plugins
    }

    /// Adds systems to the [`Step`], [`Evaluation`] or [`NeighbourSearch`] schedule; place
    /// them in a set with `.in_set(StepSet::Probes)` and the like.
    pub fn add_systems<M>(
        &mut self,
        schedule: impl ScheduleLabel,
        systems: impl IntoScheduleConfigs<ScheduleSystem, M>,
    ) -> &mut Self {
        self.world
            .resource_mut::<Schedules>()
            .add_systems(schedule, systems);
        self
    }

    /// Inserts a resource.
    pub fn insert_resource<R: Resource>(&mut self, resource: R) -> &mut Self {
        self.world.insert_resource(resource);
        self
    }

    /// The clock.
    pub fn clock(&self) -> &SimClock {
        self.world.resource::<SimClock>()
    }

    /// Number of fluid particles.
    pub fn particle_count(&self) -> usize {
        self.world.resource::<ParticleStore>().len()
    }

    /// Whole-fluid statistics of the current state (what `/stats` carries).
    pub fn stats(&self) -> crate::run_stats::RunStats {
        crate::run_stats::RunStats::measure(
            self.world.resource::<ParticleStore>(),
            self.world.resource::<GhostParticles>().len(),
            self.world.resource::<Fluid>(),
            self.world.resource::<Tank>(),
            self.clock(),
            self.world.resource::<WallContacts>().total,
        )
    }

    /// Runs the initialisation pass (phases, probes and first output at t = 0) if it has not
    /// run yet. [`Simulation::step`] calls it on first use.
    pub fn initialise(&mut self) -> Result<(), Diagnosis> {
        if self.world.resource::<RunStatus>().initialised {
            return Ok(());
        }
        self.world.resource_mut::<SimClock>().initialising = true;
        self.world.run_schedule(Step);
        self.world.resource_mut::<SimClock>().initialising = false;
        self.world.resource_mut::<RunStatus>().initialised = true;
        self.status()
    }

    /// Advances one time step. A failure detected during the step is returned (and stays in
    /// [`RunStatus`]); the state is then that of the failed step. Run inside a rayon pool
    /// (as the command line does), the pool's other workers stay awake through the step
    /// ([`crate::workers`]).
    pub fn step(&mut self) -> Result<(), Diagnosis> {
        self.initialise()?;
        self.status()?;
        let world = &mut self.world;
        crate::workers::with_workers_awake(|| world.run_schedule(Step));
        self.status()
    }

    /// Advances `n` steps, stopping at the first failure.
    pub fn run_steps(&mut self, n: u64) -> Result<(), Diagnosis> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// A hash of every particle's id, position, velocity and density bits: equal hashes mean
    /// bitwise equal states (for determinism and resume checks).
    pub fn state_hash(&mut self) -> u64 {
        use crate::particles::{Density, ParticleId, Position, Velocity};
        use std::hash::{Hash, Hasher};
        let mut rows: Vec<_> = self
            .world
            .query::<(&ParticleId, &Position, &Velocity, &Density)>()
            .iter(&self.world)
            .map(|(id, p, v, r)| {
                let position = [p.0.x, p.0.y].map(f64::to_bits);
                (id.0, position, [v.0.x, v.0.y, r.0].map(Real::to_bits))
            })
            .collect();
        rows.sort_unstable_by_key(|r| r.0);
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        rows.hash(&mut hasher);
        self.clock().step.hash(&mut hasher);
        hasher.finish()
    }

    fn status(&self) -> Result<(), Diagnosis> {
        match &self.world.resource::<RunStatus>().failure {
            Some(d) => Err(d.clone()),
            None => Ok(()),
        }
    }
}

/// Runs the [`NeighbourSearch`] schedule.
fn run_neighbour_search(world: &mut World) {
    world.run_schedule(NeighbourSearch);
}

/// Runs the [`Evaluation`] schedule as the predictor's (`PREDICTOR`) or corrector's.
fn run_evaluation<const PREDICTOR: bool>(world: &mut World) {
    world.resource_mut::<SimClock>().stage = if PREDICTOR {
        Stage::Predictor
    } else {
        Stage::Corrector
    };
    world.run_schedule(Evaluation);
}

/// The step is done: time tⁿ⁺¹.
fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.time = (clock.step + 1) as f64 * clock.dt;
    clock.step += 1;
    clock.stage = Stage::Predictor;
}
