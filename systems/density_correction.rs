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
//! fluid's do). With `scheme.pair_kernels: Lanes` the two sums are taken in f32 lanes
//! (`src/neighbours/lanes.rs`), the quotient in f64.

use crate::clock::SimClock;
use crate::fluid::Fluid;
use crate::neighbours::lanes::{
    ClusterPair, LANES, LaneFields, LaneKernel, LaneSums, PairLanes, PairLaw, Reads, Separations,
    by_slot,
};
use crate::neighbours::{ClusterPairs, NeighbourGrid};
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
#[allow(clippy::too_many_arguments)]
pub fn shepard_filter(
    mut store: ResMut<ParticleStore>,
    mut ghosts: ResMut<GhostParticles>,
    grid: Res<NeighbourGrid>,
    fluid: Res<Fluid>,
    clock: Res<SimClock>,
    filter: Res<ShepardFilter>,
    mut scratch: ResMut<SlotScratch>,
    lanes: Option<(ResMut<PairLanes>, Res<ClusterPairs>)>,
) {
    if !(clock.step + 1).is_multiple_of(u64::from(filter.every)) {
        return;
    }
    let kernel = fluid.kernel;
    let w0 = kernel.value(0.0);
    let filtered = scratch.slice::<Real>(store.len());
    let view = store.fields();
    let ghost_view = ghosts.fields();
    if let Some((mut lanes, clusters)) = lanes {
        let law = ShepardLaw(LaneKernel::of(&kernel));
        let lane_sums = lanes.sum(&clusters, &view, &ghost_view, law);
        by_slot(&clusters, lane_sums, filtered, |i, [mass, volume]| {
            let (m, rho) = (wide(view.mass[i]), wide(view.rho[i]));
            let w0 = wide(w0);
            ((m * w0 + mass) / (m / rho * w0 + volume)) as Real
        });
    } else {
        shepard_sums(&grid, &view, &ghost_view, kernel, filtered);
    }
    store.rho.copy_from_slice(filtered);
    ghosts.copy_density_from(&store);
}

/// The filtered densities by the scalar f64 loop over the neighbour lists.
fn shepard_sums(
    grid: &NeighbourGrid,
    view: &crate::particles::FieldView<'_>,
    ghost_view: &crate::particles::FieldView<'_>,
    kernel: crate::kernel::QuinticKernel,
    filtered: &mut [Real],
) {
    let w0 = kernel.value(0.0);
    filtered
        .par_iter_mut()
        .enumerate()
        .with_min_len(64)
        .for_each(|(i, out)| {
            let mut num = view.mass[i] * w0;
            let mut den = view.mass[i] / view.rho[i] * w0;
            grid.for_each_neighbour(i, view.pos[i], view, ghost_view, |nb, j, _, r| {
                let w = kernel.value(r);
                num += nb.mass[j] * w;
                den += nb.mass[j] / nb.rho[j] * w;
            });
            *out = num / den;
        });
}

/// The filter's two neighbour sums, Σⱼ mⱼWᵢⱼ and Σⱼ (mⱼ/ρⱼ)Wᵢⱼ, in f32 lanes; symmetric in the
/// pair, the partner's terms with mᵢ and mᵢ/ρᵢ.
#[derive(Clone, Copy)]
struct ShepardLaw(LaneKernel);

impl PairLaw<2> for ShepardLaw {
    const READS: Reads = Reads {
        mass: true,
        ..Reads::POSITIONS
    };

    #[inline(always)]
    fn add<const MUTUAL: bool>(
        &self,
        _: ClusterPair,
        i: &LaneFields,
        j: &LaneFields,
        s: &Separations,
        own: &mut LaneSums<2>,
        theirs: &mut LaneSums<2>,
    ) {
        for l in 0..LANES {
            let on = if s.inside[l] { 1.0 } else { 0.0 };
            let w = on * self.0.value(s.r[l]);
            own[0][l] += j.mass[l] * w;
            own[1][l] += j.volume[l] * w;
            if MUTUAL {
                theirs[0][l] += i.mass[l] * w;
                theirs[1][l] += i.volume[l] * w;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud::{self, Snapshot, in_first_step};

    /// The store and ghosts just before and just after the filter of the first step of the
    /// perturbed coarse cloud (filter every step), with `overrides`, and the kernel.
    fn around_filter(overrides: &[&str]) -> (Snapshot, Snapshot, crate::kernel::QuinticKernel) {
        let mut all = vec!["scheme.density_correction=Some(Shepard(every: 1))"];
        all.extend_from_slice(overrides);
        let mut sim = Simulation::from_scene(&test_cloud::scene(&all));
        test_cloud::perturb(&mut sim, 0.2, 0.3, 0.5);
        let (mut snapshots, sim) = test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Step,
                (
                    in_first_step.before(shepard_filter),
                    in_first_step.after(shepard_filter),
                )
                    .in_set(StepSet::DensityCorrection),
            );
        });
        let after = snapshots.remove(1);
        (
            snapshots.remove(0),
            after,
            sim.world.resource::<Fluid>().kernel,
        )
    }

    /// Σ mⱼWᵢⱼ / Σ (mⱼ/ρⱼ)Wᵢⱼ over every particle and ghost, particle i included, from
    /// `before`: each particle's largest relative difference from `after`'s density.
    fn largest_error(
        before: &Snapshot,
        after: &Snapshot,
        kernel: crate::kernel::QuinticKernel,
    ) -> f64 {
        let (s, g) = (&before.store, &before.ghosts);
        let all = (0..s.len())
            .map(|j| (s.pos[j], s.mass[j], s.rho[j]))
            .chain((0..g.len()).map(|j| (g.pos[j], g.mass[j], g.rho[j])));
        let all: Vec<_> = all.collect();
        let mut largest = 0.0f64;
        for i in 0..s.len() {
            let (mut num, mut den) = (0.0, 0.0);
            for &(p, m, rho) in &all {
                let r = (s.pos[i] - p).length();
                if r < wide(kernel.support()) {
                    let w = wide(kernel.value(r as Real));
                    num += wide(m) * w;
                    den += wide(m / rho) * w;
                }
            }
            let exact = num / den;
            largest = largest.max((wide(after.store.rho[i]) / exact - 1.0).abs());
        }
        largest
    }

    #[test]
    fn the_filter_is_the_normalised_kernel_sum_by_brute_force() {
        let (before, after, kernel) = around_filter(&[]);
        let error = largest_error(&before, &after, kernel);
        assert!(error < 1e-12, "{error}");
    }

    #[test]
    fn the_filter_in_lanes_is_the_brute_force_sum_to_f32_precision() {
        let (before, after, kernel) = around_filter(&["scheme.pair_kernels=Lanes"]);
        let error = largest_error(&before, &after, kernel);
        assert!(
            error < 1e-6 && error > 1e-12,
            "{error}: not f32's, or not in lanes"
        );
    }
}
