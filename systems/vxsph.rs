//! VXSPH: the XSPH correction applied to the velocity itself, in the free-surface layer only
//! (the paper's hybrid scheme, after Özbulut et al. 2014):
//!
//! uᵢ ← uᵢ + ε Σⱼ (mⱼ/ρ̄ᵢⱼ)(uⱼ − uᵢ)Wᵢⱼ,  ρ̄ᵢⱼ = (ρᵢ + ρⱼ)/2  (Monaghan 1989),
//!
//! applied every step. Because it acts on the velocity, not only on the advection, it
//! dissipates: at ε = 0.5 a first-mode free decay loses half its amplitude per period, so the
//! scenes use ε = 0.02, which leaves the paper scheme's damping (Π's, mostly) unchanged; with
//! a sixth of that Π, ε = 0.02 is most of the damping, so the low-dissipation scheme goes
//! without VXSPH and shifts the layer along the surface instead (docs/scheme.md).
//!
//! It keeps the thin surface layer together (the paper likens it to a surface tension) where
//! APD, which needs a full neighbourhood, cannot act.
//!
//! `update: Advection` applies the same correction to the advection only, as XSPH was first
//! written (Monaghan 1989): the layer's particles move by Δt ε Σⱼ (mⱼ/ρ̄ᵢⱼ)(uⱼ − uᵢ)Wᵢⱼ beyond
//! their own velocity, which is kept, so the correction orders the layer without taking its
//! kinetic energy.

use crate::particles::{ParticleShifts, ParticleStore, Phase, SlotScratch};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};
use crate::systems::free_surface::FreeSurfaceDetection;
use crate::tank::Tank;
use rayon::prelude::*;

/// XSPH in the free-surface layer, on the velocity (VXSPH) or the advection,
/// `scheme.vxsph`; `None` for none.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VxsphSpec {
    /// ε in uᵢ ← uᵢ + ε Σ (mⱼ/ρ̄ᵢⱼ)(uⱼ − uᵢ)Wᵢⱼ (or the move Δt ε Σ …), applied every step
    /// (the paper scenes use 0.02; see `docs/scheme.md` for the damping measured against ε).
    pub epsilon: f64,
    /// What the correction changes: the velocity (the paper's VXSPH) or the advection only.
    #[serde(default)]
    pub update: VxsphUpdate,
}

/// What [`VxsphSpec`]'s correction changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum VxsphUpdate {
    /// The velocity itself, every step (the paper's VXSPH; it dissipates).
    #[default]
    Velocity,
    /// The position only: the particle moves by Δt times the correction, its velocity is
    /// kept (XSPH as first written).
    Advection,
}

impl SceneBlock for VxsphSpec {
    const NAME: &'static str = "vxsph";
    const SECTION: Section = Section::Scheme;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        if scene.get::<FreeSurfaceDetection>().is_none() {
            findings.warn(
                Self::path("epsilon"),
                "VXSPH acts on the free-surface layer, but scheme.free_surface is None: no \
                 layer is detected, so it does nothing",
            );
        }
        if !(0.0..=1.0).contains(&self.epsilon) {
            findings.error(
                Self::path("epsilon"),
                format!("must be in [0, 1], got {}", self.epsilon),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(VxsphPlugin {
            epsilon: self.epsilon as Real,
            update: self.update,
        }))
    }
}

/// VXSPH in the free-surface layer.
pub struct VxsphPlugin {
    /// ε.
    pub epsilon: Real,
    /// What the correction changes.
    pub update: VxsphUpdate,
}

/// ε and what the correction changes.
#[derive(Resource, Debug)]
pub struct Vxsph {
    /// ε.
    pub epsilon: Real,
    /// What the correction changes.
    pub update: VxsphUpdate,
    /// With [`VxsphUpdate::Advection`], this step's move of each layer slot, kept from
    /// [`vxsph`] to [`vxsph_advect`].
    moves: Vec<(u32, Vec2)>,
}

impl Plugin for VxsphPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(Vxsph {
            epsilon: self.epsilon,
            update: self.update,
            moves: Vec::new(),
        });
        sim.add_systems(Step, vxsph.in_set(StepSet::VelocitySmoothing));
        // The advection moves are made after APD, whose pair sums then see the same
        // positions as VXSPH did, so that every move of the step comes after its last pair
        // pass ([`ParticleShifts`]). A move is at most ε Δt times the largest velocity
        // difference in the layer, within twice the particle's own one-step move for
        // ε ≤ 1 (the rebuild test allows for twice the last step's largest move), so the
        // jump margin stays as it is.
        if self.update == VxsphUpdate::Advection {
            sim.add_systems(
                Step,
                vxsph_advect
                    .after(crate::systems::apd::apd_shift)
                    .in_set(StepSet::Shifting),
            );
        }
    }
}

/// Corrects the velocity of the free-surface particles (or, with
/// [`VxsphUpdate::Advection`], computes their moves for [`vxsph_advect`]), all from the old
/// velocities. Only the layer's slots are visited; its slots and their corrections live in
/// the passes' shared scratch.
pub fn vxsph(
    mut store: ResMut<ParticleStore>,
    neighbourhood: Neighbourhood,
    mut params: ResMut<Vxsph>,
    clock: Res<SimClock>,
    mut scratch: ResMut<SlotScratch>,
) {
    let Neighbourhood {
        grid,
        ghosts,
        fluid,
    } = neighbourhood;
    let kernel = fluid.kernel;
    let eps = params.epsilon;
    // Room for the layer rounded up to a sixteenth of the store: the shared scratch grows
    // (it never shrinks) only when the layer passes a new sixteenth, and with the lanes,
    // whose passes take little of the scratch, a room for every slot was 20 bytes per
    // particle at the peak.
    let n = store.len();
    let layer_len = store
        .phase
        .iter()
        .filter(|p| **p == Phase::FreeSurface)
        .count();
    let room = layer_len.next_multiple_of(n.div_ceil(16).max(1)).min(n);
    let (slots, velocities) = scratch.parts::<(u32, Vec2)>((room, room));
    let free_surface = (0u32..)
        .zip(&store.phase)
        .filter(|(_, p)| **p == Phase::FreeSurface);
    for (slot, (i, _)) in slots.iter_mut().zip(free_surface) {
        *slot = i;
    }
    let (layer, corrections) = (&slots[..layer_len], &mut velocities[..layer_len]);
    let view = store.fields();
    let ghost_view = ghosts.fields();
    corrections
        .par_iter_mut()
        .zip(layer.par_iter())
        .with_min_len(64)
        .for_each(|(out, &i)| {
            let i = i as usize;
            let v_i = view.vel[i];
            let rho_i = view.rho[i];
            let mut dv = Vec2::ZERO;
            grid.for_each_neighbour(i, view.pos[i], &view, &ghost_view, |nb, j, _, r| {
                let w = kernel.value(r);
                dv += (nb.vel[j] - v_i) * (2.0 * nb.mass[j] / (rho_i + nb.rho[j]) * w);
            });
            *out = dv * eps;
        });
    match params.update {
        VxsphUpdate::Velocity => {
            for (&i, &dv) in layer.iter().zip(corrections.iter()) {
                store.vel[i as usize] += dv;
            }
        }
        VxsphUpdate::Advection => {
            let dt = clock.dt as Real;
            params.moves.clear();
            params.moves.extend(
                layer
                    .iter()
                    .zip(corrections.iter())
                    .map(|(&i, &dv)| (i, dv * dt)),
            );
        }
    }
}

/// Moves the layer by [`vxsph`]'s advection corrections, and adds them to
/// [`ParticleShifts`].
pub fn vxsph_advect(
    mut store: ResMut<ParticleStore>,
    params: Res<Vxsph>,
    tank: Res<Tank>,
    mut shifts: ResMut<ParticleShifts>,
) {
    shifts.by_slot.resize(store.len(), Vec2::ZERO);
    for &(i, shift) in &params.moves {
        let i = i as usize;
        let moved = store.pos[i] + wide2(shift);
        // The walls' reflection has run: a move that would take a particle out of the tank
        // (one lying on a wall) is not made.
        if tank.contains(moved) {
            store.pos[i] = moved;
            shifts.by_slot[i] += shift;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud::{self, in_first_step};

    /// The two snapshots around VXSPH in the first step of the perturbed test cloud.
    fn around_vxsph(update: &str) -> (Vec<test_cloud::Snapshot>, Simulation) {
        let scene = test_cloud::scene(&[&format!(
            "scheme.vxsph=Some((epsilon: {EPSILON}, update: {update}))"
        )]);
        let mut sim = Simulation::from_scene(&scene);
        test_cloud::perturb(&mut sim, 0.2, 0.3, 0.5);
        // The second snapshot after the advection's moves, in the next set (the test cloud
        // has no APD).
        test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Step,
                (
                    in_first_step
                        .before(vxsph)
                        .in_set(StepSet::VelocitySmoothing),
                    in_first_step.after(vxsph_advect).in_set(StepSet::Shifting),
                ),
            );
        })
    }

    const EPSILON: f64 = 0.5;

    /// ε Σⱼ (mⱼ/ρ̄ᵢⱼ)(uⱼ − uᵢ)Wᵢⱼ for particle `i`, summed over every fluid particle and
    /// ghost of the snapshot.
    fn brute_force_correction(
        snapshot: &test_cloud::Snapshot,
        kernel: QuinticKernel,
        i: usize,
    ) -> Vec2 {
        let (s, ghosts) = (&snapshot.store, &snapshot.ghosts);
        let support = wide(kernel.support());
        let fluid = (0..s.pos.len())
            .filter(|&j| j != i)
            .map(|j| (s.pos[j], s.vel[j], s.rho[j], s.mass[j]));
        let ghosts = (0..ghosts.len())
            .map(|g| (ghosts.pos[g], ghosts.vel[g], ghosts.rho[g], ghosts.mass[g]));
        let mut mean = Vec2::ZERO;
        for (p, v, rho, m) in fluid.chain(ghosts) {
            let r = (s.pos[i] - p).length();
            if r < support {
                let w = kernel.value(r as Real);
                mean += (v - s.vel[i]) * (m / (0.5 * (s.rho[i] + rho)) * w);
            }
        }
        mean * EPSILON as Real
    }

    #[test]
    fn the_surface_layer_gets_the_xsph_mean_and_the_interior_keeps_its_velocity() {
        let (snapshots, sim) = around_vxsph("Velocity");
        let kernel = sim.world.resource::<crate::fluid::Fluid>().kernel;
        let (s, after) = (&snapshots[0].store, &snapshots[1].store);
        let mut surface = 0;
        for (i, &smoothed) in after.vel.iter().enumerate() {
            assert_eq!(after.pos[i], s.pos[i], "particle {i} moved");
            if s.phase[i] != Phase::FreeSurface {
                assert_eq!(smoothed, s.vel[i], "interior particle {i}");
                continue;
            }
            surface += 1;
            let exact = s.vel[i] + brute_force_correction(&snapshots[0], kernel, i);
            assert!(
                (smoothed - exact).length() < 1e-12 * exact.length().max(1.0),
                "particle {i}: {smoothed} against {exact}"
            );
            assert_ne!(smoothed, s.vel[i], "particle {i} not smoothed");
        }
        assert!(surface > 20, "{surface} surface particles");
    }

    #[test]
    fn advection_moves_the_surface_layer_by_the_correction_and_keeps_every_velocity() {
        let (snapshots, sim) = around_vxsph("Advection");
        let kernel = sim.world.resource::<crate::fluid::Fluid>().kernel;
        let dt = sim.clock().dt;
        let shifts = &sim.world.resource::<ParticleShifts>().by_slot;
        let (s, after) = (&snapshots[0].store, &snapshots[1].store);
        let mut surface = 0;
        for (i, &moved_to) in after.pos.iter().enumerate() {
            assert_eq!(after.vel[i], s.vel[i], "particle {i}'s velocity changed");
            if s.phase[i] != Phase::FreeSurface {
                assert_eq!(moved_to, s.pos[i], "interior particle {i} moved");
                continue;
            }
            surface += 1;
            let exact = brute_force_correction(&snapshots[0], kernel, i) * dt as Real;
            let moved = narrow2(moved_to - s.pos[i]);
            assert!(
                (moved - exact).length() < 1e-9 * exact.length() + 1e-15,
                "particle {i}: moved {moved}, expected {exact}"
            );
            assert!(
                (shifts[i] - exact).length() < 1e-9 * exact.length() + 1e-15,
                "particle {i}: recorded shift {}, expected {exact}",
                shifts[i]
            );
        }
        assert!(surface > 20, "{surface} surface particles");
    }
}
