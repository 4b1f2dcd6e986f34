//! The piecewise quintic spline kernel (Morris 1996), support radius 3h.
//!
//! W(q) = σ [(3−q)⁵ − 6(2−q)⁵ + 15(1−q)⁵] for 0 ≤ q < 1, the last term dropped for
//! 1 ≤ q < 2, only (3−q)⁵ for 2 ≤ q < 3, zero beyond; q = r/h and, in 2D,
//! σ = 7/(478 π h²) (the paper's kernel, after Shadloo et al. 2011).

use crate::math::PI;
use crate::math::{Real, Vec2};

/// The quintic kernel for one smoothing length `h`, with its constants precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuinticKernel {
    h: Real,
    inv_h: Real,
    sigma: Real,
    support: Real,
}

impl QuinticKernel {
    /// Support radius in units of h.
    pub const SUPPORT_RATIO: Real = 3.0;

    /// The kernel for smoothing length `h` (2D normalisation).
    pub fn new(h: Real) -> Self {
        Self {
            h,
            inv_h: 1.0 / h,
            sigma: 7.0 / (478.0 * PI * h * h),
            support: Self::SUPPORT_RATIO * h,
        }
    }

    /// The smoothing length h.
    pub fn h(&self) -> Real {
        self.h
    }

    /// The support radius 3h: particles farther apart do not interact.
    pub fn support(&self) -> Real {
        self.support
    }

    /// σ = 7/(478πh²), the 2-D normalisation: W(r) = σ ((3 − q)⁵ − 6(2 − q)⁵ + 15(1 − q)⁵).
    pub fn normalisation(&self) -> Real {
        self.sigma
    }

    /// W(r) for a distance r ≥ 0.
    #[inline(always)]
    pub fn value(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let t3 = (3.0 - q).max(0.0);
        let t2 = (2.0 - q).max(0.0);
        let t1 = (1.0 - q).max(0.0);
        self.sigma * (pow5(t3) - 6.0 * pow5(t2) + 15.0 * pow5(t1))
    }

    /// dW/dr at distance r (negative inside the support).
    #[inline(always)]
    pub fn derivative(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let t3 = (3.0 - q).max(0.0);
        let t2 = (2.0 - q).max(0.0);
        let t1 = (1.0 - q).max(0.0);
        -5.0 * self.sigma * self.inv_h * (pow4(t3) - 6.0 * pow4(t2) + 15.0 * pow4(t1))
    }

    /// ∇ᵢW(rᵢⱼ) for the separation rᵢⱼ = rᵢ − rⱼ at distance r = |rᵢⱼ| > 0.
    ///
    /// 1/r is formed on its own and multiplied in, rather than dividing W′(r) by r: the
    /// division then starts as soon as r is known, beside the polynomial, which shortens the
    /// dependency chain the pair loops run at (docs/notes/performance-journal.md).
    #[inline(always)]
    pub fn gradient(&self, r_ij: Vec2, r: Real) -> Vec2 {
        if r <= 0.0 {
            return Vec2::ZERO;
        }
        let inv_r = 1.0 / r;
        r_ij * (self.derivative(r) * inv_r)
    }
}

/// The kernel's moments over one particle's neighbours, for the corrections that act where
/// the free surface cuts the support: M = Σⱼ Vⱼ (rⱼ − rᵢ) ⊗ ∇ᵢWᵢⱼ (row-major; M = I in a
/// full support) and Σⱼ Vⱼ Wᵢⱼ (with the particle's own W(0)Vᵢ, the completeness: 1 in a
/// full support, about ½ on the surface).
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C)]
pub struct KernelMoments {
    m: [Real; 4],
    neighbour_sum: Real,
}

impl KernelMoments {
    /// Adds one neighbour: d = rⱼ − rᵢ, ∇ᵢWᵢⱼ, Wᵢⱼ and its volume Vⱼ.
    #[inline(always)]
    pub fn add(&mut self, d: Vec2, grad: Vec2, w: Real, volume: Real) {
        let d = d * volume;
        self.m[0] += d.x * grad.x;
        self.m[1] += d.x * grad.y;
        self.m[2] += d.y * grad.x;
        self.m[3] += d.y * grad.y;
        self.neighbour_sum += w * volume;
    }

    /// The completeness Σⱼ Vⱼ Wᵢⱼ + W(0) Vᵢ for the particle's own volume Vᵢ.
    pub fn completeness(&self, kernel: &QuinticKernel, own_volume: Real) -> Real {
        self.neighbour_sum + kernel.value(0.0) * own_volume
    }

    /// The renormalised gradient of a field f from g = Σⱼ Vⱼ (fⱼ − fᵢ) ∇ᵢWᵢⱼ: the x with
    /// Mᵀ x = g, exact for a linear field (g = Mᵀ ∇f then) whatever part of the support is
    /// filled. Where M is near singular (a particle with almost no neighbours) g itself, the
    /// full-support limit M = I; NaN sums (a failing run) fall back too, and the diagnostics
    /// report them.
    pub fn renormalised(&self, g: Vec2) -> Vec2 {
        let [a, b, c, d] = self.m;
        let det = a * d - b * c;
        let scale = a * a + b * b + c * c + d * d;
        if det.abs() <= 1e-3 * scale || det.is_nan() {
            return g;
        }
        Vec2::new(d * g.x - c * g.y, -b * g.x + a * g.y) / det
    }
}

/// Below this kernel completeness the free surface cuts the support: [`full_support_weight`]
/// is 0.
pub const CUT_SUPPORT: Real = 0.85;
/// Above this kernel completeness the support counts as full: [`full_support_weight`] is 1.
pub const FULL_SUPPORT: Real = 0.97;

/// How full a particle's support is, for the corrections that switch between the interior
/// and the surface layer: 0 up to a completeness of [`CUT_SUPPORT`], 1 from
/// [`FULL_SUPPORT`], a smoothstep between (no jump as a particle moves through the layer).
#[inline(always)]
pub fn full_support_weight(completeness: Real) -> Real {
    let t = ((completeness - CUT_SUPPORT) / (FULL_SUPPORT - CUT_SUPPORT)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[inline(always)]
fn pow4(x: Real) -> Real {
    let x2 = x * x;
    x2 * x2
}

#[inline(always)]
fn pow5(x: Real) -> Real {
    pow4(x) * x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The moments of a square lattice of spacing `dx` around the origin, the lattice's rows
    /// with z ≤ `top` only (a free surface at top + dx/2), and the sum g of a field f over it.
    fn lattice(dx: Real, top: Real, f: impl Fn(Vec2) -> Real) -> (KernelMoments, Vec2, Real) {
        let kernel = QuinticKernel::new(1.33 * dx);
        let (mut moments, mut g) = (KernelMoments::default(), Vec2::ZERO);
        let volume = dx * dx;
        for a in -6..=6 {
            for b in -6..=6 {
                let r_j = Vec2::new(a as Real * dx, b as Real * dx);
                let r = r_j.length();
                if (a, b) == (0, 0) || r >= kernel.support() || r_j.y > top + 1e-9 {
                    continue;
                }
                // rᵢⱼ = rᵢ − rⱼ = −r_j for i at the origin.
                let grad = kernel.gradient(-r_j, r);
                moments.add(r_j, grad, kernel.value(r), volume);
                g += grad * (volume * (f(r_j) - f(Vec2::ZERO)));
            }
        }
        (moments, g, moments.completeness(&kernel, volume))
    }

    #[test]
    fn the_moments_are_the_identity_and_one_in_a_full_support() {
        let (moments, _, completeness) = lattice(0.02, Real::INFINITY, |_| 0.0);
        assert!((completeness - 1.0).abs() < 1e-3, "{completeness}");
        let [a, b, c, d] = moments.m;
        assert!(
            (a - 1.0).abs() < 1e-3 && (d - 1.0).abs() < 1e-3,
            "{:?}",
            moments.m
        );
        assert!(b.abs() < 1e-12 && c.abs() < 1e-12, "{:?}", moments.m);
        assert_eq!(full_support_weight(completeness), 1.0);
    }

    #[test]
    fn the_renormalised_gradient_is_exact_for_a_linear_field_on_a_cut_support() {
        let slope = Vec2::new(3.0, -9810.0);
        let linear = |r: Vec2| slope.dot(r) + 7.0;
        // On the free surface: half the support is empty.
        let (moments, g, completeness) = lattice(0.02, 0.0, linear);
        assert!((0.6..0.8).contains(&completeness), "{completeness}");
        assert_eq!(full_support_weight(completeness), 0.0);
        let exact = moments.renormalised(g);
        assert!((exact - slope).length() < 1e-9 * slope.length(), "{exact}");
        // The plain sum g misses half the vertical gradient there.
        assert!((g.y / slope.y - 0.5).abs() < 0.01, "{g}");
    }

    #[test]
    fn the_support_weight_rises_smoothly_from_the_cut_to_the_full_support() {
        assert_eq!(full_support_weight(CUT_SUPPORT - 0.1), 0.0);
        assert_eq!(full_support_weight(FULL_SUPPORT + 0.01), 1.0);
        let middle = full_support_weight(0.5 * (CUT_SUPPORT + FULL_SUPPORT));
        assert!((middle - 0.5).abs() < 1e-12, "{middle}");
        let mut last = 0.0;
        for k in 0..=100 {
            let w = full_support_weight(0.8 + 0.002 * k as Real);
            assert!(w >= last);
            last = w;
        }
    }
}
