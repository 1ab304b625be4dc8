//! Walls: rigid boxes in any orientation, of which a finite rectangle (zero thickness) and an
//! infinite plane are the common cases. A sphere touches a face, an edge or a corner of the solid
//! box with one contact (no doubled force where two faces of the same wall meet), and each wall
//! carries a velocity: the engine advances its position by `v dt` every step.

use super::vec3::Vec3;
use uq_base::InputError;
use serde::{Deserialize, Serialize};

/// Half extent standing for "unbounded" (finite so that the state stays JSON-serialisable).
pub const UNBOUNDED: f64 = f64::MAX;

/// A wall: the box `centre + sum_k t_k axes[k]`, `|t_k| <= half[k]`, moving at `velocity`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    pub(crate) centre: Vec3,
    /// Orthonormal, right-handed; for a rectangle `axes[2]` is its normal.
    pub(crate) axes: [Vec3; 3],
    pub(crate) half: [f64; 3],
    pub(crate) velocity: Vec3,
}

/// Handle of a wall in a [`super::World`]; stays valid until that wall is removed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct WallId(pub u32);

fn check_vec(field: &str, v: Vec3) -> Result<(), InputError> {
    if v.is_finite() { Ok(()) } else { Err(InputError::new(field, format!("{v:?} must be finite"))) }
}

fn edge(field: &str, e: Vec3) -> Result<(Vec3, f64), InputError> {
    check_vec(field, e)?;
    let l = e.norm();
    if !(l > 0.0) {
        return Err(InputError::new(field, format!("edge length {l} is outside the allowed range (0, inf)")));
    }
    Ok((e / l, l))
}

fn perpendicular(field: &str, a: Vec3, b: Vec3) -> Result<(), InputError> {
    let c = a.dot(b);
    if c.abs() > 1e-9 {
        return Err(InputError::new(field, format!("must be perpendicular to the other edges (cosine of the angle {c:.3e}, allowed |cos| <= 1e-9)")));
    }
    Ok(())
}

impl Wall {
    /// The rectangle with one corner at `origin` and edges `edge1`, `edge2` (perpendicular,
    /// non-zero). Spheres touch it from either side.
    pub fn rectangle(origin: Vec3, edge1: Vec3, edge2: Vec3) -> Result<Wall, InputError> {
        check_vec("wall.origin", origin)?;
        let (u1, l1) = edge("wall.edge1", edge1)?;
        let (u2, l2) = edge("wall.edge2", edge2)?;
        perpendicular("wall.edge2", u1, u2)?;
        let centre = origin + edge1 * 0.5 + edge2 * 0.5;
        Ok(Wall { centre, axes: [u1, u2, u1.cross(u2)], half: [0.5 * l1, 0.5 * l2, 0.0], velocity: Vec3::ZERO })
    }

    /// The solid box with one corner at `origin` and three perpendicular edges (e.g. a lip).
    pub fn cuboid(origin: Vec3, edge1: Vec3, edge2: Vec3, edge3: Vec3) -> Result<Wall, InputError> {
        check_vec("wall.origin", origin)?;
        let (u1, l1) = edge("wall.edge1", edge1)?;
        let (u2, l2) = edge("wall.edge2", edge2)?;
        let (u3, l3) = edge("wall.edge3", edge3)?;
        perpendicular("wall.edge2", u1, u2)?;
        perpendicular("wall.edge3", u1, u3)?;
        perpendicular("wall.edge3", u2, u3)?;
        let centre = origin + (edge1 + edge2 + edge3) * 0.5;
        Ok(Wall { centre, axes: [u1, u2, u3], half: [0.5 * l1, 0.5 * l2, 0.5 * l3], velocity: Vec3::ZERO })
    }

    /// The infinite plane through `point` with normal `normal` (any length but zero).
    pub fn plane(point: Vec3, normal: Vec3) -> Result<Wall, InputError> {
        check_vec("wall.point", point)?;
        let (n, _) = edge("wall.normal", normal)?;
        // Any two unit vectors completing a right-handed frame with n.
        let helper = if n.x.abs() < 0.9 { Vec3::new(1.0, 0.0, 0.0) } else { Vec3::new(0.0, 1.0, 0.0) };
        let u1 = helper.cross(n);
        let u1 = u1 / u1.norm();
        let u2 = n.cross(u1);
        Ok(Wall { centre: point, axes: [u1, u2, n], half: [UNBOUNDED, UNBOUNDED, 0.0], velocity: Vec3::ZERO })
    }

    /// The same wall moving at `velocity` [m/s].
    pub fn with_velocity(mut self, velocity: Vec3) -> Wall {
        self.velocity = velocity;
        self
    }

    pub fn velocity(&self) -> Vec3 {
        self.velocity
    }

    /// The centre of the box (moves with the wall).
    pub fn centre(&self) -> Vec3 {
        self.centre
    }

    pub fn axes(&self) -> [Vec3; 3] {
        self.axes
    }

    /// Half extents along [`Wall::axes`] ([`UNBOUNDED`] for a plane's in-plane directions).
    pub fn half_extents(&self) -> [f64; 3] {
        self.half
    }

    /// Moves the wall by `d`.
    pub fn translate(&mut self, d: Vec3) {
        self.centre += d;
    }

    /// The coordinate `a` if `axes[k]` is `+-e_a` exactly (then `axes[k].dot(d)` is `+-d_a`
    /// to the last bit, sign of a zero aside, and a distance along it needs no dot product).
    pub fn axis_aligned(&self, k: usize) -> Option<usize> {
        let u = self.axes[k];
        let c = [u.x, u.y, u.z];
        let a = c.iter().position(|v| v.abs() == 1.0)?;
        c.iter().enumerate().all(|(b, v)| b == a || *v == 0.0).then_some(a)
    }

    /// Distance from `x` to the solid box (0 inside).
    pub fn distance(&self, x: Vec3) -> f64 {
        let d = x - self.centre;
        let mut s = 0.0;
        for k in 0..3 {
            let q = self.axes[k].dot(d);
            let out = q.abs() - self.half[k];
            if out > 0.0 {
                s += out * out;
            }
        }
        s.sqrt()
    }
}
