//! The fluid's constants and its equation of state.

use crate::kernel::QuinticKernel;
use crate::math::Real;
use crate::scene::Scene;
use bevy_ecs::prelude::*;

/// Material constants and discretisation shared by every system.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// Reference density ρ₀ [kg/m³].
    pub rest_density: Real,
    /// Reference speed of sound c₀ [m/s].
    pub sound_speed: Real,
    /// Tait exponent γ.
    pub gamma: Real,
    /// Gravitational acceleration g [m/s²], acting along −z.
    pub gravity: Real,
    /// Nominal particle spacing Δx \[m\].
    pub spacing: Real,
    /// The kernel, with h = (h/Δx) · Δx.
    pub kernel: QuinticKernel,
}

impl Fluid {
    /// The constants of a scene.
    pub fn from_scene(scene: &Scene) -> Self {
        Self {
            rest_density: scene.fluid.density as Real,
            sound_speed: scene.scheme.sound_speed as Real,
            gamma: scene.scheme.gamma as Real,
            gravity: scene.scheme.gravity as Real,
            spacing: scene.fluid.spacing as Real,
            kernel: QuinticKernel::new(scene.smoothing_length() as Real),
        }
    }

    /// B = ρ₀c₀²/γ, the Tait stiffness.
    pub fn stiffness(&self) -> Real {
        self.rest_density * self.sound_speed * self.sound_speed / self.gamma
    }

    /// Tait equation of state, paper Eq. 4: p = (ρ₀c₀²/γ) [(ρ/ρ₀)^γ − 1].
    pub fn pressure(&self, rho: Real) -> Real {
        self.equation_of_state().pressure(rho)
    }

    /// The density at which Eq. 4 gives pressure `p`.
    pub fn density_at_pressure(&self, p: Real) -> Real {
        self.rest_density * (1.0 + p / self.stiffness()).powf(1.0 / self.gamma)
    }

    /// Local speed of sound cᵢ = c₀ (ρᵢ/ρ₀)^((γ−1)/2).
    pub fn local_sound_speed(&self, rho: Real) -> Real {
        self.equation_of_state().sound_speed(rho)
    }

    /// The equation of state with its constants worked out once, for a loop over particles.
    pub fn equation_of_state(&self) -> TaitEquationOfState {
        TaitEquationOfState {
            rest_density: self.rest_density,
            sound_speed: self.sound_speed,
            stiffness: self.stiffness(),
            gamma: Power::of(self.gamma),
            sound_exponent: Power::of(0.5 * (self.gamma - 1.0)),
        }
    }
}

/// Eq. 4 and the local speed of sound, prepared: the stiffness B and the kind of each
/// exponent are found once, not per particle (finding them per particle, with `fract`, a
/// library call on the portable target, and B's division, made the equation of state cost
/// more than its arithmetic). The results are those of [`Fluid::pressure`] and
/// [`Fluid::local_sound_speed`], which use it.
#[derive(Clone, Copy, Debug)]
pub struct TaitEquationOfState {
    rest_density: Real,
    sound_speed: Real,
    stiffness: Real,
    gamma: Power,
    sound_exponent: Power,
}

impl TaitEquationOfState {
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
}

/// An exponent: by multiplications when it is a small whole number (the paper's γ = 7 and
/// (γ − 1)/2 = 3; `powf` was 2.4 % of a Case 1 step, for two calls per particle), by `powf`
/// otherwise.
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
