//! Scalar and vector types of the solver.
//!
//! One alias for every particle quantity (positions, velocities, densities, pressures, the
//! pair sums), so their precision is a single decision: `f64`, or `f32` with the `f32`
//! Cargo feature (`cargo run --release --features f32 -- …`). Everything that accumulates
//! over the run or over the particles stays `f64` in both builds: the clock, the scene's
//! parameters, the tank motion, the run statistics, the probes and the validation's
//! analysis. The `f32` build is about 10 % faster but not the default: a position stored in
//! `f32` drops the local-variance APD shifts of a gentle flow, which are smaller than half
//! its rounding unit, and by itself moves the quick suite's linear sway and free decay
//! (`docs/performance.md`, "Precision").

/// The floating-point type of every particle quantity.
#[cfg(feature = "f32")]
pub type Real = f32;
/// The floating-point type of every particle quantity.
#[cfg(not(feature = "f32"))]
pub type Real = f64;

/// A 2D vector of [`Real`]: x horizontal (tank centre at 0), z vertical (tank bottom at 0).
#[cfg(feature = "f32")]
pub type Vec2 = glam::Vec2;
/// A 2D vector of [`Real`]: x horizontal (tank centre at 0), z vertical (tank bottom at 0).
#[cfg(not(feature = "f32"))]
pub type Vec2 = glam::DVec2;

/// π as a [`Real`].
#[cfg(feature = "f32")]
pub const PI: Real = std::f32::consts::PI;
/// π as a [`Real`].
#[cfg(not(feature = "f32"))]
pub const PI: Real = std::f64::consts::PI;

/// A particle quantity in `f64`, for the sums over particles and the analysis, which stay
/// `f64` in both builds (the identity in the default one).
#[inline]
#[allow(clippy::useless_conversion)]
pub fn wide(x: Real) -> f64 {
    f64::from(x)
}

/// A [`Vec2`] in `f64`, as [`wide`].
#[inline]
pub fn wide2(v: Vec2) -> glam::DVec2 {
    #[cfg(feature = "f32")]
    return v.as_dvec2();
    #[cfg(not(feature = "f32"))]
    return v;
}
