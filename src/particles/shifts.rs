//! Moves made after the step's last pair pass.

use crate::math::Vec2;
use bevy_ecs::prelude::*;

/// This step's displacement of each store slot made after the step's last pair pass, outside
/// the time integration \[m\] (particle shifting: empty, or one entry per slot).
///
/// The neighbour lists must hold for the positions the pair passes saw; the diagnostics
/// check that on the current positions minus these moves, and the next step's rebuild test
/// sees the moves in full. A system that moves particles after the pair passes (the stock
/// APD shifting, or a user's) sizes this to the store and adds its moves here.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct ParticleShifts {
    /// Displacement of each slot \[m\].
    pub by_slot: Vec<Vec2>,
}
