//! Closed-form leave-one-point-out predictions, without refitting.
//!
//! With `P = K^-1 - K^-1 H (H^T K^-1 H)^-1 H^T K^-1`, the prediction of run `i` from the other
//! runs (same hyperparameters, mean coefficients re-estimated by GLS without run `i`) has
//! residual `y_i - mu_i = [P y]_i / P_ii = alpha_i / P_ii` and predictive variance, noise
//! included, `1 / P_ii` (Dubrule 1983; with a known mean `P = K^-1` and these are Rasmussen &
//! Williams 2006, eq. 5.12). The runs held out together are those at one input point: holding
//! out a run while its replicate (the same inputs, another placement) stays in the fit predicts
//! it from its twin, and `Q2` would then measure the noise rather than how the surrogate does at
//! a point it has not seen. For a point's runs `G` the block form of the same identity gives the
//! residuals `(P_GG)^-1 alpha_G` and their predictive covariance `(P_GG)^-1`; a point with one
//! run is the scalar case above. Then `Q2 = 1 - PRESS / SS` with `PRESS = sum (y_i - mu_i)^2`
//! and `SS = sum (y_i - mean y)^2`, and the coverage is the share of standardised residuals
//! `(y_i - mu_i) / sd_i` within +/-1.96.

use super::model::Gp;
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;

/// Leave-one-point-out predictions of the training runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Loo {
    /// Predictive mean of each run from the runs at the other points, in units of `y`.
    pub mean: Vec<f64>,
    /// Predictive standard deviation of each run's observation (noise included).
    pub sd: Vec<f64>,
    /// `1 - PRESS / SS`.
    pub q2: f64,
    /// Share of `|y_i - mean_i| / sd_i <= 1.96` (0.95 when the predictive law is right).
    pub coverage_95: f64,
    /// The number of distinct input points held out in turn (the number of runs when no run is
    /// replicated).
    pub points: usize,
}

impl Gp {
    /// Leave-one-point-out predictions in closed form: `O(n^2 p)` given the factorisation,
    /// plus a small solve per replicated point.
    pub fn loo(&self) -> Loo {
        let f = &self.f;
        let n = self.n();
        let (ym, ys) = (self.data.y_mean, self.data.y_sd);
        let kh_c = &f.kinv_h * &f.cov_beta;
        let p = |i: usize, j: usize| f.kinv[(i, j)] - kh_c.row(i).dot(&f.kinv_h.row(j));
        // standardised residuals and predictive sds
        let (mut resid, mut s) = (vec![f64::NAN; n], vec![f64::NAN; n]);
        let groups = self.points();
        for g in &groups {
            let m = g.len();
            let pgg = DMatrix::from_fn(m, m, |a, b| p(g[a], g[b]));
            // P_GG is positive definite while the other points still determine the mean's
            // coefficients; otherwise the point's predictions stay NaN, and so does Q2
            let Some(chol) = pgg.cholesky() else { continue };
            let cov = chol.inverse();
            let r = &cov * DVector::from_iterator(m, g.iter().map(|&i| f.alpha[i]));
            for (a, &i) in g.iter().enumerate() {
                resid[i] = r[a];
                s[i] = cov[(a, a)].sqrt();
            }
        }
        let press: f64 = resid.iter().map(|r| r * r).sum();
        let inside = resid.iter().zip(&s).filter(|(r, s)| r.abs() <= 1.96 * **s).count();
        // SS of the standardised outputs is n - 1 by construction
        let q2 = 1.0 - press / (n - 1) as f64;
        Loo {
            mean: (0..n).map(|i| ym + ys * (self.ystd[i] - resid[i])).collect(),
            sd: s.iter().map(|s| ys * s).collect(),
            q2,
            coverage_95: inside as f64 / n as f64,
            points: groups.len(),
        }
    }

    /// The training runs by input point, points in order of first appearance: runs whose
    /// inputs are equal to the bit are replicates of one point.
    pub fn points(&self) -> Vec<Vec<usize>> {
        let d = self.data.dim;
        let mut index: HashMap<Vec<u64>, usize> = HashMap::new();
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for (i, row) in self.data.x.chunks(d).enumerate() {
            let key: Vec<u64> = row.iter().map(|v| v.to_bits()).collect();
            let k = *index.entry(key).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[k].push(i);
        }
        groups
    }

    /// `Q2` of the leave-one-point-out predictions.
    pub fn q2_loo(&self) -> f64 {
        self.loo().q2
    }

    /// The share of leave-one-point-out standardised residuals within +/-1.96.
    pub fn coverage_95_loo(&self) -> f64 {
        self.loo().coverage_95
    }
}
