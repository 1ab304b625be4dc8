//! Plain Monte Carlo: independent uniform points.

use super::Points;
use crate::seed::{rng, uniform_open};

/// `n` independent uniform points in `(0, 1)^d` from `seed`.
pub fn monte_carlo(n: usize, d: usize, seed: u64) -> Points {
    let mut r = rng(seed);
    Points::new(d, (0..n * d).map(|_| uniform_open(&mut r)).collect())
}
