//! A rolling tank's run as a user sees it: `/tf` turns the tank by the roll angle (a
//! quaternion about the axis normal to the plane), the sensors and the loads are logged on
//! `/sensors/<name>` and `/loads` at every step when the scene asks, and `export` turns them
//! into CSV.

mod common;

use foxglove::messages::FrameTransform;
use prost::Message as _;

use common::slosh as run;

#[test]
fn a_rolling_run_logs_the_turned_frame_the_sensors_and_the_loads() {
    let dir = common::temp_dir("motion_output");
    let scene = dir.join("roll.ron");
    std::fs::write(
        &scene,
        r#"Scene(
    tank: (length: 1.0, height: 0.6),
    fluid: (spacing: 0.025, body: Layer(depth: 0.2)),
    motion: Some(Rigid(
        pivot: (0.0, 0.0),
        surge: Some(Harmonic(amplitude: 0.01, frequency: 3.0)),
        roll: Some(Harmonic(amplitude: 0.05, frequency: 4.0)),
    )),
    scheme: (time_step: 2.5e-4, viscosity: Some((alpha: 0.06, theta: 0.05))),
    sensors: [(name: "s1", wall: Left, position: 0.1, diameter: 0.02)],
    loads: true,
    output: (rate: 20.0, load_rate: EveryStep),
    end_time: 0.3,
)"#,
    )
    .unwrap();
    let file = dir.join("roll.mcap");
    let (code, _, stderr) = run(&[
        scene.to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let bytes = std::fs::read(&file).unwrap();
    let (mut tf, mut sensor, mut loads) = (0, 0, 0);
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let m = message.unwrap();
        let t = m.log_time as f64 * 1e-9;
        match m.channel.topic.as_str() {
            "/tf" => {
                let frame = FrameTransform::decode(&m.data[..]).unwrap();
                let (r, x) = (frame.rotation.unwrap(), frame.translation.unwrap());
                let theta = 0.05 * (4.0 * t).sin();
                assert!(
                    (r.z - (0.5 * theta).sin()).abs() < 1e-9
                        && (r.w - (0.5 * theta).cos()).abs() < 1e-9
                        && r.x == 0.0
                        && r.y == 0.0,
                    "t = {t}: rotation {r:?} for θ = {theta}"
                );
                // The tank's origin (the bottom's centre, the pivot) surges by A sin 3t.
                assert!((x.x - 0.01 * (3.0 * t).sin()).abs() < 1e-9 && x.y == 0.0);
                tf += 1;
            }
            "/sensors/s1" => {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                let p = v["pressure"].as_f64().unwrap();
                // 10 cm under the surface: about ρ g · 0.1 m.
                assert!(p > 500.0 && p < 1500.0, "t = {t}: {p} Pa");
                assert_eq!(v["wetted"].as_f64(), Some(1.0));
                sensor += 1;
            }
            "/loads" => {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                for field in [
                    "fx", "fz", "fx_world", "fz_world", "moment", "left", "right", "bottom", "roof",
                ] {
                    assert!(v[field].as_f64().unwrap().is_finite(), "{field}: {v}");
                }
                // The bottom carries about the fluid's weight, 1000 · 9.81 · 0.2 · 1.0 N/m.
                let bottom = v["bottom"].as_f64().unwrap();
                assert!(
                    (bottom - 1962.0).abs() < 0.1 * 1962.0,
                    "t = {t}: bottom {bottom}"
                );
                loads += 1;
            }
            _ => {}
        }
    }
    // 0.3 s at 20 Hz: 7 frames; 1200 steps and t = 0 for the per-step topics.
    assert_eq!((tf, sensor, loads), (7, 1201, 1201));
    let (code, csv, stderr) = run(&[
        "export",
        file.to_str().unwrap(),
        "--topic",
        "/loads",
        "--csv",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let header = csv.lines().next().unwrap();
    for field in ["fx", "fz", "moment", "time"] {
        assert!(header.split(',').any(|h| h == field), "{header}");
    }
    assert_eq!(csv.lines().count(), 1202);
}
