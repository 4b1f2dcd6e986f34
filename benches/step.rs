//! Micro-benchmarks of the step's parts on Case 1 at the paper's resolution (5,190
//! particles): neighbour grid (gather, and gather + sort on a rebuild), ghost generation
//! and neighbour lists (both on a rebuild), the
//! continuity + momentum pair loop, free-surface detection, APD, VXSPH, and one full step.
//! Each part runs alone on a state prepared by 20 full steps.
//!
//! `cargo bench --bench step`

use bevy_ecs::system::RunSystemOnce;
use criterion::{Criterion, criterion_group, criterion_main};
use slosh_ecs::prelude::*;
use slosh_ecs::systems::{
    apd, continuity_momentum, free_slip_walls, free_surface, neighbour_grid, vxsph,
};

fn case1() -> Simulation {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/case1.ron");
    let scene = slosh_ecs::scene::load(&path, &[]).unwrap().scene;
    let mut sim = Simulation::from_scene(&scene);
    sim.run_steps(20).unwrap();
    sim
}

fn parts(c: &mut Criterion) {
    {
        let mut sim = case1();
        let w = &mut sim.world;
        let mut g = c.benchmark_group("case1");
        g.sample_size(30);
        g.bench_function("neighbour grid: gather (lists kept)", |b| {
            b.iter(|| w.run_system_once(neighbour_grid::sort_into_cells).unwrap())
        });
        g.bench_function("neighbour grid: gather + sort (rebuild)", |b| {
            b.iter(|| {
                w.resource_mut::<NeighbourGrid>().request_rebuild();
                w.run_system_once(neighbour_grid::sort_into_cells).unwrap()
            })
        });
        // The grid is now marked rebuilt: the ghost and list systems below do their work.
        g.bench_function("ghosts: build + bin", |b| {
            b.iter(|| w.run_system_once(free_slip_walls::build_ghosts).unwrap())
        });
        g.bench_function("neighbour lists", |b| {
            b.iter(|| {
                w.run_system_once(neighbour_grid::build_neighbour_lists)
                    .unwrap()
            })
        });
        g.bench_function("continuity + momentum pair loop", |b| {
            b.iter(|| {
                w.run_system_once(continuity_momentum::continuity_momentum)
                    .unwrap()
            })
        });
        g.bench_function("free-surface detection", |b| {
            b.iter(|| {
                w.run_system_once(free_surface::detect_free_surface)
                    .unwrap()
            })
        });
        g.bench_function("APD", |b| b.iter(|| w.run_system_once(apd::apd).unwrap()));
        g.bench_function("VXSPH", |b| {
            b.iter(|| w.run_system_once(vxsph::vxsph).unwrap())
        });
        g.finish();
        let mut g = c.benchmark_group("case1 step");
        g.sample_size(20);
        g.bench_function("one full step", |b| b.iter(|| sim.step().unwrap()));
        g.finish();
    }
}

criterion_group!(benches, parts);
criterion_main!(benches);
