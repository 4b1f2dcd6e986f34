//! Moves made after the step's last pair pass.

use crate::math::Vec2;
use bevy_ecs::prelude::*;

/// This step's displacement of each store slot made after the step's last pair pass, outside
/// the time integration \[m\] (particle shifting): empty, or one entry per slot.
///
/// The neighbour lists must hold for the positions the pair passes saw; the diagnostics
/// check that on the current positions minus these moves, and the next step's rebuild test
/// sees the moves in full. The engine empties it at the start of every step. A system that
/// moves particles after the pair passes (the stock APD shifting, or a user's) sizes it to
/// the store (`resize(n, Vec2::ZERO)`, which keeps what an earlier system added) and *adds*
/// its moves, and raises [`NeighbourGrid::jump_margin`](crate::neighbours::NeighbourGrid::jump_margin)
/// to its largest move when it is built, as APD does, so that the lists are rebuilt in time.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct ParticleShifts {
    /// Displacement of each slot \[m\].
    pub by_slot: Vec<Vec2>,
}

/// Empties [`ParticleShifts`] at the start of a step (the engine's, before the neighbour
/// search).
pub fn clear_shifts(mut shifts: ResMut<ParticleShifts>) {
    shifts.by_slot.clear();
}
