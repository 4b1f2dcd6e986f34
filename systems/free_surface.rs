//! Free-surface detection by neighbour count, and the dynamic free-surface condition.
//!
//! A particle with fewer neighbours (fluid and ghosts inside the support, itself excluded)
//! than the threshold is a free-surface particle (paper: "fewer than 25"). Its density is set
//! to ρ₀, and the equation of state gives it zero pressure, the paper's dynamic condition.
//! Detection runs once per step on the end-of-step state; the phase holds for the next step.
//! It is two systems, the count ([`count_neighbours`]) and the classification
//! ([`classify_free_surface`]); a system that walks the same pairs anyway may write the count
//! itself in between and insert [`NeighbourCountProvided`], and the detection's own count is
//! then skipped (APD's sums with `shifting.pass: WithFreeSurface`, `systems/apd.rs`).
//!
//! With [`SurfacePressure::Zero`] (the paper's condition) the top layer's centres, which lie
//! half a spacing below the surface where the true pressure is ρ₀gΔx/2, lose the push of
//! their own pressure: the layer settles by about a third of a spacing towards the one
//! below, its count rises to the threshold and particles then flip between zero and full
//! pressure (measured in a tank at rest at Δx = 0.02 m: spurious speeds of 3 % of √(gD)).
//! [`SurfacePressure::EquationOfState`] keeps the detection (for VXSPH, APD and the probes)
//! and leaves the pressure to the equation of state (spurious speeds below 0.1 % of √(gD)).

use crate::fluid::Fluid;
use crate::neighbours::lanes::{
    ClusterPair, LANES, LaneFields, LaneSums, PairLanes, PairLaw, Reads, Separations, by_slot,
};
use crate::neighbours::{ClusterPairs, NeighbourGrid};
use crate::particles::{GhostParticles, ParticleStore, Phase};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section, lattice_neighbour_counts};
use rayon::prelude::*;

/// Free-surface detection by neighbour count, `scheme.free_surface`; `None` for none.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeSurfaceDetection {
    /// A particle with fewer neighbours (fluid and ghost, self excluded) is on the free
    /// surface. See `docs/scheme.md` for why the scenes use 31, not the paper's 25.
    pub neighbour_threshold: u32,
    /// The pressure of free-surface particles.
    #[serde(default)]
    pub pressure: SurfacePressure,
}

/// Pressure on the free-surface particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum SurfacePressure {
    /// The paper's dynamic condition: ρ = ρ₀ and p = 0 on free-surface particles.
    #[default]
    Zero,
    /// Detection only (for VXSPH, APD and the probes); the pressure follows from the
    /// equation of state as in the interior.
    EquationOfState,
}

impl SceneBlock for FreeSurfaceDetection {
    const NAME: &'static str = "free_surface";
    const SECTION: Section = Section::Scheme;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        let ratio = scene.scheme.smoothing_ratio;
        // Counted only for a sane ratio (the lattice loop grows as its square); the scene's
        // own check refuses the others.
        if !(ratio.is_finite() && ratio > 0.0 && ratio <= 4.0) {
            return;
        }
        let (top, interior) = lattice_neighbour_counts(ratio);
        let threshold = self.neighbour_threshold;
        if threshold == 0 || threshold > interior {
            findings.error(
                Self::path("neighbour_threshold"),
                format!(
                    "must be in 1..={interior} (a full neighbourhood at h/Δx = {ratio} has {interior}), got {threshold}"
                ),
            );
        } else if threshold <= top {
            findings.warn(
                Self::path("neighbour_threshold"),
                format!(
                    "{threshold} does not detect a flat free surface: its particles have {top} neighbours at h/Δx = {ratio}"
                ),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(FreeSurfacePlugin {
            neighbour_threshold: self.neighbour_threshold,
            pressure: self.pressure,
        }))
    }
}

/// Detects the free surface.
pub struct FreeSurfacePlugin {
    /// Fewer neighbours than this: free surface.
    pub neighbour_threshold: u32,
    /// Zero pressure (paper) or the equation of state on the surface.
    pub pressure: SurfacePressure,
}

/// The detection settings, as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct FreeSurfaceSettings {
    /// Fewer neighbours than this: free surface.
    pub threshold: u32,
    /// Zero pressure (paper) or the equation of state on the surface.
    pub pressure: SurfacePressure,
}

impl Plugin for FreeSurfacePlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(FreeSurfaceSettings {
            threshold: self.neighbour_threshold,
            pressure: self.pressure,
        });
        sim.add_systems(
            Step,
            (
                count_neighbours.run_if(not(resource_exists::<NeighbourCountProvided>)),
                classify_free_surface,
            )
                .chain()
                .in_set(StepSet::FreeSurface),
        );
    }
}

/// Present when another system's pair pass writes the neighbour count
/// ([`ParticleStore::neighbour_count`], the same count as [`count_neighbours`]) in
/// `StepSet::FreeSurface`, after [`count_neighbours`] and before [`classify_free_surface`]:
/// the detection then takes that count instead of walking the pairs once more (APD's sums
/// with `pass: WithFreeSurface`, `systems/apd.rs`).
#[derive(Resource, Debug)]
pub struct NeighbourCountProvided;

/// Counts every fluid particle's neighbours (fluid and ghosts inside the support, itself
/// excluded) at the end-of-step positions; with `scheme.pair_kernels: Lanes` in f32 lanes
/// (a pair on the support's edge may then count where the f64 test does not, or not count).
pub fn count_neighbours(
    mut store: ResMut<ParticleStore>,
    ghosts: Res<GhostParticles>,
    grid: Res<NeighbourGrid>,
    lanes: Option<(ResMut<PairLanes>, Res<ClusterPairs>)>,
) {
    if let Some((mut lanes, clusters)) = lanes {
        let (view, out) = store.split();
        let lane_sums = lanes.sum(&clusters, &view, &ghosts.fields(), CountLaw);
        by_slot(&clusters, lane_sums, out.neighbour_count, |_, [n]| n as u16);
        return;
    }
    let (view, out) = store.split();
    // The count is symmetric in the pair: each fluid pair is counted once, for both. Every
    // listed pair adds its in-support test (0 or 1) without a branch: in developed flow the
    // test is unpredictable and its mispredictions cost more than the count.
    let in_support = grid.support_test();
    let inside = move |r2: Real| u16::from(in_support(r2));
    out.neighbour_count.fill(0);
    grid.for_each_listed_pair(
        view.pos,
        &ghosts.pos,
        out.neighbour_count,
        move |n_i, n_j, _, _, _, r2| {
            let k = inside(r2);
            *n_i += k;
            *n_j += k;
        },
        move |n_i, _, _, _, r2| *n_i += inside(r2),
    );
}

/// The neighbour count in f32 lanes (`src/neighbours/lanes.rs`): one per lane inside the
/// support, for both particles.
#[derive(Clone, Copy)]
struct CountLaw;

impl PairLaw<1> for CountLaw {
    const READS: Reads = Reads::POSITIONS;

    #[inline(always)]
    fn add<const MUTUAL: bool>(
        &self,
        _: ClusterPair,
        _: &LaneFields,
        _: &LaneFields,
        s: &Separations,
        own: &mut LaneSums<1>,
        theirs: &mut LaneSums<1>,
    ) {
        for l in 0..LANES {
            let on = if s.inside[l] { 1.0 } else { 0.0 };
            own[0][l] += on;
            if MUTUAL {
                theirs[0][l] += on;
            }
        }
    }
}

/// Sets the phase from the neighbour count and (zero-pressure condition) puts free-surface
/// particles at ρ₀.
pub fn classify_free_surface(
    mut store: ResMut<ParticleStore>,
    fluid: Res<Fluid>,
    settings: Res<FreeSurfaceSettings>,
) {
    let threshold = settings.threshold;
    let rho0 = fluid.rest_density;
    let (_, out) = store.split();
    out.neighbour_count
        .par_iter()
        .zip(out.phase.par_iter_mut())
        .with_min_len(512)
        .for_each(|(&n, phase)| {
            *phase = if u32::from(n) < threshold {
                Phase::FreeSurface
            } else {
                Phase::Interior
            };
        });
    if settings.pressure == SurfacePressure::EquationOfState {
        return;
    }
    let ParticleStore { rho, phase, .. } = &mut *store;
    rho.par_iter_mut()
        .zip(phase.par_iter())
        .filter(|(_, p)| **p == Phase::FreeSurface)
        .for_each(|(r, _)| *r = rho0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud::{self, Snapshot, in_first_step};

    /// The hydrostatic layer at Δx = 5 cm (depth 0.3 m, 6 rows), displaced by up to 0.1 Δx,
    /// with the detection's surface `pressure` rule: what the detection left in the first
    /// step, and the kernel's support.
    fn detect(pressure: &str) -> (Snapshot, Real) {
        detect_with(pressure, &[])
    }

    /// [`detect`] with more `overrides`.
    fn detect_with(pressure: &str, overrides: &[&str]) -> (Snapshot, Real) {
        let rule =
            format!("scheme.free_surface=Some((neighbour_threshold: 31, pressure: {pressure}))");
        let mut all = vec![rule.as_str()];
        all.extend_from_slice(overrides);
        let scene = test_cloud::scene(&all);
        let mut sim = Simulation::from_scene(&scene);
        test_cloud::perturb(&mut sim, 0.1, 0.0, 0.0);
        let (mut snapshots, sim) = test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Step,
                in_first_step
                    .after(classify_free_surface)
                    .in_set(StepSet::FreeSurface),
            );
        });
        let support = sim.world.resource::<Fluid>().kernel.support();
        (snapshots.remove(0), support)
    }

    #[test]
    fn the_count_is_every_neighbour_inside_the_support_and_the_top_row_is_the_surface() {
        let (d, support) = detect("EquationOfState");
        let (s, ghosts, support) = (&d.store, &d.ghosts.pos, wide(support));
        for (i, p) in s.pos.iter().enumerate() {
            let inside = |q: &Point| (*p - *q).length() < support;
            let fluid = s
                .pos
                .iter()
                .enumerate()
                .filter(|&(j, q)| j != i && inside(q));
            let exact = (fluid.count() + ghosts.iter().filter(|q| inside(q)).count()) as u32;
            assert_eq!(
                u32::from(s.neighbour_count[i]),
                exact,
                "particle {i} at {p}"
            );
        }
        // Six rows of 5 cm under a surface at 0.3 m: the top row's supports are cut by
        // about half (count < 31), those a support below the surface are full.
        let (depth, spacing) = (0.3, 0.05);
        let mut flagged = 0;
        for (i, p) in s.pos.iter().enumerate() {
            if p.y > depth - spacing {
                assert_eq!(
                    s.phase[i],
                    Phase::FreeSurface,
                    "top-row particle {i} at {p}"
                );
                flagged += 1;
            } else if p.y < depth - support {
                assert_eq!(s.phase[i], Phase::Interior, "deep particle {i} at {p}");
            }
        }
        assert!(flagged > 20, "{flagged} top-row particles");
    }

    #[test]
    fn the_count_in_lanes_is_the_brute_force_count_away_from_the_support_edge() {
        let (d, support) = detect_with("EquationOfState", &["scheme.pair_kernels=Lanes"]);
        let (s, ghosts, support) = (&d.store, &d.ghosts.pos, wide(support));
        let mut checked = 0;
        for (i, p) in s.pos.iter().enumerate() {
            let others = s.pos.iter().enumerate().filter(|&(j, _)| j != i);
            let distances: Vec<f64> = others
                .map(|(_, q)| (*p - *q).length())
                .chain(ghosts.iter().map(|q| (*p - *q).length()))
                .collect();
            // f32 separations decide a pair within ~1e-6 of the support either way.
            if distances.iter().any(|r| (r / support - 1.0).abs() < 1e-5) {
                continue;
            }
            let exact = distances.iter().filter(|&&r| r < support).count() as u32;
            assert_eq!(
                u32::from(s.neighbour_count[i]),
                exact,
                "particle {i} at {p}"
            );
            checked += 1;
        }
        assert!(checked > s.len() / 2, "{checked} of {} checked", s.len());
    }

    #[test]
    fn the_zero_pressure_rule_puts_the_surface_at_rest_density() {
        let (zero, _) = detect("Zero");
        let (eos, _) = detect("EquationOfState");
        for i in 0..zero.store.len() {
            if zero.store.phase[i] == Phase::FreeSurface {
                assert_eq!(zero.store.rho[i], 1000.0, "surface particle {i}");
                assert_ne!(
                    eos.store.rho[i], 1000.0,
                    "surface particle {i} under the EOS rule"
                );
            }
        }
    }
}
