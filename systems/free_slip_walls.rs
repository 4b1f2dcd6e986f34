//! Free-slip walls by mirror ghost particles (the paper's boundary condition).
//!
//! Every fluid particle closer to a wall than the support radius (plus half the grid skin)
//! gets a mirror image across that wall, and a corner image across both walls near a corner.
//! A ghost carries its source's density, mass and pressure; its velocity is mirrored (normal
//! component reversed, tangential kept), which makes the wall free-slip and impermeable. The
//! ghosts are decided in a dense buffer whenever the neighbour grid is rebuilt, binned into
//! it, and refreshed from their sources before each use.
//!
//! Ghost pressure (the paper is silent): with [`WallPressure::BodyForce`] (the default) a
//! ghost's pressure is its source's plus ρ f·(r_ghost − r_source), f the body force at the
//! source ([`TankKinematics::body_force_at`]: (−ẍ_T, −g) for a swaying tank), where
//! that term is positive, so the pressure field continues linearly into the walls the body
//! force presses the fluid onto, with the gradient ∂p/∂n = ρ f·n the momentum equation
//! demands there (at the roof and a trailing wall the ghost keeps its source's pressure,
//! which never pulls fluid onto the wall) (as for the fixed ghosts of Marrone et al. 2011 and the
//! wall pressure of Adami et al. 2012). Plain mirroring ([`WallPressure::Mirror`], as in
//! Colagrossi & Landrini 2003) makes ∂p/∂n = 0 at the wall: the layer next to the bottom is
//! then under-supported, sinks towards the wall where the quintic kernel's gradient (which
//! vanishes at r = 0) stops repelling it, and particles leak through the bottom of a tank at
//! rest within about a second.
//!
//! The ghosts push a particle off a wall through pressure, and free-surface particles
//! running up a wall have (nearly) none, so one can still reach the wall in a violent
//! run-up. A particle found outside after the corrector is reflected back specularly
//! (position mirrored, normal velocity reversed), which is the free-slip contact law; the
//! count of reflections is in [`WallContacts`] and in `/stats`.

use crate::fluid::Fluid;
use crate::neighbours::NeighbourGrid;
use crate::particles::{GhostParticles, ParticleStore};
use crate::prelude::*;
use crate::scene::{Form, SceneBlock, Section};
use crate::tank::Mirror;

/// Mirror ghosts across the bottom, side walls and roof.
pub struct FreeSlipWallsPlugin {
    /// How a ghost's pressure follows from its source's.
    pub pressure: WallPressure,
}

/// Pressure of a wall ghost, `scheme.wall_pressure` (the paper leaves it open; see the
/// module doc); also the rule's resource.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
pub enum WallPressure {
    /// The source's pressure plus ρ f·(r_ghost − r_source) where positive: ∂p/∂n = ρ f·n at
    /// the walls the body force presses the fluid onto.
    #[default]
    BodyForce,
    /// The source's pressure: ∂p/∂n = 0 at the wall.
    Mirror,
}

impl SceneBlock for WallPressure {
    const NAME: &'static str = "wall_pressure";
    const SECTION: Section = Section::Scheme;
    const FORM: Form = Form::Plain;
}

impl Plugin for FreeSlipWallsPlugin {
    fn build(&self, sim: &mut Simulation) {
        sim.insert_resource(self.pressure);
        sim.add_systems(NeighbourSearch, build_ghosts.in_set(SearchSet::Ghosts));
        sim.add_systems(
            Step,
            (reflect_at_walls, mirror_ghosts)
                .chain()
                .in_set(StepSet::Boundary),
        );
        sim.add_systems(Evaluation, mirror_ghosts.in_set(EvalSet::Ghosts));
    }
}

/// Reflects particles that crossed a wall during the step back inside.
pub fn reflect_at_walls(
    mut store: ResMut<ParticleStore>,
    tank: Res<Tank>,
    mut contacts: ResMut<WallContacts>,
) {
    let ParticleStore { pos, vel, .. } = &mut *store;
    for (p, v) in pos.iter_mut().zip(vel.iter_mut()) {
        if !tank.contains(*p) && reflect_inside(&tank, p, v) {
            contacts.total += 1;
        }
    }
}

/// Scratch of the ghost build, kept between steps.
#[derive(Default)]
pub struct GhostScratch {
    images: Vec<(u32, Mirror)>,
    cells: Vec<u32>,
    slots: Vec<u32>,
    cursor: Vec<u32>,
}

/// Decides the ghosts and sorts them into the grid cells, when the grid was rebuilt: the
/// ghost set holds until the next rebuild (every particle within support + skin/2 of a wall
/// at the build has its images, and none moves more than skin/2 before the next), and the
/// images follow their sources through [`mirror_ghosts`].
pub fn build_ghosts(
    store: Res<ParticleStore>,
    mut ghosts: ResMut<GhostParticles>,
    mut grid: ResMut<NeighbourGrid>,
    tank: Res<Tank>,
    mut scratch: Local<GhostScratch>,
) {
    if !grid.rebuilt {
        return;
    }
    let scratch = &mut *scratch;
    let reach = grid.support + 0.5 * grid.skin;
    scratch.images.clear();
    for (k, &p) in store.pos.iter().enumerate() {
        tank.for_each_mirror(p, reach, |m| scratch.images.push((k as u32, m)));
    }
    let count = scratch.images.len();
    scratch.cells.clear();
    scratch.cells.extend(
        scratch
            .images
            .iter()
            .map(|&(k, m)| grid.cell_of(m.position(store.pos[k as usize])) as u32),
    );
    scratch.slots.resize(count, 0);
    scratch.cursor.resize(grid.cell_count(), 0);
    NeighbourGrid::counting_sort(
        &scratch.cells,
        &mut grid.ghost_start,
        &mut scratch.cursor,
        &mut scratch.slots,
    );
    ghosts.resize(count);
    for (g, &(source, mirror)) in scratch.images.iter().enumerate() {
        let d = scratch.slots[g] as usize;
        ghosts.source[d] = source;
        ghosts.mirror[d] = mirror;
    }
    mirror_from(&mut ghosts, &store, None);
}

/// Refreshes every ghost from its source particle's current state.
pub fn mirror_ghosts(
    store: Res<ParticleStore>,
    mut ghosts: ResMut<GhostParticles>,
    rule: Res<WallPressure>,
    fluid: Res<Fluid>,
    tank: Res<TankKinematics>,
) {
    let body_force = match *rule {
        WallPressure::BodyForce => Some((&*tank, fluid.gravity)),
        WallPressure::Mirror => None,
    };
    mirror_from(&mut ghosts, &store, body_force);
}

/// Specular reflection of a particle that has crossed a wall within the last step: its
/// position is mirrored back inside and its normal velocity reversed, the free-slip wall's
/// contact law. Returns true if the particle was outside.
pub fn reflect_inside(tank: &Tank, p: &mut Point, v: &mut Vec2) -> bool {
    let mut crossed = false;
    for (wall, below) in [(wide(tank.left()), true), (wide(tank.right()), false)] {
        if (below && p.x < wall) || (!below && p.x > wall) {
            p.x = 2.0 * wall - p.x;
            v.x = -v.x;
            crossed = true;
        }
    }
    for (wall, below) in [(0.0, true), (wide(tank.height), false)] {
        if (below && p.y < wall) || (!below && p.y > wall) {
            p.y = 2.0 * wall - p.y;
            v.y = -v.y;
            crossed = true;
        }
    }
    crossed
}

/// The image of a velocity across the wall(s) of `mirror` under the free-slip condition:
/// the component normal to each wall changes sign, the tangential one is kept (the wall is
/// impermeable and exerts no shear).
#[inline]
pub fn free_slip_velocity(mirror: Mirror, v: Vec2) -> Vec2 {
    Vec2::new(
        if mirror.across_x.is_some() { -v.x } else { v.x },
        if mirror.across_z.is_some() { -v.y } else { v.y },
    )
}

/// Refreshes every ghost from its source: mirrored position, free-slip velocity, copied
/// density, mass and sound speed. The pressure is the source's, plus ρ f·(r_ghost − r_source)
/// when the tank's motion and gravity are given (f the body force per unit mass at the
/// source, [`TankKinematics::body_force_at`]) and that term is positive: the wall-normal
/// gradient ∂p/∂n = ρ f·n that the momentum equation requires at a wall at rest in the
/// tank frame, where the body force presses the fluid onto the wall. Where it pulls the
/// fluid off a wall (the roof under gravity, the trailing wall of an accelerating tank) the
/// ghost keeps the source's pressure: a lower ghost pressure would draw surface particles,
/// whose own pressure is zero, onto the wall.
pub fn mirror_from(
    ghosts: &mut GhostParticles,
    store: &ParticleStore,
    body_force: Option<(&TankKinematics, Real)>,
) {
    let field = body_force.map(|(tank, g)| tank.body_force_field(g));
    for g in 0..ghosts.source.len() {
        let s = ghosts.source[g] as usize;
        let m = ghosts.mirror[g];
        let pos = m.position(store.pos[s]);
        ghosts.pos[g] = pos;
        ghosts.vel[g] = free_slip_velocity(m, store.vel[s]);
        ghosts.rho[g] = store.rho[s];
        ghosts.mass[g] = store.mass[s];
        let (rho, p) = (store.rho[s], store.pressure[s]);
        let p = match &field {
            Some(field) => {
                let f = field.at(store.pos[s], store.vel[s]);
                p + (rho * f.dot(narrow2(pos - store.pos[s]))).max(0.0)
            }
            None => p,
        };
        ghosts.pressure[g] = p;
        ghosts.sound_speed[g] = store.sound_speed[s];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::test_cloud::{self, Snapshot, in_first_evaluation};
    use crate::tank::Mirror;

    /// The ghosts as the first evaluation mirrors them, on a displaced, moving, uneven
    /// cloud in a tank at rest, under `rule`.
    fn ghosts(rule: &str) -> (Snapshot, Fluid, Tank) {
        let scene = test_cloud::scene(&[&format!("scheme.wall_pressure={rule}")]);
        let mut sim = Simulation::from_scene(&scene);
        test_cloud::perturb(&mut sim, 0.2, 0.3, 0.5);
        let (mut snapshots, sim) = test_cloud::first_step(sim, |sim| {
            sim.add_systems(
                Evaluation,
                in_first_evaluation::<0>
                    .after(mirror_ghosts)
                    .in_set(EvalSet::Ghosts),
            );
        });
        let (fluid, tank) = (
            *sim.world.resource::<Fluid>(),
            *sim.world.resource::<Tank>(),
        );
        (snapshots.remove(0), fluid, tank)
    }

    #[test]
    fn a_ghost_is_its_source_mirrored_with_the_pressure_of_its_rule() {
        for rule in ["BodyForce", "Mirror"] {
            let (s, fluid, _) = ghosts(rule);
            assert!(s.ghosts.pos.len() > 20, "{} ghosts", s.ghosts.pos.len());
            let mut raised = 0;
            for g in 0..s.ghosts.pos.len() {
                let (k, m) = (s.ghosts.source[g] as usize, s.ghosts.mirror[g]);
                let (p, v) = (s.store.pos[k], s.store.vel[k]);
                // Across a wall at w, x ↦ 2w − x; free slip: the normal component of the
                // velocity reverses, the tangential one stays.
                let (x, vx) = m
                    .across_x
                    .map_or((p.x, v.x), |w| (2.0 * wide(w) - p.x, -v.x));
                let (z, vz) = m
                    .across_z
                    .map_or((p.y, v.y), |w| (2.0 * wide(w) - p.y, -v.y));
                assert!(m.across_x.is_some() || m.across_z.is_some(), "ghost {g}");
                assert_eq!(s.ghosts.pos[g], Point::new(x, z), "ghost {g}");
                assert_eq!(s.ghosts.vel[g], Vec2::new(vx, vz), "ghost {g}");
                let same = [
                    (s.ghosts.rho[g], s.store.rho[k]),
                    (s.ghosts.mass[g], s.store.mass[k]),
                    (s.ghosts.sound_speed[g], s.store.sound_speed[k]),
                ];
                assert!(same.iter().all(|(a, b)| a == b), "ghost {g}: {same:?}");
                // The tank is at rest: the body force is gravity alone.
                let lift =
                    s.store.rho[k] * -fluid.gravity * narrow2(s.ghosts.pos[g] - s.store.pos[k]).y;
                let expected = match rule {
                    "BodyForce" => s.store.pressure[k] + lift.max(0.0),
                    _ => s.store.pressure[k],
                };
                let p = s.ghosts.pressure[g];
                assert!(
                    (p - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                    "{rule} ghost {g}: {p} against {expected}"
                );
                raised += usize::from(p > s.store.pressure[k]);
            }
            // Under the bottom the rule raises the pressure; mirroring never does.
            assert_eq!(raised > 0, rule == "BodyForce", "{rule}: {raised} raised");
        }
    }

    #[test]
    fn every_image_within_reach_of_the_fluid_has_its_ghost() {
        let (s, fluid, tank) = ghosts("BodyForce");
        let support = wide(fluid.kernel.support());
        let walls_x = [None, Some(tank.left()), Some(tank.right())];
        let walls_z = [None, Some(0.0), Some(tank.height)];
        let mut needed = 0;
        for k in 0..s.store.pos.len() {
            for across_x in walls_x {
                for across_z in walls_z {
                    let mirror = Mirror { across_x, across_z };
                    if mirror == Mirror::default() {
                        continue;
                    }
                    let image = mirror.position(s.store.pos[k]);
                    if !s.store.pos.iter().any(|p| (*p - image).length() < support) {
                        continue;
                    }
                    needed += 1;
                    let found = (0..s.ghosts.pos.len())
                        .any(|g| s.ghosts.source[g] as usize == k && s.ghosts.mirror[g] == mirror);
                    assert!(
                        found,
                        "particle {k} at {}: no ghost across {mirror:?}",
                        s.store.pos[k]
                    );
                }
            }
        }
        // Bottom, both side walls and both bottom corners.
        assert!(needed > 40, "{needed} images needed");
    }
}
