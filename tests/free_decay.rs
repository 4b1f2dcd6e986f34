//! A first-mode free decay oscillates at ω₁ of the paper's Eq. 12.

use slosh_ecs::prelude::*;

mod common;

#[test]
fn free_decay_oscillates_at_the_first_natural_frequency() {
    let scene = common::scene(
        "free_decay.ron",
        &["fluid.spacing=0.025", "scheme.time_step=3.5e-4"],
    );
    let (l, d, g): (f64, f64, f64) = (1.73, 0.30, 9.81);
    let k1 = std::f64::consts::PI / l;
    let omega1 = (g * k1 * (k1 * d).tanh()).sqrt();
    let mut sim = Simulation::from_scene(&scene);
    let (mut t, mut x) = (Vec::new(), Vec::new());
    let mut k = 0;
    common::run_until(&mut sim, 5.0, |sim| {
        if k % 20 == 0 {
            t.push(sim.clock().time);
            x.push(common::centre_of_mass_x(sim));
        }
        k += 1;
    });
    let omega = common::crossing_frequency(&t, &x);
    let error = omega / omega1 - 1.0;
    eprintln!(
        "free decay: ω = {omega:.4} rad/s, ω₁ = {omega1:.4}, error {:.2} %",
        error * 100.0
    );
    assert!(error.abs() < 0.03, "ω = {omega}, ω₁ = {omega1}");
    // The motion decays but does not vanish in two periods.
    let first = x
        .iter()
        .take(x.len() / 4)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let last = x
        .iter()
        .skip(3 * x.len() / 4)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        last < first && last > 0.2 * first,
        "amplitude {first} → {last}"
    );
}
