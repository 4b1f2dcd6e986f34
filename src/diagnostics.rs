//! Failure detection: every step, within that step, the state is checked for non-finite
//! values, particles outside the tank, density deviations beyond the scene's bound and
//! particles that moved farther than the neighbour lists allow (at the positions the step's
//! pair passes used: before APD's shift, the step's last move). A failure stops the run with
//! a [`Diagnosis`]: where, what, and the likely cause.

use crate::clock::SimClock;
use crate::fluid::Fluid;
use crate::math::{Real, wide2};
use crate::neighbours::NeighbourGrid;
use crate::particles::{ParticleShifts, ParticleStore};
use crate::scene::SceneResource;
use crate::tank::Tank;
use bevy_ecs::prelude::*;
use std::fmt;

/// Which check stopped a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailureKind {
    /// A position, velocity or density is NaN or infinite.
    NonFinite,
    /// A particle left the tank.
    OutsideTank,
    /// A density deviation beyond the scene's `density_bound`.
    DensityBound,
    /// A particle moved farther than the neighbour lists allow.
    SkinExceeded,
}

/// Why and where a run failed.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    /// The check that failed.
    pub kind: FailureKind,
    /// Steps completed when the failure was found.
    pub step: u64,
    /// Simulated time \[s\].
    pub time: f64,
    /// The particle id, where one particle is to blame.
    pub particle: Option<u32>,
    /// The failing quantity and its value.
    pub what: String,
    /// The likely cause.
    pub cause: String,
}

impl fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "step {} (t = {:.6} s): ", self.step, self.time)?;
        if let Some(p) = self.particle {
            write!(f, "particle {p}: ")?;
        }
        write!(f, "{}; likely cause: {}", self.what, self.cause)
    }
}

/// Whether the run has been initialised, and its failure if it failed.
#[derive(Resource, Clone, Debug, Default)]
pub struct RunStatus {
    /// The initialisation pass has run.
    pub initialised: bool,
    /// The first failure detected.
    pub failure: Option<Diagnosis>,
}

/// Checks the end-of-step state in the store.
#[allow(clippy::too_many_arguments)] // a system: one parameter per resource it reads
pub fn check_state(
    store: Res<ParticleStore>,
    grid: Res<NeighbourGrid>,
    tank: Res<Tank>,
    fluid: Res<Fluid>,
    scene: Res<SceneResource>,
    clock: Res<SimClock>,
    shifts: Res<ParticleShifts>,
    mut status: ResMut<RunStatus>,
) {
    if status.failure.is_some() {
        return;
    }
    let bound = scene.0.scheme.density_bound as Real;
    let max_move = 0.5 * grid.skin;
    let shifts = if shifts.by_slot.len() == store.len() {
        &shifts.by_slot[..]
    } else {
        &[]
    };
    let fail = |k: usize, kind: FailureKind, what: String, cause: &str| Diagnosis {
        kind,
        step: clock.step,
        time: clock.time,
        particle: Some(store.id[k]),
        what,
        cause: cause.to_string(),
    };
    for k in 0..store.len() {
        let (p, v, rho) = (store.pos[k], store.vel[k], store.rho[k]);
        let moved = if grid.binned_pos.len() == store.len() {
            let shift = wide2(shifts.get(k).copied().unwrap_or_default());
            (p - shift - grid.binned_pos[k]).length() as Real
        } else {
            0.0
        };
        let diagnosis = if !(p.is_finite() && v.is_finite() && rho.is_finite()) {
            Some(fail(
                k,
                FailureKind::NonFinite,
                format!("non-finite state (position {p}, velocity {v}, density {rho})"),
                "the scheme became unstable: Δt above the CFL limit, or c₀ too low for the flow speed",
            ))
        } else if !tank.contains(p) {
            Some(fail(
                k,
                FailureKind::OutsideTank,
                format!("position ({:.5}, {:.5}) m is outside the tank", p.x, p.y),
                "a particle crossed a wall: Δt too large for the wall's ghost repulsion, or a pressure blow-up",
            ))
        } else if (rho / fluid.rest_density - 1.0).abs() > bound {
            Some(fail(
                k,
                FailureKind::DensityBound,
                format!(
                    "density deviation |ρ/ρ₀ − 1| = {:.4} above the bound {bound}",
                    (rho / fluid.rest_density - 1.0).abs()
                ),
                "c₀ too low for this flow speed (too compressible), or a pressure blow-up",
            ))
        } else if moved > max_move {
            Some(fail(
                k,
                FailureKind::SkinExceeded,
                format!(
                    "moved {moved:.3e} m since the neighbour lists were built, more than half their skin ({max_move:.3e} m)"
                ),
                "Δt above the CFL limit for this speed, or a system that moves particles by more than the grid's jump margin in one step",
            ))
        } else {
            None
        };
        if diagnosis.is_some() {
            status.failure = diagnosis;
            return;
        }
    }
}
