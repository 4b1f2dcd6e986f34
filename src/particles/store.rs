//! The cell-sorted working set of one step: a structure of arrays, one slot per particle.

use super::Phase;
use crate::math::{Point, Real, Vec2};
use bevy_ecs::prelude::*;

/// Dense, cell-sorted particle arrays. Slot `k` holds the particle with id `id[k]`;
/// `slot_of_id[id]` is the inverse. Arrays are sized once at spawn and never reallocated.
#[derive(Resource, Default, Debug, Clone)]
pub struct ParticleStore {
    /// Particle id of each slot.
    pub id: Vec<u32>,
    /// Slot of each particle id.
    pub slot_of_id: Vec<u32>,
    /// Position \[m\], tank frame.
    pub pos: Vec<Point>,
    /// Position at the start of the running step (or of the last one, between steps), by
    /// slot: what the step has moved `pos` from. Kept by the engine after each neighbour
    /// search.
    pub start_pos: Vec<Point>,
    /// Velocity relative to the tank [m/s].
    pub vel: Vec<Vec2>,
    /// Density [kg/m³].
    pub rho: Vec<Real>,
    /// Mass [kg/m].
    pub mass: Vec<Real>,
    /// Pressure \[Pa\].
    pub pressure: Vec<Real>,
    /// Local speed of sound cᵢ = c₀ (ρᵢ/ρ₀)^((γ−1)/2) [m/s].
    pub sound_speed: Vec<Real>,
    /// Free-surface / interior.
    pub phase: Vec<Phase>,
    /// Number of neighbours (fluid and ghost) inside the support, self excluded (16 bits:
    /// a support holds some 50 at the paper's h/Δx, a few hundred in the most crowded
    /// splash; two bytes per particle less than a u32 at 10⁶ particles).
    pub neighbour_count: Vec<u16>,
    /// The rates of the running evaluation: Duᵢ/Dt and Dρᵢ/Dt.
    pub rates: Vec<Rates>,
}

/// One particle's time derivatives in the running evaluation, side by side: the rates'
/// pair pass sums into them in place, and the integrator reads both together.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rates {
    /// Acceleration Duᵢ/Dt [m/s²].
    pub acc: Vec2,
    /// Density rate Dρᵢ/Dt [kg/m³/s].
    pub drho: Real,
}

/// Read-only view of the fields a neighbour contributes to a pair sum. Fluid particles and
/// ghosts both provide one, so a pair loop body is written once for both.
#[derive(Clone, Copy)]
pub struct FieldView<'a> {
    /// Positions.
    pub pos: &'a [Point],
    /// Velocities.
    pub vel: &'a [Vec2],
    /// Densities.
    pub rho: &'a [Real],
    /// Masses.
    pub mass: &'a [Real],
    /// Pressures.
    pub pressure: &'a [Real],
    /// Sound speeds.
    pub sound_speed: &'a [Real],
}

impl FieldView<'_> {
    /// The same view with every field cut to the length of `pos`, so that in a pair loop
    /// the one bounds check of `pos[j]` covers every field (the compiler then drops the
    /// others, which shortens the loop body: docs/notes/performance-journal.md).
    #[inline(always)]
    pub fn trimmed(&self) -> Self {
        let n = self.pos.len();
        FieldView {
            pos: self.pos,
            vel: &self.vel[..n],
            rho: &self.rho[..n],
            mass: &self.mass[..n],
            pressure: &self.pressure[..n],
            sound_speed: &self.sound_speed[..n],
        }
    }
}

impl ParticleStore {
    /// A store for `n` particles, all fields zero.
    pub fn with_len(n: usize) -> Self {
        Self {
            id: (0..n as u32).collect(),
            slot_of_id: (0..n as u32).collect(),
            pos: vec![Point::ZERO; n],
            start_pos: vec![Point::ZERO; n],
            vel: vec![Vec2::ZERO; n],
            rho: vec![0.0; n],
            mass: vec![0.0; n],
            pressure: vec![0.0; n],
            sound_speed: vec![0.0; n],
            phase: vec![Phase::Interior; n],
            neighbour_count: vec![0; n],
            rates: vec![Rates::default(); n],
        }
    }

    /// Number of fluid particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when the store holds no particle.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Moves the gathered state of every slot k (id, position and step-start position,
    /// velocity, density, pressure, mass, phase) to slot `dest[k]`, in place, following the
    /// permutation's cycles (no memory beyond `dest`, which it consumes), and updates
    /// `slot_of_id`. The other fields are rewritten by every step before they are read, and
    /// are left where they are.
    pub fn permute(&mut self, dest: &mut [u32]) {
        let n = self.len();
        assert_eq!(dest.len(), n, "a destination slot per slot");
        for i in 0..n {
            loop {
                let j = dest[i] as usize;
                if j == i {
                    break;
                }
                self.id.swap(i, j);
                self.pos.swap(i, j);
                self.start_pos.swap(i, j);
                self.vel.swap(i, j);
                self.rho.swap(i, j);
                self.pressure.swap(i, j);
                self.mass.swap(i, j);
                self.phase.swap(i, j);
                dest.swap(i, j);
            }
        }
        for (k, &id) in self.id.iter().enumerate() {
            self.slot_of_id[id as usize] = k as u32;
        }
    }

    /// The fields a fluid neighbour contributes.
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

    /// Splits the store: the fields neighbours contribute, read-only, beside the
    /// per-particle results a pair loop writes (rates, neighbour counts, phases), so that one
    /// pass can read every neighbour and write the results of both particles of a pair.
    pub fn split(&mut self) -> (FieldView<'_>, PairResults<'_>) {
        let Self {
            pos,
            vel,
            rho,
            mass,
            pressure,
            sound_speed,
            rates,
            neighbour_count,
            phase,
            ..
        } = self;
        (
            FieldView {
                pos,
                vel,
                rho,
                mass,
                pressure,
                sound_speed,
            },
            PairResults {
                rates,
                neighbour_count,
                phase,
            },
        )
    }
}

/// The per-particle arrays a pair loop writes, split off the store by
/// [`ParticleStore::split`].
pub struct PairResults<'a> {
    /// Rates.
    pub rates: &'a mut [Rates],
    /// Neighbour count.
    pub neighbour_count: &'a mut [u16],
    /// Phase.
    pub phase: &'a mut [Phase],
}
