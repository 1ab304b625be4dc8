//! Closed-form leave-one-out predictions, without refitting.
//!
//! With `P = K^-1 - K^-1 H (H^T K^-1 H)^-1 H^T K^-1`, the prediction of run `i` from the other
//! runs (same hyperparameters, mean coefficients re-estimated by GLS without run `i`) has
//! residual `y_i - mu_i = [P y]_i / P_ii = alpha_i / P_ii` and predictive variance, noise
//! included, `1 / P_ii` (Dubrule 1983; with a known mean `P = K^-1` and these are Rasmussen &
//! Williams 2006, eq. 5.12). Then `Q2 = 1 - PRESS / SS` with `PRESS = sum (y_i - mu_i)^2` and
//! `SS = sum (y_i - mean y)^2`, and the coverage is the share of standardised residuals
//! `(y_i - mu_i) / sd_i` within +/-1.96.

use super::model::Gp;

/// Leave-one-out predictions of the training runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Loo {
    /// Predictive mean of each run from the others, in units of `y`.
    pub mean: Vec<f64>,
    /// Predictive standard deviation of each run's observation (noise included).
    pub sd: Vec<f64>,
    /// `1 - PRESS / SS`.
    pub q2: f64,
    /// Share of `|y_i - mean_i| / sd_i <= 1.96` (0.95 when the predictive law is right).
    pub coverage_95: f64,
}

impl Gp {
    /// Leave-one-out predictions in closed form: `O(n^2 p)` given the factorisation.
    pub fn loo(&self) -> Loo {
        let f = &self.f;
        let n = self.n();
        let (ym, ys) = (self.data.y_mean, self.data.y_sd);
        let kh_c = &f.kinv_h * &f.cov_beta;
        let mut mean = Vec::with_capacity(n);
        let mut sd = Vec::with_capacity(n);
        let (mut press, mut inside) = (0.0, 0usize);
        for i in 0..n {
            let p_ii = f.kinv[(i, i)] - kh_c.row(i).dot(&f.kinv_h.row(i));
            let resid = f.alpha[i] / p_ii;
            let s = (1.0 / p_ii).sqrt();
            mean.push(ym + ys * (self.ystd[i] - resid));
            sd.push(ys * s);
            press += resid * resid;
            if resid.abs() <= 1.96 * s {
                inside += 1;
            }
        }
        // SS of the standardised outputs is n - 1 by construction
        let q2 = 1.0 - press / (n - 1) as f64;
        Loo { mean, sd, q2, coverage_95: inside as f64 / n as f64 }
    }

    /// `Q2` of the leave-one-out predictions.
    pub fn q2_loo(&self) -> f64 {
        self.loo().q2
    }

    /// The share of leave-one-out standardised residuals within +/-1.96.
    pub fn coverage_95_loo(&self) -> f64 {
        self.loo().coverage_95
    }
}
