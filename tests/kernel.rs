//! The quintic kernel against its closed forms (the Tait equation's tests are beside its
//! system, `systems/equation_of_state.rs`).

use slosh_ecs::kernel::QuinticKernel;
use slosh_ecs::math::{Real, Vec2, wide};

#[test]
fn kernel_integrates_to_one_in_2d() {
    for h in [0.0133, 0.05, 1.0] {
        let k = QuinticKernel::new(h);
        // ∫ W dA = ∫ 2π r W(r) dr over [0, 3h], by Simpson's rule, summed in f64 so that
        // only the kernel's own rounding (one ulp of `Real`) enters.
        let n = 3000;
        let dr = wide(k.support()) / n as f64;
        let mut sum = 0.0;
        for i in 0..=n {
            let r = i as f64 * dr;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            sum += w * 2.0 * std::f64::consts::PI * r * wide(k.value(r as Real));
        }
        let integral = sum * dr / 3.0;
        assert!((integral - 1.0).abs() < 1e-6, "h = {h}: ∫W = {integral}");
    }
}

#[test]
fn kernel_is_smooth_and_compact() {
    let k = QuinticKernel::new(0.1);
    assert_eq!(k.value(0.3), 0.0);
    assert_eq!(k.value(0.31), 0.0);
    assert_eq!(k.derivative(0.3), 0.0);
    // Continuous at the joints q = 1 and q = 2.
    for q in [1.0, 2.0] {
        // Either side of the joint by 1e-6 m: the values differ by the slope times the
        // gap and the rounding, not by a jump.
        let (a, b) = (k.value(0.1 * q - 1e-6), k.value(0.1 * q + 1e-6));
        let slope = k.derivative(0.1 * q).abs();
        assert!(
            (a - b).abs() < 3e-6 * slope + 1e-5 * k.value(0.0),
            "q = {q}: {a} {b}"
        );
    }
    // W(0) = σ (3⁵ − 6·2⁵ + 15) = 66σ.
    let sigma = 7.0 / (478.0 * std::f64::consts::PI * 0.01);
    assert!((wide(k.value(0.0)) - 66.0 * sigma).abs() < 1e-6 * 66.0 * sigma);
}

#[test]
fn kernel_derivative_matches_finite_differences() {
    let k = QuinticKernel::new(0.02);
    for i in 1..59 {
        // The difference quotient in f64 of the kernel written out in f64, against the
        // engine's derivative (a step small enough for f64 would drown in `Real`'s rounding).
        let r = i as Real * 0.001;
        let e = 1e-7;
        let value = |r: f64| {
            let (q, sigma) = (r / 0.02, 7.0 / (478.0 * std::f64::consts::PI * 0.0004));
            let t = |a: f64| (a - q).max(0.0).powi(5);
            sigma * (t(3.0) - 6.0 * t(2.0) + 15.0 * t(1.0))
        };
        let fd = (value(wide(r) + e) - value(wide(r) - e)) / (2.0 * e);
        let derivative = wide(k.derivative(r));
        assert!(
            (fd - derivative).abs() < 1e-5 * wide(k.derivative(0.02)).abs(),
            "r = {r}: {fd} vs {}",
            k.derivative(r)
        );
        let grad = k.gradient(Vec2::new(0.6 * r, 0.8 * r), r);
        assert!((grad.length() - k.derivative(r).abs()).abs() < 1e-6 * grad.length().max(1.0));
    }
}

#[test]
fn lattice_sums_reproduce_a_constant_and_a_linear_gradient() {
    // On a square lattice of spacing dx with h = 1.33 dx: Σ W dx² ≈ 1, and the gradient
    // estimate Σ (f_j − f_i) ∇ᵢW dx² of f = x is 1.
    let dx = 0.01;
    let k = QuinticKernel::new(1.33 * dx);
    let (mut sum, mut moment) = (0.0, 0.0);
    for i in -5..=5 {
        for j in -5..=5 {
            let r_ij = Vec2::new(-(i as Real) * dx, -(j as Real) * dx);
            let r = r_ij.length();
            sum += k.value(r) * dx * dx;
            if r > 0.0 {
                moment += (i as Real * dx) * k.gradient(r_ij, r).x * dx * dx;
            }
        }
    }
    assert!((sum - 1.0).abs() < 2e-3, "Σ W ΔV = {sum}");
    assert!((moment - 1.0).abs() < 2e-3, "Σ x ∂W/∂x ΔV = {moment}");
}
