//! Bayesian calibration: which values of a few model inputs make the simulated mean angle (and,
//! optionally, its spread) match an experiment, given an emulator of the simulation.
//!
//! The emulator comes in as closures: the caller builds `ln L(theta)` from
//! [`likelihood::mean_log_likelihood`] and [`likelihood::sd_log_likelihood`] with the emulator's
//! numbers at `theta`, and this module does the rest:
//!
//! 1. [`prior`]: a uniform or truncated normal prior on each input's physical range;
//! 2. [`metropolis`]: several chains of adaptive random-walk Metropolis on the logit of each
//!    input, burn-in, thinning, acceptance rates;
//! 3. [`diagnostics`]: split R-hat and effective sample size per input;
//! 4. [`summary`]: posterior mean, sd, 5 % and 95 % quantiles, shrinkage, the correlation
//!    matrix, the warning when a posterior piles at a bound, and the convergence rule between
//!    rounds;
//! 5. [`next_round`]: the design points of the next round of simulations.
//!
//! Everything is a function of its arguments and a seed: no files, no threads, no global state.
//! The same inputs and seed give bit-identical draws.
//!
//! ```
//! use uq_stats::posterior::*;
//! let priors = [Prior::Uniform { lo: 0.0, hi: 0.1 }];
//! let target = MeanTarget { mean: 40.9, se: 0.4 };
//! // a stand-in for the emulator: mean angle and its uncertainty at theta
//! let emulator = |t: &[f64]| (30.0 + 300.0 * t[0], 0.5);
//! let ll = |t: &[f64]| {
//!     let (m, s) = emulator(t);
//!     mean_log_likelihood(&target, m, s)
//! };
//! let options = SamplerOptions { burn_in: 500, steps: 1000, ..SamplerOptions::default() };
//! let post = sample_posterior(&priors, ll, &options).unwrap();
//! let summary = summarize(&priors, &post).unwrap();
//! assert!((summary.marginals[0].post_mean - 10.9 / 300.0).abs() < 0.002);
//! let design = next_round_design(&priors, &post.samples, 8, 1).unwrap();
//! assert_eq!(design.len(), 8);
//! ```

pub mod diagnostics;
pub mod error;
pub mod likelihood;
pub mod metropolis;
pub mod next_round;
pub mod prior;
pub mod random;
pub mod summary;
pub mod transform;

pub use diagnostics::{Diagnostics, effective_sample_size, split_r_hat};
pub use error::PosteriorError;
pub use likelihood::{MeanTarget, SdTarget, mean_log_likelihood, sd_log_likelihood};
pub use metropolis::{Posterior, SamplerOptions, Samples, Start, sample_posterior};
pub use next_round::next_round_design;
pub use prior::Prior;
pub use summary::{
    BoundSide, Marginal, RoundConvergence, RoundShift, Summary, bound_warning, round_convergence, summarize,
};
