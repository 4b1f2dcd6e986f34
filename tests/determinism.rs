//! The same scene gives a bitwise identical state, whatever the thread count: the pair loops
//! write per particle or in fixed rounds of cell columns (symmetric pairs), the sort is a
//! stable counting sort, and no sum depends on the split.

use slosh_ecs::prelude::*;

mod common;

fn state_hash(threads: usize) -> u64 {
    state_hash_of(threads, &[])
}

fn state_hash_of(threads: usize, overrides: &[&str]) -> u64 {
    let scene = common::coarse_case1(overrides);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::from_scene(&scene);
        sim.run_steps(300).unwrap();
        sim.state_hash()
    })
}

#[test]
fn identical_state_for_one_and_two_threads_and_repeated_runs() {
    let one = state_hash(1);
    assert_eq!(one, state_hash(1), "two runs with one thread differ");
    assert_eq!(one, state_hash(2), "one and two threads differ");
}

#[test]
fn identical_state_for_one_and_two_threads_with_the_pair_kernels_in_lanes() {
    let lanes = ["scheme.pair_kernels=Lanes"];
    let one = state_hash_of(1, &lanes);
    assert_eq!(
        one,
        state_hash_of(1, &lanes),
        "two runs with one thread differ"
    );
    assert_eq!(one, state_hash_of(2, &lanes), "one and two threads differ");
    assert_ne!(one, state_hash(1), "the lanes are not in use");
}

#[test]
fn identical_state_for_one_and_two_threads_with_the_riemann_solver_in_lanes() {
    let lanes = [
        "scheme.pair_kernels=Lanes",
        "scheme.riemann_solver=Some((limiter: 3.0))",
        "scheme.viscosity=Some((alpha: 0.01, theta: 0.05))",
    ];
    let one = state_hash_of(1, &lanes);
    assert_eq!(one, state_hash_of(2, &lanes), "one and two threads differ");
    assert_ne!(
        one,
        state_hash_of(1, &lanes[1..]),
        "the lanes are not in use"
    );
}
