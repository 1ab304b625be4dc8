//! Contact geometry (Yade's "geometry" functor): shape pair -> normal, overlap, lever arms.
//! The normal always points from the particle towards the other body.

use super::lanes::{Lanes, Vec3s, select3};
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
    let (normal, overlap) = touching_spheres(Vec3s::splat(d), Lanes([d2]), Lanes([cut]));
    Some(Contact { normal: normal.get(0), overlap: overlap.0[0] })
}

/// [`sphere_sphere`]'s normal and overlap for `L` pairs known to touch (`d2 <= cut^2`), lane by lane.
#[inline(always)]
pub fn touching_spheres<const L: usize>(d: Vec3s<L>, d2: Lanes<L>, cut: Lanes<L>) -> (Vec3s<L>, Lanes<L>) {
    let dist = d2.sqrt();
    // Coincident centres have no direction; pick one (the overlap guard reports the state anyway).
    let normal = select3(dist.gt(Lanes::splat(0.0)), d.scale(Lanes::splat(1.0) / dist), Vec3s::splat(Vec3::new(0.0, 0.0, 1.0)));
    (normal, cut - dist)
}

/// Sphere at `x` (radius `r`) against a wall's solid box, with the feature it touches.
#[inline(always)]
pub fn sphere_wall(wall: &Wall, x: Vec3, r: f64) -> Option<(Contact, WallFeature)> {
    let (c, closest) = wall_contact(wall, x, r)?;
    let Some((p, diff)) = closest else { return Some((c, WallFeature::Inside)) };
    // Axes on which the closest point lies on the box's boundary: 1 face, 2 edge, 3 corner
    // (a rectangle's normal axis always counts: its half thickness is 0).
    let on_boundary = (0..3).filter(|&k| p[k].abs() == wall.half[k]).count();
    let clamped = diff.iter().filter(|d| **d != 0.0).count();
    let feature = match on_boundary.max(clamped) {
        1 => WallFeature::Face,
        2 => WallFeature::Edge,
        _ => WallFeature::Corner,
    };
    Some((c, feature))
}

/// The contact alone (the force loop's path): `None` if apart, else the contact and, unless
/// the centre is inside the box, the closest point's box coordinates `p` and `p - q` per axis (`q` the centre's).
/// Each axis rejects on its own (`|q_k| - h_k > r`), the rectangle's normal axis (2) first: most
/// listed particles that do not touch a wall are too far from its plane, one dot product.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub fn wall_contact(wall: &Wall, x: Vec3, r: f64) -> Option<(Contact, Option<([f64; 3], [f64; 3])>)> {
    box_contact(wall, x, r, |k, d| wall.axes[k].dot(d), |diff| wall.axes[0] * diff[0] + wall.axes[1] * diff[1] + wall.axes[2] * diff[2])
}

/// A wall whose axes are coordinate axes up to sign, `axes[k] = sign_k e_{axis_k}` exactly
/// (every wall of the repose box): its box coordinates are signed components of `x - centre`,
/// no dot products, and the contact normal is assembled component by component.
#[derive(Clone, Copy, Debug)]
pub struct AlignedFrame {
    axis: [usize; 3],
    sign: [f64; 3],
}

impl AlignedFrame {
    /// `None` unless every axis of the wall is `+-e_a` exactly.
    pub fn of(wall: &Wall) -> Option<AlignedFrame> {
        let mut f = AlignedFrame { axis: [0; 3], sign: [0.0; 3] };
        for k in 0..3 {
            f.axis[k] = wall.axis_aligned(k)?;
            f.sign[k] = wall.axes[k].get(f.axis[k]);
        }
        Some(f)
    }
}

/// What to do with a wall's contact function: given one monomorphised for the wall's geometry,
/// so that the force loop over the wall's particles is compiled for it.
pub trait WithContact {
    type Output;
    fn with(self, contact: impl Fn(Vec3, f64) -> Option<Contact>) -> Self::Output;
}

/// Calls `job` with `wall`'s contact function (the contact alone, as [`wall_contact`]). For a
/// wall with an [`AlignedFrame`] it is the aligned one, compiled for the frame's axis
/// permutation (one of six): box coordinate `k` is then a fixed component of `x - centre` and
/// the normal's components fixed places, with no indexing by an axis known only at run time.
pub fn with_wall_contact<J: WithContact>(wall: &Wall, job: J) -> J::Output {
    let general = |x, r| wall_contact(wall, x, r).map(|c| c.0);
    let Some(f) = AlignedFrame::of(wall) else { return job.with(general) };
    let s = f.sign;
    match f.axis {
        [0, 1, 2] => job.with(move |x, r| aligned::<0, 1, 2>(wall, s, x, r).map(|c| c.0)),
        [0, 2, 1] => job.with(move |x, r| aligned::<0, 2, 1>(wall, s, x, r).map(|c| c.0)),
        [1, 0, 2] => job.with(move |x, r| aligned::<1, 0, 2>(wall, s, x, r).map(|c| c.0)),
        [1, 2, 0] => job.with(move |x, r| aligned::<1, 2, 0>(wall, s, x, r).map(|c| c.0)),
        [2, 0, 1] => job.with(move |x, r| aligned::<2, 0, 1>(wall, s, x, r).map(|c| c.0)),
        [2, 1, 0] => job.with(move |x, r| aligned::<2, 1, 0>(wall, s, x, r).map(|c| c.0)),
        // Orthonormal axes make a permutation; anything else takes the general path.
        _ => job.with(general),
    }
}

/// [`wall_contact`] for a wall whose box axis `k` is `sign[k]` times world axis `[A0, A1, A2][k]`,
/// bitwise the same contact: `axes[k].dot(d) = sign_k d_a` and each component of
/// `sum_k axes[k] diff_k` is one `sign_k diff_k`, exactly (the other terms are zeros; only the
/// sign of a zero result could differ, and no force or state depends on it).
#[inline(always)]
#[allow(clippy::type_complexity)]
fn aligned<const A0: usize, const A1: usize, const A2: usize>(wall: &Wall, sign: [f64; 3], x: Vec3, r: f64) -> Option<(Contact, Option<([f64; 3], [f64; 3])>)> {
    let axis = [A0, A1, A2];
    box_contact(
        wall,
        x,
        r,
        |k, d| sign[k] * d.get(axis[k]),
        |diff| {
            let mut n = [0.0; 3];
            for k in 0..3 {
                n[axis[k]] = sign[k] * diff[k];
            }
            Vec3::new(n[0], n[1], n[2])
        },
    )
}

/// The box contact, given how to take box coordinate `k` of `d = x - centre` and how to turn
/// box-coordinate offsets back into a world vector.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn box_contact(
    wall: &Wall,
    x: Vec3,
    r: f64,
    coordinate: impl Fn(usize, Vec3) -> f64,
    to_world: impl Fn([f64; 3]) -> Vec3,
) -> Option<(Contact, Option<([f64; 3], [f64; 3])>)> {
    let d = x - wall.centre;
    let mut q = [0.0; 3];
    let mut p = [0.0; 3];
    let mut diff = [0.0; 3];
    for k in [2, 0, 1] {
        q[k] = coordinate(k, d);
        let h = wall.half[k];
        if q[k].abs() - h > r {
            return None;
        }
        p[k] = q[k].clamp(-h, h);
        diff[k] = p[k] - q[k];
    }
    // Summed in axis order (0, 1, 2) whatever the test order: the same bits as before.
    let dist2 = diff[0] * diff[0] + diff[1] * diff[1] + diff[2] * diff[2];
    if diff == [0.0; 3] {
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
        return Some((Contact { normal, overlap: r + depth }, None));
    }
    if dist2 > r * r {
        return None;
    }
    // On a face one offset is non-zero and the others are +0, so the distance is that offset's
    // size: `sqrt(x * x) == |x|` exactly in binary floating point (short of underflow below
    // 1e-154 m), the same bits without the square root, the wall loops' slowest instruction.
    let face = (diff[0] == 0.0) as u32 + (diff[1] == 0.0) as u32 + (diff[2] == 0.0) as u32 == 2;
    let dist = if face { (diff[0] + diff[1] + diff[2]).abs() } else { dist2.sqrt() };
    let normal = to_world(diff) * (1.0 / dist);
    Some((Contact { normal, overlap: r - dist }, Some((p, diff))))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The face shortcut of [`box_contact`] rests on `sqrt(x * x) == |x|` for every `x` whose
    /// square neither underflows nor overflows: checked on 10^6 values spread over those
    /// exponents, and on face contacts against the square root taken as before.
    #[test]
    fn face_distance_is_the_square_root() {
        let mut state = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..1_000_000 {
            let mantissa = 1.0 + (next() >> 11) as f64 / (1u64 << 53) as f64;
            let x = mantissa * 2f64.powi((next() % 1000) as i32 - 500);
            assert_eq!((x * x).sqrt(), x, "{x:e}");
        }
        let wall = Wall::rectangle(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.2, 0.0, 0.0), Vec3::new(0.0, 0.025, 0.0)).unwrap();
        let r = 0.005;
        let mut faces = 0;
        for _ in 0..100_000 {
            let u = |v: u64| (v >> 11) as f64 / (1u64 << 53) as f64;
            let x = Vec3::new(0.2 * u(next()), 0.025 * u(next()), (2.0 * u(next()) - 1.0) * r);
            let Some((c, Some((_, diff)))) = wall_contact(&wall, x, r) else { continue };
            let dist = (diff[0] * diff[0] + diff[1] * diff[1] + diff[2] * diff[2]).sqrt();
            assert_eq!(c.overlap, r - dist, "{x:?}");
            assert_eq!(c.normal, wall.axes[2] * (diff[2] * (1.0 / dist)), "{x:?}");
            faces += 1;
        }
        assert!(faces > 90_000, "only {faces} face contacts");
    }

    /// The aligned path is the general one with the zero terms left out: on a grid of sphere
    /// centres around aligned walls (faces, edges, corners, inside a cuboid, apart) both give
    /// the same contact to the last bit (`==`: a zero's sign is the only freedom).
    #[test]
    fn aligned_contact_is_bitwise_the_general_one() {
        let walls = [
            Wall::rectangle(Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.0, 0.04, 0.0), Vec3::new(0.0, 0.0, 0.2)).unwrap(),
            Wall::rectangle(Vec3::new(0.0, 0.04, 0.0), Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.0, 0.0, -0.2)).unwrap(),
            Wall::cuboid(Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.0, 0.04, 0.0), Vec3::new(-0.005, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.01)).unwrap(),
            Wall::plane(Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0)).unwrap(),
            Wall::rectangle(Vec3::new(0.0, 0.0, 0.05), Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.0, 0.04, 0.0)).unwrap(),
            Wall::rectangle(Vec3::new(0.0, 0.02, 0.0), Vec3::new(0.0, 0.0, 0.2), Vec3::new(0.1, 0.0, 0.0)).unwrap(),
            Wall::cuboid(Vec3::new(0.05, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.01), Vec3::new(0.0, 0.04, 0.0), Vec3::new(-0.005, 0.0, 0.0)).unwrap(),
        ];
        // Every one of the six axis permutations is among them.
        let mut perms: Vec<[usize; 3]> = walls.iter().map(|w| AlignedFrame::of(w).expect("an aligned wall").axis).collect();
        perms.sort();
        perms.dedup();
        assert_eq!(perms.len(), 6, "{perms:?}");
        /// The contact at one centre, through the function `with_wall_contact` picks.
        struct At(Vec3, f64);
        impl WithContact for At {
            type Output = Option<Contact>;
            fn with(self, contact: impl Fn(Vec3, f64) -> Option<Contact>) -> Option<Contact> {
                contact(self.0, self.1)
            }
        }
        let mut compared = 0;
        for wall in &walls {
            assert!(AlignedFrame::of(wall).is_some(), "an aligned wall");
            for a in -6..=26 {
                for b in -3..=11 {
                    for c in -4..=24 {
                        let x = Vec3::new(a as f64 * 0.0043, b as f64 * 0.0041, c as f64 * 0.0097);
                        let general = wall_contact(wall, x, 0.005).map(|c| c.0);
                        assert_eq!(with_wall_contact(wall, At(x, 0.005)), general, "{x:?}");
                        compared += general.is_some() as usize;
                    }
                }
            }
        }
        assert!(compared > 500, "only {compared} contacts compared");
        // A tilted wall has no aligned frame.
        let tilted = Wall::rectangle(Vec3::ZERO, Vec3::new(0.1, 0.0, 0.1), Vec3::new(0.0, 0.1, 0.0)).unwrap();
        assert!(AlignedFrame::of(&tilted).is_none());
    }
}
