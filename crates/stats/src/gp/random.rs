//! The surrogate's random streams and its normal draws. Generators, uniforms and bounded integers
//! are the crate's ([`crate::seed`]); normals are Box-Muller pairs on two open uniforms with
//! libm's `log`, `sin` and `cos`, so they depend neither on `rand`'s version nor on the
//! platform's maths library.

pub use crate::seed::{below, derive_seed as derive, rng, uniform_open};
use rand::Rng;

/// Streams of [`derive()`] inside the module, so the starts, the bootstrap draws, the refits'
/// realisations and the Monte Carlo designs never share numbers.
pub mod stream {
    /// Random starts of the optimiser.
    pub const STARTS: u64 = 11;
    /// The subset the starts are run on when there are many runs.
    pub const SUBSET: u64 = 12;
    /// Parametric-bootstrap data sets.
    pub const REFIT: u64 = 13;
    /// Posterior realisations (frequencies, weights, noise).
    pub const REALISATION: u64 = 14;
    /// Monte Carlo designs of the index estimators.
    pub const DESIGN: u64 = 15;
    /// Resampling of the large design of the mean function.
    pub const RESAMPLE: u64 = 16;
}

/// Fills `out` with independent standard normals (Box-Muller, both values of each pair used).
pub fn fill_normal(rng: &mut impl Rng, out: &mut [f64]) {
    let mut chunks = out.chunks_exact_mut(2);
    for pair in &mut chunks {
        let (a, b) = box_muller(rng);
        pair[0] = a;
        pair[1] = b;
    }
    if let [last] = chunks.into_remainder() {
        *last = box_muller(rng).0;
    }
}

fn box_muller(rng: &mut impl Rng) -> (f64, f64) {
    let radius = libm::sqrt(-2.0 * libm::log(uniform_open(rng)));
    let angle = std::f64::consts::TAU * uniform_open(rng);
    (radius * libm::cos(angle), radius * libm::sin(angle))
}
