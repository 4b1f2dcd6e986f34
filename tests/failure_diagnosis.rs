//! The failure check (`diagnostics::check_state`) names the first failing particle in slot
//! order, with its first failing check, on any thread count.

use slosh_ecs::diagnostics::{FailureKind, RunStatus, check_state};
use slosh_ecs::particles::ParticleStore;
use slosh_ecs::prelude::*;

mod common;

/// Case 1 two steps in, at Δx = 0.012 m (about 3,600 particles: failures far apart in slot
/// order, as a parallel search would split them).
fn sim() -> Simulation {
    let mut sim = Simulation::from_scene(&common::scene("case1.ron", &["fluid.spacing=0.012"]));
    sim.run_steps(2).unwrap();
    sim
}

/// The diagnosis after `corrupt` edits the store of [`sim`], on a pool of `threads`.
fn diagnosis(threads: usize, corrupt: impl Fn(&mut ParticleStore)) -> Option<(FailureKind, u32)> {
    let mut sim = sim();
    corrupt(&mut sim.world.resource_mut::<ParticleStore>());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut system = IntoSystem::into_system(check_state);
        system.initialize(&mut sim.world);
        system.run((), &mut sim.world).unwrap();
    });
    let status = sim.world.resource::<RunStatus>();
    status
        .failure
        .as_ref()
        .map(|d| (d.kind, d.particle.unwrap()))
}

#[test]
fn the_first_failing_slot_is_named_with_its_first_failing_check() {
    let ids = sim().world.resource::<ParticleStore>().id.clone();
    assert!(ids.len() > 3_000, "{}", ids.len());
    for threads in [1, 2] {
        assert_eq!(diagnosis(threads, |_| {}), None, "a sound state fails");
        // Slots 1,500 (density far off and outside the tank: outside comes first), 2,000
        // (NaN velocity), 3,000 (moved 5 cm, more than half the skin): slot 1,500's
        // particle, outside the tank.
        let (kind, id) = diagnosis(threads, |s| {
            s.rho[1_500] *= 3.0;
            s.pos[1_500].x += 100.0;
            s.vel[2_000].x = f64::NAN as _;
            s.pos[3_000].x += 0.05;
        })
        .unwrap();
        assert_eq!(
            (kind, id),
            (FailureKind::OutsideTank, ids[1_500]),
            "{threads}"
        );
        // Without slot 1,500: the NaN of slot 2,000 before slot 3,000's move.
        let (kind, id) = diagnosis(threads, |s| {
            s.vel[2_000].x = f64::NAN as _;
            s.pos[3_000].x += 0.05;
        })
        .unwrap();
        assert_eq!(
            (kind, id),
            (FailureKind::NonFinite, ids[2_000]),
            "{threads}"
        );
        let (kind, id) = diagnosis(threads, |s| s.pos[3_000].x += 0.05).unwrap();
        assert_eq!(
            (kind, id),
            (FailureKind::SkinExceeded, ids[3_000]),
            "{threads}"
        );
        let (kind, id) = diagnosis(threads, |s| s.rho[100] *= 1.5).unwrap();
        assert_eq!(
            (kind, id),
            (FailureKind::DensityBound, ids[100]),
            "{threads}"
        );
    }
}
