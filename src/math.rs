//! Scalar and vector types of the solver.
//!
//! One alias for the whole engine, so the precision is a single decision: `f64` throughout
//! (positions, velocities, densities). The output converts to `f32` where Foxglove wants it.

/// The floating-point type of every particle quantity.
pub type Real = f64;

/// A 2D vector of [`Real`]: x horizontal (tank centre at 0), z vertical (tank bottom at 0).
pub type Vec2 = glam::DVec2;
