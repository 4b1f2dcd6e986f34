//! The tank: a closed rectangle (bottom, two side walls, roof) in its own frame, and its
//! prescribed motion.
//!
//! The solver works in the tank frame: walls are fixed at x = ±L/2, z = 0 and z = H, and the
//! tank's acceleration enters the momentum equation as the inertial body force −ẍ_T (see
//! `systems/body_force.rs`). [`TankKinematics`] holds the tank's displacement, velocity and
//! acceleration at the time of the running evaluation; without a motion system it stays zero.

use crate::math::{Point, Real, Vec2, wide};
use bevy_ecs::prelude::*;

/// Geometry of the closed tank, in the tank frame.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Tank {
    /// Width L between the side walls \[m\].
    pub length: Real,
    /// Height H from bottom to roof \[m\].
    pub height: Real,
}

/// Particles the wall treatment has put back inside the tank since the start of the run
/// (`wall_reflections` in `/stats`, kept in checkpoints). The engine inserts it; a wall
/// treatment counts its contacts into it (the stock free-slip walls: one per particle
/// reflected back after the corrector).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WallContacts {
    /// Reflections since the start of the run.
    pub total: u64,
}

/// One mirror image across one or two walls (two for the corner images).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Mirror {
    /// x of the side wall mirrored across, if any.
    pub across_x: Option<Real>,
    /// z of the bottom or roof mirrored across, if any.
    pub across_z: Option<Real>,
}

impl Mirror {
    /// Image of a position.
    #[inline]
    pub fn position(&self, p: Point) -> Point {
        Point::new(
            self.across_x.map_or(p.x, |w| 2.0 * wide(w) - p.x),
            self.across_z.map_or(p.y, |w| 2.0 * wide(w) - p.y),
        )
    }
}

impl Tank {
    /// x of the left wall.
    pub fn left(&self) -> Real {
        -0.5 * self.length
    }

    /// x of the right wall.
    pub fn right(&self) -> Real {
        0.5 * self.length
    }

    /// True when `p` lies inside the tank walls (boundaries included).
    pub fn contains(&self, p: Point) -> bool {
        let (left, right) = (wide(self.left()), wide(self.right()));
        p.x >= left && p.x <= right && p.y >= 0.0 && p.y <= wide(self.height)
    }

    /// Calls `f` with each mirror image a particle at `p` needs: one per wall closer than
    /// `reach`, and the corner image across both walls where two such walls meet.
    pub fn for_each_mirror(&self, p: Point, reach: Real, mut f: impl FnMut(Mirror)) {
        let (left, right, reach) = (wide(self.left()), wide(self.right()), wide(reach));
        let across_x = if p.x - left < reach {
            Some(self.left())
        } else if right - p.x < reach {
            Some(self.right())
        } else {
            None
        };
        let across_z = if p.y < reach {
            Some(0.0)
        } else if wide(self.height) - p.y < reach {
            Some(self.height)
        } else {
            None
        };
        if across_x.is_some() {
            f(Mirror {
                across_x,
                across_z: None,
            });
        }
        if across_z.is_some() {
            f(Mirror {
                across_x: None,
                across_z,
            });
        }
        if across_x.is_some() && across_z.is_some() {
            f(Mirror { across_x, across_z });
        }
    }
}

/// The tank's rigid motion at the time of the running evaluation: the pivot's displacement,
/// velocity and acceleration (world axes) and the roll angle about it with its rates.
/// Written by a motion system; zero for a tank at rest.
///
/// The solver works in the tank frame, so the motion enters as the fictitious body force
/// of a frame that translates with the pivot and turns with the tank
/// ([`Self::body_force_at`]); the tank frame's origin (the bottom's centre) and axes follow
/// from [`Self::tank_origin`] and the angle.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct TankKinematics {
    /// Pivot displacement from its rest position (x, z), world axes \[m\].
    pub displacement: glam::DVec2,
    /// Pivot velocity [m/s].
    pub velocity: glam::DVec2,
    /// Pivot acceleration [m/s²].
    pub acceleration: glam::DVec2,
    /// Roll angle θ, counter-clockwise (x right, z up) \[rad\].
    pub angle: f64,
    /// θ̇ [rad/s].
    pub angular_velocity: f64,
    /// θ̈ [rad/s²].
    pub angular_acceleration: f64,
    /// The pivot in tank coordinates \[m\].
    pub pivot: glam::DVec2,
}

/// The vector turned a quarter turn counter-clockwise: ẑ × u in the plane (x right, z up).
#[inline]
fn perp(u: glam::DVec2) -> glam::DVec2 {
    glam::DVec2::new(-u.y, u.x)
}

impl TankKinematics {
    /// True when the tank turns or is turned: the body force then varies with position.
    pub fn rotates(&self) -> bool {
        self.angle != 0.0 || self.angular_velocity != 0.0 || self.angular_acceleration != 0.0
    }

    /// The body force per unit mass of a tank that does not turn, f = (−ẍ, −g − z̈): gravity
    /// and the inertial force of the pivot's acceleration, the same at every point; `None`
    /// when the tank turns ([`Self::body_force_at`]).
    pub fn uniform_body_force(&self, gravity: Real) -> Option<Vec2> {
        (!self.rotates()).then(|| {
            Vec2::new(
                -self.acceleration.x as Real,
                -gravity - self.acceleration.y as Real,
            )
        })
    }

    /// The body force per unit mass on fluid at tank position `p` moving with tank-frame
    /// velocity `v`: gravity and the fictitious forces of the tank frame,
    ///
    /// f = Rᵀ(g − a_P) − θ̈ ẑ×r − θ̇² ẑ×(ẑ×r) − 2θ̇ ẑ×v,  r = p − pivot,
    ///
    /// (Rᵀ turns world vectors into tank axes; translation, Euler, centrifugal (+θ̇² r) and
    /// Coriolis terms). Without rotation it is [`Self::uniform_body_force`] to the bit. For a
    /// loop over particles, take [`Self::body_force_field`] once instead.
    pub fn body_force_at(&self, gravity: Real, p: Point, v: Vec2) -> Vec2 {
        self.body_force_field(gravity).at(p, v)
    }

    /// The body force at this instant with its position-independent part (gravity and the
    /// pivot's acceleration in tank axes) worked out once.
    pub fn body_force_field(&self, gravity: Real) -> BodyForceField {
        let (s, c) = self.angle.sin_cos();
        let world = glam::DVec2::new(0.0, -wide(gravity)) - self.acceleration;
        BodyForceField {
            uniform: self.uniform_body_force(gravity),
            to_tank: glam::DVec2::new(c * world.x + s * world.y, -s * world.x + c * world.y),
            pivot: self.pivot,
            angular_velocity: self.angular_velocity,
            angular_acceleration: self.angular_acceleration,
        }
    }

    /// World position of the tank frame's origin (the bottom's centre), with the world
    /// frame the tank frame at rest: pivot + displacement − R·pivot.
    pub fn tank_origin(&self) -> glam::DVec2 {
        self.pivot + self.displacement - self.to_world_axes(self.pivot)
    }

    /// A vector in tank axes turned into world axes (R·v).
    pub fn to_world_axes(&self, v: glam::DVec2) -> glam::DVec2 {
        let (s, c) = self.angle.sin_cos();
        glam::DVec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }

    /// World position of tank point `p`.
    pub fn to_world(&self, p: Point) -> glam::DVec2 {
        self.tank_origin() + self.to_world_axes(p)
    }
}

/// The tank frame's body force at one instant ([`TankKinematics::body_force_field`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyForceField {
    uniform: Option<Vec2>,
    to_tank: glam::DVec2,
    pivot: glam::DVec2,
    angular_velocity: f64,
    angular_acceleration: f64,
}

impl BodyForceField {
    /// The same force everywhere when the tank does not turn.
    pub fn uniform(&self) -> Option<Vec2> {
        self.uniform
    }

    /// The force per unit mass at tank position `p` on fluid moving with velocity `v`.
    #[inline]
    pub fn at(&self, p: Point, v: Vec2) -> Vec2 {
        if let Some(f) = self.uniform {
            return f;
        }
        let r = p - self.pivot;
        let (w, dw) = (self.angular_velocity, self.angular_acceleration);
        let f = self.to_tank - dw * perp(r) + w * w * r - 2.0 * w * perp(crate::math::wide2(v));
        crate::math::narrow2(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    /// A body on which no real force acts moves in a straight line in the world; seen from
    /// the tank it moves under the fictitious forces alone. Integrating the tank-frame
    /// equation u̇ = f(r, u) (gravity off) with RK4 must give the world's straight line,
    /// turned into tank coordinates: a check of every term (translation, Euler,
    /// centrifugal, Coriolis) and of their signs.
    #[test]
    fn a_free_body_seen_from_a_surging_heaving_rolling_tank_keeps_a_straight_world_line() {
        let motion = |t: f64| {
            let (th, dth, ddth) = (
                0.3 * (1.7 * t).sin(),
                0.3 * 1.7 * (1.7 * t).cos(),
                -0.3 * 1.7 * 1.7 * (1.7 * t).sin(),
            );
            TankKinematics {
                displacement: DVec2::new(
                    0.2 * (2.3 * t).sin(),
                    0.1 * (0.9 * t + 0.4).sin() - 0.1 * 0.4f64.sin(),
                ),
                velocity: DVec2::new(
                    0.2 * 2.3 * (2.3 * t).cos(),
                    0.1 * 0.9 * (0.9 * t + 0.4).cos(),
                ),
                acceleration: DVec2::new(
                    -0.2 * 2.3 * 2.3 * (2.3 * t).sin(),
                    -0.1 * 0.81 * (0.9 * t + 0.4).sin(),
                ),
                angle: th,
                angular_velocity: dth,
                angular_acceleration: ddth,
                pivot: DVec2::new(0.1, 0.05),
            }
        };
        // World start and velocity of the body; its tank-frame start from the inverse map.
        let (x0, u0) = (DVec2::new(0.3, 0.4), DVec2::new(-0.2, 0.15));
        let to_tank = |k: &TankKinematics, x: DVec2| {
            let (s, c) = k.angle.sin_cos();
            let d = x - k.tank_origin();
            DVec2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
        };
        let k0 = motion(0.0);
        let r0 = to_tank(&k0, x0);
        // Tank-frame velocity: Rᵀ(u − u_P − θ̇ ẑ×R(r − pivot)).
        let rel = |k: &TankKinematics, r: DVec2, u: DVec2| {
            let (s, c) = k.angle.sin_cos();
            let arm = r - k.pivot;
            let arm_w = DVec2::new(c * arm.x - s * arm.y, s * arm.x + c * arm.y);
            let w = u - k.velocity - k.angular_velocity * perp(arm_w);
            DVec2::new(c * w.x + s * w.y, -s * w.x + c * w.y)
        };
        let v0 = rel(&k0, r0, u0);
        let rhs = |t: f64, r: DVec2, v: DVec2| {
            let f = motion(t).body_force_at(0.0, r, crate::math::narrow2(v));
            (v, crate::math::wide2(f))
        };
        let (mut r, mut v, dt) = (r0, v0, 1e-3);
        for step in 0..2000 {
            let t = step as f64 * dt;
            let (a1, b1) = rhs(t, r, v);
            let (a2, b2) = rhs(t + dt / 2.0, r + a1 * dt / 2.0, v + b1 * dt / 2.0);
            let (a3, b3) = rhs(t + dt / 2.0, r + a2 * dt / 2.0, v + b2 * dt / 2.0);
            let (a4, b4) = rhs(t + dt, r + a3 * dt, v + b3 * dt);
            r += (a1 + 2.0 * a2 + 2.0 * a3 + a4) * dt / 6.0;
            v += (b1 + 2.0 * b2 + 2.0 * b3 + b4) * dt / 6.0;
        }
        let k = motion(2.0);
        let exact = to_tank(&k, x0 + 2.0 * u0);
        assert!(
            (r - exact).length() < 1e-9,
            "tank frame {r} against {exact}"
        );
        assert!((k.to_world(r) - (x0 + 2.0 * u0)).length() < 1e-9);
    }

    #[test]
    fn gravity_in_a_tilted_tank_points_down_the_world_and_the_uniform_force_is_the_old_one() {
        let tilted = TankKinematics {
            angle: 0.2,
            ..TankKinematics::default()
        };
        let f = crate::math::wide2(tilted.body_force_at(9.81, Point::new(0.4, 0.3), Vec2::ZERO));
        // Rᵀ(0, −g): a positive roll (left wall down) pushes the fluid towards the left.
        assert!((f - DVec2::new(-9.81 * 0.2f64.sin(), -9.81 * 0.2f64.cos())).length() < 1e-12);
        let surging = TankKinematics {
            acceleration: DVec2::new(1.5, -0.5),
            ..TankKinematics::default()
        };
        assert_eq!(
            surging.body_force_at(9.81, Point::new(0.4, 0.3), Vec2::ZERO),
            Vec2::new(-1.5, -9.81 + 0.5)
        );
    }
}
