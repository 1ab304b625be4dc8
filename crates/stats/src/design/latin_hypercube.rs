//! Latin hypercube sampling (McKay, Beckman & Conover 1979).

use super::Points;
use crate::seed::{rng, shuffle, uniform_open};

/// `n` points in `(0, 1)^d` with exactly one point in each stratum `[k/n, (k+1)/n)` of every
/// coordinate: coordinate `j` of point `i` lies in stratum `perm_j[i]`, uniformly inside it.
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Points {
    let mut r = rng(seed);
    let mut data = vec![0.0; n * d];
    let mut perm: Vec<usize> = (0..n).collect();
    let scale = n as f64;
    for j in 0..d {
        shuffle(&mut r, &mut perm);
        for (i, &stratum) in perm.iter().enumerate() {
            let x = (stratum as f64 + uniform_open(&mut r)) / scale;
            // `stratum + u` can round up to the next integer when u is within an ulp of 1;
            // pull such a point back below the stratum's upper edge
            let edge = (stratum + 1) as f64 / scale;
            data[i * d + j] = if x < edge { x } else { f64::from_bits(edge.to_bits() - 1) };
        }
    }
    Points::new(d, data)
}
