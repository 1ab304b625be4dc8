//! Likelihoods of an experiment's mean and sd given the emulator's prediction at `theta`.
//!
//! **Mean.** The experiment's mean angle `D` with standard error `u_D`, against the emulator's
//! mean `m(theta)` (over the nuisance inputs) with its own uncertainty `s_m(theta)`: the two
//! errors are independent and normal, so
//!
//! `D ~ N(m(theta), u_D^2 + s_m(theta)^2)`,
//! `ln L = -ln sqrt(2 pi v) - (D - m)^2 / (2 v)`, `v = u_D^2 + s_m^2`
//!
//! (Kennedy & O'Hagan 2001, with the emulator's variance added to the observation's).
//!
//! **Sd.** The experiment's sd `s_D` of `n_D` trials, against the model's sd `sigma(theta)`.
//! For normal trials `(n_D - 1) s_D^2 / sigma^2 ~ chi2(k)`, `k = n_D - 1`, so the density of
//! `s_D` given `sigma` is, exactly,
//!
//! `ln f(s_D | sigma) = ln f_chi2(k s_D^2 / sigma^2; k) + ln(2 k s_D / sigma^2)`
//! `= const - k ln sigma - k s_D^2 / (2 sigma^2)`.
//!
//! The exact form is used, not the normal approximation `s_D ~ N(sigma, sigma^2 / (2k))`:
//! experiments have few trials (5 to 20), where the sd's distribution is visibly skewed (for
//! `k = 4` its 1 % quantile is 0.27 sigma, the approximation's 0.18; for `k = 2` the
//! approximation puts 2.3 % of its mass below zero), and the exact form costs no more.
//!
//! When the emulator gives `sigma(theta)` with its own uncertainty, `sigma ~ N(hat sigma, s^2)`
//! restricted to `sigma > 0` (a sd is positive, and renormalising by `Phi(hat sigma / s)` keeps
//! it a distribution), and the likelihood is the marginal
//!
//! `L = int_0^inf f(s_D | sigma) N(sigma; hat sigma, s^2) / Phi(hat sigma / s) dsigma`,
//!
//! computed in `u = ln sigma`, where both factors are unimodal and the product's mode lies
//! between theirs (`u = ln s_D`, and `sigma_G = (hat sigma + sqrt(hat sigma^2 + 4 s^2)) / 2`
//! for the normal with its Jacobian): the mode by bisection on the log-integrand's derivative
//! between the two, its width `w` from the curvature there, the range stepped out by `w` until
//! the log-integrand has fallen 40 below its peak (a relative error of `e^-40` from the cut),
//! and composite Simpson with spacing `w / 6` on that range (at most 4000 intervals). Tested
//! against a brute-force quadrature to 1e-8 relative.
//!
//! The sample mean and sd of normal trials are independent, so the two log-likelihoods add;
//! when both come from the same `n_D` trials, `u_D = s_D / sqrt(n_D)` (plus any uncertainty of
//! the apparatus that is not in the trials' scatter).

// `!(a > 0)` on purpose: a NaN must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::normal::{self, LN_SQRT_2PI};
use serde::{Deserialize, Serialize};

/// The experiment's mean and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanTarget {
    /// The measured mean `D`.
    pub mean: f64,
    /// Its standard error `u_D` (positive).
    pub se: f64,
}

/// The experiment's sd and the number of trials it comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SdTarget {
    /// The measured sd `s_D` (positive, `n - 1` denominator).
    pub sd: f64,
    /// The number of trials `n_D` (at least 2).
    pub trials: usize,
}

/// `ln N(D | m, u_D^2 + s_m^2)`: the log-likelihood of the experiment's mean given the emulator's
/// mean `model_mean` and its sd `model_mean_sd` (0 for an exact model) at one `theta`.
pub fn mean_log_likelihood(target: &MeanTarget, model_mean: f64, model_mean_sd: f64) -> f64 {
    let v = target.se * target.se + model_mean_sd * model_mean_sd;
    let r = target.mean - model_mean;
    -0.5 * v.ln() - LN_SQRT_2PI - 0.5 * r * r / v
}

/// `ln f(s_D | sigma)`: the exact log density of a normal sample's sd `s_D` (`k = n_D - 1`
/// degrees of freedom) given the population sd `sigma`.
fn sd_log_density(s: f64, k: f64, sigma: f64) -> f64 {
    if !(sigma > 0.0) {
        return f64::NEG_INFINITY;
    }
    let x = k * s * s / (sigma * sigma);
    let ln_chi2 =
        (0.5 * k - 1.0) * x.ln() - 0.5 * x - 0.5 * k * std::f64::consts::LN_2 - libm::lgamma(0.5 * k);
    ln_chi2 + (2.0 * k * s).ln() - 2.0 * sigma.ln()
}

/// The log-likelihood of the experiment's sd given the model's sd `model_sd` at one `theta` and
/// the emulator's sd of it, `model_sd_sd` (0 when `model_sd` is exact): the exact chi-square
/// form, marginalised over `N(model_sd, model_sd_sd^2)` on `sigma > 0` when `model_sd_sd > 0`.
/// `-inf` for a non-positive exact `model_sd`; NaN for `trials < 2`, `sd <= 0` or a negative or
/// NaN `model_sd_sd` (the sampler rejects a NaN).
pub fn sd_log_likelihood(target: &SdTarget, model_sd: f64, model_sd_sd: f64) -> f64 {
    let s = target.sd;
    if target.trials < 2 || !(s > 0.0) || !(model_sd_sd >= 0.0) {
        return f64::NAN;
    }
    let k = (target.trials - 1) as f64;
    if model_sd_sd == 0.0 {
        return sd_log_density(s, k, model_sd);
    }
    marginal_sd_log_likelihood(s, k, model_sd, model_sd_sd)
}

/// `ln int_0^inf f(s | sigma) N(sigma; mu, tau^2) / Phi(mu / tau) dsigma`, in `u = ln sigma`.
fn marginal_sd_log_likelihood(s: f64, k: f64, mu: f64, tau: f64) -> f64 {
    let log_norm = tau.ln() + LN_SQRT_2PI + normal::log_cdf(mu / tau);
    // log-integrand in u, with the Jacobian d sigma = sigma du
    let g = |u: f64| {
        let sigma = u.exp();
        let r = (sigma - mu) / tau;
        sd_log_density(s, k, sigma) - 0.5 * r * r - log_norm + u
    };
    // its derivative: the chi-square part -k + k s^2 / sigma^2, the normal part with the
    // Jacobian 1 - sigma (sigma - mu) / tau^2
    let dg = |u: f64| {
        let sigma = u.exp();
        -k + k * s * s / (sigma * sigma) + 1.0 - sigma * (sigma - mu) / (tau * tau)
    };
    let d2g = |u: f64| {
        let sigma = u.exp();
        -2.0 * k * s * s / (sigma * sigma) - sigma * (2.0 * sigma - mu) / (tau * tau)
    };
    let disc = (mu * mu + 4.0 * tau * tau).sqrt();
    // the positive root of sigma^2 - mu sigma - tau^2, without cancellation for mu < 0
    let sigma_g = if mu >= 0.0 { 0.5 * (mu + disc) } else { 2.0 * tau * tau / (disc - mu) };
    let (mut a, mut b) = (s.ln().min(sigma_g.ln()), s.ln().max(sigma_g.ln()));
    // dg >= 0 at a and <= 0 at b: each factor peaks at one end
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if dg(m) > 0.0 { a = m } else { b = m }
    }
    let mode = 0.5 * (a + b);
    let peak = g(mode);
    let curvature = d2g(mode);
    // The product is no wider than the narrower factor (widths in u from each one's curvature
    // at its own mode); that also stands in where the product's curvature is not negative.
    let narrower = (1.0 / (2.0 * k).sqrt()).min(tau / (sigma_g * (2.0 * sigma_g - mu)).sqrt());
    let w = if curvature < 0.0 { (1.0 / (-curvature).sqrt()).min(narrower) } else { narrower };
    let reach = |dir: f64| {
        let mut u = mode;
        for _ in 0..2000 {
            u += dir * w;
            if g(u) < peak - 40.0 {
                break;
            }
        }
        u
    };
    let (lo, hi) = (reach(-1.0), reach(1.0));
    let intervals = ((((hi - lo) / (w / 6.0)).ceil() as usize).clamp(16, 4000) + 1) & !1;
    let h = (hi - lo) / intervals as f64;
    let mut sum = 0.0;
    for j in 0..=intervals {
        let c = if j == 0 || j == intervals {
            1.0
        } else if j % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += c * (g(lo + j as f64 * h) - peak).exp();
    }
    peak + (sum * h / 3.0).ln()
}
