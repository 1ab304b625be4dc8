//! The kernel and the mean chosen by evidence: each of {Matérn 5/2, squared exponential} x
//! {constant, linear} is fitted by restricted likelihood (REML). Under each mean basis the
//! kernel with the larger maximised restricted likelihood wins; between the two bases' winners,
//! the one with the larger leave-one-point-out log predictive density (LOO-LPD) wins. Every
//! candidate's REML and LOO-LPD are reported.
//!
//! **Why REML for the kernel.** The restricted likelihood
//!
//! `ln p_R(y | theta) = -1/2 y^T P y - 1/2 ln|K| - 1/2 ln|H^T K^-1 H| - (n - p)/2 ln(2 pi)`,
//! `P = K^-1 - K^-1 H (H^T K^-1 H)^-1 H^T K^-1`,
//!
//! is the likelihood of the contrasts of `y` that the mean basis `H` does not see (Harville 1974;
//! Rasmussen & Williams 2006, eq. 2.45, as the flat-prior limit), so two kernels under one basis
//! are compared on the same data: a log Bayes factor between their maximised evidences. It does
//! not shrink the variances by the degrees of freedom the mean uses, as the profile likelihood
//! does, which matters for the noise.
//!
//! **Why not REML, nor the profile likelihood, for the mean.** The profile likelihood plugs in
//! the GLS coefficients, and the constant mean is the linear one with zero slopes, so it can only
//! gain from the larger basis. REML across bases compares likelihoods of different contrasts:
//! as a Bayes factor it integrates the coefficients under a flat, improper prior whose scale (one
//! per unit of coefficient) is arbitrary, and where the process itself can produce a trend the
//! slopes are poorly determined, their `ln|H^T K^-1 H|` small, and the "Occam factor" a reward.
//! Measured (`crates/stats/tests/gp_select.rs`): on draws of a constant-mean Matérn process
//! without a trend, both the profile likelihood and REML (in standardised units) prefer the
//! linear mean in 10 of 10 seeds. The LOO-LPD, `sum_i ln N(y_i; mu_-i, s_-i^2)` with the
//! closed-form leave-one-point-out predictions of `loo` (the GLS mean re-estimated without the
//! point), has no prior to scale and charges the slopes through their estimation variance in the
//! held-out predictions (Rasmussen & Williams 2006, section 5.4.2).
//!
//! **The margins** are in log units: `kernel_margin` the winner's `ln p_R` minus the other
//! kernel's under the same mean (Kass & Raftery 1995, halved from their `2 ln` scale: below 1
//! barely worth a mention, 1-3 positive, 3-5 strong, above 5 very strong), `mean_margin` the
//! winner's LOO-LPD minus the other basis's best (a difference of summed log densities; an
//! expected log predictive density difference below ~1-2 is within its own noise).
//!
//! No overall scale is profiled out analytically (as DiceKriging does with
//! `sigma^2 = y^T P y / (n - p)` under REML, which needs `K = sigma^2 R` with a fixed nugget
//! ratio): the signal and noise variances are both hyperparameters here, so `ln p_R` is
//! maximised over them with the length scales, by the same BFGS as the profile likelihood, with
//! the gradient `1/2 tr((P - alpha alpha^T) dK/dtheta)` (`fit`).

use super::fit::FitOptions;
use super::kernel::Kernel;
use super::model::{Gp, GpError, Likelihood, Mean};

/// One fitted candidate of [`select_model`].
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Kernel family.
    pub kernel: Kernel,
    /// Mean function.
    pub mean: Mean,
    /// The maximised restricted log likelihood, in standardised units (module doc).
    pub log_reml: f64,
    /// The leave-one-point-out log predictive density `sum_i ln N(y_i; mu_-i, s_-i^2)`, in
    /// units of `y`.
    pub loo_lpd: f64,
    /// The fitted noise sd, in units of `y`.
    pub noise_sd: f64,
}

/// The outcome of [`select_model`].
#[derive(Debug, Clone)]
pub struct Selection {
    /// The winner's REML fit.
    pub chosen: Gp,
    /// Every candidate, in the order Matérn 5/2 constant, Matérn 5/2 linear, squared exponential
    /// constant, squared exponential linear; those that could not be fitted are left out.
    pub candidates: Vec<Candidate>,
    /// The winner's `log_reml` minus that of the other kernel under the same mean, in log units
    /// (infinite when the other did not fit).
    pub kernel_margin: f64,
    /// The winner's `loo_lpd` minus that of the other mean basis's best kernel, in log units
    /// (infinite when the other basis did not fit).
    pub mean_margin: f64,
}

impl Selection {
    /// The winner's entry in `candidates`.
    pub fn winner(&self) -> &Candidate {
        let (k, m) = (self.chosen.data().kernel, self.chosen.data().mean);
        self.candidates.iter().find(|c| c.kernel == k && c.mean == m).expect("the winner is a candidate")
    }
}

/// The four kernel and mean pairs compared.
pub const CANDIDATES: [(Kernel, Mean); 4] = [
    (Kernel::Matern52, Mean::Constant),
    (Kernel::Matern52, Mean::Linear),
    (Kernel::SquaredExponential, Mean::Constant),
    (Kernel::SquaredExponential, Mean::Linear),
];

/// The sum of the leave-one-point-out log predictive densities, in units of `y`.
pub fn loo_log_predictive_density(gp: &Gp) -> f64 {
    let loo = gp.loo();
    let y = &gp.data().y;
    let ln_2pi = (2.0 * std::f64::consts::PI).ln();
    y.iter()
        .zip(loo.mean.iter().zip(&loo.sd))
        .map(|(v, (m, s))| -0.5 * ((v - m) / s).powi(2) - s.ln() - 0.5 * ln_2pi)
        .sum()
}

/// Fits every kernel and mean pair of [`CANDIDATES`] to `(x, y)` by REML (the other fields of
/// `opts` as given; its `kernel`, `mean` and `likelihood` are overridden) and returns the one
/// with the largest restricted likelihood (module doc). Costs four fits and four LOOs. Errs when
/// no candidate could be fitted.
pub fn select_model(x: &[f64], y: &[f64], d: usize, opts: &FitOptions) -> Result<Selection, GpError> {
    let mut fits: Vec<(Gp, Candidate)> = Vec::new();
    let mut last_error = None;
    for (kernel, mean) in CANDIDATES {
        let o = FitOptions { kernel, mean, likelihood: Likelihood::Restricted, ..*opts };
        match Gp::fit(x, y, d, &o) {
            Ok(gp) => {
                let c = Candidate {
                    kernel,
                    mean,
                    log_reml: gp.log_restricted_likelihood(),
                    loo_lpd: loo_log_predictive_density(&gp),
                    noise_sd: gp.noise_sd(),
                };
                fits.push((gp, c));
            }
            Err(e) => last_error = Some(e),
        }
    }
    if fits.is_empty() {
        return Err(last_error.unwrap_or_else(|| GpError::new("no candidate")));
    }
    // per mean basis, the kernel with the larger REML; `None` when neither kernel fitted
    let best_kernel = |mean: Mean| -> Option<(usize, f64)> {
        let mut idx: Vec<usize> = (0..fits.len()).filter(|&i| fits[i].1.mean == mean).collect();
        idx.sort_by(|&a, &b| fits[b].1.log_reml.total_cmp(&fits[a].1.log_reml));
        let first = *idx.first()?;
        let margin = idx.get(1).map_or(f64::INFINITY, |&r| fits[first].1.log_reml - fits[r].1.log_reml);
        Some((first, margin))
    };
    let per_mean: Vec<(usize, f64)> = [Mean::Constant, Mean::Linear].into_iter().filter_map(best_kernel).collect();
    let (winner, kernel_margin, mean_margin) = match per_mean.as_slice() {
        [(a, ma), (b, mb)] => {
            let (la, lb) = (fits[*a].1.loo_lpd, fits[*b].1.loo_lpd);
            if la >= lb { (*a, *ma, la - lb) } else { (*b, *mb, lb - la) }
        }
        [(a, ma)] => (*a, *ma, f64::INFINITY),
        _ => unreachable!("at least one candidate fitted"),
    };
    let candidates = fits.iter().map(|(_, c)| c.clone()).collect();
    let chosen = fits.swap_remove(winner).0;
    Ok(Selection { chosen, candidates, kernel_margin, mean_margin })
}
