//! Laminar (physical) viscosity, Morris, Fox & Zhu 1997 (their Eq. 8, with μ = ρν):
//!
//! (Duᵢ/Dt)_ν = Σⱼ mⱼ ν (ρᵢ + ρⱼ)/(ρᵢ ρⱼ) · (rᵢⱼ·∇ᵢWᵢⱼ)/(rᵢⱼ² + η²) · uᵢⱼ,  η² = 0.01 h²,
//!
//! a discrete ν∇²u that needs only first derivatives of the kernel, summed in the rates'
//! pair loop (`EvalSet::Rates`) when this block is present. Beside (or instead of)
//! Monaghan's Π, which acts like ν ≈ αhc₀/8 (four thousand times water's at the paper's
//! α = 0.06, c₀ = 40 m/s, h = 1.33 cm), this is the viscosity of the fluid itself:
//! `scheme.laminar_viscosity: Some((nu: 1.0e-6))` for water at 20 °C.
//!
//! At the walls the ghosts take part with the velocity the wall condition gives them:
//! `walls: FreeSlip` (the default) their mirrored velocity, which has no tangential
//! difference with the source, so no shear at the wall; `walls: NoSlip` the opposite of
//! their source's velocity, the wall being at rest in the tank's frame, so the wall drags
//! the fluid beside it (only this term sees it: the pressure and Π still use the mirror).

use crate::prelude::*;
use crate::scene::{Findings, SceneBlock, Section};

/// `scheme.laminar_viscosity`: the kinematic viscosity and the wall condition it sees.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaminarViscositySpec {
    /// ν [m²/s] (water at 20 °C: 1.0e-6).
    pub nu: f64,
    /// The velocity of the wall ghosts in this term.
    #[serde(default)]
    pub walls: ViscousWalls,
}

/// What the wall ghosts' velocity is in the viscous term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum ViscousWalls {
    /// The mirrored velocity: no shear stress at the walls.
    #[default]
    FreeSlip,
    /// −u of the ghost's source: the fluid at the wall at rest relative to the tank.
    NoSlip,
}

impl SceneBlock for LaminarViscositySpec {
    const NAME: &'static str = "laminar_viscosity";
    const SECTION: Section = Section::Scheme;

    fn check(&self, scene: &Scene, findings: &mut Findings) {
        if !(self.nu.is_finite() && self.nu >= 0.0) {
            findings.error(
                Self::path("nu"),
                format!(
                    "must be zero or positive (water: 1.0e-6 m²/s), got {}",
                    self.nu
                ),
            );
            return;
        }
        // The explicit viscous limit, Δt ≤ 0.125 h²/ν (Morris et al. 1997, Eq. 12).
        let (h, dt) = (scene.smoothing_length(), scene.scheme.time_step);
        if self.nu > 0.0 && dt > 0.125 * h * h / self.nu {
            findings.warn(
                "scheme.time_step",
                format!(
                    "Δt = {dt} s exceeds the laminar viscous limit 0.125 h²/ν = {:.2e} s",
                    0.125 * h * h / self.nu
                ),
            );
        }
    }

    fn plugin(&self, _scene: &Scene) -> Option<Box<dyn Plugin>> {
        Some(Box::new(LaminarViscosityPlugin(LaminarViscosity {
            nu: self.nu as Real,
            walls: self.walls,
        })))
    }
}

/// Switches the laminar term on: its settings become a resource, which the rates' pair loop
/// (`systems/continuity_momentum.rs`) reads and then sums the term in the same traversal as
/// Eqs. 6–7, from the pair's ∇ᵢWᵢⱼ it has already formed (a pass of its own cost as much as
/// the rates' whole pass).
pub struct LaminarViscosityPlugin(pub LaminarViscosity);

/// ν and the wall condition of the term, as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct LaminarViscosity {
    /// ν [m²/s].
    pub nu: Real,
    /// The wall condition of the term.
    pub walls: ViscousWalls,
}

impl Plugin for LaminarViscosityPlugin {
    fn build(&self, sim: &mut Simulation) {
        // The rates with the laminar term walk the listed pairs (no lanes for them).
        sim.insert_resource(crate::neighbours::KeepNeighbourLists);
        sim.insert_resource(self.0);
    }
}

/// The pair's factor ν (ρᵢ + ρⱼ)/(ρᵢ ρⱼ) · (rᵢⱼ·∇ᵢWᵢⱼ)/(rᵢⱼ² + η²), from `r_dot_grad` =
/// rᵢⱼ·∇ᵢWᵢⱼ and `r2` = rᵢⱼ²: particle i gains mⱼ times it times uᵢⱼ, particle j loses mᵢ
/// times it times uᵢⱼ (the pair's forces cancel: momentum is conserved).
#[inline(always)]
pub fn pair_factor(
    nu: Real,
    rho_i: Real,
    rho_j: Real,
    r_dot_grad: Real,
    r2: Real,
    eta2: Real,
) -> Real {
    nu * (rho_i + rho_j) / (rho_i * rho_j) * r_dot_grad / (r2 + eta2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::Fluid;
    use crate::systems::FreeSlipWallsPlugin;
    use crate::systems::continuity_momentum::continuity_momentum;
    use crate::systems::test_cloud::{self, Snapshot, in_first_evaluation};

    /// The store right after the rates' pass in the first evaluation, for the scene with
    /// `overrides` and then `laminar`, with or without the walls, initialised and its state
    /// set by `prepare`.
    fn after_the_rates(
        overrides: &[&str],
        laminar: Option<&str>,
        walls: bool,
        prepare: &impl Fn(&mut Simulation),
    ) -> (Snapshot, Fluid) {
        let mut all = overrides.to_vec();
        all.extend(laminar);
        let scene = test_cloud::scene(&all);
        let mut sim = Simulation::from_scene_with(&scene, |set| {
            if !walls {
                set.disable::<FreeSlipWallsPlugin>();
            }
        });
        prepare(&mut sim);
        let (mut snapshots, sim) = test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Evaluation,
                in_first_evaluation::<0>
                    .after(continuity_momentum)
                    .in_set(EvalSet::Rates),
            );
        });
        (snapshots.remove(0), *sim.world.resource::<Fluid>())
    }

    /// The rates' pass without and with the `laminar` block on the same state (the term is
    /// what the second adds).
    fn around_the_term(
        overrides: &[&str],
        laminar: &str,
        walls: bool,
        prepare: impl Fn(&mut Simulation),
    ) -> (Snapshot, Snapshot, Fluid) {
        let (before, fluid) = after_the_rates(overrides, None, walls, &prepare);
        let (after, _) = after_the_rates(overrides, Some(laminar), walls, &prepare);
        (before, after, fluid)
    }

    /// Initialises and sets every particle's velocity to `u(x, z)`.
    fn velocities(u: impl Fn(Point) -> Vec2) -> impl Fn(&mut Simulation) {
        move |sim: &mut Simulation| {
            sim.initialise().unwrap_or_else(|d| panic!("{d}"));
            let mut q = sim.world.query::<(&Position, &mut Velocity)>();
            for (p, mut v) in q.iter_mut(&mut sim.world) {
                v.0 = u(p.0);
            }
        }
    }

    /// Each slot's viscous acceleration: what the term added.
    fn added(before: &Snapshot, after: &Snapshot) -> Vec<Vec2> {
        before
            .store
            .rates
            .iter()
            .zip(&after.store.rates)
            .map(|(b, a)| a.acc - b.acc)
            .collect()
    }

    const NU: &str = "scheme.laminar_viscosity=Some((nu: 1.0e-3))";

    #[test]
    fn a_quadratic_shear_gets_nu_times_its_laplacian() {
        // u = (A z², 0): ν∇²u = (2Aν, 0) everywhere. The bottom's free-slip mirror extends
        // z² evenly, so the sum is complete there too; the rows within a support of the
        // surface and of the side walls (where the mirror reverses uₓ) are left out.
        let a = 2.0;
        let (before, after, fluid) = around_the_term(
            &["fluid.spacing=0.02", "scheme.time_step=2e-4"],
            NU,
            true,
            velocities(|p| Vec2::new((a * p.y * p.y) as Real, 0.0)),
        );
        let reach = wide(fluid.kernel.support());
        let exact = 2.0 * a * 1.0e-3;
        let added = added(&before, &after);
        let mut checked = 0;
        for (k, p) in before.store.pos.iter().enumerate() {
            if p.y < 0.30 - reach - 0.01 && p.x.abs() < 0.865 - reach - 0.01 {
                let got = wide2(added[k]);
                assert!(
                    (got.x - exact).abs() < 0.03 * exact && got.y.abs() < 1e-3 * exact,
                    "at {p}: {got} against ({exact}, 0)"
                );
                checked += 1;
            }
        }
        assert!(checked > 300, "{checked} particles checked");
    }

    #[test]
    fn the_pass_is_the_brute_force_sum_and_conserves_momentum_without_walls() {
        // A displaced, moving, uneven cloud: the pass against Morris's sum over every other
        // particle; without walls the pair forces cancel.
        let (before, after, fluid) = around_the_term(&[], NU, false, |sim| {
            test_cloud::perturb(sim, 0.2, 0.3, 0.5)
        });
        let kernel = fluid.kernel;
        let (before, after) = (&before, &after);
        let s = &before.store;
        let eta2 = 0.01 * kernel.h() * kernel.h();
        let added = added(before, after);
        let mut momentum = Vec2::ZERO;
        let mut scale: Real = 0.0;
        for (i, &added) in added.iter().enumerate() {
            let mut acc = Vec2::ZERO;
            for j in (0..s.pos.len()).filter(|&j| j != i) {
                let r = narrow2(s.pos[i] - s.pos[j]).length();
                if r >= kernel.support() || r == 0.0 {
                    continue;
                }
                let f = 1.0e-3 * (s.rho[i] + s.rho[j]) / (s.rho[i] * s.rho[j])
                    * r
                    * kernel.derivative(r)
                    / (r * r + eta2);
                acc += (s.vel[i] - s.vel[j]) * (s.mass[j] * f);
            }
            assert!(
                (added - acc).length() <= 1e-9 * acc.length().max(1e-6),
                "slot {i}: {added} against {acc}"
            );
            momentum += added * s.mass[i];
            scale = scale.max((added * s.mass[i]).length());
        }
        assert!(
            momentum.length() < 1e-10 * scale * s.pos.len() as Real,
            "Σ m a = {momentum} (largest term {scale})"
        );
    }

    #[test]
    fn a_no_slip_wall_drags_a_uniform_flow_and_a_free_slip_wall_does_not() {
        let uniform = |_: Point| Vec2::new(0.1, 0.0);
        for (walls, drags) in [("FreeSlip", false), ("NoSlip", true)] {
            let spec = format!("scheme.laminar_viscosity=Some((nu: 1.0e-3, walls: {walls}))");
            let (before, after, fluid) = around_the_term(&[], &spec, true, velocities(uniform));
            let added = added(&before, &after);
            let reach = wide(fluid.kernel.support());
            // Away from the side walls, where either mirror turns the flow into the wall.
            let away = before
                .store
                .pos
                .iter()
                .enumerate()
                .filter(|(_, p)| p.x.abs() < 0.865 - reach);
            for (k, p) in away {
                let ax = wide(added[k].x);
                // (A particle a support or more above the nearest ghost row sees none.)
                if drags && p.y < reach - 0.03 {
                    assert!(ax < -1e-6, "{walls}: at {p} the bottom must brake: {ax}");
                } else {
                    assert!(ax.abs() < 1e-9, "{walls}: at {p} a uniform flow feels {ax}");
                }
            }
        }
    }
}
