//! The kernel and the mean chosen by evidence: each of {Matérn 5/2, squared exponential} x
//! {constant, linear} is fitted by restricted likelihood (REML) and the one with the largest
//! maximised restricted likelihood wins; every candidate's leave-one-point-out log predictive
//! density (LOO-LPD) is reported beside it as a check that needs no prior.
//!
//! **Why REML and not the profile likelihood.** The profile likelihood `p(y | theta, beta_hat)`
//! plugs in the GLS coefficients, which fit the data better the more of them there are, so it
//! favours the larger mean basis whatever the truth (a linear mean on data without a trend gains
//! about `d/2` log units from fitting noise). The restricted likelihood
//!
//! `ln p_R(y | theta) = -1/2 y^T P y - 1/2 ln|K| - 1/2 ln|H^T K^-1 H| - (n - p)/2 ln(2 pi)`,
//! `P = K^-1 - K^-1 H (H^T K^-1 H)^-1 H^T K^-1`,
//!
//! is the marginal likelihood with the coefficients integrated out under a flat prior, so the
//! `ln|H^T K^-1 H|` term charges each coefficient its Occam factor (Rasmussen & Williams 2006,
//! eq. 2.45; Harville 1974). The flat prior is improper, so the comparison across mean bases
//! depends on its scale: one per unit of coefficient, in standardised units (`y / sd(y)`, inputs
//! on the unit cube), which makes the choice independent of the units of `y` and of the planned
//! ranges. Kernels under the same mean compare without that caveat. The LOO-LPD,
//! `sum_i ln N(y_i; mu_-i, s_-i^2)` with the closed-form leave-one-point-out predictions of
//! `loo` (GLS mean re-estimated without the point), has no such scale, and is reported so a
//! reader can see whether the two agree.
//!
//! **The margin** is the winner's `ln p_R` minus the runner-up's: a log Bayes factor between the
//! two maximised evidences (Kass & Raftery 1995, halved from their `2 ln` scale: below 1 barely
//! worth a mention, 1-3 positive, 3-5 strong, above 5 very strong).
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
    /// The winner's `log_reml` minus the runner-up's (infinite with one candidate).
    pub margin: f64,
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
    let mut order: Vec<usize> = (0..fits.len()).collect();
    order.sort_by(|&a, &b| fits[b].1.log_reml.total_cmp(&fits[a].1.log_reml));
    let margin = match order.get(1) {
        Some(&r) => fits[order[0]].1.log_reml - fits[r].1.log_reml,
        None => f64::INFINITY,
    };
    let candidates = fits.iter().map(|(_, c)| c.clone()).collect();
    let chosen = fits.swap_remove(order[0]).0;
    Ok(Selection { chosen, candidates, margin })
}
