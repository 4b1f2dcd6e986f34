//! Rigid tank motion and the loads on the walls, against exact answers: a tank tilted at
//! rest (hydrostatics in the turned frame, the surface level in the world), heave below the
//! parametric threshold (the surface stays flat, the bottom carries m(g + z̈)), a full tank
//! surging (its walls push it with m·a), a full tank in steady rotation (the centrifugal
//! pressure ρΩ²r²/2), and the momentum balance of the loads to round-off.

mod common;

use slosh_ecs::particles::{ParticleStore, Phase};
use slosh_ecs::prelude::*;
use slosh_ecs::scene;
use slosh_ecs::systems::pressure_sensors::Sensors;
use slosh_ecs::systems::wall_loads::WallLoads;

/// A scene from RON text (the loader's checks included); `{motion}` and `{extra}` filled in.
fn tank_scene(length: f64, height: f64, depth: f64, motion: &str, extra: &str) -> Scene {
    let text = format!(
        "Scene(
            tank: (length: {length}, height: {height}),
            fluid: (spacing: 0.01, body: Layer(depth: {depth})),
            motion: Some(Rigid({motion})),
            scheme: (
                time_step: 1.5e-4,
                viscosity: Some((alpha: 0.06, theta: 0.05)),
                {extra}
            ),
            loads: true,
            sensors: [
                (name: \"bottom\", wall: Bottom, position: 0.0),
                (name: \"left\", wall: Left, position: {half}),
            ],
            end_time: 10.0,
        )",
        half = 0.5 * height,
    );
    scene::load_str(&text, "test scene", &[])
        .unwrap_or_else(|e| panic!("{e}"))
        .scene
}

/// The latest pressure of the scene's sensor `index` (0: bottom centre, 1: left wall).
fn sensor(sim: &Simulation, index: usize) -> f64 {
    let sensors = sim.world.resource::<Sensors>();
    match sim
        .world
        .resource::<ProbeTopics>()
        .get(sensors.0[index].topic, 0)
    {
        ProbeValue::Number(p) => p,
        other => panic!("pressure is a number, got {other:?}"),
    }
}

/// The fluid's mass (initialises the simulation: the store is filled at the first gather).
fn total_mass(sim: &mut Simulation) -> f64 {
    sim.initialise().unwrap_or_else(|d| panic!("{d}"));
    sim.world
        .resource::<ParticleStore>()
        .mass
        .iter()
        .map(|&m| wide(m))
        .sum()
}

/// The acceleration of a harmonic a sin ωt at the midpoint of the step just taken, where
/// the corrector's evaluation took the loads; `None` in the first 0.2 s (the start-up).
fn settled_accel(sim: &Simulation, amplitude: f64, omega: f64) -> Option<f64> {
    let t = sim.clock().time;
    let mid = t - 0.5 * sim.clock().dt;
    (t >= 0.2).then(|| -amplitude * omega * omega * (omega * mid).sin())
}

#[test]
fn a_tank_tilted_at_rest_holds_its_fluid_still_with_the_surface_level_in_the_world() {
    let theta: f64 = 0.1;
    let scene = tank_scene(
        0.6,
        0.4,
        0.15,
        &format!("roll: Some(Constant({theta}))"),
        "free_surface: Some((neighbour_threshold: 31)), density_correction: Some(Shepard(every: 30)),",
    );
    let mut sim = Simulation::from_scene(&scene);
    let (g, rho0, depth) = (9.81, 1000.0, 0.15);
    let mass = total_mass(&mut sim);
    let mut samples = Vec::new();
    common::on_one_worker(|| {
        common::run_until(&mut sim, 0.6, |sim| {
            if sim.clock().time > 0.2 {
                let loads = *sim.world.resource::<WallLoads>();
                samples.push((loads, sensor(sim, 0)));
            }
        })
    });
    let n = samples.len() as f64;
    let mean = |f: &dyn Fn(&(WallLoads, f64)) -> f64| samples.iter().map(f).sum::<f64>() / n;
    // The fluid's weight, straight down in the world; in tank axes (−sin θ, −cos θ).
    let weight = mass * g;
    let (fxw, fzw) = (mean(&|s| s.0.force_world.x), mean(&|s| s.0.force_world.y));
    assert!(fxw.abs() < 0.01 * weight, "world horizontal load {fxw} N/m");
    assert!(
        (fzw + weight).abs() < 0.01 * weight,
        "world vertical load {fzw} against −{weight}"
    );
    let fx = mean(&|s| s.0.force.x);
    assert!(
        (fx + weight * theta.sin()).abs() < 0.02 * weight * theta.sin() + 0.002 * weight,
        "tank-axis load {fx} against {}",
        -weight * theta.sin()
    );
    // At the bottom's centre the world depth is D cos θ.
    let p = mean(&|s| s.1);
    let exact = rho0 * g * depth * theta.cos();
    assert!(
        (p - exact).abs() < 0.02 * exact,
        "bottom sensor {p} Pa against {exact}"
    );
    // Still, and level in the world: the surface particles' world heights fit a line of
    // slope ≈ 0 (the tank's own axes see a slope of −tan θ = −0.1).
    let kin = *sim.world.resource::<TankKinematics>();
    let store = sim.world.resource::<ParticleStore>();
    let fastest = store
        .vel
        .iter()
        .map(|v| wide2(*v).length())
        .fold(0.0, f64::max);
    assert!(
        fastest < 0.03,
        "fastest particle {fastest} m/s in a tank at rest"
    );
    // The top particle of each column of width Δx, away from the walls (the free-surface
    // flags of the paper's scheme fade in a still tank without shifting: the surface layer
    // settles past the neighbour-count threshold).
    let mut tops = [f64::MIN; 50];
    for p in &store.pos {
        let column = ((p.x + 0.25) / 0.01).floor();
        if (0.0..50.0).contains(&column) {
            tops[column as usize] = tops[column as usize].max(p.y);
        }
    }
    let surface: Vec<_> = tops
        .iter()
        .enumerate()
        .map(|(k, &z)| kin.to_world(Point::new(-0.245 + 0.01 * k as f64, z)))
        .collect();
    let (mx, mz) = surface
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.x, b + p.y));
    let (mx, mz) = (mx / surface.len() as f64, mz / surface.len() as f64);
    let (sxz, sxx) = surface.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.x - mx) * (p.y - mz), b + (p.x - mx).powi(2))
    });
    let slope = sxz / sxx;
    assert!(slope.abs() < 0.02, "world surface slope {slope}");
}

#[test]
fn heave_below_the_parametric_threshold_keeps_the_surface_flat_and_loads_the_bottom_with_m_g_plus_a()
 {
    let (amplitude, omega): (f64, f64) = (0.005, 6.0);
    let scene = tank_scene(
        0.6,
        0.4,
        0.15,
        &format!("heave: Some(Harmonic(amplitude: {amplitude}, frequency: {omega}))"),
        "free_surface: Some((neighbour_threshold: 31)), density_correction: Some(Shepard(every: 30)),",
    );
    let mut sim = Simulation::from_scene(&scene);
    let mass = total_mass(&mut sim);
    let (mut fit, mut norm, mut worst_surface) = (0.0, 0.0, 0.0f64);
    common::on_one_worker(|| {
        common::run_until(&mut sim, 1.5, |sim| {
            let Some(accel) = settled_accel(sim, amplitude, omega) else {
                return;
            };
            let fz = sim.world.resource::<WallLoads>().force.y;
            fit += (-fz / mass - 9.81) * accel;
            norm += accel * accel;
            let store = sim.world.resource::<ParticleStore>();
            let heights: Vec<f64> = store
                .pos
                .iter()
                .zip(&store.phase)
                .filter(|(p, phase)| **phase == Phase::FreeSurface && p.y > 0.1)
                .map(|(p, _)| p.y)
                .collect();
            let (lo, hi) = heights
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &z| (a.min(z), b.max(z)));
            worst_surface = worst_surface.max(hi - lo);
        })
    });
    // The bottom load is −m(g + z̈) plus the fluid's own acoustic ringing (1.5 % of the
    // weight, standard deviation, with the paper's scheme), which is not correlated with z̈:
    // the least-squares factor of z̈ in the load is 1 (1.07 measured).
    let factor = fit / norm;
    assert!(
        (factor - 1.0).abs() < 0.1,
        "the load follows m·z̈ with the factor {factor}"
    );
    // The surface particles stay within one spacing of one another.
    assert!(worst_surface < 0.0125, "surface spread {worst_surface} m");
}

#[test]
fn a_full_tank_surging_is_pushed_by_its_walls_with_m_times_a() {
    let (amplitude, omega): (f64, f64) = (0.1, 3.0);
    let scene = tank_scene(
        0.4,
        0.2,
        0.2,
        &format!("surge: Some(Harmonic(amplitude: {amplitude}, frequency: {omega}))"),
        "",
    );
    let mut sim = Simulation::from_scene(&scene);
    let mass = total_mass(&mut sim);
    let peak = mass * amplitude * omega * omega;
    let mut worst = 0.0f64;
    common::on_one_worker(|| {
        common::run_until(&mut sim, 1.0, |sim| {
            let Some(accel) = settled_accel(sim, amplitude, omega) else {
                return;
            };
            let fx = sim.world.resource::<WallLoads>().force.x;
            // The fluid's load on the tank is −m·a: the tank drags the fluid along.
            worst = worst.max((fx + mass * accel).abs());
        })
    });
    assert!(
        worst < 0.05 * peak,
        "load off −m·a by {worst} of {peak} N/m"
    );
}

#[test]
fn a_full_tank_in_steady_rotation_holds_the_centrifugal_pressure() {
    // θ = Ωt from a table with linear interpolation: θ̇ = Ω exactly, θ̈ = 0.
    let omega = 4.0;
    let dir = common::temp_dir("steady_rotation");
    let table = dir.join("spin.csv");
    std::fs::write(&table, format!("time,angle\n0,0\n10,{}\n", 10.0 * omega)).unwrap();
    let scene = tank_scene(
        0.6,
        0.3,
        0.3,
        &format!(
            "pivot: (0.0, 0.15), roll: Some(Table(file: {:?}, interpolation: Linear))",
            table.display().to_string()
        ),
        "density_correction: Some(Shepard(every: 30)),",
    );
    let mut sim = Simulation::from_scene(&scene);
    let (rho0, g) = (1000.0, 9.81);
    let (left, bottom) = (Point::new(-0.3, 0.15), Point::new(0.0, 0.0));
    let mut excess = Vec::new();
    common::on_one_worker(|| {
        common::run_until(&mut sim, 1.6, |sim| {
            if sim.clock().time < 0.4 {
                return;
            }
            // The hydrostatic part, ρ g (z_bottom − z_left) in the world, taken off.
            let kin = *sim.world.resource::<TankKinematics>();
            let gravity = rho0 * g * (kin.to_world(bottom).y - kin.to_world(left).y);
            excess.push(sensor(sim, 1) - sensor(sim, 0) - gravity);
        })
    });
    let measured = excess.iter().sum::<f64>() / excess.len() as f64;
    // ρΩ²(r_left² − r_bottom²)/2 about the tank's centre.
    let exact = 0.5 * rho0 * omega * omega * (0.3f64.powi(2) - 0.15f64.powi(2));
    assert!(
        (measured - exact).abs() < 0.1 * exact,
        "centrifugal pressure difference {measured} Pa against {exact}"
    );
    let store = sim.world.resource::<ParticleStore>();
    let fastest = store
        .vel
        .iter()
        .map(|v| wide2(*v).length())
        .fold(0.0, f64::max);
    assert!(
        fastest < 0.05 * omega * 0.33,
        "fastest particle in the tank frame {fastest} m/s: the fluid no longer turns rigidly"
    );
}

#[test]
fn the_loads_close_the_fluids_momentum_balance_to_round_off() {
    // No correction after the corrector (no VXSPH, shifting or filter): the step's change
    // of the fluid's momentum is the body force's and minus the loads' to round-off, with
    // the paper's pair terms and with the Riemann solver's.
    for scheme in [
        "",
        "riemann_solver: Some((limiter: 3.0, surface_pairs: Dissipate)),",
    ] {
        momentum_balance_closes(tank_scene(
            0.6,
            0.4,
            0.15,
            "surge: Some(Harmonic(amplitude: 0.05, frequency: 5.0))",
            scheme,
        ));
    }
}

/// Steps `scene` 300 times, checking each step's momentum balance against the loads.
fn momentum_balance_closes(scene: Scene) {
    let mut sim = Simulation::from_scene(&scene);
    let momentum = |sim: &Simulation| {
        let store = sim.world.resource::<ParticleStore>();
        store
            .vel
            .iter()
            .zip(&store.mass)
            .fold(glam::DVec2::ZERO, |acc, (v, m)| acc + wide2(*v) * wide(*m))
    };
    let mass = total_mass(&mut sim);
    for _ in 0..300 {
        let before = momentum(&sim);
        sim.step().unwrap();
        let dt = sim.clock().dt;
        let mid = sim.clock().time - 0.5 * dt;
        let f = glam::DVec2::new(0.05 * 25.0 * (5.0 * mid).sin(), -9.81);
        let loads = sim.world.resource::<WallLoads>().force;
        let residual = (momentum(&sim) - before) / dt - (mass * f - loads);
        assert!(
            residual.length() < 1e-8 * mass * 9.81,
            "step {}: momentum balance off by {residual}",
            sim.clock().step
        );
    }
}
