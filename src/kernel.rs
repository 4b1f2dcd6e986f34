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

#[inline(always)]
fn pow4(x: Real) -> Real {
    let x2 = x * x;
    x2 * x2
}

#[inline(always)]
fn pow5(x: Real) -> Real {
    pow4(x) * x
}
