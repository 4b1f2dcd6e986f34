//! Which pair kernels the pair passes use, `scheme.pair_kernels`: `Reference` (the default),
//! the scalar f64 pair loops over the neighbour lists, or `Lanes`, 16 f32 lanes over clusters
//! of four particles (the driver `src/neighbours/lanes.rs`, the relation
//! `src/neighbours/clusters.rs`), for the rates (`continuity_momentum.rs`, Eqs. 6–9), APD's
//! sums (`apd.rs`, Eqs. 10–11), the free-surface count (`free_surface.rs`) and the Shepard
//! filter's sums (`density_correction.rs`).
//!
//! What changes against the reference, and why it is allowed (issue 27's rules): the state
//! stays f64; inside the kernels the separations, kernel values and pair terms are f32,
//! summed per particle in a fixed order and added to the f64 state. Each fluid pair is
//! evaluated once and its terms added to both clusters' sums, under the same kind of
//! schedule as the reference's pair loops (groups of strips for cell columns): the same bits
//! on any thread count and any vector width. The measured agreement with the reference is
//! in docs/performance.md.
//!
//! The rates' lanes have the paper's pair law and the Riemann solver's
//! (`continuity_momentum/lanes.rs`); with the laminar term the rates keep the reference loop
//! (the scene check warns). APD's sums, the free-surface count and the Shepard filter run in
//! lanes with any pair law of the rates; the count can then differ from the f64 test by one
//! for a pair on the support's edge. VXSPH (the free-surface layer only),
//! the density diffusion, the layer's normals and the wall loads stay scalar f64 (so the
//! loads balance the rates' wall forces to f32's precision, not to round-off).

use super::laminar_viscosity::LaminarViscositySpec;
use super::neighbour_grid::build_neighbour_lists;
use crate::neighbours::lanes::{LaneTarget, PairLanes};
use crate::neighbours::{ClusterPairs, NeighbourListsOptional};
use crate::particles::{GhostParticles, SlotScratch};
use crate::prelude::*;
use crate::scene::{Findings, Form, SceneBlock, Section};

/// Which pair kernels the rates use, `scheme.pair_kernels`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum PairKernels {
    /// The scalar f64 pair loop over the neighbour lists: the reference.
    #[default]
    Reference,
    /// f32 lanes over clusters of four: equal to the reference within the tolerance measured
    /// in docs/performance.md, about twice as fast on Case 1 on a CPU with AVX-512.
    Lanes,
}

impl SceneBlock for PairKernels {
    const NAME: &'static str = "pair_kernels";
    const SECTION: Section = Section::Scheme;
    const FORM: Form = Form::Plain;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        if *self != PairKernels::Lanes {
            return;
        }
        if scene.get::<LaminarViscositySpec>().is_some() {
            findings.warn(
                Self::path(""),
                "the rates' lanes have no laminar term: with scheme.laminar_viscosity the rates \
                 keep the reference loop (APD's sums, the free-surface count and the Shepard \
                 filter still run in lanes)"
                    .to_string(),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        (*self == PairKernels::Lanes).then(|| Box::new(PairLanesPlugin) as Box<dyn Plugin>)
    }
}

/// Builds the cluster pairs with the neighbour grid; the pair passes that have lanes find
/// them and [`PairLanes`] and sum in lanes. The grid may then drop its neighbour lists
/// ([`NeighbourListsOptional`]); the plugins whose pair loops have no lanes (the laminar
/// term's rates, the density diffusion) keep them.
pub struct PairLanesPlugin;

impl Plugin for PairLanesPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(NeighbourListsOptional);
        sim.insert_resource(ClusterPairs::default());
        sim.insert_resource(PairLanes::new(LaneTarget::detect()));
        sim.add_systems(
            NeighbourSearch,
            build_cluster_pairs
                .after(build_neighbour_lists)
                .in_set(SearchSet::Lists),
        );
    }
}

/// Rebuilds the clusters and their partners whenever the neighbour grid was rebuilt.
pub fn build_cluster_pairs(
    mut clusters: ResMut<ClusterPairs>,
    grid: Res<NeighbourGrid>,
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    mut scratch: ResMut<SlotScratch>,
) {
    if grid.rebuilt {
        clusters.build(
            &store.pos,
            &ghosts.pos,
            grid.support,
            grid.support + grid.skin,
            &mut scratch,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud;

    /// The state after `steps` steps of the coarse perturbed cloud with the lanes compiled
    /// for `target`, the scheme `overrides` on top.
    fn state_after(target: LaneTarget, steps: u64, overrides: &[&str]) -> u64 {
        let mut all = vec!["scheme.pair_kernels=Lanes"];
        all.extend_from_slice(overrides);
        let scene = test_cloud::scene(&all);
        let mut sim = Simulation::from_scene(&scene);
        sim.insert_resource(PairLanes::new(target));
        test_cloud::perturb(&mut sim, 0.2, 0.3, 0.5);
        sim.run_steps(steps).unwrap_or_else(|d| panic!("{d}"));
        sim.state_hash()
    }

    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        let targets = LaneTarget::available();
        assert!(targets.contains(&LaneTarget::Portable));
        // The paper's laws, and the Riemann solver's rates (min, max and a floor of their own).
        let riemann = "scheme.riemann_solver=Some((limiter: 3.0))";
        for overrides in [&[][..], &[riemann][..]] {
            let portable = state_after(LaneTarget::Portable, 30, overrides);
            for &target in &targets {
                let state = state_after(target, 30, overrides);
                assert_eq!(state, portable, "{target:?} {overrides:?}");
            }
        }
    }

    #[test]
    fn lanes_with_a_pair_law_they_do_not_have_warn_naming_the_field() {
        let text = include_str!("../scenes/hydrostatic.ron");
        let ours = |w: &&crate::scene::Finding| w.field == "scheme.pair_kernels";
        let laminar = [
            "scheme.pair_kernels=Lanes".to_string(),
            "scheme.laminar_viscosity=Some((nu: 1.0e-6))".to_string(),
        ];
        let loaded =
            crate::scene::load_str(text, "x.ron", &laminar).unwrap_or_else(|e| panic!("{e}"));
        let warned = loaded
            .warnings
            .iter()
            .any(|w| ours(&w) && w.message.contains("laminar_viscosity"));
        assert!(warned, "{:?}", loaded.warnings);
        // The Riemann solver's rates have lanes: the low-dissipation scheme runs in them.
        let scheme = crate::scene::shipped_scheme("low_dissipation.ron");
        let lanes = ["scheme.pair_kernels=Lanes".to_string()];
        let low = crate::scene::load_str_with_scheme(text, "x.ron", Some(&scheme), &lanes)
            .unwrap_or_else(|e| panic!("{e}"));
        let plain = crate::scene::load_str(text, "x.ron", &lanes).unwrap();
        for loaded in [low, plain] {
            assert!(
                !loaded.warnings.iter().any(|w| ours(&w)),
                "{:?}",
                loaded.warnings
            );
        }
    }
}
