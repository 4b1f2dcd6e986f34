//! Resources are entities in bevy_ecs, each stored in a sparse set indexed by entity, so a
//! resource whose entity comes after a million particles costs 4 MB. The core keeps low
//! entity indices free for the resources and schedules added after the particles are
//! spawned (by itself, by the plugins, by a user's own systems).

use slosh_ecs::particles::ParticleId;
use slosh_ecs::prelude::*;
use slosh_ecs::simulation::RESOURCE_INDICES;

mod common;

/// A user's resource, added after the scene's plugins.
#[derive(Resource)]
struct UserResource;

#[test]
fn resources_added_after_the_particles_take_entity_indices_below_theirs() {
    let mut sim = Simulation::from_scene(&common::scene("case1.ron", &[]));
    sim.insert_resource(UserResource);
    sim.run_steps(1).unwrap();
    let lowest_particle = sim
        .world
        .query_filtered::<Entity, With<ParticleId>>()
        .iter(&sim.world)
        .map(|e| e.index_u32())
        .min()
        .unwrap();
    assert!(lowest_particle < RESOURCE_INDICES as u32 + 64);
    let resources: Vec<u32> = sim
        .world
        .resource_entities()
        .iter()
        .map(|(_, e)| e.index_u32())
        .collect();
    assert!(resources.len() > 20, "{} resources", resources.len());
    let user = sim.world.resource_entity::<UserResource>().unwrap();
    assert!(user.index_u32() < lowest_particle);
    assert!(
        resources.iter().all(|&r| r < lowest_particle),
        "resource entity indices {resources:?}, particles from {lowest_particle}"
    );
}
