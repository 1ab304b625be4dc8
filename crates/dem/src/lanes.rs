//! Several contacts side by side: `f64` lanes (`Lanes<L>`, `[f64; L]`) and 3-vectors of lanes
//! (`Vec3s<L>`), with the contact law's operations applied lane by lane.
//!
//! Why: the law is most of the force loops' work and has the same operations for every contact,
//! so the loops evaluate it for [`WIDTH`] contacts at once. Written as plain per-lane loops over
//! fixed arrays, the compiler turns them into packed instructions (`ymm` in the AVX2 copy of
//! [`super::isa`], `xmm` pairs in the baseline). Each lane performs exactly the IEEE operations
//! of the scalar formula, in the same order (`Vec3s::dot` adds `x, y, z` as `Vec3::dot` does, no
//! fused multiply-add), and a branch becomes a [`select`] of both outcomes, so a lane's result is
//! bitwise the scalar result and does not depend on its neighbours. `L = 1` is the scalar law.

use super::vec3::Vec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// How many contacts the force loops evaluate at once: four `f64` fill a 256-bit register.
pub const WIDTH: usize = 4;

/// One `f64` per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const L: usize>(pub [f64; L]);

/// One condition per lane, as the packed compare instructions give it: all bits set (`-1`) for
/// true, none for false (a `bool` per lane would be unpacked to bytes and back).
pub type Mask<const L: usize> = [i64; L];

/// A mask with every lane `m`.
#[inline(always)]
pub fn mask<const L: usize>(m: bool) -> Mask<L> {
    [-(m as i64); L]
}

/// Lane `l` of a mask.
#[inline(always)]
pub fn lane<const L: usize>(m: &Mask<L>, l: usize) -> bool {
    m[l] != 0
}

#[inline(always)]
fn map<const L: usize>(f: impl Fn(usize) -> f64) -> Lanes<L> {
    let mut r = [0.0; L];
    for (l, r) in r.iter_mut().enumerate() {
        *r = f(l);
    }
    Lanes(r)
}

#[inline(always)]
fn test<const L: usize>(f: impl Fn(usize) -> bool) -> Mask<L> {
    let mut r = [0; L];
    for (l, r) in r.iter_mut().enumerate() {
        *r = -(f(l) as i64);
    }
    r
}

impl<const L: usize> Lanes<L> {
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Lanes([v; L])
    }
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        map(|l| self.0[l].sqrt())
    }
    /// `f64::max` per lane (the same NaN rule).
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        map(|l| self.0[l].max(o.0[l]))
    }
    #[inline(always)]
    pub fn min(self, o: Self) -> Self {
        map(|l| self.0[l].min(o.0[l]))
    }
    #[inline(always)]
    pub fn gt(self, o: Self) -> Mask<L> {
        test(|l| self.0[l] > o.0[l])
    }
    #[inline(always)]
    pub fn ge(self, o: Self) -> Mask<L> {
        test(|l| self.0[l] >= o.0[l])
    }
    #[inline(always)]
    pub fn lt(self, o: Self) -> Mask<L> {
        test(|l| self.0[l] < o.0[l])
    }
    #[inline(always)]
    pub fn ne(self, o: Self) -> Mask<L> {
        test(|l| self.0[l] != o.0[l])
    }
}

impl<const L: usize> Add for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        map(|l| self.0[l] + o.0[l])
    }
}
impl<const L: usize> Sub for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        map(|l| self.0[l] - o.0[l])
    }
}
impl<const L: usize> Mul for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        map(|l| self.0[l] * o.0[l])
    }
}
impl<const L: usize> Div for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        map(|l| self.0[l] / o.0[l])
    }
}
impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        map(|l| -self.0[l])
    }
}

/// `a` where `m`, else `b`, lane by lane: a branch of the scalar law with both arms computed.
#[inline(always)]
pub fn select<const L: usize>(m: Mask<L>, a: Lanes<L>, b: Lanes<L>) -> Lanes<L> {
    // By bits, so that it stays one packed and/and-not/or (exact for every value, NaN too).
    map(|l| f64::from_bits((a.0[l].to_bits() & m[l] as u64) | (b.0[l].to_bits() & !(m[l] as u64))))
}

/// `select` for vectors.
#[inline(always)]
pub fn select3<const L: usize>(m: Mask<L>, a: Vec3s<L>, b: Vec3s<L>) -> Vec3s<L> {
    Vec3s { x: select(m, a.x, b.x), y: select(m, a.y, b.y), z: select(m, a.z, b.z) }
}

#[inline(always)]
pub fn and<const L: usize>(a: Mask<L>, b: Mask<L>) -> Mask<L> {
    std::array::from_fn(|l| a[l] & b[l])
}

#[inline(always)]
pub fn not<const L: usize>(a: Mask<L>) -> Mask<L> {
    std::array::from_fn(|l| !a[l])
}

/// Whether any lane's condition holds: lets a loop skip an arm no lane takes (a resting pile
/// rarely slides or rotates a spring), which changes no lane's result.
#[inline(always)]
pub fn any<const L: usize>(a: Mask<L>) -> bool {
    a.iter().fold(0, |acc, &m| acc | m) != 0
}

/// A 3-vector per lane, stored by component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vec3s<const L: usize> {
    pub x: Lanes<L>,
    pub y: Lanes<L>,
    pub z: Lanes<L>,
}

impl<const L: usize> Vec3s<L> {
    #[inline(always)]
    pub fn splat(v: Vec3) -> Self {
        Vec3s { x: Lanes::splat(v.x), y: Lanes::splat(v.y), z: Lanes::splat(v.z) }
    }
    /// The vectors of the lanes, one per lane.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> Vec3) -> Self {
        let mut v = Vec3s::splat(Vec3::ZERO);
        for l in 0..L {
            v.set(l, f(l));
        }
        v
    }
    #[inline(always)]
    pub fn get(&self, l: usize) -> Vec3 {
        Vec3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }
    #[inline(always)]
    pub fn set(&mut self, l: usize, v: Vec3) {
        (self.x.0[l], self.y.0[l], self.z.0[l]) = (v.x, v.y, v.z);
    }
    /// In the order of [`Vec3::dot`].
    #[inline(always)]
    pub fn dot(self, o: Self) -> Lanes<L> {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn norm2(self) -> Lanes<L> {
        self.dot(self)
    }
    /// In the order of [`Vec3::cross`].
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Vec3s { x: self.y * o.z - self.z * o.y, y: self.z * o.x - self.x * o.z, z: self.x * o.y - self.y * o.x }
    }
    /// Each component times the lane's scalar.
    #[inline(always)]
    pub fn scale(self, s: Lanes<L>) -> Self {
        Vec3s { x: self.x * s, y: self.y * s, z: self.z * s }
    }
}

impl<const L: usize> Add for Vec3s<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Vec3s { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}
impl<const L: usize> Sub for Vec3s<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Vec3s { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_operations_are_the_scalar_ones() {
        let a = Vec3::new(0.3, -1.7e-3, 2.5);
        let b = Vec3::new(-4.1, 0.9, 1e-9);
        let (va, vb) = (Vec3s::<4>::from_fn(|l| a * (l as f64 + 1.0)), Vec3s::<4>::from_fn(|l| b * (l as f64 - 1.5)));
        for l in 0..4 {
            let (al, bl) = (a * (l as f64 + 1.0), b * (l as f64 - 1.5));
            assert_eq!(va.dot(vb).0[l], al.dot(bl));
            assert_eq!(va.cross(vb).get(l), al.cross(bl));
            assert_eq!((va - vb).norm2().0[l], (al - bl).norm2());
        }
        let m = [-1, 0, 0, -1];
        let s = select(m, Lanes([1.0; 4]), Lanes([2.0; 4]));
        assert_eq!(s.0, [1.0, 2.0, 2.0, 1.0]);
        assert!(any(m) && !any(not(mask::<4>(true))) && lane(&m, 3) && !lane(&m, 1));
        assert_eq!(Lanes([f64::NAN, 1.0, -0.0, 3.0]).max(Lanes::splat(0.0)).0[..2], [0.0, 1.0]);
    }
}
