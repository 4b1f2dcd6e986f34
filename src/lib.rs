//! slosh-ecs: a data-oriented ECS engine for violent free-surface flow in moving tanks,
//! solved with weakly compressible SPH (WCSPH) after Özbulut et al., "SPH modelling of
//! long-term sway-sloshing motion in a rectangular tank".
//!
//! The crate has two halves, and the folders show them:
//!
//! * `src/` is the **engine**: the data model ([`particles`]), the schedule and its ordered
//!   system sets ([`schedule`]), the simulation driver and plugin trait ([`simulation`]), the
//!   cell-sorted neighbour grid ([`neighbours`]), the kernel ([`kernel`]), the tank
//!   ([`tank`]), scenes in RON ([`scene`]), the topics probes publish ([`probe_topics`]) and
//!   the run's statistics ([`run_stats`]); and above it, the front ends: output to MCAP
//!   ([`output`]), the command line ([`cli`]), the validation suite, studies, sweeps and
//!   pictures, and the per-set timer behind `bench --profile` ([`profile`]).
//! * `systems/` holds the **physics and probes**: one file per system (equation of state,
//!   continuity + momentum, free-surface detection, APD, VXSPH, ...), each a [`Plugin`]
//!   written against the same public API a user's plugin uses. See [`systems`].
//!
//! A user adds a custom system by writing a [`Plugin`] that places systems into the
//! public sets [`StepSet`] and [`EvalSet`]; see `examples/wall_pressure_probe.rs`.

pub mod checkpoint;
pub mod cli;
pub mod clock;
pub mod diagnostics;
pub mod fluid;
pub mod kernel;
pub mod math;
pub mod motion;
pub mod neighbours;
pub mod output;
pub mod particles;
pub mod plot;
pub mod probe_topics;
pub mod profile;
pub mod render;
pub mod run_stats;
pub mod scene;
pub mod schedule;
pub mod simulation;
pub mod studies;
pub mod sweep;
pub mod tank;
pub mod validation;
pub mod workers;

#[path = "../systems/mod.rs"]
pub mod systems;

pub use schedule::{EvalSet, Evaluation, NeighbourSearch, SearchSet, Step, StepSet};
pub use simulation::{Plugin, PluginSet, Simulation};

/// The names most users and plugin authors need.
pub mod prelude {
    pub use crate::clock::{SimClock, Stage};
    pub use crate::kernel::QuinticKernel;
    pub use crate::math::{Point, Real, Vec2, narrow2, wide, wide2};
    pub use crate::neighbours::{NeighbourGrid, Neighbourhood};
    pub use crate::particles::{
        Density, Mass, ParticleId, ParticleShifts, ParticleStore, Phase, Position, Pressure,
        Velocity,
    };
    pub use crate::probe_topics::{ProbeTopicId, ProbeTopics, ProbeValue};
    pub use crate::scene::Scene;
    pub use crate::schedule::{EvalSet, Evaluation, NeighbourSearch, SearchSet, Step, StepSet};
    pub use crate::simulation::{Plugin, PluginSet, Simulation};
    pub use crate::tank::{Tank, TankKinematics, WallContacts};
    pub use bevy_ecs::prelude::*;
}
