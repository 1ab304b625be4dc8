//! Gaussian-process surrogate with an explicit noise term, and Sobol indices computed on it.
//!
//! A study's output `y` (an angle of repose) is noisy: the same inputs give different answers.
//! The surrogate models `y = f(x) + e`, `f ~ GP(m, sf2 c)`, `e ~ N(0, sn2)`, on inputs the caller
//! has scaled to the unit cube `[0, 1]^d`, and the sensitivity indices are those of the latent
//! `f` (the part of the output the inputs explain), with the noise share beside them.
//!
//! | file | what it owns |
//! |---|---|
//! | `kernel.rs` | Matérn 5/2 and squared-exponential kernels, their log-length-scale derivatives and spectral densities |
//! | `linalg.rs` | blocked Cholesky factorisation and inverses on nalgebra |
//! | `model.rs` | `Gp`, its stored form `GpData` (what serde writes), the GLS factorisation |
//! | `fit.rs` | likelihood and gradient, bounds, starts, `Gp::fit`, the Wald interval of the noise |
//! | `optim.rs` | box-constrained BFGS with a projected backtracking line search |
//! | `predict.rs` | pointwise and joint posterior, exact joint realisations |
//! | `loo.rs` | closed-form leave-one-out, `Q2`, coverage |
//! | `pathwise.rs` | realisations as functions (random Fourier features + kriging of the residuals) |
//! | `refit.rs` | parametric-bootstrap refits |
//! | `select.rs` | the kernel and mean chosen by restricted likelihood, with the LOO log predictive density beside it |
//! | `sobol.rs` | `S1`, `ST`, variance and noise share with intervals |
//! | `main_effects.rs` | `E[f | x_i]` curves with bands |
//! | `reach.rs` | whether and where `f` reaches a target value: its maximum, the share and the region that reach it |
//! | `random.rs` | the surrogate's random streams and its normal draws |
//!
//! Everything is a function of slices and seeds: no files, no threads, no global state. The same
//! inputs and seeds give bit-identical outputs on one machine (the matrix products run in
//! `matrixmultiply`, whose kernel is chosen by the CPU's features, so another CPU may differ in
//! the last bits).
//!
//! Conventions: inputs are row-major `n x d` slices; `y` is standardised internally and every
//! result is returned in the caller's units; hyperparameters are estimated in
//! `theta = (ln l, ln sf2, ln sn2)`.
//!
//! References: Rasmussen & Williams (2006), *Gaussian Processes for Machine Learning*;
//! Dubrule (1983), "Cross validation of kriging in a unique neighborhood"; Le Gratiet,
//! Cannamela & Iooss (2014), "A Bayesian approach for global sensitivity analysis of
//! (multifidelity) computer codes"; Wilson et al. (2020), "Efficiently sampling functions from
//! Gaussian process posteriors"; Saltelli et al. (2010); Jansen (1999).

pub mod fit;
pub mod kernel;
pub mod linalg;
pub mod loo;
pub mod main_effects;
pub mod model;
pub mod optim;
pub mod pathwise;
pub mod predict;
pub mod random;
pub mod reach;
pub mod refit;
pub mod select;
pub mod sobol;

pub use fit::{FitOptions, Noise};
pub use crate::bootstrap::Estimate;
pub use kernel::Kernel;
pub use loo::Loo;
pub use main_effects::{MainEffect, MainEffectOptions, main_effects};
pub use model::{Gp, GpData, GpError, Hyperparameters, Likelihood, Mean};
pub use predict::{Posterior, Prediction};
pub use reach::{Reach, ReachOptions, candidates, candidates_in, reach, reach_in};
pub use select::{Candidate, Selection, select_model};
pub use sobol::{IntervalRule, Marginal, PointMap, SobolGp, SobolOptions, sobol};
