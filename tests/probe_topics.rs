//! A user's probe publishes its own MCAP topic through the engine's `ProbeTopics`, with no
//! engine file changed: the topic is declared by a plugin built after the output, and every
//! output frame carries its latest fields.

use slosh_ecs::output::{McapOutputPlugin, RunMetadata, close_output};
use slosh_ecs::prelude::*;

mod common;

/// Counts the free-surface particles in the store.
struct SurfaceCount;

#[derive(Resource)]
struct SurfaceCountTopic(ProbeTopicId);

impl Plugin for SurfaceCount {
    fn build(&self, sim: &mut Simulation) {
        let id = sim.world.resource_mut::<ProbeTopics>().declare(
            "/probes/surface_count",
            "test.SurfaceCount",
            r#"{"type": "object"}"#,
            &[("count", ProbeValue::Count(0))],
        );
        sim.insert_resource(SurfaceCountTopic(id));
        sim.add_systems(Step, count_surface.in_set(StepSet::Probes));
    }
}

fn count_surface(
    store: Res<ParticleStore>,
    topic: Res<SurfaceCountTopic>,
    topics: Res<ProbeTopics>,
) {
    let count = store
        .phase
        .iter()
        .filter(|&&p| p == Phase::FreeSurface)
        .count();
    topics.set(topic.0, 0, ProbeValue::Count(count as u64));
}

#[test]
fn a_user_probe_topic_is_logged_with_every_frame() {
    let scene = common::coarse_case1(&["output.rate=250.0"]);
    let dir = common::temp_dir("probe_topics");
    let file = dir.join("p.mcap");
    let mut sim = Simulation::from_scene(&scene);
    sim.add_plugin(McapOutputPlugin::create(&file, RunMetadata::new()).unwrap());
    sim.add_plugin(SurfaceCount);
    sim.run_steps(40).unwrap();
    close_output(&mut sim.world).unwrap();

    let bytes = std::fs::read(&file).unwrap();
    let json =
        |m: &mcap::Message| -> serde_json::Value { serde_json::from_slice(&m.data).unwrap() };
    let (mut ours, mut stats) = (Vec::new(), Vec::new());
    for m in mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
    {
        match m.channel.topic.as_str() {
            "/probes/surface_count" => {
                let schema = m.channel.schema.as_ref().expect("the topic has a schema");
                assert_eq!(schema.name, "test.SurfaceCount");
                ours.push((m.log_time, json(&m)));
            }
            "/stats" => stats.push((m.log_time, json(&m))),
            _ => {}
        }
    }
    // Outputs at 250 Hz with Δt = 4e-4 s: every 10 steps, t = 0 included.
    assert_eq!(ours.len(), 5, "{ours:?}");
    assert_eq!(ours.len(), stats.len());
    for ((t, msg), (t_stats, stat)) in ours.iter().zip(&stats) {
        assert_eq!(t, t_stats);
        assert!(msg["count"].is_u64(), "{msg}");
        assert_eq!(msg["count"], stat["free_surface_particles"], "{msg} {stat}");
        assert_eq!(msg["time"], stat["time"], "{msg} {stat}");
    }
    assert!(ours.iter().any(|(_, m)| m["count"].as_u64() > Some(0)));
}
