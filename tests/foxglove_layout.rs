//! The shipped Foxglove layout is valid JSON, every panel it places is configured, and it
//! shows the contract topics: particles coloured by pressure (turbo), the walls, every probe
//! elevation of the paper scenes, the tank displacement, the statistics, the SPHERIC scene's
//! wall sensor and the loads.

use serde_json::Value;
use slosh_ecs::systems::elevation_probe::Probes;
use slosh_ecs::systems::pressure_sensors::SensorSpecs;

mod common;

fn panel_ids(node: &Value, out: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(o) => {
            for key in ["first", "second"] {
                if let Some(child) = o.get(key) {
                    panel_ids(child, out);
                }
            }
        }
        _ => panic!("unexpected layout node {node}"),
    }
}

#[test]
fn the_layout_shows_the_contract_topics() {
    let text = std::fs::read_to_string(common::root().join("docs/foxglove-layout.json")).unwrap();
    let layout: Value = serde_json::from_str(&text).unwrap();
    let configs = layout["configById"].as_object().unwrap();
    let mut ids = Vec::new();
    panel_ids(&layout["layout"], &mut ids);
    for id in &ids {
        assert!(configs.contains_key(id), "panel {id} has no config");
    }
    let three_d = &configs["3D!tank"];
    assert_eq!(three_d["cameraState"]["perspective"], false, "2D view");
    let particles = &three_d["topics"]["/particles"];
    assert_eq!(particles["colorField"], "pressure");
    assert_eq!(particles["colorMap"], "turbo");
    assert_eq!(three_d["topics"]["/tank/walls"]["visible"], true);
    let plotted: Vec<&str> = configs
        .values()
        .filter_map(|c| c["paths"].as_array())
        .flatten()
        .filter_map(|p| p["value"].as_str())
        .collect();
    assert!(plotted.contains(&"/tf.translation.x"));
    assert!(plotted.iter().any(|p| p.starts_with("/stats.")));
    assert!(plotted.iter().any(|p| p.starts_with("/loads.")));
    let scene = common::scene("spheric10_lateral.ron", &[]);
    for sensor in &scene.get::<SensorSpecs>().expect("sensors").0 {
        let path = format!("/sensors/{}.pressure", sensor.name);
        assert!(plotted.contains(&path.as_str()), "{path} not plotted");
    }
    for scene in [
        "case1.ron",
        "case2.ron",
        "free_decay.ron",
        "hydrostatic.ron",
    ] {
        let name = scene;
        let scene = common::scene(name, &[]);
        for probe in &scene.get::<Probes>().expect("probes").0 {
            let path = format!("/probes/{}.elevation", probe.name);
            assert!(
                plotted.contains(&path.as_str()),
                "{name}: {path} not plotted"
            );
        }
    }
}
