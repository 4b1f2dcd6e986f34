//! Tait equation of state (paper Eq. 4) and the local speed of sound, for every particle.
//!
//! With the zero-pressure condition on (the paper's dynamic free-surface condition),
//! free-surface particles get p = 0. The plugin also brings the spawned lattice to the
//! equation's density: the engine spawns the fluid at rest with its hydrostatic pressure,
//! at the rest density ρ₀, and knows no law that relates the two.

use crate::diagnostics::RunStatus;
use crate::fluid::Fluid;
use crate::particles::{Density, LatticeSpacing, Mass, ParticleStore, Phase};
use crate::prelude::*;
use rayon::prelude::*;

/// Pressure and sound speed from density.
pub struct TaitEquationOfStatePlugin {
    /// p = 0 on free-surface particles.
    pub zero_surface_pressure: bool,
}

/// Whether free-surface particles get zero pressure, as a resource.
#[derive(Resource, Clone, Copy, Debug)]
pub struct ZeroSurfacePressure(pub bool);

impl Plugin for TaitEquationOfStatePlugin {
    fn build(&self, sim: &mut Simulation) {
        settle_spawned_lattice(&mut sim.world);
        sim.insert_resource(ZeroSurfacePressure(self.zero_surface_pressure));
        sim.add_systems(
            Evaluation,
            equation_of_state.in_set(EvalSet::EquationOfState),
        );
    }
}

/// Gives every spawned particle the density at which Eq. 4 holds its hydrostatic pressure,
/// ρ = ρ₀ (1 + p/B)^(1/γ), and the mass of its lattice cell at that density
/// ([`LatticeSpacing::mass_at`]). Only before the first step (a plugin built into a running
/// simulation leaves its state alone); a restored checkpoint overwrites it.
fn settle_spawned_lattice(world: &mut World) {
    if world.resource::<SimClock>().step > 0 || world.resource::<RunStatus>().initialised {
        return;
    }
    let eos = TaitEquationOfState::new(world.resource::<Fluid>());
    let spacing = *world.resource::<LatticeSpacing>();
    let mut particles = world.query::<(&Pressure, &mut Density, &mut Mass)>();
    for (p, mut rho, mut mass) in particles.iter_mut(world) {
        rho.0 = eos.density_at_pressure(p.0);
        mass.0 = spacing.mass_at(rho.0);
    }
}

/// pᵢ = (ρ₀c₀²/γ)[(ρᵢ/ρ₀)^γ − 1] (zero on the free surface if so set),
/// cᵢ = c₀(ρᵢ/ρ₀)^((γ−1)/2).
pub fn equation_of_state(
    mut store: ResMut<ParticleStore>,
    fluid: Res<Fluid>,
    zero_surface: Res<ZeroSurfacePressure>,
) {
    let zero_surface = zero_surface.0;
    let eos = TaitEquationOfState::new(&fluid);
    let ParticleStore {
        rho,
        phase,
        pressure,
        sound_speed,
        ..
    } = &mut *store;
    pressure
        .par_iter_mut()
        .zip(sound_speed.par_iter_mut())
        .zip(rho.par_iter().zip(phase.par_iter()))
        .with_min_len(256)
        .for_each(|((p, c), (&rho, &phase))| {
            *c = eos.sound_speed(rho);
            *p = if zero_surface && phase == Phase::FreeSurface {
                0.0
            } else {
                eos.pressure(rho)
            };
        });
}

/// Eq. 4, its inverse and the local speed of sound, prepared: the stiffness B and the kind of
/// each exponent are found once, not per particle (finding them per particle, with `fract`,
/// a library call on the portable target, and B's division, made the equation of state cost
/// more than its arithmetic).
#[derive(Clone, Copy, Debug)]
pub struct TaitEquationOfState {
    rest_density: Real,
    sound_speed: Real,
    stiffness: Real,
    gamma: Power,
    inverse_gamma: Real,
    sound_exponent: Power,
}

impl TaitEquationOfState {
    /// The equation of the fluid's ρ₀, c₀ and γ.
    pub fn new(fluid: &Fluid) -> Self {
        Self {
            rest_density: fluid.rest_density,
            sound_speed: fluid.sound_speed,
            stiffness: Self::stiffness_of(fluid),
            gamma: Power::of(fluid.gamma),
            inverse_gamma: 1.0 / fluid.gamma,
            sound_exponent: Power::of(0.5 * (fluid.gamma - 1.0)),
        }
    }

    /// B = ρ₀c₀²/γ, the Tait stiffness.
    pub fn stiffness_of(fluid: &Fluid) -> Real {
        fluid.rest_density * fluid.sound_speed * fluid.sound_speed / fluid.gamma
    }

    /// p = B [(ρ/ρ₀)^γ − 1] (Eq. 4).
    #[inline]
    pub fn pressure(&self, rho: Real) -> Real {
        self.stiffness * (self.gamma.of_base(rho / self.rest_density) - 1.0)
    }

    /// c = c₀ (ρ/ρ₀)^((γ−1)/2).
    #[inline]
    pub fn sound_speed(&self, rho: Real) -> Real {
        self.sound_speed * self.sound_exponent.of_base(rho / self.rest_density)
    }

    /// The density at which Eq. 4 gives pressure `p`: ρ₀ (1 + p/B)^(1/γ).
    pub fn density_at_pressure(&self, p: Real) -> Real {
        self.rest_density * (1.0 + p / self.stiffness).powf(self.inverse_gamma)
    }
}

/// An exponent: by multiplications when it is a small whole number (the paper's γ = 7 and
/// (γ − 1)/2 = 3; `powf`, a library call, cost more than the rest of the equation), by
/// `powf` otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Power {
    Whole(u32),
    Real(Real),
}

impl Power {
    fn of(e: Real) -> Self {
        if e.fract() == 0.0 && (0.0..=16.0).contains(&e) {
            Self::Whole(e as u32)
        } else {
            Self::Real(e)
        }
    }

    /// x to this power.
    #[inline]
    fn of_base(self, x: Real) -> Real {
        match self {
            // Square and multiply, written out: `powi` does the same but its rounding may
            // differ between call sites and builds (the standard library says so).
            Self::Whole(e) => {
                let (mut base, mut n, mut result) = (x, e, 1.0);
                loop {
                    if n & 1 == 1 {
                        result *= base;
                    }
                    n >>= 1;
                    if n == 0 {
                        break result;
                    }
                    base *= base;
                }
            }
            Self::Real(e) => x.powf(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud;

    fn fluid(overrides: &[&str]) -> Fluid {
        Fluid::from_scene(&test_cloud::scene(overrides))
    }

    /// The pressure resolution of the stored density: one rounding unit of ρ/ρ₀ moves p by
    /// B·γ·ε (0.1 Pa for Case 1 in f32), so the closed forms are compared to a few of those.
    fn pressure_resolution(b: f64, gamma: f64) -> f64 {
        4.0 * b * gamma * wide(Real::EPSILON)
    }

    #[test]
    fn eq4_its_inverse_and_the_sound_speed_match_their_closed_forms() {
        let eos = TaitEquationOfState::new(&fluid(&[]));
        let b = 1000.0 * 40.0 * 40.0 / 7.0;
        let dp = pressure_resolution(b, 7.0);
        assert!(wide(eos.pressure(1000.0)).abs() < 1e-9);
        assert!((wide(eos.pressure(1010.0)) - b * (1.01f64.powi(7) - 1.0)).abs() < dp);
        for p in [0.0, 100.0, 2943.0, 1e5] {
            let back = wide(eos.pressure(eos.density_at_pressure(p as Real)));
            assert!(
                (back - p).abs() < dp.max(1e-6 * p),
                "{p} Pa came back as {back}"
            );
        }
        let c = |rho: Real| wide(eos.sound_speed(rho));
        assert!((c(1000.0) - 40.0).abs() < 1e-12);
        assert!((c(1010.0) - 40.0 * 1.01f64.powi(3)).abs() < 1e-5);
    }

    #[test]
    fn a_fractional_exponent_takes_the_general_power() {
        let eos = TaitEquationOfState::new(&fluid(&["scheme.gamma=7.5"]));
        let b = 1000.0 * 40.0 * 40.0 / 7.5;
        let dp = pressure_resolution(b, 7.5);
        assert!((wide(eos.pressure(1010.0)) - b * (1.01f64.powf(7.5) - 1.0)).abs() < dp);
        let c = wide(eos.sound_speed(1010.0));
        assert!((c - 40.0 * 1.01f64.powf(3.25)).abs() < 1e-5);
        for p in [100.0, 2943.0] {
            let back = wide(eos.pressure(eos.density_at_pressure(p as Real)));
            assert!(
                (back - p).abs() < dp.max(1e-6 * p),
                "{p} Pa came back as {back}"
            );
        }
    }

    #[test]
    fn whole_number_exponents_round_the_same_in_every_build() {
        // γ = 7 is evaluated as x · x² · x⁴ (square and multiply, in that order), not by
        // `powi`, whose rounding may change with the call site: a build that only changed a
        // buffer's capacity once gave a different Case 1 flow after 1.5 s because of it.
        let f = fluid(&[]);
        let eos = TaitEquationOfState::new(&f);
        let b = TaitEquationOfState::stiffness_of(&f);
        for rho in [999.3, 1000.7, 1013.9, 1042.1] {
            let x: Real = rho / 1000.0;
            let x2 = x * x;
            let x4 = x2 * x2;
            assert_eq!(eos.pressure(rho), b * (x * x2 * x4 - 1.0));
            assert_eq!(eos.sound_speed(rho), 40.0 * (x * x2));
        }
    }

    #[test]
    fn the_spawned_lattice_holds_its_hydrostatic_pressure_and_its_area() {
        // Without the plugin the engine spawns at ρ₀; with it every particle has the density
        // Eq. 4 gives its pressure, and Σ m/ρ is the layer's area (1.73 m × 0.30 m).
        let scene = test_cloud::scene(&[]);
        let mut core = Simulation::core(&scene);
        let mut sim = Simulation::core(&scene);
        sim.add_plugin(TaitEquationOfStatePlugin {
            zero_surface_pressure: false,
        });
        let eos = TaitEquationOfState::new(&Fluid::from_scene(&scene));
        let mut q = core.world.query::<(&ParticleId, &Density)>();
        assert!(q.iter(&core.world).all(|(_, rho)| rho.0 == 1000.0));
        let mut q = sim.world.query::<(&Pressure, &Density, &Mass)>();
        let mut area = 0.0;
        let mut deepest: Real = 0.0;
        for (p, rho, m) in q.iter(&sim.world) {
            assert!((wide(eos.pressure(rho.0)) - wide(p.0)).abs() < 1e-6 * wide(p.0) + 1e-3);
            area += wide(m.0) / wide(rho.0);
            deepest = deepest.max(rho.0);
        }
        assert!((area - 1.73 * 0.30).abs() < 1e-9, "Σ m/ρ = {area}");
        assert!(deepest > 1000.3, "the bottom row is compressed: {deepest}");
    }
}
