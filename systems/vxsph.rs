//! VXSPH: the XSPH correction applied to the velocity itself, in the free-surface layer only
//! (the paper's hybrid scheme, after Özbulut et al. 2014):
//!
//! uᵢ ← uᵢ + ε Σⱼ (mⱼ/ρ̄ᵢⱼ)(uⱼ − uᵢ)Wᵢⱼ,  ρ̄ᵢⱼ = (ρᵢ + ρⱼ)/2  (Monaghan 1989),
//!
//! applied every step. Because it acts on the velocity, not only on the advection, it
//! dissipates: at ε = 0.5 a first-mode free decay loses half its amplitude per period, so the
//! scenes use ε = 0.02, which leaves the paper scheme's damping (Π's, mostly) unchanged; with
//! a sixth of that Π, ε = 0.02 is most of the damping, so the low-dissipation scheme takes
//! 0.01 (docs/scheme.md).
//!
//! It keeps the thin surface layer together (the paper likens it to a surface tension) where
//! APD, which needs a full neighbourhood, cannot act.

use crate::particles::{ParticleStore, Phase, SlotScratch};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};
use rayon::prelude::*;

/// Velocity-updated XSPH in the free-surface layer, `scheme.vxsph`; `None` for none.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VxsphSpec {
    /// ε in uᵢ ← uᵢ + ε Σ (mⱼ/ρ̄ᵢⱼ)(uⱼ − uᵢ)Wᵢⱼ, applied every step (the scenes use 0.02; see
    /// `docs/scheme.md` for the damping measured against ε).
    pub epsilon: f64,
}

impl SceneBlock for VxsphSpec {
    const NAME: &'static str = "vxsph";
    const SECTION: Section = Section::Scheme;

    fn check(&self, _scene: &Scene, findings: &mut Findings) {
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
        }))
    }
}

/// VXSPH in the free-surface layer.
pub struct VxsphPlugin {
    /// ε.
    pub epsilon: Real,
}

/// ε.
#[derive(Resource, Debug)]
pub struct Vxsph {
    /// ε.
    pub epsilon: Real,
}

impl Plugin for VxsphPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(Vxsph {
            epsilon: self.epsilon,
        });
        sim.add_systems(Step, vxsph.in_set(StepSet::VelocitySmoothing));
    }
}

/// Smooths the velocity of the free-surface particles (all from the old velocities). Only
/// the layer's slots are visited; its slots and their smoothed velocities live in the passes'
/// shared scratch.
pub fn vxsph(
    mut store: ResMut<ParticleStore>,
    neighbourhood: Neighbourhood,
    params: Res<Vxsph>,
    mut scratch: ResMut<SlotScratch>,
) {
    let Neighbourhood {
        grid,
        ghosts,
        fluid,
    } = neighbourhood;
    let kernel = fluid.kernel;
    let eps = params.epsilon;
    // Room for a layer of every slot (the rates take more of the scratch than that), filled
    // in one pass over the phases and cut to the layer.
    let n = store.len();
    let (slots, velocities) = scratch.parts::<(u32, Vec2)>((n, n));
    let mut layer_len = 0;
    for (i, phase) in (0u32..).zip(&store.phase) {
        if *phase == Phase::FreeSurface {
            slots[layer_len] = i;
            layer_len += 1;
        }
    }
    let (layer, smoothed) = (&slots[..layer_len], &mut velocities[..layer_len]);
    let view = store.fields();
    let ghost_view = ghosts.fields();
    smoothed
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
            *out = v_i + dv * eps;
        });
    for (&i, &v) in layer.iter().zip(smoothed.iter()) {
        store.vel[i as usize] = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud::{self, in_first_step};

    #[test]
    fn the_surface_layer_gets_the_xsph_mean_and_the_interior_keeps_its_velocity() {
        let epsilon = 0.5;
        let scene = test_cloud::scene(&[&format!("scheme.vxsph=Some((epsilon: {epsilon}))")]);
        let mut sim = Simulation::from_scene(&scene);
        test_cloud::perturb(&mut sim, 0.2, 0.3, 0.5);
        let (snapshots, sim) = test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Step,
                (in_first_step.before(vxsph), in_first_step.after(vxsph))
                    .in_set(StepSet::VelocitySmoothing),
            );
        });
        let kernel = sim.world.resource::<crate::fluid::Fluid>().kernel;
        let (s, smoothed) = (&snapshots[0].store, &snapshots[1].store.vel);
        let ghosts = &snapshots[0].ghosts;
        let support = wide(kernel.support());
        let mut surface = 0;
        for (i, &after) in smoothed.iter().enumerate() {
            if s.phase[i] != Phase::FreeSurface {
                assert_eq!(after, s.vel[i], "interior particle {i}");
                continue;
            }
            surface += 1;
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
            let exact = s.vel[i] + mean * epsilon;
            assert!(
                (after - exact).length() < 1e-12 * exact.length().max(1.0),
                "particle {i}: {after} against {exact}"
            );
            assert_ne!(after, s.vel[i], "particle {i} not smoothed");
        }
        assert!(surface > 20, "{surface} surface particles");
    }
}
