//! Pure statistics: distributions, designs, sensitivity and Sobol indices, bootstrap, validation.
//!
//! Everything here is a function of slices and seeds: no files, no threads, no global state.
//! `docs/statistics.md` states the formulas, conventions and measured costs.

pub mod area_metric;
pub mod bootstrap;
pub mod convergence;
pub mod correlation;
pub mod describe;
pub mod design;
pub mod distribution;
pub mod gp;
pub mod level_means;
pub mod normal;
pub mod pbox;
pub mod posterior;
pub mod rank;
pub mod regression;
pub mod seed;
pub mod sensitivity;
pub mod sobol_indices;
pub mod sweep_calibration;
pub mod two_sample;
pub mod two_study;
pub mod variance_interval;
pub mod variance_split;
pub mod vv20;

pub use area_metric::{area_metric, area_metric_empirical, bootstrap_area_metric};
pub use bootstrap::{Bootstrap, Estimate, Interval};
pub use correlation::{pearson, prcc, spearman};
pub use describe::{Describe, describe};
pub use design::{Block, Points, Saltelli, SaltelliLabel, Sobol};
pub use distribution::{Distribution, Fixed, Normal, TruncatedNormal, Uniform};
pub use regression::{Src, src};
pub use seed::{derive_seed, stream};
pub use sensitivity::{CorrelationSensitivity, correlation_sensitivity};
pub use sobol_indices::{SaltelliOutputs, SobolEstimate, SobolIndices, sobol_bootstrap, sobol_indices};
pub use variance_split::{
    CrossedSplit, CrossedSplitEstimate, VarianceSplit, VarianceSplitEstimate, variance_split,
    variance_split_bootstrap, variance_split_crossed, variance_split_crossed_bootstrap,
};
pub use vv20::{Vv20, Vv20Input, vv20};
