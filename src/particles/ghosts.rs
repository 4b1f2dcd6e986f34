//! The ghost (mirror) particles of the free-slip walls: a dense buffer rebuilt with the grid,
//! never entities.

use super::{FieldView, ParticleStore};
use crate::math::{Point, Real, Vec2};
use crate::tank::Mirror;
use bevy_ecs::prelude::*;

/// Mirror images of the fluid particles near the walls, sorted by neighbour-grid cell.
/// Each ghost carries the state of its source particle (`source` is a store slot), with the
/// position and velocity mirrored. Capacity grows to the largest ghost count seen and is
/// then reused, so the steady step loop does not allocate.
#[derive(Resource, Default, Debug, Clone)]
pub struct GhostParticles {
    /// Store slot of the source particle.
    pub source: Vec<u32>,
    /// The wall(s) each ghost mirrors across.
    pub mirror: Vec<Mirror>,
    /// Mirrored position.
    pub pos: Vec<Point>,
    /// Mirrored velocity.
    pub vel: Vec<Vec2>,
    /// Source density.
    pub rho: Vec<Real>,
    /// Source mass.
    pub mass: Vec<Real>,
    /// Source pressure.
    pub pressure: Vec<Real>,
    /// Source sound speed.
    pub sound_speed: Vec<Real>,
}

impl GhostParticles {
    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.source.len()
    }

    /// True when no particle is near a wall.
    pub fn is_empty(&self) -> bool {
        self.source.is_empty()
    }

    /// The fields a ghost neighbour contributes.
    pub fn fields(&self) -> FieldView<'_> {
        FieldView {
            pos: &self.pos,
            vel: &self.vel,
            rho: &self.rho,
            mass: &self.mass,
            pressure: &self.pressure,
            sound_speed: &self.sound_speed,
        }
    }

    /// Sets the number of ghosts, keeping the capacity (no allocation once it has grown to
    /// the largest count seen). Fields of new entries are zero until filled.
    pub fn resize(&mut self, n: usize) {
        self.source.resize(n, 0);
        self.mirror.resize(n, Mirror::default());
        self.pos.resize(n, Point::ZERO);
        self.vel.resize(n, Vec2::ZERO);
        self.rho.resize(n, 0.0);
        self.mass.resize(n, 0.0);
        self.pressure.resize(n, 0.0);
        self.sound_speed.resize(n, 0.0);
    }

    /// Copies each source's density to its ghosts: for a system that changes the fluid's
    /// densities after the ghosts were refreshed in the step (the density filter), so that
    /// the passes after it (VXSPH) see one density field on both sides of a wall.
    pub fn copy_density_from(&mut self, store: &ParticleStore) {
        for (rho, &s) in self.rho.iter_mut().zip(&self.source) {
            *rho = store.rho[s as usize];
        }
    }
}
