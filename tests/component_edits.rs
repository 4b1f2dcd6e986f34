//! The components are the state between steps: an edit to them (by a user's system, or from
//! outside the schedule) reaches the next step, and the write-back marks the phase changed
//! only where it changed.

use slosh_ecs::particles::{Density, Mass, ParticleId, ParticleStore, Velocity};
use slosh_ecs::prelude::*;

mod common;

fn sim() -> Simulation {
    let scene = common::coarse_case1(&[]);
    Simulation::from_scene(&scene)
}

#[test]
fn edits_between_steps_reach_the_store() {
    let mut sim = sim();
    sim.run_steps(10).unwrap();
    let mut query = sim.world.query::<(&ParticleId, &mut Velocity, &mut Mass)>();
    for (id, mut vel, mut mass) in query.iter_mut(&mut sim.world) {
        match id.0 {
            3 => vel.0 = Vec2::new(0.25, -0.5),
            7 => mass.0 *= 2.0,
            _ => {}
        }
    }
    let masses = {
        let store = sim.world.resource::<ParticleStore>();
        [3usize, 7].map(|id| store.mass[store.slot_of_id[id] as usize])
    };
    sim.world.run_schedule(NeighbourSearch);
    let store = sim.world.resource::<ParticleStore>();
    let slot = |id: usize| store.slot_of_id[id] as usize;
    assert_eq!(store.vel[slot(3)], Vec2::new(0.25, -0.5));
    assert_eq!(store.mass[slot(7)], 2.0 * masses[1]);
    assert_eq!(store.mass[slot(3)], masses[0], "an untouched field stays");
}

#[test]
fn an_edit_by_a_system_before_the_step_reaches_it() {
    // Particle 0 is given an upward velocity of 0.5 m/s in `StepSet::First` of one step:
    // after the step it still has about that velocity (the step's accelerations change it
    // by a few per cent), where the plain run's particle is all but at rest.
    fn kick(mut particles: Query<(&ParticleId, &mut Velocity)>, clock: Res<SimClock>) {
        if clock.step == 20 {
            for (id, mut vel) in &mut particles {
                if id.0 == 0 {
                    vel.0 = Vec2::new(0.0, 0.5);
                }
            }
        }
    }
    let velocity_of_0 = |sim: &mut Simulation| {
        let mut q = sim.world.query::<(&ParticleId, &Velocity)>();
        q.iter(&sim.world).find(|(id, _)| id.0 == 0).unwrap().1.0
    };
    let mut plain = sim();
    let mut kicked = sim();
    kicked.add_systems(Step, kick.in_set(StepSet::First));
    plain.run_steps(21).unwrap();
    kicked.run_steps(21).unwrap();
    let (v_plain, v_kicked) = (velocity_of_0(&mut plain), velocity_of_0(&mut kicked));
    assert!(v_plain.length() < 0.05, "plain run: {v_plain}");
    assert!((v_kicked.y - 0.5).abs() < 0.1, "kicked run: {v_kicked}");
}

#[test]
fn the_phase_is_marked_changed_only_where_it_changed() {
    #[derive(Resource, Default)]
    struct PhaseChanges(Vec<usize>);
    fn count(changed: Query<(), Changed<Phase>>, mut seen: ResMut<PhaseChanges>) {
        seen.0.push(changed.iter().count());
    }
    let mut sim = sim();
    sim.insert_resource(PhaseChanges::default());
    sim.add_systems(Step, count.in_set(StepSet::Probes));
    sim.run_steps(30).unwrap();
    let n = sim.particle_count();
    let seen = &sim.world.resource::<PhaseChanges>().0;
    // The first run sees every particle as new (spawned); after it, only phase changes.
    assert_eq!(seen[0], n);
    let most = *seen[1..].iter().max().unwrap();
    assert!(
        most < n / 10,
        "{most} of {n} particles marked changed in one step"
    );
}

#[test]
fn an_edit_after_the_write_back_reaches_the_next_step() {
    // The gather copies only particles changed since the write-back: an edit in
    // `StepSet::Last` of step 10 (after the write-back) must be in the store when step 11
    // begins, as one from outside the schedule must (`edits_between_steps_reach_the_store`).
    fn halve_density_of_5(mut particles: Query<(&ParticleId, &mut Density)>, clock: Res<SimClock>) {
        if clock.step == 10 {
            for (id, mut rho) in &mut particles {
                if id.0 == 5 {
                    rho.0 *= 0.5;
                }
            }
        }
    }
    let mut sim = sim();
    sim.add_systems(Step, halve_density_of_5.in_set(StepSet::Last));
    sim.run_steps(10).unwrap();
    let halved = {
        let mut q = sim.world.query::<(&ParticleId, &Density)>();
        q.iter(&sim.world).find(|(id, _)| id.0 == 5).unwrap().1.0
    };
    sim.world.run_schedule(NeighbourSearch);
    let store = sim.world.resource::<ParticleStore>();
    assert_eq!(store.rho[store.slot_of_id[5] as usize], halved);
    // An untouched particle's slot holds its components' values.
    let mut q = sim.world.query::<(&ParticleId, &Density)>();
    let (_, rho6) = q.iter(&sim.world).find(|(id, _)| id.0 == 6).unwrap();
    let store = sim.world.resource::<ParticleStore>();
    assert_eq!(store.rho[store.slot_of_id[6] as usize], rho6.0);
}

#[test]
fn a_mass_edit_within_the_step_reaches_the_next_one() {
    // The write-back never writes the mass, so an edit of it between the gather and the
    // write-back (here in `StepSet::Boundary` of step 10) must still be gathered.
    fn double_mass_of_9(mut particles: Query<(&ParticleId, &mut Mass)>, clock: Res<SimClock>) {
        if clock.step == 9 {
            for (id, mut mass) in &mut particles {
                if id.0 == 9 {
                    mass.0 *= 2.0;
                }
            }
        }
    }
    let mut sim = sim();
    sim.add_systems(Step, double_mass_of_9.in_set(StepSet::Boundary));
    sim.run_steps(9).unwrap();
    let before = {
        let store = sim.world.resource::<ParticleStore>();
        store.mass[store.slot_of_id[9] as usize]
    };
    sim.run_steps(2).unwrap();
    let store = sim.world.resource::<ParticleStore>();
    assert_eq!(store.mass[store.slot_of_id[9] as usize], 2.0 * before);
}
