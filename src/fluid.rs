//! The fluid's constants: the material and the discretisation every system shares.
//!
//! The laws that use them live with the systems that own them (the Tait equation of state
//! in `systems/equation_of_state.rs`).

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
}
