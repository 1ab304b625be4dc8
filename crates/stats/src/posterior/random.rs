//! The posterior sampler's random streams; generators and draws are the crate's
//! ([`crate::seed`]).

pub use crate::seed::{below, derive_seed, rng, standard_normal, uniform_open};

/// The streams of one calibration's seed: unrelated uses never share numbers, so changing the
/// number of chains or the design's size moves no other stream.
pub mod stream {
    /// The starting points of the chains (index: chain).
    pub const START: u64 = 1;
    /// The proposals and acceptance draws of a chain (index: chain).
    pub const CHAIN: u64 = 2;
    /// The candidate pool of the next round's design (index 0).
    pub const DESIGN: u64 = 3;
}
