//! δ-SPH density diffusion in the continuity equation (Molteni & Colagrossi 2009):
//!
//! Dρᵢ/Dt += δ h c₀ Σⱼ 2 (ρⱼᵢ − ρⱼᵢ*) (−rᵢⱼ·∇ᵢWᵢⱼ)/(rᵢⱼ² + η²) Vⱼ,  Vⱼ = mⱼ/ρⱼ,
//!
//! with ρⱼᵢ = ρⱼ − ρᵢ, η² = 0.01h², and ρⱼᵢ* the part of the difference the term leaves
//! alone ([`DiffusionForm`]). Since −rᵢⱼ·∇ᵢWᵢⱼ ≥ 0, a neighbour denser than expected makes a
//! particle denser: the term smooths the density's acoustic noise. Molteni & Colagrossi's
//! plain ρⱼᵢ* = 0 would diffuse the hydrostatic gradient itself and drive a spurious flow
//! towards the free surface, so:
//!
//! * **Antuono et al. 2010** (the default): ρⱼᵢ* = ½(∇ρᵢᴸ + ∇ρⱼᴸ)·(rⱼ − rᵢ), with the
//!   renormalised gradients ∇ρᵢᴸ = (Mᵢᵀ)⁻¹ Σⱼ (ρⱼ − ρᵢ) ∇ᵢWᵢⱼ Vⱼ,
//!   Mᵢ = Σⱼ (rⱼ − rᵢ) ⊗ ∇ᵢWᵢⱼ Vⱼ, exact for a linear field even where the free surface cuts
//!   the kernel: any linear density field, the hydrostatic one included, feels none. The
//!   wall ghosts take part, with their sources' density continued hydrostatically to the
//!   ghost's place. One pair pass for the gradients, one for the term.
//! * **Fourtakas et al. 2019**: ρⱼᵢ* = (ρᵢ/cᵢ²) f·(rⱼ − rᵢ), the hydrostatic difference under
//!   the body force f at particle i ([`TankKinematics::body_force_at`]), between fluid
//!   particles only; one pass.
//!
//! Neither is in a shipped scheme yet: within a kernel's reach of the free surface the
//! settled WCSPH density profile is not linear (the rows under the surface stand up to 8 %
//! apart, the top row closer), both forms diffuse that kink, and the top rows sink towards
//! the ones below, steadily, in a tank at rest. [`NearSurface::Taper`] switches the term off
//! where the surface cuts the kernel, which takes most of that away (`docs/scheme.md`,
//! "Density diffusion").
//!
//! Its own pair pass after the rates (`EvalSet::Rates`): a scene without it pays nothing.

use crate::kernel::{KernelMoments, full_support_weight};
use crate::particles::{ParticleStore, Rates};
use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};

/// δ-SPH density diffusion, `scheme.density_diffusion`; `None` for none (the paper's
/// scheme).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DensityDiffusionSpec {
    /// δ (0.1 is the usual choice).
    pub delta: f64,
    /// What the density difference of a pair is measured against.
    #[serde(default)]
    pub form: DiffusionForm,
    /// Whether the term acts where the free surface cuts the kernel (Antuono form only).
    #[serde(default)]
    pub near_surface: NearSurface,
}

/// The diffusion within a kernel's reach of the free surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum NearSurface {
    /// Everywhere, as Antuono et al. write it.
    #[default]
    Diffuse,
    /// Weighted off where the free surface cuts a particle's kernel: the pair's term is
    /// scaled by min(wᵢ, wⱼ), wᵢ the [`full_support_weight`] of the particle's kernel
    /// completeness Σⱼ Vⱼ Wᵢⱼ (self and wall ghosts included). There the settled density
    /// profile is not linear, and diffusing it makes the surface rows sink.
    Taper,
}

/// What the diffusion leaves alone: the part of a pair's density difference it subtracts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum DiffusionForm {
    /// Antuono et al. 2010: the difference the renormalised density gradients of the two
    /// particles predict, ½(∇ρᵢᴸ + ∇ρⱼᴸ)·(rⱼ − rᵢ): any linear density field, the
    /// hydrostatic one included, feels none, next to the free surface too.
    #[default]
    Antuono,
    /// Fourtakas et al. 2019: the hydrostatic difference (ρᵢ/cᵢ²) f·(rⱼ − rᵢ) under the
    /// body force; one pair pass fewer, but next to the free surface the settled density
    /// profile is not the hydrostatic line and the layer under the surface sinks.
    Fourtakas,
}

impl SceneBlock for DensityDiffusionSpec {
    const NAME: &'static str = "density_diffusion";
    const SECTION: Section = Section::Scheme;

    fn check(&self, _scene: &Scene, findings: &mut Findings) {
        if !(self.delta.is_finite() && (0.0..=1.0).contains(&self.delta)) {
            findings.error(
                Self::path("delta"),
                format!("must be in [0, 1] (0.1 is usual), got {}", self.delta),
            );
        }
        if self.near_surface == NearSurface::Taper && self.form == DiffusionForm::Fourtakas {
            findings.error(
                Self::path("near_surface"),
                "Taper needs form: Antuono (the taper reads the kernel completeness of its \
                 gradient pass)"
                    .to_string(),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(DensityDiffusionPlugin {
            delta: self.delta as Real,
            form: self.form,
            near_surface: self.near_surface,
        }))
    }
}

/// Adds the δ-SPH diffusion to the continuity equation.
pub struct DensityDiffusionPlugin {
    /// δ (0.1 in Molteni & Colagrossi and most δ-SPH work).
    pub delta: Real,
    /// What a pair's density difference is measured against.
    pub form: DiffusionForm,
    /// Whether the term acts where the free surface cuts the kernel.
    pub near_surface: NearSurface,
}

/// δ and the near-surface rule, as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct DensityDiffusion {
    /// δ.
    pub delta: Real,
    /// Whether the term acts where the free surface cuts the kernel.
    pub near_surface: NearSurface,
}

impl Plugin for DensityDiffusionPlugin {
    fn build(&self, sim: &mut Simulation) {
        // Its pair loops walk the listed pairs (no lanes for them).
        sim.insert_resource(crate::neighbours::KeepNeighbourLists);
        sim.insert_resource(DensityDiffusion {
            delta: self.delta,
            near_surface: self.near_surface,
        });
        let after_rates = super::continuity_momentum::continuity_momentum;
        match self.form {
            DiffusionForm::Antuono => sim.add_systems(
                Evaluation,
                diffuse_density_renormalised
                    .after(after_rates)
                    .in_set(EvalSet::Rates),
            ),
            DiffusionForm::Fourtakas => sim.add_systems(
                Evaluation,
                diffuse_density.after(after_rates).in_set(EvalSet::Rates),
            ),
        };
    }
}

/// What both forms' passes read besides the store: the neighbourhood (lists, ghosts,
/// constants), the body force and the settings.
#[derive(bevy_ecs::system::SystemParam)]
pub struct DiffusionPass<'w> {
    neighbourhood: Neighbourhood<'w>,
    tank: Res<'w, TankKinematics>,
    diffusion: Res<'w, DensityDiffusion>,
}

impl DiffusionPass<'_> {
    /// The kernel, δ h c₀, η² = 0.01h² and the body-force field of this evaluation.
    fn constants(&self) -> (QuinticKernel, Real, Real, crate::tank::BodyForceField) {
        let fluid = &self.neighbourhood.fluid;
        let kernel = fluid.kernel;
        let h = kernel.h();
        (
            kernel,
            self.diffusion.delta * h * fluid.sound_speed,
            0.01 * h * h,
            self.tank.body_force_field(fluid.gravity),
        )
    }
}

/// The diffusion term of one pair for particle i, 2 (ρⱼᵢ − ρⱼᵢᴴ) a/(r² + η²) with
/// a = −rᵢⱼ·∇ᵢWᵢⱼ ≥ 0, to be weighted by δ h c₀ Vⱼ.
#[inline(always)]
pub fn pair_term(rho_ji: Real, hydrostatic_ji: Real, along: Real, r: Real, eta2: Real) -> Real {
    2.0 * (rho_ji - hydrostatic_ji) * along / (r * r + eta2)
}

/// Adds δ h c₀ Σⱼ … to every particle's Dρ/Dt (see the module doc); each fluid pair once.
/// The hydrostatic density difference is taken at each particle's own state,
/// ρⱼᵢᴴ = (ρᵢ/cᵢ²) f·(rⱼ − rᵢ) (dρ/dp = 1/cᵢ² for the Tait equation, dp = ρᵢ f·dr), so that
/// the Tait lattice at rest is hydrostatic to second order in the pair's height difference.
pub fn diffuse_density(mut store: ResMut<ParticleStore>, pass: DiffusionPass) {
    let Neighbourhood { grid, ghosts, .. } = &pass.neighbourhood;
    let (kernel, scale, eta2, field) = pass.constants();
    let (view, out) = store.split();
    let (rho, mass, pos, vel, c) = (view.rho, view.mass, view.pos, view.vel, view.sound_speed);
    let force = move |k: usize| field.at(pos[k], vel[k]);
    grid.for_each_pair(
        view.pos,
        &ghosts.pos,
        out.rates,
        move |s_i: &mut Rates, s_j: &mut Rates, i, j, r_ij, r| {
            let along = -r_ij.dot(kernel.gradient(r_ij, r));
            // rⱼ − rᵢ = −rᵢⱼ.
            let hydro_ji = -rho[i] / (c[i] * c[i]) * force(i).dot(r_ij);
            let hydro_ij = rho[j] / (c[j] * c[j]) * force(j).dot(r_ij);
            let rho_ji = rho[j] - rho[i];
            s_i.drho += scale * pair_term(rho_ji, hydro_ji, along, r, eta2) * mass[j] / rho[j];
            s_j.drho += scale * pair_term(-rho_ji, hydro_ij, along, r, eta2) * mass[i] / rho[i];
        },
        |_, _, _, _, _| {},
    );
}

/// One particle's sums for its renormalised density gradient ∇ρᵢᴸ: the kernel moments and
/// g = Σⱼ Vⱼ (ρⱼ − ρᵢ) ∇ᵢWᵢⱼ.
#[derive(Clone, Copy, Debug, Default, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C)]
struct GradientSum {
    moments: KernelMoments,
    g: Vec2,
}

impl GradientSum {
    /// Adds one neighbour's terms: d = rⱼ − rᵢ, ∇ᵢWᵢⱼ, Wᵢⱼ, Vⱼ and ρⱼ − ρᵢ.
    #[inline(always)]
    fn add(&mut self, d: Vec2, grad: Vec2, w: Real, volume: Real, rho_ji: Real) {
        self.moments.add(d, grad, w, volume);
        self.g += grad * (volume * rho_ji);
    }
}

/// The ghost's density for the diffusion: its source's, continued hydrostatically to the
/// ghost's place, so that across a wall the non-hydrostatic density is mirrored (no flux of
/// it through the wall).
#[inline(always)]
fn ghost_density(rho_s: Real, c_s: Real, force_s: Vec2, from_source: Vec2) -> Real {
    rho_s + rho_s / (c_s * c_s) * force_s.dot(from_source)
}

/// Adds δ h c₀ Σⱼ 2 (ρⱼ − ρᵢ − ½(∇ρᵢᴸ + ∇ρⱼᴸ)·(rⱼ − rᵢ)) (−rᵢⱼ·∇ᵢWᵢⱼ)/(rᵢⱼ² + η²) Vⱼ to
/// every particle's Dρ/Dt (Antuono et al. 2010), ∇ρᴸ the renormalised gradients (one pair
/// pass for them, one for the term); the wall ghosts take part with their sources' density
/// continued hydrostatically (ρ_g = ρ_s + (ρ_s/c_s²) f·(r_g − r_s)), the pair's linear part
/// from the particle's own gradient.
pub fn diffuse_density_renormalised(
    mut store: ResMut<ParticleStore>,
    pass: DiffusionPass,
    mut scratch: ResMut<crate::particles::SlotScratch>,
) {
    let Neighbourhood { grid, ghosts, .. } = &pass.neighbourhood;
    let (kernel, scale, eta2, field) = pass.constants();
    let taper = pass.diffusion.near_surface == NearSurface::Taper;
    // The kernel values feed only the taper's completeness.
    let value = move |r: Real| if taper { kernel.value(r) } else { 0.0 };
    let n = store.len();
    let (sums, gradients, weights) = scratch.parts::<(GradientSum, Vec2, Real)>((n, n, n));
    sums.fill(GradientSum::default());
    let (view, out) = store.split();
    let (rho, mass, pos, vel, c) = (view.rho, view.mass, view.pos, view.vel, view.sound_speed);
    let force = move |k: usize| field.at(pos[k], vel[k]);
    let (source, ghost_pos) = (&ghosts.source, &ghosts.pos);
    let ghost_rho = move |g: usize| {
        let s = source[g] as usize;
        ghost_density(rho[s], c[s], force(s), narrow2(ghost_pos[g] - pos[s]))
    };
    grid.for_each_pair(
        view.pos,
        &ghosts.pos,
        sums,
        move |s_i: &mut GradientSum, s_j: &mut GradientSum, i, j, r_ij, r| {
            let (grad, w) = (kernel.gradient(r_ij, r), value(r));
            let rho_ji = rho[j] - rho[i];
            // For j: rᵢ − rⱼ = r_ij and ∇ⱼWⱼᵢ = −∇ᵢWᵢⱼ.
            s_i.add(-r_ij, grad, w, mass[j] / rho[j], rho_ji);
            s_j.add(r_ij, -grad, w, mass[i] / rho[i], -rho_ji);
        },
        move |s_i: &mut GradientSum, i, g, r_ig, r| {
            let rho_g = ghost_rho(g);
            let (grad, w) = (kernel.gradient(r_ig, r), value(r));
            s_i.add(
                -r_ig,
                grad,
                w,
                mass[source[g] as usize] / rho_g,
                rho_g - rho[i],
            );
        },
    );
    for (i, sum) in sums.iter().enumerate() {
        gradients[i] = sum.moments.renormalised(sum.g);
        weights[i] = if taper {
            full_support_weight(sum.moments.completeness(&kernel, mass[i] / rho[i]))
        } else {
            1.0
        };
    }
    let (gradients, weights) = (&*gradients, &*weights);
    grid.for_each_pair(
        view.pos,
        &ghosts.pos,
        out.rates,
        move |s_i: &mut Rates, s_j: &mut Rates, i, j, r_ij, r| {
            let along = -r_ij.dot(kernel.gradient(r_ij, r));
            // ½(∇ρᵢ + ∇ρⱼ)·(rⱼ − rᵢ), rⱼ − rᵢ = −rᵢⱼ.
            let linear_ji = -0.5 * (gradients[i] + gradients[j]).dot(r_ij);
            let rho_ji = rho[j] - rho[i];
            // One weight for the pair keeps the term antisymmetric (conservative).
            let scale = scale * weights[i].min(weights[j]);
            s_i.drho += scale * pair_term(rho_ji, linear_ji, along, r, eta2) * mass[j] / rho[j];
            s_j.drho += scale * pair_term(-rho_ji, -linear_ji, along, r, eta2) * mass[i] / rho[i];
        },
        move |s_i: &mut Rates, i, g, r_ig, r| {
            let rho_g = ghost_rho(g);
            let along = -r_ig.dot(kernel.gradient(r_ig, r));
            let linear_gi = -gradients[i].dot(r_ig);
            s_i.drho += scale
                * weights[i].min(weights[source[g] as usize])
                * pair_term(rho_g - rho[i], linear_gi, along, r, eta2)
                * mass[source[g] as usize]
                / rho_g;
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_term_is_diffusive_and_vanishes_in_hydrostatic_balance() {
        let (along, r, eta2) = (50.0, 0.01, 1e-6);
        // A denser neighbour makes i denser, a lighter one lighter.
        assert!(pair_term(1.0, 0.0, along, r, eta2) > 0.0);
        assert!(pair_term(-1.0, 0.0, along, r, eta2) < 0.0);
        // The neighbour above is lighter by the hydrostatic difference: no diffusion.
        assert_eq!(pair_term(-0.06, -0.06, along, r, eta2), 0.0);
    }
}
