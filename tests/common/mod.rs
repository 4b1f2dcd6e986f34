//! Helpers shared by the integration tests.
#![allow(dead_code)]

#[macro_use]
pub mod quick_suite;

use slosh_ecs::prelude::*;
use slosh_ecs::scene::{self, Scene};
use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A scene from `scenes/` with overrides applied.
pub fn scene(name: &str, overrides: &[&str]) -> Scene {
    let path = root().join("scenes").join(name);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scene::load(&path, &overrides)
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// Case 1 at a coarse spacing (Δx = 0.03 m, Δt = 4·10⁻⁴ s: about 570 particles, the paper's
/// full scheme), the tests' small sloshing run, with further overrides.
pub fn coarse_case1(overrides: &[&str]) -> Scene {
    let mut all = vec!["fluid.spacing=0.03", "scheme.time_step=4e-4"];
    all.extend_from_slice(overrides);
    scene("case1.ron", &all)
}

/// Steps `sim` until `t_end`, calling `sample` after every step.
pub fn run_until(sim: &mut Simulation, t_end: f64, mut sample: impl FnMut(&Simulation)) {
    sim.initialise().unwrap_or_else(|d| panic!("{d}"));
    sample(sim);
    while sim.clock().time < t_end - 0.5 * sim.clock().dt {
        sim.step().unwrap_or_else(|d| panic!("{d}"));
        sample(sim);
    }
}

/// The slosh-ecs binary.
pub fn binary() -> &'static Path {
    Path::new(env!("CARGO_BIN_EXE_slosh-ecs"))
}

/// Runs the slosh-ecs binary in the repository root: (exit code, stdout, stderr).
pub fn slosh(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(binary())
        .args(args)
        .current_dir(root())
        .output()
        .expect("run slosh-ecs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `command` and returns its output, failing the test with its stderr unless it exits 0.
pub fn succeed(command: &mut std::process::Command) -> std::process::Output {
    let out = command.output().expect("run the command");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A fresh temporary directory under target/.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = root().join("target").join("test-output").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `f` inside a rayon pool of its own with one worker. For the long simulations: the
/// test harness already runs two tests at once on a 2-core machine, and a simulation started
/// outside any pool hands each of its parallel loops, some fifteen per step, to rayon's
/// global pool from outside (a wake-up and a wait for each), where the two tests' loops then
/// queue behind each other. The results do not depend on the thread count (the pair loops'
/// fixed order, `NeighbourGrid::for_each_listed_pair`).
pub fn on_one_worker<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-worker pool")
        .install(f)
}
