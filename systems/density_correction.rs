//! Density re-initialisation by the Shepard filter, every N steps.
//!
//! ρᵢ ← Σⱼ mⱼWᵢⱼ / Σⱼ (mⱼ/ρⱼ)Wᵢⱼ, the sums over the neighbours and the particle itself
//! (Colagrossi & Landrini 2003; the paper's density correction, whose exact form the paper
//! leaves to Özbulut et al. 2014). The zeroth-order normalisation makes it exact for a
//! constant density and keeps it consistent next to the free surface, where the support is
//! truncated. It removes the high-frequency density (and so pressure) noise that
//! the continuity equation accumulates. The ghosts take the filtered densities of their
//! sources at once, so that VXSPH, later in the same step, reads one density field on
//! both sides of a wall (their pressures follow at the next equation of state, as the
//! fluid's do).

use crate::clock::SimClock;
use crate::fluid::Fluid;
use crate::neighbours::NeighbourGrid;
use crate::particles::{GhostParticles, ParticleStore, SlotScratch};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};
use rayon::prelude::*;

/// Density re-initialisation, `scheme.density_correction`; `None` for none.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum DensityCorrection {
    /// Shepard filter ρᵢ = Σ mⱼWᵢⱼ / Σ (mⱼ/ρⱼ)Wᵢⱼ every `every` steps (Colagrossi & Landrini 2003).
    Shepard {
        /// Steps between two filters.
        every: u32,
    },
}

impl SceneBlock for DensityCorrection {
    const NAME: &'static str = "density_correction";
    const SECTION: Section = Section::Scheme;

    fn check(&self, _scene: &Scene, findings: &mut Findings) {
        let Self::Shepard { every } = *self;
        if every == 0 {
            findings.error(Self::path("every"), "must be at least 1");
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        let Self::Shepard { every } = *self;
        Some(Box::new(ShepardFilterPlugin { every }))
    }
}

/// Shepard density filter.
pub struct ShepardFilterPlugin {
    /// Steps between two filters.
    pub every: u32,
}

/// Filter period.
#[derive(Resource, Debug)]
pub struct ShepardFilter {
    /// Steps between two filters.
    pub every: u32,
}

impl Plugin for ShepardFilterPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(ShepardFilter { every: self.every });
        sim.add_systems(Step, shepard_filter.in_set(StepSet::DensityCorrection));
    }
}

/// Applies the filter on steps that are multiples of the period.
pub fn shepard_filter(
    mut store: ResMut<ParticleStore>,
    mut ghosts: ResMut<GhostParticles>,
    grid: Res<NeighbourGrid>,
    fluid: Res<Fluid>,
    clock: Res<SimClock>,
    filter: Res<ShepardFilter>,
    mut scratch: ResMut<SlotScratch>,
) {
    if !(clock.step + 1).is_multiple_of(u64::from(filter.every)) {
        return;
    }
    let kernel = fluid.kernel;
    let w0 = kernel.value(0.0);
    let filtered = scratch.slice::<Real>(store.len());
    let view = store.fields();
    let ghost_view = ghosts.fields();
    filtered
        .par_iter_mut()
        .enumerate()
        .with_min_len(64)
        .for_each(|(i, out)| {
            let mut num = view.mass[i] * w0;
            let mut den = view.mass[i] / view.rho[i] * w0;
            grid.for_each_neighbour(i, view.pos[i], &view, &ghost_view, |nb, j, _, r| {
                let w = kernel.value(r);
                num += nb.mass[j] * w;
                den += nb.mass[j] / nb.rho[j] * w;
            });
            *out = num / den;
        });
    store.rho.copy_from_slice(filtered);
    ghosts.copy_density_from(&store);
}
