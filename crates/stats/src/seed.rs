//! Seeds and generators: every random number in a study derives from the study seed.
//!
//! A run's seed is a pure function of `(study_seed, stream, index)`, so results do not depend on
//! which worker ran what, or in what order. Streams keep unrelated uses apart (the run's own
//! randomness, the initial placement, the design, the bootstrap), so adding runs or changing the
//! bootstrap never moves another stream's numbers.
//!
//! The generator is `rand_pcg::Pcg64Mcg` built with `Pcg64Mcg::new` from a state we derive
//! ourselves, and uniforms and bounded integers are drawn from `next_u64` by fixed rules below, so
//! the numbers are fixed by these algorithms rather than by `rand`'s version.

use rand::Rng;
use rand_pcg::Pcg64Mcg;

/// Named streams for [`derive_seed`]. Any `u64` works; these are the ones the tool uses.
pub mod stream {
    /// The run's own randomness (everything that is not the initial placement).
    pub const RUN: u64 = 1;
    /// The initial placement of a run.
    pub const PLACEMENT: u64 = 2;
    /// The parameter design (Monte Carlo draws, Latin hypercube permutations, Sobol scrambling).
    pub const DESIGN: u64 = 3;
    /// Bootstrap resampling in summaries.
    pub const BOOTSTRAP: u64 = 4;
}

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijection on `u64` whose output bits
/// each depend on every input bit.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of item `index` of `stream` in a study seeded with `study_seed`.
///
/// Chained SplitMix64: each argument is mixed in through a full-avalanche step, so neighbouring
/// indices, streams or study seeds give unrelated seeds.
pub fn derive_seed(study_seed: u64, stream: u64, index: u64) -> u64 {
    splitmix64(splitmix64(splitmix64(study_seed) ^ stream) ^ index)
}

/// A `Pcg64Mcg` whose 128-bit state is two SplitMix64 words of `seed` (never the zero-ish states
/// a raw small integer would give).
pub fn rng(seed: u64) -> Pcg64Mcg {
    let hi = splitmix64(seed);
    let lo = splitmix64(seed ^ 0xD1B5_4A32_D192_ED03);
    Pcg64Mcg::new((u128::from(hi) << 64) | u128::from(lo))
}

/// A uniform number in the open interval (0, 1): 53 random bits, offset by half a step, so an
/// inverse CDF of an unbounded distribution never sees 0.
pub fn uniform_open(rng: &mut impl Rng) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// A uniform integer in `0..n` without modulo bias (Lemire 2019, multiply-and-reject).
/// `n` must be positive.
pub fn below(rng: &mut impl Rng, n: u64) -> u64 {
    assert!(n > 0, "below(0) has no value");
    let threshold = n.wrapping_neg() % n;
    loop {
        let m = u128::from(rng.next_u64()) * u128::from(n);
        if (m as u64) >= threshold {
            return (m >> 64) as u64;
        }
    }
}

/// A standard normal number by the inverse CDF of one [`uniform_open`] (one `next_u64` a draw,
/// never infinite).
pub fn standard_normal(rng: &mut impl Rng) -> f64 {
    crate::normal::quantile(uniform_open(rng))
}

/// Shuffles `items` in place (Fisher-Yates with [`below`]).
pub fn shuffle<T>(rng: &mut impl Rng, items: &mut [T]) {
    for i in (1..items.len()).rev() {
        let j = below(rng, i as u64 + 1) as usize;
        items.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_reference_vector() {
        // First outputs of the reference SplitMix64 generator seeded with 0 (state advanced by
        // the golden gamma, then finalised): 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4.
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
        assert_eq!(splitmix64(0x9E37_79B9_7F4A_7C15), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn below_is_unbiased_on_small_ranges() {
        let mut r = rng(7);
        let mut counts = [0u32; 3];
        for _ in 0..300_000 {
            counts[below(&mut r, 3) as usize] += 1;
        }
        // each count ~ Binomial(300000, 1/3): sd = 258; allow 5 sd
        for c in counts {
            assert!((c as f64 - 100_000.0).abs() < 5.0 * 258.0, "{counts:?}");
        }
    }
}
