//! A tank at rest stays at rest with the hydrostatic pressure p = ρ₀ g (D − z).

use slosh_ecs::math::wide;
use slosh_ecs::prelude::*;

mod common;

/// Runs the tank at rest for 2 s; returns (max spurious speed / √(gD) after 0.5 s, relative
/// L2 pressure error of the interior, mean bottom-row pressure / ρ₀g(D − z)).
fn hydrostatic(surface_pressure: &str) -> (f64, f64, f64) {
    common::on_one_worker(|| hydrostatic_in_pool(surface_pressure))
}

fn hydrostatic_in_pool(surface_pressure: &str) -> (f64, f64, f64) {
    let setting = format!(
        "scheme.free_surface=Some((neighbour_threshold: 31, pressure: {surface_pressure}))"
    );
    let scene = common::scene(
        "hydrostatic.ron",
        &["fluid.spacing=0.02", "scheme.time_step=3e-4", &setting],
    );
    let depth: f64 = 0.30;
    let g: f64 = 9.81;
    let mut sim = Simulation::from_scene(&scene);
    let n0 = sim.particle_count();
    let mut max_speed: f64 = 0.0;
    common::run_until(&mut sim, 2.0, |sim| {
        if sim.clock().time > 0.5 {
            let s = sim.world.resource::<ParticleStore>();
            max_speed = max_speed.max(slosh_ecs::validation::measure::max_speed(s));
        }
    });
    assert_eq!(sim.particle_count(), n0);
    let speed_scale = (g * depth).sqrt();

    // Pressure profile: relative L2 error against ρ₀ g (D − z), from the components.
    let mut query = sim.world.query::<(&Position, &Pressure, &Phase)>();
    let (mut err2, mut ref2) = (0.0, 0.0);
    let mut bottom = Vec::new();
    for (pos, p, phase) in query.iter(&sim.world) {
        let (z, p) = (pos.0.y, wide(p.0));
        if *phase == Phase::Interior {
            let exact = 1000.0 * g * (depth - z);
            err2 += (p - exact).powi(2);
            ref2 += exact * exact;
            if z < 0.02 {
                bottom.push(p / exact);
            }
        }
    }
    let l2 = (err2 / ref2).sqrt();
    let bottom_mean = bottom.iter().sum::<f64>() / bottom.len() as f64;
    eprintln!(
        "{surface_pressure}: spurious speed {:.2e} √(gD), L2 pressure error {l2:.4}, bottom {bottom_mean:.4}",
        max_speed / speed_scale
    );
    (max_speed / speed_scale, l2, bottom_mean)
}

#[test]
fn hydrostatic_tank_stays_at_rest_with_the_equation_of_state_on_the_surface() {
    let (speed, l2, bottom) = hydrostatic("EquationOfState");
    // Measured at Δx = 0.02 m: 7.8e-4 √(gD), 1.6 %, 0.967.
    assert!(speed < 2e-3, "spurious speed {speed:.2e} √(gD)");
    assert!(l2 < 0.03, "relative L2 pressure error {l2}");
    assert!(
        (bottom - 1.0).abs() < 0.05,
        "bottom pressure ratio {bottom}"
    );
}

#[test]
fn hydrostatic_tank_with_the_papers_zero_surface_pressure() {
    // The zero-pressure condition compacts the top layer and makes it flip (see
    // systems/free_surface.rs); the tank still holds its hydrostatic pressure.
    let (speed, l2, bottom) = hydrostatic("Zero");
    // Measured at Δx = 0.02 m: 3.5e-2 √(gD), 4.4 %, 0.987.
    assert!(speed < 0.06, "spurious speed {speed:.2e} √(gD)");
    assert!(l2 < 0.06, "relative L2 pressure error {l2}");
    assert!(
        (bottom - 1.0).abs() < 0.05,
        "bottom pressure ratio {bottom}"
    );
}
