//! `slosh-ecs render`: PNG frames of a run that decode, have the size asked for, and differ
//! between two instants; a GIF movie of them; bad input refused with exit code 2.

mod common;

use std::path::Path;
use std::process::Command;

fn slosh() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slosh-ecs"))
}

/// A short coarse Case 1 run (0.5 s, the tank swaying), written once per test binary.
fn run_file(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("case1.mcap");
    let status = slosh()
        .args(["scenes/case1.ron", "--duration", "0.5"])
        .args([
            "--set",
            "fluid.spacing=0.03",
            "--set",
            "scheme.time_step=4e-4",
        ])
        .arg("--out")
        .arg(&path)
        .current_dir(common::root())
        .status()
        .unwrap();
    assert!(status.success());
    path
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    pixels.truncate(info.buffer_size());
    (info.width, info.height, pixels)
}

#[test]
fn frames_decode_have_their_size_and_differ_between_instants() {
    let dir = std::env::temp_dir().join(format!("slosh-render-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let file = run_file(&dir);
    let frames = dir.join("frames");
    let movie = dir.join("movie.gif");
    let out = common::succeed(
        slosh()
            .arg("render")
            .arg(&file)
            .args([
                "--at", "0.1", "--at", "0.45", "--width", "640", "--field", "velocity",
            ])
            .arg("--out")
            .arg(&frames)
            .arg("--movie")
            .arg(&movie),
    );
    let written: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
    assert_eq!(written.len(), 3, "{written:?}");
    let (w0, h0, first) = decode(Path::new(written[0]));
    let (w1, h1, second) = decode(Path::new(written[1]));
    assert_eq!((w0, w1), (640, 640));
    assert_eq!(h0, h1);
    assert!(h0 > 200 && h0 < 640, "height {h0}");
    let differing = first.iter().zip(&second).filter(|(a, b)| a != b).count();
    assert!(
        differing > first.len() / 100,
        "{differing} of {} bytes differ",
        first.len()
    );
    // Coloured particles, not a blank picture: many pixels neither white nor black.
    let coloured = first
        .chunks(3)
        .filter(|p| p.len() == 3 && !(p[0] == p[1] && p[1] == p[2]))
        .count();
    assert!(coloured > 1000, "{coloured} coloured pixels");
    let gif = std::fs::read(&movie).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");

    // An instant outside the run, and a file that is not a run: exit 2, one line.
    let late = slosh()
        .arg("render")
        .arg(&file)
        .args(["--at", "9"])
        .output()
        .unwrap();
    assert_eq!(late.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&late.stderr);
    assert!(
        stderr.contains("--at 9") && stderr.contains("span t = 0 to"),
        "{stderr}"
    );
    let not_mcap = dir.join("not.mcap");
    std::fs::write(&not_mcap, "hello").unwrap();
    let bad = slosh().arg("render").arg(&not_mcap).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&bad.stderr).lines().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every shipped scene's output renders (slow tier: `cargo test --release -- --ignored`):
/// 0.1 s of each at twice its spacing, one frame drawn per field.
#[test]
#[ignore = "slow tier: runs every shipped scene"]
fn every_shipped_scene_renders() {
    let dir = std::env::temp_dir().join(format!("slosh-render-all-{}", std::process::id()));
    for (name, _) in slosh_ecs::scene::BUNDLED {
        let scene = slosh_ecs::scene::bundled(name, &[]);
        let file = dir.join(name.replace(".ron", ".mcap"));
        let status = slosh()
            .arg(format!("scenes/{name}"))
            .args(["--duration", "0.1", "--threads", "1"])
            .arg("--set")
            .arg(format!("fluid.spacing={}", 2.0 * scene.fluid.spacing))
            .arg("--set")
            .arg(format!("scheme.time_step={}", 2.0 * scene.scheme.time_step))
            .arg("--out")
            .arg(&file)
            .current_dir(common::root())
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&status.stderr)
        );
        for field in ["pressure", "velocity", "density", "phase"] {
            let out = slosh()
                .arg("render")
                .arg(&file)
                .args(["--field", field, "--width", "400"])
                .arg("--out")
                .arg(dir.join(format!("{name}-{field}")))
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{name} {field}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let written = String::from_utf8_lossy(&out.stdout);
            let (width, ..) = decode(Path::new(written.trim()));
            assert_eq!(width, 400, "{name} {field}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
