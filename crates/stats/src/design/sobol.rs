//! The Sobol sequence (Sobol 1967) with Joe & Kuo's direction numbers, optionally scrambled by a
//! random linear matrix scramble plus a digital shift (Matousek 1998; Owen 2003).
//!
//! Digits are held in 64-bit words, most significant bit = first binary digit. The unscrambled
//! sequence has 32 digits. Scrambling multiplies every point by a random lower-triangular binary
//! matrix `L` with unit diagonal (64 x 64, so the scramble also fills digits 33..64) and XORs a
//! random shift. `L` is linear over GF(2), so scrambling the direction numbers once scrambles every
//! point; and because `L` is triangular with unit diagonal, the first `m` digits of a point are a
//! bijection of its unscrambled first `m` digits, so every net property of the sequence survives.

use super::{Points, bad_design, joe_kuo::JOE_KUO};
use uq_base::InputError;
use crate::seed::rng;
use rand::Rng;

/// The number of dimensions with direction numbers (dimension 1 plus Joe & Kuo's rows).
pub const MAX_SOBOL_DIM: usize = 1 + JOE_KUO.len();

/// Unscrambled digits per coordinate; the sequence has `2^BITS` distinct points.
const BITS: usize = 32;

/// A Sobol sequence generator in Gray-code order (the order of Joe & Kuo's own program).
#[derive(Debug, Clone)]
pub struct Sobol {
    /// `directions[j][k]`: direction number `V_{k+1}` of dimension `j`, possibly scrambled.
    directions: Vec<[u64; BITS]>,
    /// Digital shift per dimension (zero when unscrambled).
    shift: Vec<u64>,
}

/// Direction numbers `V_1..V_32` of dimension `j` (0-based), as 32-digit fractions in a `u64`'s
/// upper half: the Bratley-Fox recurrence
/// `V_k = V_{k-s} ^ (V_{k-s} >> s) ^ sum_{i<s} a_i V_{k-i}`.
fn directions(j: usize) -> [u64; BITS] {
    let mut v = [0u32; BITS];
    if j == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1 << (31 - k);
        }
    } else {
        let (s, a, m) = JOE_KUO[j - 1];
        let s = s as usize;
        for k in 0..BITS {
            v[k] = if k < s {
                m[k] << (31 - k)
            } else {
                let mut x = v[k - s] ^ (v[k - s] >> s);
                for i in 1..s {
                    if (a >> (s - 1 - i)) & 1 == 1 {
                        x ^= v[k - i];
                    }
                }
                x
            };
        }
    }
    v.map(|x| u64::from(x) << 32)
}

impl Sobol {
    /// The plain sequence in `d` dimensions (its first point is the origin).
    pub fn unscrambled(d: usize) -> Result<Self, InputError> {
        check_dim(d)?;
        Ok(Sobol { directions: (0..d).map(directions).collect(), shift: vec![0; d] })
    }

    /// The sequence scrambled from `seed`: a random linear matrix scramble and digital shift.
    pub fn scrambled(d: usize, seed: u64) -> Result<Self, InputError> {
        let mut sobol = Self::unscrambled(d)?;
        let mut r = rng(seed);
        for (dirs, shift) in sobol.directions.iter_mut().zip(&mut sobol.shift) {
            // column `l` of L: its diagonal digit and random digits below it
            let columns: [u64; 64] = std::array::from_fn(|l| {
                let diagonal = 1u64 << (63 - l);
                diagonal | (r.next_u64() & (diagonal - 1))
            });
            for v in dirs.iter_mut() {
                let mut y = 0;
                for (l, column) in columns.iter().enumerate() {
                    if (*v >> (63 - l)) & 1 == 1 {
                        y ^= column;
                    }
                }
                *v = y;
            }
            *shift = r.next_u64();
        }
        Ok(sobol)
    }

    /// The dimension.
    pub fn dim(&self) -> usize {
        self.directions.len()
    }

    /// The first `n` points as 64-digit binary fractions, row-major (`n <= 2^32`).
    pub fn integers(&self, n: usize) -> Vec<u64> {
        assert!(n as u64 <= 1 << BITS, "a 32-digit Sobol sequence has 2^32 points");
        let d = self.dim();
        let mut out = Vec::with_capacity(n * d);
        let mut x = self.shift.clone();
        for i in 0..n {
            if i > 0 {
                // Gray code: point i differs from point i-1 by direction number c, the index of
                // the lowest zero bit of i-1
                let c = (i - 1).trailing_ones() as usize;
                for (xj, dirs) in x.iter_mut().zip(&self.directions) {
                    *xj ^= dirs[c];
                }
            }
            out.extend_from_slice(&x);
        }
        out
    }

    /// The first `n` points in `(0, 1)^d`: the top 53 digits, offset by half a unit in the last.
    pub fn points(&self, n: usize) -> Points {
        let to_unit = |x: u64| ((x >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        Points::new(self.dim(), self.integers(n).into_iter().map(to_unit).collect())
    }
}

fn check_dim(d: usize) -> Result<(), InputError> {
    if (1..=MAX_SOBOL_DIM).contains(&d) {
        Ok(())
    } else {
        Err(bad_design(
            "design",
            format!("a Sobol sequence here has 1 to {MAX_SOBOL_DIM} dimensions, not {d}"),
        ))
    }
}

/// `n` points of a scrambled Sobol sequence in `(0, 1)^d` from `seed`. Every aligned block of
/// `2^m` points is balanced in every coordinate; take `n` a power of two for the full benefit.
pub fn sobol(n: usize, d: usize, seed: u64) -> Result<Points, InputError> {
    Ok(Sobol::scrambled(d, seed)?.points(n))
}
