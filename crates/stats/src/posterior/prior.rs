//! Priors of the calibrated inputs: uniform, or a normal truncated to the input's physical range.
//!
//! `lo` and `hi` are the physical range and always finite: a calibrated input is a model
//! parameter with limits (a friction coefficient in [0, 1], a box width between what fits and
//! what is built), and the sampler maps `(lo, hi)` onto the real line.
//!
//! Uniform on `[lo, hi]`: density `1 / (hi - lo)`, mean `(lo + hi) / 2`, sd `(hi - lo) / sqrt 12`.
//!
//! Truncated normal: `N(mean, sd^2)` restricted to `[lo, hi]`. With `alpha = (lo - mean) / sd`,
//! `beta = (hi - mean) / sd` and `Z = Phi(beta) - Phi(alpha)` (computed in whichever tail keeps
//! its digits), the density is `phi((x - mean) / sd) / (sd Z)` and (Johnson, Kotz & Balakrishnan
//! 1994, ch. 13)
//!
//! - mean: `mean + sd (phi(alpha) - phi(beta)) / Z`;
//! - variance: `sd^2 [1 + (alpha phi(alpha) - beta phi(beta)) / Z - ((phi(alpha) - phi(beta)) / Z)^2]`;
//! - quantile: `mean + sd Phi^-1(Phi(alpha) + u Z)`, through the upper tail when `alpha >= 0`.
//!
//! Draws are by inverse CDF of one uniform, so one draw costs one `next_u64`.

// `!(a < b)` on purpose: a NaN parameter must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::normal::{self, LN_SQRT_2PI};
use crate::posterior::random::uniform_open;
use rand::Rng;
use serde::{Deserialize, Serialize};

/// The prior of one calibrated input. Check it with [`Prior::check`] (the sampler does).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Prior {
    /// Uniform on `[lo, hi]`.
    Uniform { lo: f64, hi: f64 },
    /// `N(mean, sd^2)` truncated to `[lo, hi]`.
    TruncatedNormal { mean: f64, sd: f64, lo: f64, hi: f64 },
}

impl Prior {
    /// Why the prior is not a distribution, if it is not: `lo < hi` both finite; for the
    /// truncated normal `mean` finite, `sd > 0` finite, and a probability mass inside `[lo, hi]`
    /// that does not round to zero.
    pub fn check(&self) -> Result<(), String> {
        let (lo, hi) = self.bounds();
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(format!("the range [{lo}, {hi}] must be finite"));
        }
        if !(lo < hi) {
            return Err(format!("the range [{lo}, {hi}] is empty (need lo < hi)"));
        }
        if let Prior::TruncatedNormal { mean, sd, .. } = *self {
            if !mean.is_finite() {
                return Err(format!("mean {mean} is not a finite number"));
            }
            if !(sd > 0.0 && sd.is_finite()) {
                return Err(format!("sd {sd} is outside the allowed range (0, inf)"));
            }
            if !(self.mass() > 0.0) {
                return Err(format!("N({mean}, {sd}^2) has no probability mass left in [{lo}, {hi}]"));
            }
        }
        Ok(())
    }

    /// The physical range `(lo, hi)`.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Prior::Uniform { lo, hi } | Prior::TruncatedNormal { lo, hi, .. } => (lo, hi),
        }
    }

    /// The prior width `hi - lo`: the unit of the bound warning and of the convergence rule.
    pub fn width(&self) -> f64 {
        let (lo, hi) = self.bounds();
        hi - lo
    }

    /// The log density at `x` (`-inf` outside `[lo, hi]`).
    pub fn log_density(&self, x: f64) -> f64 {
        let (lo, hi) = self.bounds();
        if !(lo <= x && x <= hi) {
            return f64::NEG_INFINITY;
        }
        match *self {
            Prior::Uniform { .. } => -(hi - lo).ln(),
            Prior::TruncatedNormal { mean, sd, .. } => {
                let z = (x - mean) / sd;
                -0.5 * z * z - LN_SQRT_2PI - sd.ln() - self.mass().ln()
            }
        }
    }

    /// The CDF at `x`.
    pub fn cdf(&self, x: f64) -> f64 {
        let (lo, hi) = self.bounds();
        if x <= lo {
            return 0.0;
        }
        if x >= hi {
            return 1.0;
        }
        match *self {
            Prior::Uniform { .. } => (x - lo) / (hi - lo),
            Prior::TruncatedNormal { mean, sd, .. } => {
                let (alpha, _) = self.standardised_bounds();
                let z = (x - mean) / sd;
                let p = if alpha >= 0.0 {
                    normal::sf(alpha) - normal::sf(z)
                } else {
                    normal::cdf(z) - normal::cdf(alpha)
                };
                (p / self.mass()).clamp(0.0, 1.0)
            }
        }
    }

    /// The quantile at `u` in [0, 1], always inside `[lo, hi]`.
    pub fn quantile(&self, u: f64) -> f64 {
        let (lo, hi) = self.bounds();
        match *self {
            Prior::Uniform { .. } => (lo + u * (hi - lo)).clamp(lo, hi),
            Prior::TruncatedNormal { mean, sd, .. } => {
                let (alpha, _) = self.standardised_bounds();
                let z = if alpha >= 0.0 {
                    // upper tail: count down from Q(alpha) so small masses keep their digits
                    normal::isf(normal::sf(alpha) - u * self.mass())
                } else {
                    normal::quantile(normal::cdf(alpha) + u * self.mass())
                };
                (mean + sd * z).clamp(lo, hi)
            }
        }
    }

    /// One draw by inverse CDF.
    pub fn sample(&self, rng: &mut impl Rng) -> f64 {
        self.quantile(uniform_open(rng))
    }

    /// The prior's own mean (for the truncated normal, the truncated one in closed form).
    pub fn mean(&self) -> f64 {
        self.moments().0
    }

    /// The prior's own sd (closed form for the truncated normal); the denominator of the
    /// shrinkage `post_sd / prior_sd`.
    pub fn sd(&self) -> f64 {
        self.moments().1
    }

    fn standardised_bounds(&self) -> (f64, f64) {
        match *self {
            Prior::Uniform { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Prior::TruncatedNormal { mean, sd, lo, hi } => ((lo - mean) / sd, (hi - mean) / sd),
        }
    }

    /// The parent normal's mass inside the range (1 for the uniform).
    fn mass(&self) -> f64 {
        if let Prior::Uniform { .. } = self {
            return 1.0;
        }
        let (alpha, beta) = self.standardised_bounds();
        if alpha >= 0.0 {
            normal::sf(alpha) - normal::sf(beta)
        } else if beta <= 0.0 {
            normal::cdf(beta) - normal::cdf(alpha)
        } else {
            1.0 - normal::cdf(alpha) - normal::sf(beta)
        }
    }

    fn moments(&self) -> (f64, f64) {
        let (lo, hi) = self.bounds();
        match *self {
            Prior::Uniform { .. } => (0.5 * (lo + hi), (hi - lo) / 12f64.sqrt()),
            Prior::TruncatedNormal { mean, sd, .. } => {
                let (a, b) = self.standardised_bounds();
                let z = self.mass();
                let lambda = (normal::pdf(a) - normal::pdf(b)) / z;
                let var = sd * sd * (1.0 + (a * normal::pdf(a) - b * normal::pdf(b)) / z - lambda * lambda);
                ((mean + sd * lambda).clamp(lo, hi), var.max(0.0).sqrt())
            }
        }
    }
}
