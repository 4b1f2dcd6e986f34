//! Free-surface detection by neighbour count, and the dynamic free-surface condition.
//!
//! A particle with fewer neighbours (fluid and ghosts inside the support, itself excluded)
//! than the threshold is a free-surface particle (paper: "fewer than 25"). Its density is set
//! to ρ₀, and the equation of state gives it zero pressure, the paper's dynamic condition.
//! Detection runs once per step on the end-of-step state; the phase holds for the next step.

use crate::fluid::Fluid;
use crate::neighbours::NeighbourGrid;
use crate::particles::{GhostParticles, ParticleStore, Phase};
use crate::prelude::*;
use crate::schedule::Step;
use rayon::prelude::*;

/// Detects the free surface.
pub struct FreeSurfacePlugin {
    /// Fewer neighbours than this: free surface.
    pub neighbour_threshold: u32,
}

/// The detection threshold, as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct FreeSurfaceThreshold(pub u32);

impl Plugin for FreeSurfacePlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(FreeSurfaceThreshold(self.neighbour_threshold));
        sim.add_systems(Step, detect_free_surface.in_set(StepSet::FreeSurface));
    }
}

/// Counts neighbours, sets the phase, and puts free-surface particles at ρ₀.
pub fn detect_free_surface(
    mut store: ResMut<ParticleStore>,
    ghosts: Res<GhostParticles>,
    grid: Res<NeighbourGrid>,
    fluid: Res<Fluid>,
    threshold: Res<FreeSurfaceThreshold>,
) {
    let threshold = threshold.0;
    let rho0 = fluid.rest_density;
    let ParticleStore {
        pos,
        vel,
        rho,
        mass,
        pressure,
        sound_speed,
        phase,
        neighbour_count,
        ..
    } = &mut *store;
    let view = crate::particles::FieldView {
        pos,
        vel,
        rho,
        mass,
        pressure,
        sound_speed,
    };
    let ghost_view = ghosts.fields();
    neighbour_count
        .par_iter_mut()
        .zip(phase.par_iter_mut())
        .enumerate()
        .with_min_len(64)
        .for_each(|(i, (count, phase))| {
            let mut n = 0;
            grid.for_each_neighbour(view.pos[i], &view, &ghost_view, |_, _, _, _| n += 1);
            *count = n;
            *phase = if n < threshold {
                Phase::FreeSurface
            } else {
                Phase::Interior
            };
        });
    rho.par_iter_mut()
        .zip(phase.par_iter())
        .filter(|(_, p)| **p == Phase::FreeSurface)
        .for_each(|(r, _)| *r = rho0);
}
