//! Contact geometry (Yade's "geometry" functor): shape pair -> normal, overlap, lever arms.
//! The normal always points from the particle towards the other body.

use super::vec3::Vec3;
use super::walls::Wall;

/// Which feature of a wall a sphere touches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WallFeature {
    Face,
    Edge,
    Corner,
    /// The sphere's centre is inside a solid box (deep penetration): pushed out of the nearest face.
    Inside,
}

/// A sphere's contact with another body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Unit normal from the sphere's centre towards the other body.
    pub normal: Vec3,
    /// Overlap `s > 0` [m].
    pub overlap: f64,
}

/// Sphere at `xi` (radius `ri`) against sphere at `xi + d` (radius `rj`): `None` if apart.
/// Touching (`s = 0`) counts as a contact: a dashpot's force jumps at the onset, and evaluating it
/// there (its one-sided limit) keeps a collision that starts on a step second-order accurate.
/// `d2 = |d|^2` is passed in because the caller has already computed it to reject non-contacts
/// without a square root.
#[inline(always)]
pub fn sphere_sphere(d: Vec3, d2: f64, cut: f64) -> Option<Contact> {
    if d2 > cut * cut {
        return None;
    }
    let dist = d2.sqrt();
    // Coincident centres have no direction; pick one (the overlap guard reports the state anyway).
    let normal = if dist > 0.0 { d * (1.0 / dist) } else { Vec3::new(0.0, 0.0, 1.0) };
    Some(Contact { normal, overlap: cut - dist })
}

/// Sphere at `x` (radius `r`) against a wall's solid box.
#[inline(always)]
pub fn sphere_wall(wall: &Wall, x: Vec3, r: f64) -> Option<(Contact, WallFeature)> {
    let d = x - wall.centre;
    let mut q = [0.0; 3];
    let mut diff = [0.0; 3];
    let mut clamped = 0;
    // Axes on which the closest point lies on the box's boundary: 1 face, 2 edge, 3 corner
    // (a rectangle's normal axis always counts: its half thickness is 0).
    let mut on_boundary = 0;
    let mut dist2 = 0.0;
    for k in 0..3 {
        q[k] = wall.axes[k].dot(d);
        let h = wall.half[k];
        let p = q[k].clamp(-h, h);
        diff[k] = p - q[k];
        on_boundary += usize::from(p.abs() == h);
        if diff[k] != 0.0 {
            clamped += 1;
            dist2 += diff[k] * diff[k];
        }
    }
    if clamped == 0 {
        // Centre inside the box: leave through the nearest face.
        let (mut best, mut depth) = (0, f64::INFINITY);
        #[allow(clippy::needless_range_loop)]
        for k in 0..3 {
            let dk = wall.half[k] - q[k].abs();
            if dk < depth {
                best = k;
                depth = dk;
            }
        }
        let sign = if q[best] >= 0.0 { 1.0 } else { -1.0 };
        let normal = wall.axes[best] * -sign;
        return Some((Contact { normal, overlap: r + depth }, WallFeature::Inside));
    }
    if dist2 > r * r {
        return None;
    }
    let dist = dist2.sqrt();
    let normal = (wall.axes[0] * diff[0] + wall.axes[1] * diff[1] + wall.axes[2] * diff[2]) * (1.0 / dist);
    let feature = match on_boundary.max(clamped) {
        1 => WallFeature::Face,
        2 => WallFeature::Edge,
        _ => WallFeature::Corner,
    };
    Some((Contact { normal, overlap: r - dist }, feature))
}
