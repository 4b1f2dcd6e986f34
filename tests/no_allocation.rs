//! The steady-state step loop does not allocate: a counting global allocator sees no
//! allocation over 200 steps after a warm-up (buffers reach their final capacity in the
//! first steps and are reused).

use slosh_ecs::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

mod common;

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The count is process-wide: the tests take turns.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Allocations made by `counted`, after `warm_up`, on the full paper scheme (all
/// corrections, the paper's probe and a connected one) of Case 1 at a coarse spacing. Run inside the pool, as the command
/// line does: parallel loops started from a worker thread use its own deque; started from
/// outside, rayon's global injector allocates a block every 63 jobs.
fn allocations(
    warm_up: impl FnOnce(&mut Simulation) + Send,
    counted: impl FnOnce(&mut Simulation) + Send,
) -> u64 {
    allocations_with(&[], warm_up, counted)
}

/// [`allocations`] with `overrides` on the scene.
fn allocations_with(
    overrides: &[&str],
    warm_up: impl FnOnce(&mut Simulation) + Send,
    counted: impl FnOnce(&mut Simulation) + Send,
) -> u64 {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let mut all = vec![
        "probes=[(name: \"left\", x: -0.815, width: 0.02), \
             (name: \"column\", x: -0.815, width: 0.02, surface: Connected(gap: 2.0))]",
    ];
    all.extend_from_slice(overrides);
    let scene = common::coarse_case1(&all);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::from_scene(&scene);
        sim.run_steps(50).unwrap();
        warm_up(&mut sim);
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        counted(&mut sim);
        ALLOCATIONS.load(Ordering::Relaxed) - before
    })
}

#[test]
fn steady_steps_do_not_allocate() {
    let during = allocations(|_| {}, |sim| sim.run_steps(200).unwrap());
    assert_eq!(during, 0, "{during} allocations in 200 steady steps");
}

#[test]
fn steady_steps_in_lanes_do_not_allocate() {
    let paper = ["scheme.pair_kernels=Lanes"];
    let riemann = [paper[0], "scheme.riemann_solver=Some((limiter: 3.0))"];
    for lanes in [&paper[..], &riemann[..]] {
        let during = allocations_with(lanes, |_| {}, |sim| sim.run_steps(200).unwrap());
        assert_eq!(
            during, 0,
            "{lanes:?}: {during} allocations in 200 steady steps"
        );
    }
}

/// Widens the skin to three times its width (the calm flow narrows it back at the next
/// step), then runs 20 steps.
fn widen_and_step(sim: &mut Simulation) {
    let mut grid = sim.world.resource_mut::<NeighbourGrid>();
    let wide = 3.0 * grid.skin;
    grid.set_skin(wide);
    assert!(grid.nx > 0 && grid.skin == wide);
    sim.run_steps(20).unwrap();
}

#[test]
fn widening_and_narrowing_the_skin_does_not_allocate() {
    // The skin widens at violent events and narrows back after (`NeighbourGrid::fit_skin`):
    // the cells, their ranges and the column schedule are laid out again each time, in the
    // capacity of the starting (narrowest, most columns) layout. Once for the buffers to
    // grow, then counted.
    let during = allocations(widen_and_step, |sim| {
        for _ in 0..3 {
            widen_and_step(sim);
        }
    });
    assert_eq!(during, 0, "{during} allocations over three skin changes");
}
