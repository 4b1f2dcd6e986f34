//! Checkpoints: a resumed run is bitwise identical to an uninterrupted one; a corrupt or
//! mismatched checkpoint is an error that says so.

use slosh_ecs::checkpoint::Checkpoint;
use slosh_ecs::particles::{GhostParticles, ParticleStore};
use slosh_ecs::prelude::*;

mod common;

#[test]
fn resumed_run_is_bitwise_identical() {
    resumed_run_matches(1.0, "checkpoint_lib");
}

#[test]
fn resumed_run_with_a_widened_skin_is_bitwise_identical() {
    resumed_run_matches(1.8, "checkpoint_wide");
}

/// Runs 300 steps straight and resumed from a checkpoint taken at a step that keeps the
/// neighbour lists, with the skin set to `skin_factor` times the starting one (the run does
/// not narrow it back: the jump margin alone keeps it above a sixteenth of the move).
fn resumed_run_matches(skin_factor: Real, dir: &str) {
    let scene = common::coarse_case1(&[]);
    let dir = common::temp_dir(dir);
    let path = dir.join("a.ckpt");
    let widen = |sim: &mut Simulation| {
        let mut grid = sim.world.resource_mut::<NeighbourGrid>();
        let skin = grid.skin * skin_factor;
        grid.set_skin(skin);
    };
    // Checkpoint before a step that keeps the neighbour lists (they are rebuilt only every
    // few steps), so that the resumed run must restore them as they were.
    let rebuilds = |sim: &Simulation| sim.world.resource::<NeighbourGrid>().rebuilds;
    let mut scout = Simulation::from_scene(&scene);
    widen(&mut scout);
    scout.run_steps(150).unwrap();
    let at = loop {
        let before = rebuilds(&scout);
        scout.run_steps(1).unwrap();
        if rebuilds(&scout) == before {
            break scout.clock().step - 1;
        }
    };
    let mut straight = Simulation::from_scene(&scene);
    widen(&mut straight);
    straight.run_steps(at).unwrap();
    let skin = straight.world.resource::<NeighbourGrid>().skin;
    assert!(skin > 0.0);
    Checkpoint::capture(&mut straight, "scene")
        .write(&path)
        .unwrap();
    let grid_state = |sim: &Simulation| {
        let w = &sim.world;
        (
            w.resource::<ParticleStore>().id.clone(),
            w.resource::<GhostParticles>().source.clone(),
            w.resource::<NeighbourGrid>().listed_pairs(),
            w.resource::<NeighbourGrid>().binned_pos.clone(),
        )
    };
    let kept = grid_state(&straight);
    straight.run_steps(300 - at).unwrap();

    let ckpt = Checkpoint::read(&path).unwrap();
    assert_eq!(ckpt.step, at);
    let mut resumed = Simulation::from_scene(&scene);
    ckpt.restore(&mut resumed).unwrap();
    assert_eq!(resumed.world.resource::<NeighbourGrid>().skin, skin);
    assert!(
        grid_state(&resumed) == kept,
        "the restored cell order, ghosts and lists differ from the run's"
    );
    resumed.run_steps(300 - at).unwrap();
    assert_eq!(resumed.clock().step, 300);
    assert_eq!(straight.state_hash(), resumed.state_hash());
}

fn slosh(args: &[&str]) -> (i32, String) {
    let (code, _, stderr) = common::slosh(args);
    (code, stderr)
}

#[test]
fn command_line_checkpoint_resume_and_bad_checkpoints() {
    let dir = common::temp_dir("checkpoint_cli");
    let full = dir.join("full.mcap");
    let part = dir.join("part.mcap");
    let rest = dir.join("rest.mcap");
    let sets = [
        "--set",
        "fluid.spacing=0.03",
        "--set",
        "scheme.time_step=4e-4",
        "--quiet",
    ];
    let run = |out: &std::path::Path, extra: &[&str]| {
        let mut a = vec!["scenes/case1.ron", "--out", out.to_str().unwrap()];
        a.extend_from_slice(&sets);
        a.extend_from_slice(extra);
        slosh(&a)
    };
    assert_eq!(run(&full, &["--duration", "0.4"]).0, 0);
    assert_eq!(
        run(&part, &["--duration", "0.2", "--checkpoint-every", "0.1"]).0,
        0
    );
    let ckpt = part.with_extension("ckpt");
    assert!(ckpt.exists());
    let (code, err) = run(
        &rest,
        &["--duration", "0.4", "--resume", ckpt.to_str().unwrap()],
    );
    assert_eq!(code, 0, "{err}");
    // The last /stats message of the resumed run equals the uninterrupted one's.
    let last_stats = |p: &std::path::Path| {
        let bytes = std::fs::read(p).unwrap();
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .filter_map(Result::ok)
            .filter(|m| m.channel.topic == "/stats")
            .last()
            .map(|m| m.data.to_vec())
            .unwrap()
    };
    assert_eq!(last_stats(&full), last_stats(&rest));

    // `bench --resume` times the steps after the checkpoint (written at t = 0.2 s).
    let bench = |extra: &[&str]| {
        let mut a = vec!["bench", "scenes/case1.ron", "--steps", "3", "--warmup", "0"];
        a.extend_from_slice(&sets[..4]);
        a.extend_from_slice(&["--resume", ckpt.to_str().unwrap()]);
        a.extend_from_slice(extra);
        common::slosh(&a)
    };
    let (code, stdout, stderr) = bench(&[]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let start = v["start_time_s"].as_f64().unwrap();
    assert!((start - 0.2).abs() < 1e-9, "{v}");
    let (code, _, stderr) = bench(&["--scale", "2"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("drop --scale 2"), "{stderr}");
    let (code, _, stderr) = bench(&["--set", "motion.amplitude=0.01"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("different scene"), "{stderr}");

    // A different scene is refused.
    let mut a = vec![
        "scenes/case1.ron",
        "--out",
        rest.to_str().unwrap(),
        "--set",
        "fluid.spacing=0.04",
    ];
    a.extend_from_slice(&[
        "--set",
        "scheme.time_step=4e-4",
        "--resume",
        ckpt.to_str().unwrap(),
    ]);
    let (code, err) = slosh(&a);
    assert_eq!(code, 2);
    assert!(err.contains("different scene"), "{err}");
    // A corrupt one too.
    let mut bytes = std::fs::read(&ckpt).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0xff;
    let bad = dir.join("bad.ckpt");
    std::fs::write(&bad, &bytes).unwrap();
    let (code, err) = run(&rest, &["--resume", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("checksum"), "{err}");
    std::fs::write(&bad, &bytes[..100]).unwrap();
    let (code, err) = run(&rest, &["--resume", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("truncated"), "{err}");
    let (code, err) = run(&rest, &["--checkpoint-every", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("--checkpoint-every 0"), "{err}");
    let (code, err) = run(&rest, &["--live", "nowhere"]);
    assert_eq!(code, 2);
    assert!(err.contains("--live nowhere: expected HOST:PORT"), "{err}");
    // None of the refused commands touched the resumed run's file.
    assert_eq!(last_stats(&full), last_stats(&rest));

    // Without --out, a resumed run writes beside the run it continues, not over it.
    let scene = dir.join("tank.ron");
    std::fs::copy(common::root().join("scenes/case1.ron"), &scene).unwrap();
    let in_dir = |extra: &[&str]| {
        let mut a = vec![scene.to_str().unwrap()];
        a.extend_from_slice(&sets);
        a.extend_from_slice(extra);
        let out = std::process::Command::new(common::binary())
            .args(&a)
            .current_dir(&dir)
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, err) = in_dir(&["--duration", "0.2", "--checkpoint-every", "0.1"]);
    assert_eq!(code, Some(0), "{err}");
    let first = dir.join("out/tank.mcap");
    let before = std::fs::read(&first).unwrap();
    let ckpt = dir.join("out/tank.ckpt");
    let (code, err) = in_dir(&["--duration", "0.4", "--resume", ckpt.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        std::fs::read(&first).unwrap(),
        before,
        "the first run's file changed"
    );
    assert_eq!(
        last_stats(&dir.join("out/tank.from-0.2s.mcap")),
        last_stats(&full)
    );
}

#[test]
fn version_1_checkpoint_without_grid_state_still_resumes() {
    let scene = common::coarse_case1(&[]);
    let dir = common::temp_dir("checkpoint_v1");
    let (current, v1) = (dir.join("current.ckpt"), dir.join("v1.ckpt"));
    let mut straight = Simulation::from_scene(&scene);
    straight.run_steps(100).unwrap();
    Checkpoint::capture(&mut straight, "scene")
        .write(&current)
        .unwrap();
    straight.run_steps(50).unwrap();
    // The same file as version 1 wrote it: no grid section and no skin at the end of the
    // payload (the particle count, two positions per particle, then the skin).
    let bytes = std::fs::read(&current).unwrap();
    let n = straight.particle_count();
    let payload = &bytes[24..bytes.len() - 8 - 32 * n - 8];
    let mut old = b"SLOSHCKP".to_vec();
    old.extend_from_slice(&1u32.to_le_bytes());
    old.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    old.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    old.extend_from_slice(payload);
    std::fs::write(&v1, old).unwrap();

    let ckpt = Checkpoint::read(&v1).unwrap();
    let mut resumed = Simulation::from_scene(&scene);
    ckpt.restore(&mut resumed).unwrap();
    resumed.run_steps(50).unwrap();
    // The grid is rebuilt at the first step: the same flow, to round-off.
    let centre = |sim: &mut Simulation| {
        let mut q = sim.world.query::<&Position>();
        let ps: Vec<_> = q.iter(&sim.world).map(|p| p.0).collect();
        ps.iter().copied().sum::<glam::DVec2>() / ps.len() as f64
    };
    let (a, b) = (centre(&mut straight), centre(&mut resumed));
    assert!((a - b).length() < 1e-9, "{a} against {b}");
}

#[test]
fn restore_rebuilds_with_the_simulations_own_systems() {
    // A simulation without the stock walls: its steps never build ghosts, so neither may
    // its restore (the restore runs the same neighbour-search schedule as the steps).
    let scene = common::coarse_case1(&[]);
    let without_walls = || {
        let mut sim = Simulation::core(&scene);
        for plugin in slosh_ecs::systems::plugins_for(&scene) {
            if plugin.name() != "FreeSlipWallsPlugin" {
                sim.add_boxed_plugin(plugin);
            }
        }
        sim
    };
    let path = common::temp_dir("checkpoint_core").join("a.ckpt");
    let mut straight = without_walls();
    straight.run_steps(40).unwrap();
    Checkpoint::capture(&mut straight, "scene")
        .write(&path)
        .unwrap();
    straight.run_steps(20).unwrap();
    let mut resumed = without_walls();
    Checkpoint::read(&path)
        .unwrap()
        .restore(&mut resumed)
        .unwrap();
    assert_eq!(resumed.world.resource::<GhostParticles>().source.len(), 0);
    resumed.run_steps(20).unwrap();
    assert_eq!(straight.state_hash(), resumed.state_hash());
}
