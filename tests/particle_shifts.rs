//! A user's shifting system and the stock APD share `ParticleShifts`: each adds its moves,
//! the engine empties it at the start of every step, and the diagnostics take the sum off
//! their skin check. A one-off jump of 0.6 skins recorded there passes; lost (overwritten by
//! APD) or kept into the next step (not emptied), it would be reported as the skin exceeded.

use slosh_ecs::prelude::*;
use slosh_ecs::systems::apd::{apd_shift, apd_sums};

mod common;

/// Moves the particles near the tank's centre by 0.6 skins in x once, at step 10.
fn jump_once(
    mut store: ResMut<ParticleStore>,
    mut shifts: ResMut<ParticleShifts>,
    grid: Res<NeighbourGrid>,
    clock: Res<SimClock>,
    mut jumped: ResMut<Jumped>,
) {
    if clock.step != 10 {
        return;
    }
    let n = store.len();
    shifts.by_slot.resize(n, Vec2::ZERO);
    let jump = Vec2::new(0.6 * grid.skin, 0.0);
    for k in 0..n {
        if store.pos[k].x.abs() < 0.5 {
            store.pos[k] += wide2(jump);
            shifts.by_slot[k] += jump;
            jumped.0 += 1;
        }
    }
}

#[derive(Resource, Default)]
struct Jumped(usize);

struct JumpOnce;

impl Plugin for JumpOnce {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(Jumped::default());
        sim.add_systems(
            Step,
            jump_once
                .after(apd_sums)
                .before(apd_shift)
                .in_set(StepSet::Shifting),
        );
    }
}

#[test]
fn a_user_shift_before_apd_is_kept_and_does_not_outlive_its_step() {
    let scene = common::coarse_case1(&[]);
    let mut sim = Simulation::from_scene(&scene);
    sim.add_plugin(JumpOnce);
    sim.run_steps(10).unwrap();
    sim.step()
        .unwrap_or_else(|d| panic!("the jump's own step: {d}"));
    assert!(sim.world.resource::<Jumped>().0 > 100);
    let n = sim.particle_count();
    assert_eq!(sim.world.resource::<ParticleShifts>().by_slot.len(), n);
    sim.run_steps(10)
        .unwrap_or_else(|d| panic!("the steps after the jump: {d}"));
}
