//! The initial particle lattice: fluid at rest with hydrostatic pressure, at the rest
//! density (the equation-of-state plugin gives it the density of its pressure).

use super::{Density, Mass, ParticleId, Phase, Position, Pressure, Velocity};
use crate::math::{Point, Real, Vec2};
use crate::neighbours::NeighbourGrid;
use crate::scene::{FluidBody, Scene};
use bevy_ecs::prelude::*;

/// Initial particles: positions, pressures and masses.
#[derive(Clone, Debug, Default)]
pub struct FluidLattice {
    /// Particle centres.
    pub pos: Vec<Point>,
    /// The rest density ρ₀, every particle's.
    pub density: Real,
    /// Hydrostatic pressures.
    pub pressure: Vec<Real>,
    /// Horizontal and vertical lattice spacing: the nominal Δx adjusted so that a whole
    /// number of particles fills the body's width and height exactly (particle centres half a
    /// spacing from each wall).
    pub spacing: LatticeSpacing,
}

impl FluidLattice {
    /// Builds the lattice of a scene. Each particle's hydrostatic pressure is
    /// p = ρ₀ g cos θ₀ (η − z) below the local surface η. A layer in a tank that starts
    /// rolled by θ₀ has its surface level in the world, η = D − x tan θ₀ in the tank (the
    /// line through the tank's centre at the still depth, which keeps the fluid's area).
    pub fn from_scene(scene: &Scene) -> Self {
        let tilt = initial_roll(scene);
        let dx = scene.fluid.spacing;
        let l = scene.tank.length;
        let rho0 = scene.fluid.density;
        let (width, base_height) = match scene.fluid.body {
            FluidBody::Layer { depth, .. } => (l, depth),
            FluidBody::Column { width, height } => (width, height),
        };
        let nx = ((width / dx).round() as usize).max(1);
        let nz = ((base_height / dx).round() as usize).max(1);
        let sx = width / nx as f64;
        let sz = base_height / nz as f64;
        let left = -0.5 * l;
        let mut lattice = Self {
            density: rho0 as Real,
            spacing: LatticeSpacing(Vec2::new(sx as Real, sz as Real)),
            ..Self::default()
        };
        for i in 0..nx {
            let x = left + (i as f64 + 0.5) * sx;
            let surface = match scene.fluid.body {
                FluidBody::Layer {
                    depth,
                    first_mode_amplitude,
                } => {
                    depth + first_mode_amplitude * (std::f64::consts::PI * (x - left) / l).cos()
                        - x * tilt.tan()
                }
                FluidBody::Column { height, .. } => height,
            };
            let rows = (surface / sz).round().max(1.0) as usize;
            for k in 0..rows {
                let z = (k as f64 + 0.5) * sz;
                let p = (rho0 * scene.scheme.gravity * tilt.cos() * (surface - z).max(0.0)) as Real;
                let k = lattice.pos.len() as u64;
                let jiggle = scene.fluid.perturbation;
                lattice.pos.push(Point::new(
                    x + jiggle * unit_noise(2 * k),
                    z + jiggle * unit_noise(2 * k + 1),
                ));
                lattice.pressure.push(p);
            }
        }
        lattice
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True for an empty lattice.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

/// A fixed pseudo-random number in [−1, 1) for draw `k` (SplitMix64's finaliser): the
/// `fluid.perturbation` field, the same on every machine.
fn unit_noise(k: u64) -> f64 {
    let mut x = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// The roll angle at t = 0 of a scene's motion (0 without one; a table the scene loader
/// has not checked counts as 0 here and fails where the motion is built).
fn initial_roll(scene: &Scene) -> f64 {
    let Some(motion) = &scene.motion else {
        return 0.0;
    };
    match motion.rigid().roll {
        Some(roll) => crate::motion::Signal::from_scene(&roll).map_or(0.0, |s| s.at(0.0)[0]),
        None => 0.0,
    }
}

/// The spawned lattice's horizontal and vertical spacing: a particle's area is their product.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct LatticeSpacing(pub Vec2);

impl LatticeSpacing {
    /// The mass ρ · Δx · Δz of a lattice cell at density `rho` (so Σ mᵢ/ρᵢ is the fluid's
    /// area exactly).
    pub fn mass_at(&self, rho: Real) -> Real {
        rho * self.0.x * self.0.y
    }
}

/// Spawns one entity per lattice particle, with ids 0..N in lattice order (column by
/// column), but in the order of the neighbour grid's cells (lattice order within a cell).
/// The entities' order in their table, which every query walks, is then the store's slot
/// order at the first sort by cell, and stays close to it while the particles stay near
/// where they started: the per-step gather into the cell-sorted store and the write-back
/// run almost sequentially instead of jumping a lattice column's height of cells at every
/// particle (docs/notes/performance-journal.md, "Scaling"). The ids, which order the particles within a
/// cell (the sort by cell is stable in id order) and so every sum, keep the lattice's
/// column-major order, so the simulated state is that of a spawn in lattice order to the
/// last bit; only a sum taken along the query's walk (the elevation probe's mean) adds in
/// another order. The world must hold the [`NeighbourGrid`].
pub fn spawn_fluid(world: &mut World, lattice: &FluidLattice) {
    let grid = world.resource::<NeighbourGrid>();
    let cell_of = |k: u32| grid.cell_of(lattice.pos[k as usize]);
    let mut order: Vec<u32> = (0..lattice.len() as u32).collect();
    order.sort_unstable_by_key(|&k| (cell_of(k), k));
    world.spawn_batch(order.iter().map(|&k| {
        let id = ParticleId(k);
        let k = k as usize;
        (
            id,
            Position(lattice.pos[k]),
            Velocity(Vec2::ZERO),
            Density(lattice.density),
            Pressure(lattice.pressure[k]),
            Mass(lattice.spacing.mass_at(lattice.density)),
            Phase::Interior,
        )
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(overrides: &[&str]) -> FluidLattice {
        let text = include_str!("../../scenes/hydrostatic.ron");
        let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let scene = crate::scene::load_str(text, "hydrostatic.ron", &overrides)
            .unwrap_or_else(|e| panic!("{e}"))
            .scene;
        FluidLattice::from_scene(&scene)
    }

    #[test]
    fn the_perturbation_moves_every_position_by_at_most_its_size_and_zero_moves_none() {
        let plain = lattice(&[]);
        assert_eq!(plain.pos, lattice(&["fluid.perturbation=0.0"]).pos);
        let moved = lattice(&["fluid.perturbation=1e-12"]);
        assert_eq!(moved.len(), plain.len());
        let mut changed = 0;
        for (a, b) in plain.pos.iter().zip(&moved.pos) {
            let d = *b - *a;
            assert!(d.x.abs() <= 1.01e-12 && d.y.abs() <= 1.01e-12, "{d}");
            changed += usize::from(d != Point::ZERO);
        }
        assert!(changed > plain.len() / 2, "{changed} of {}", plain.len());
        assert_eq!(moved.pos, lattice(&["fluid.perturbation=1e-12"]).pos);
    }
}
