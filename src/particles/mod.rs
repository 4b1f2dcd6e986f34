//! The particle data model.
//!
//! Every fluid particle is an entity with [`Position`], [`Velocity`], [`Density`],
//! [`Pressure`], [`Mass`], [`Phase`] and a permanent [`ParticleId`]. The phase is a component
//! *value*, so a particle reaching the free surface never moves between archetypes.
//!
//! The components hold the state between steps. Within a step the pair loops work on the
//! [`ParticleStore`], a dense structure of arrays sorted by neighbour-grid cell, and on the
//! [`GhostParticles`] buffer of wall mirrors. The store is filled at the start of each step
//! and written back to the components at its end (see [`sync`]); the ghost set is decided
//! when the neighbour grid is rebuilt and refreshed from its sources before each use. The
//! passes' per-slot working arrays come from one shared [`SlotScratch`].

mod components;
mod ghosts;
mod scratch;
mod shifts;
mod spawn;
mod store;
pub mod sync;

pub use components::{Density, Mass, ParticleId, Phase, Position, Pressure, Velocity};
pub use ghosts::GhostParticles;
pub use scratch::{ScratchParts, SlotScratch};
pub use shifts::{ParticleShifts, clear_shifts};
pub use spawn::{FluidLattice, LatticeSpacing, spawn_fluid};
pub use store::{FieldView, PairResults, ParticleStore, Rates};
