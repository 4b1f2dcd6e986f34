//! Artificial particle displacement (APD, Shadloo et al. 2011) in the interior, paper Eq. 10:
//!
//! δrᵢ = β Σⱼ (rᵢⱼ / rᵢⱼ³) r₀ᵢ² u_c Δt,  r₀ᵢ = Σⱼ rᵢⱼ / Nᵢ (mean neighbour distance),
//!
//! with the velocity scale u_c either the global maximum speed (Eq. 10 as first published)
//! or the paper's local velocity variance, Eq. 11:
//!
//! δuᵢ = Σⱼ (uᵢ − uⱼ)Wᵢⱼ / Σⱼ Wᵢⱼ,  u_c = |δuᵢ|,
//!
//! which keeps the volume constant over long runs where the global one makes it grow. The
//! displacement moves the particle only (no state is re-interpolated), and acts on interior
//! particles only: the free-surface layer has VXSPH instead. Velocities are relative to the
//! tank, so u_max is Galilean-invariant under the sway.
//!
//! Not in the paper: each displacement is capped at `max_shift` (5 % of Δx by default).
//! Where a splash crowds particles, the 1/r² sum and the local u_c (metres per second there)
//! give displacements near half a spacing per step with β = 1; uncapped, they overlap
//! particles and a coarse Case 1 run blew up at its first wall impact.

use crate::clock::SimClock;
use crate::neighbours::NeighbourGrid;
use crate::particles::{GhostParticles, ParticleStore, Phase};
use crate::prelude::*;
use crate::scene::ApdVelocity;
use crate::schedule::Step;
use rayon::prelude::*;

/// APD shifting.
pub struct ApdPlugin {
    /// Local (Eq. 11) or global velocity scale.
    pub velocity: ApdVelocity,
    /// β.
    pub beta: Real,
    /// Largest displacement per step \[m\]; 0 for no cap.
    pub max_shift: Real,
}

/// Parameters and scratch.
#[derive(Resource, Debug)]
pub struct Apd {
    /// Local or global velocity scale.
    pub velocity: ApdVelocity,
    /// β.
    pub beta: Real,
    /// Largest displacement per step \[m\]; 0 for no cap.
    pub max_shift: Real,
    shift: Vec<Vec2>,
}

impl Plugin for ApdPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(Apd {
            velocity: self.velocity,
            beta: self.beta,
            max_shift: self.max_shift,
            shift: Vec::new(),
        });
        // A shift is a jump beyond the motion with the velocity: the kept neighbour lists
        // must allow for the largest (uncapped: any, so rebuild every step).
        let mut grid = sim.world.resource_mut::<NeighbourGrid>();
        grid.jump_margin = if self.max_shift > 0.0 {
            grid.jump_margin.max(self.max_shift)
        } else {
            0.5 * grid.skin
        };
        sim.add_systems(Step, apd.in_set(StepSet::Shifting));
    }
}

/// Computes every interior particle's displacement from the unshifted positions, then moves.
pub fn apd(
    mut store: ResMut<ParticleStore>,
    ghosts: Res<GhostParticles>,
    grid: Res<NeighbourGrid>,
    fluid: Res<crate::fluid::Fluid>,
    clock: Res<SimClock>,
    mut params: ResMut<Apd>,
) {
    let kernel = fluid.kernel;
    let params = &mut *params;
    let scale = params.beta * clock.dt;
    let u_max = match params.velocity {
        ApdVelocity::Global => store
            .vel
            .par_iter()
            .map(|v| v.length())
            .reduce(|| 0.0, Real::max),
        ApdVelocity::Local => 0.0,
    };
    let local = params.velocity == ApdVelocity::Local;
    let cap = params.max_shift;
    params.shift.resize(store.len(), Vec2::ZERO);
    let view = store.fields();
    let ghost_view = ghosts.fields();
    let phase = &store.phase;
    params
        .shift
        .par_iter_mut()
        .enumerate()
        .with_min_len(64)
        .for_each(|(i, out)| {
            *out = Vec2::ZERO;
            if phase[i] != Phase::Interior {
                return;
            }
            let v_i = view.vel[i];
            let mut push = Vec2::ZERO;
            let mut dist_sum = 0.0;
            let mut count = 0u32;
            let mut du = Vec2::ZERO;
            let mut w_sum = 0.0;
            grid.for_each_neighbour(i, view.pos[i], &view, &ghost_view, |nb, j, r_ij, r| {
                push += r_ij / (r * r * r);
                dist_sum += r;
                count += 1;
                if local {
                    let w = kernel.value(r);
                    du += (v_i - nb.vel[j]) * w;
                    w_sum += w;
                }
            });
            if count == 0 {
                return;
            }
            let r0 = dist_sum / Real::from(count);
            let u_c = if local {
                if w_sum > 0.0 {
                    (du / w_sum).length()
                } else {
                    0.0
                }
            } else {
                u_max
            };
            let shift = push * (r0 * r0 * u_c * scale);
            let length = shift.length();
            *out = if cap > 0.0 && length > cap {
                shift * (cap / length)
            } else {
                shift
            };
        });
    store
        .pos
        .par_iter_mut()
        .zip(params.shift.par_iter())
        .for_each(|(p, d)| *p += *d);
}
