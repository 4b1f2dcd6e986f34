//! The Shepard filter leaves one density field on both sides of a wall: after it, every
//! ghost carries its source's filtered density, so that VXSPH later in the same step does
//! not mix filtered fluid densities with the ghosts' unfiltered ones.

use slosh_ecs::particles::GhostParticles;
use slosh_ecs::prelude::*;
use slosh_ecs::systems::density_correction::shepard_filter;

mod common;

/// What the check saw on the filter steps.
#[derive(Resource, Default)]
struct Seen {
    before: Vec<Real>,
    filter_steps: u32,
    largest_change: Real,
    largest_mismatch: Real,
}

fn before_filter(store: Res<ParticleStore>, mut seen: ResMut<Seen>) {
    seen.before.clone_from(&store.rho);
}

fn after_filter(
    store: Res<ParticleStore>,
    ghosts: Res<GhostParticles>,
    clock: Res<SimClock>,
    mut seen: ResMut<Seen>,
) {
    if !(clock.step + 1).is_multiple_of(5) {
        return;
    }
    seen.filter_steps += 1;
    for (g, &s) in ghosts.source.iter().enumerate() {
        let s = s as usize;
        let change = (store.rho[s] - seen.before[s]).abs();
        let mismatch = (ghosts.rho[g] - store.rho[s]).abs();
        seen.largest_change = seen.largest_change.max(change);
        seen.largest_mismatch = seen.largest_mismatch.max(mismatch);
    }
}

struct Check;

impl Plugin for Check {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(Seen::default());
        sim.add_systems(
            Step,
            (
                before_filter.before(shepard_filter),
                after_filter.after(shepard_filter),
            )
                .in_set(StepSet::DensityCorrection),
        );
    }
}

#[test]
fn ghosts_carry_their_sources_filtered_density() {
    let scene = common::coarse_case1(&["scheme.density_correction=Some(Shepard(every: 5))"]);
    let mut sim = Simulation::from_scene(&scene);
    sim.add_plugin(Check);
    sim.run_steps(40).unwrap();
    let seen = sim.world.resource::<Seen>();
    assert_eq!(seen.filter_steps, 8);
    // The filter moved the densities of particles next to a wall…
    assert!(seen.largest_change > 1e-3, "{}", seen.largest_change);
    // …and their ghosts followed.
    assert_eq!(seen.largest_mismatch, 0.0);
}
