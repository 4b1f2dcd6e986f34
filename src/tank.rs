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

    /// Image of a velocity under the free-slip condition: the component normal to each wall
    /// mirrored across changes sign, the tangential one is kept.
    #[inline]
    pub fn velocity(&self, v: Vec2) -> Vec2 {
        Vec2::new(
            if self.across_x.is_some() { -v.x } else { v.x },
            if self.across_z.is_some() { -v.y } else { v.y },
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

    /// Specular reflection of a particle that has crossed a wall within the last step: its
    /// position is mirrored back inside and its normal velocity reversed, the free-slip
    /// wall's contact law. Returns true if the particle was outside.
    pub fn reflect_inside(&self, p: &mut Point, v: &mut Vec2) -> bool {
        let mut crossed = false;
        for (wall, below) in [(wide(self.left()), true), (wide(self.right()), false)] {
            if (below && p.x < wall) || (!below && p.x > wall) {
                p.x = 2.0 * wall - p.x;
                v.x = -v.x;
                crossed = true;
            }
        }
        for (wall, below) in [(0.0, true), (wide(self.height), false)] {
            if (below && p.y < wall) || (!below && p.y > wall) {
                p.y = 2.0 * wall - p.y;
                v.y = -v.y;
                crossed = true;
            }
        }
        crossed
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

/// Tank displacement, velocity and acceleration (horizontal, inertial frame) at the time of
/// the running evaluation. Written by a motion system; zero for a tank at rest.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct TankKinematics {
    /// Displacement x_T \[m\].
    pub displacement: f64,
    /// Velocity ẋ_T [m/s].
    pub velocity: f64,
    /// Acceleration ẍ_T [m/s²].
    pub acceleration: f64,
}

impl TankKinematics {
    /// The body force per unit mass in the tank's frame, f = (−ẍ_T, −g): gravity and the
    /// inertial force of the tank's acceleration (the momentum equation's source term, and
    /// the pressure gradient the free-slip ghosts continue into the walls).
    pub fn body_force(&self, gravity: Real) -> Vec2 {
        Vec2::new(-self.acceleration as Real, -gravity)
    }
}
