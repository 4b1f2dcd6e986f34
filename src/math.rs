//! Scalar and vector types of the solver.
//!
//! Positions are [`Point`], `f64` in every build. Every other particle quantity (velocities,
//! densities, pressures, the rates and pair sums) is [`Real`], so its precision is a single
//! decision: `f64`, or `f32` with the `f32` Cargo feature (`cargo run --release --features
//! f32 -- …`), faster and less accurate. Everything that accumulates over the run or over
//! the particles stays `f64` in both builds: the clock, the scene's parameters, the tank motion,
//! the run statistics, the probes and the validation's analysis. Why positions are kept in
//! `f64`, and why `f32` is not the default: `docs/notes/performance-journal.md`, "Precision".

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

/// A position \[m\], tank frame: `f64` in both builds. Its per-step increments (an APD
/// shift of 10⁻⁹ m, a slow particle's 10⁻⁷ m) are at or below an f32 position's rounding
/// unit, and f32 positions changed the results (`docs/notes/performance-journal.md`, "Precision"). Pair
/// loops form rᵢⱼ in `f64` and go on in [`Real`].
pub type Point = glam::DVec2;

/// An `f64` vector (a difference of [`Point`]s) as a [`Vec2`].
#[inline]
pub fn narrow2(v: glam::DVec2) -> Vec2 {
    #[cfg(feature = "f32")]
    return v.as_vec2();
    #[cfg(not(feature = "f32"))]
    return v;
}
