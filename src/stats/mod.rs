//! Pure statistics: distributions, designs, sensitivity and Sobol indices, bootstrap, validation.
//! Owned by the statistics work (issue 4).
//!
//! Everything here is a function of slices and seeds: no files, no threads, no global state.
//! `docs/statistics.md` states the formulas, conventions and measured costs.

pub mod design;
pub mod distribution;
pub mod normal;
pub mod seed;

pub use design::{Block, Points, Saltelli, SaltelliLabel, Sobol};
pub use distribution::{Distribution, Fixed, Normal, TruncatedNormal, Uniform};
pub use seed::{derive_seed, stream};
