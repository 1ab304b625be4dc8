//! What a posterior says about each input, whether it piles at a bound of its prior, and whether
//! a round of calibration moved it.
//!
//! **Marginals.** Per input over the pooled draws: mean, sd (`n - 1`), the 5 % and 95 %
//! quantiles (type 7 of Hyndman & Fan 1996, as R and NumPy), `shrinkage = post_sd / prior_sd`
//! (1: the data said nothing; near 0: the data fixed it), and the Monte Carlo standard error of
//! the mean, `post_sd / sqrt(ESS)`. The correlation matrix is Pearson's over the pooled draws.
//!
//! **Bound warning.** With `w = hi - lo` the prior width and the band `[lo, lo + 0.02 w]`, the
//! posterior piles at the lower bound when both
//!
//! 1. `q05 <= lo + 0.02 w`: at least 5 % of the posterior lies within 2 % of the width of the
//!    bound, and
//! 2. the posterior's share of the band is at least twice the prior's:
//!    `P_post(band) >= 2 P_prior(band)`.
//!
//! (mirrored at the upper bound with `q95` and `[hi - 0.02 w, hi]`). The ratio of posterior to
//! prior density is the normalised likelihood, so (2) says the data favour the bound's
//! neighbourhood at least twice as much as the prior's range on average: the density at the
//! bound is well above the density away from it, once the prior's own shape is divided out. A
//! flat posterior on a wide prior has `q05` at 5 % of the width and a ratio of 1, and never
//! warns; a truncated normal prior centred on the bound piles there by itself, satisfies (1),
//! and does not warn either unless the data add to it. A uniform prior that satisfies (1) has
//! a ratio of at least 2.5, so for it (1) decides. A posterior whose bulk sits within 2 % of
//! the width of a bound warns even if its peak is a little inside: there the prior range no
//! longer leaves room on that side.
//!
//! **Convergence between rounds.** Round `r` has converged when every calibrated input's
//! posterior mean and sd each moved by less than `tolerance x w` from round `r - 1`. The prior
//! width is the one scale that every input has, does not change between rounds and does not
//! shrink to zero as the posterior sharpens (a rule relative to `post_sd` would never be met
//! by a well-identified input's noise); the sd is included because a round that only narrows
//! the posterior has still changed the answer. The moves include Monte Carlo noise, about
//! `mcse_mean` for the mean: a tolerance below a few `mcse_mean / w` measures the sampler
//! rather than the calibration.

use crate::posterior::error::PosteriorError;
use crate::posterior::metropolis::{Posterior, Samples};
use crate::posterior::prior::Prior;
use serde::{Deserialize, Serialize};

/// The width of the band at each bound, as a fraction of the prior width.
pub const BOUND_BAND: f64 = 0.02;
/// The least posterior-to-prior ratio of the band's mass for a warning.
pub const BOUND_LIFT: f64 = 2.0;

/// Which bound of its prior a posterior piles at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundSide {
    Lower,
    Upper,
    /// Both at once (a posterior split between the two ends).
    Both,
}

/// The posterior of one input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Marginal {
    pub post_mean: f64,
    pub post_sd: f64,
    /// The 5 % quantile.
    pub post_q05: f64,
    /// The 95 % quantile.
    pub post_q95: f64,
    /// The prior's own mean.
    pub prior_mean: f64,
    /// The prior's own sd.
    pub prior_sd: f64,
    /// `post_sd / prior_sd`.
    pub shrinkage: f64,
    /// Split R-hat.
    pub r_hat: f64,
    /// Effective sample size of the pooled draws.
    pub ess: f64,
    /// Monte Carlo standard error of `post_mean`, `post_sd / sqrt(ess)`.
    pub mcse_mean: f64,
    /// The bound the posterior piles at, if any (the rule in the module docs).
    pub at_bound: Option<BoundSide>,
}

/// Every input's marginal and the posterior correlation matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub marginals: Vec<Marginal>,
    /// `correlation[i][j]`, Pearson over the pooled draws (1 on the diagonal).
    pub correlation: Vec<Vec<f64>>,
}

impl Summary {
    /// One line per input whose posterior piles at a bound, named by `names` (the inputs' names
    /// in the study file, in the priors' order).
    pub fn warnings(&self, priors: &[Prior], names: &[&str]) -> Vec<String> {
        let mut out = Vec::new();
        for ((m, p), name) in self.marginals.iter().zip(priors).zip(names) {
            let (lo, hi) = p.bounds();
            let side = match m.at_bound {
                None => continue,
                Some(BoundSide::Lower) => format!("the lower bound {lo}"),
                Some(BoundSide::Upper) => format!("the upper bound {hi}"),
                Some(BoundSide::Both) => format!("both bounds {lo} and {hi}"),
            };
            out.push(format!(
                "{name}: the posterior piles at {side} of its prior (90 % interval [{:.4}, {:.4}]): \
                 the data favour values at or beyond the prior's range; widen it if the physics allows",
                m.post_q05, m.post_q95
            ));
        }
        out
    }
}

/// The type-7 quantile at `p` of ascending `sorted` (non-empty).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let ss: f64 = x.iter().map(|v| (v - mean) * (v - mean)).sum();
    (mean, (ss / (n - 1.0)).sqrt())
}

/// The bound that `draws` (one input, pooled) pile at under `prior`, by the rule in the module
/// docs; `None` for no draws.
pub fn bound_warning(prior: &Prior, draws: &[f64]) -> Option<BoundSide> {
    if draws.is_empty() {
        return None;
    }
    let mut sorted = draws.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    let (lo, hi) = prior.bounds();
    let band = BOUND_BAND * (hi - lo);
    let n = sorted.len() as f64;
    let lower_share = sorted.partition_point(|&x| x <= lo + band) as f64 / n;
    let upper_share = (sorted.len() - sorted.partition_point(|&x| x < hi - band)) as f64 / n;
    let lower =
        quantile_sorted(&sorted, 0.05) <= lo + band && lower_share >= BOUND_LIFT * prior.cdf(lo + band);
    let upper = quantile_sorted(&sorted, 0.95) >= hi - band
        && upper_share >= BOUND_LIFT * (1.0 - prior.cdf(hi - band));
    match (lower, upper) {
        (true, true) => Some(BoundSide::Both),
        (true, false) => Some(BoundSide::Lower),
        (false, true) => Some(BoundSide::Upper),
        (false, false) => None,
    }
}

/// The Pearson correlation matrix of the pooled draws (NaN off the diagonal for an input that
/// never moved).
pub fn correlation(samples: &Samples) -> Vec<Vec<f64>> {
    let d = samples.dim;
    let cols: Vec<Vec<f64>> = (0..d).map(|i| samples.pooled_input(i)).collect();
    let centred: Vec<Vec<f64>> = cols
        .iter()
        .map(|c| {
            let m = c.iter().sum::<f64>() / c.len() as f64;
            c.iter().map(|v| v - m).collect()
        })
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let norms: Vec<f64> = centred.iter().map(|c| dot(c, c).sqrt()).collect();
    let mut r = vec![vec![1.0; d]; d];
    for i in 0..d {
        for j in 0..i {
            let v = dot(&centred[i], &centred[j]) / (norms[i] * norms[j]);
            r[i][j] = v;
            r[j][i] = v;
        }
    }
    r
}

/// The marginals and correlation of `posterior` under `priors`.
pub fn summarize(priors: &[Prior], posterior: &Posterior) -> Result<Summary, PosteriorError> {
    let s = &posterior.samples;
    if priors.len() != s.dim {
        return Err(PosteriorError::Dimension { expected: priors.len(), found: s.dim });
    }
    let marginals = priors
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut x = s.pooled_input(i);
            let (post_mean, post_sd) = mean_sd(&x);
            let at_bound = bound_warning(p, &x);
            x.sort_unstable_by(f64::total_cmp);
            let ess = posterior.diagnostics.ess[i];
            Marginal {
                post_mean,
                post_sd,
                post_q05: quantile_sorted(&x, 0.05),
                post_q95: quantile_sorted(&x, 0.95),
                prior_mean: p.mean(),
                prior_sd: p.sd(),
                shrinkage: post_sd / p.sd(),
                r_hat: posterior.diagnostics.r_hat[i],
                ess,
                mcse_mean: post_sd / ess.sqrt(),
                at_bound,
            }
        })
        .collect();
    Ok(Summary { marginals, correlation: correlation(s) })
}

/// How far one input's posterior moved between two rounds, in prior widths.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RoundShift {
    /// `|post_mean - previous post_mean| / w`.
    pub mean_shift: f64,
    /// `|post_sd - previous post_sd| / w`.
    pub sd_shift: f64,
}

/// Whether a round moved the posterior: [`round_convergence`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundConvergence {
    /// Every shift below the tolerance.
    pub converged: bool,
    /// Per input.
    pub shifts: Vec<RoundShift>,
}

/// The convergence rule between rounds: converged when every input's posterior mean and sd each
/// moved by less than `tolerance x (hi - lo)` of its prior (e.g. `tolerance = 0.01`).
pub fn round_convergence(
    priors: &[Prior],
    previous: &[Marginal],
    current: &[Marginal],
    tolerance: f64,
) -> Result<RoundConvergence, PosteriorError> {
    for found in [previous.len(), current.len()] {
        if found != priors.len() {
            return Err(PosteriorError::Dimension { expected: priors.len(), found });
        }
    }
    let shifts: Vec<RoundShift> = priors
        .iter()
        .zip(previous.iter().zip(current))
        .map(|(p, (a, b))| RoundShift {
            mean_shift: (b.post_mean - a.post_mean).abs() / p.width(),
            sd_shift: (b.post_sd - a.post_sd).abs() / p.width(),
        })
        .collect();
    let converged = shifts.iter().all(|s| s.mean_shift < tolerance && s.sd_shift < tolerance);
    Ok(RoundConvergence { converged, shifts })
}
