//! Micro-benchmarks of the step's parts on Case 1 at the paper's resolution (5,190
//! particles): neighbour grid (gather, and gather + sort on a rebuild), ghost generation
//! and neighbour lists (both on a rebuild), the
//! continuity + momentum pair loop, free-surface count, APD (sums, shift), VXSPH, the short per-particle
//! loops (equation of state, predictor, corrector, body force, ghost mirror, write-back,
//! diagnostics), and one full step. Each part runs alone on a state prepared by 20 full
//! steps; the parts that move the particles (the predictor, APD's shift) and the full step
//! each get a fresh one, so that no part runs on a state the others have pushed past the
//! diagnostics' checks.
//!
//! `cargo bench --bench step`

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use slosh_ecs::particles::sync;
use slosh_ecs::prelude::*;
use slosh_ecs::systems::{
    apd, body_force, continuity_momentum, equation_of_state, free_slip_walls, free_surface,
    neighbour_grid, predictor_corrector, vxsph,
};

fn case1() -> Simulation {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/case1.ron");
    let scene = slosh_ecs::scene::load(&path, &[]).unwrap().scene;
    let mut sim = Simulation::from_scene(&scene);
    sim.run_steps(20).unwrap();
    sim
}

/// Registers `system` once in `w` (its `Local` scratch then persists between runs, as in
/// the schedule; `run_system_once` would rebuild it, and so allocate, every iteration) and
/// benchmarks running it, after `before` (a request the system answers).
fn bench_system<M>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    w: &mut World,
    name: &str,
    system: impl IntoSystem<(), (), M> + 'static,
    before: fn(&mut World),
) {
    let id = w.register_system(system);
    g.bench_function(name, |b| {
        b.iter(|| {
            before(w);
            w.run_system(id).unwrap()
        })
    });
}

fn parts(c: &mut Criterion) {
    let mut sim = case1();
    let w = &mut sim.world;
    let mut g = c.benchmark_group("case1");
    g.sample_size(30);
    let nothing: fn(&mut World) = |_| {};
    // The engine's gather and the grid's sort run together, as in the step.
    let gather = w.register_system(sync::gather);
    let sort = w.register_system(neighbour_grid::sort_into_cells);
    let rebuild: fn(&mut World) = |w| w.resource_mut::<NeighbourGrid>().request_rebuild();
    for (name, before) in [
        ("neighbour grid: gather (lists kept)", nothing),
        ("neighbour grid: gather + sort (rebuild)", rebuild),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                before(w);
                w.run_system(gather).unwrap();
                w.run_system(sort).unwrap()
            })
        });
    }
    // The grid is now marked rebuilt: the ghost and list systems below do their work.
    bench_system(
        &mut g,
        w,
        "ghosts: build + bin",
        free_slip_walls::build_ghosts,
        nothing,
    );
    bench_system(
        &mut g,
        w,
        "neighbour lists",
        neighbour_grid::build_neighbour_lists,
        nothing,
    );
    bench_system(
        &mut g,
        w,
        "continuity + momentum pair loop",
        continuity_momentum::continuity_momentum,
        nothing,
    );
    bench_system(
        &mut g,
        w,
        "free-surface count",
        free_surface::count_neighbours,
        nothing,
    );
    // The short loops between the pair passes, each a few nanoseconds per particle.
    bench_system(
        &mut g,
        w,
        "equation of state",
        equation_of_state::equation_of_state,
        nothing,
    );
    bench_system(
        &mut g,
        w,
        "corrector",
        predictor_corrector::correct,
        nothing,
    );
    bench_system(&mut g, w, "body force", body_force::body_force, nothing);
    bench_system(
        &mut g,
        w,
        "ghost mirror",
        free_slip_walls::mirror_ghosts,
        nothing,
    );
    bench_system(
        &mut g,
        w,
        "write-back",
        slosh_ecs::particles::sync::write_back,
        nothing,
    );
    bench_system(
        &mut g,
        w,
        "diagnostics",
        slosh_ecs::diagnostics::check_state,
        nothing,
    );
    // A check that had failed would return at once, timing nothing.
    assert!(
        (w.resource::<slosh_ecs::diagnostics::RunStatus>().failure).is_none(),
        "the diagnostics ran on a failed state"
    );
    bench_system(&mut g, w, "APD sums", apd::apd_sums, nothing);
    bench_system(&mut g, w, "VXSPH", vxsph::vxsph, nothing);
    // Each iteration of these moves the particles again: a state of their own.
    bench_system(
        &mut g,
        &mut case1().world,
        "predictor half step",
        predictor_corrector::predict,
        nothing,
    );
    bench_system(
        &mut g,
        &mut case1().world,
        "APD shift",
        apd::apd_shift,
        nothing,
    );
    g.finish();
    let mut g = c.benchmark_group("case1 step");
    g.sample_size(20);
    let mut sim = case1();
    g.bench_function("one full step", |b| b.iter(|| sim.step().unwrap()));
    g.finish();
}

criterion_group!(benches, parts);
criterion_main!(benches);
