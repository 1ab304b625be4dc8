//! Refits over parametric-bootstrap data sets: the spread of the hyperparameter estimates.
//!
//! Data set `b` is a draw from the fitted model at the training inputs,
//! `y*_b = H beta + L z_b` (`L L^T = K`, `z_b` standard normal, standardised units), and the
//! hyperparameters are re-estimated on it. Each refit starts at the fitted `theta` with the
//! inverse observed information as BFGS's initial inverse Hessian, so its first step is the
//! Newton step of the one-step bootstrap and the next ones refine it; `max_iter` bounds the work.
//! The refitted hyperparameters are then used to condition on the *original* runs: the refits
//! stand for the uncertainty of `theta` alone, while the posterior given the runs carries the
//! uncertainty of the function given `theta`. Conditioning on `y*_b` instead would count the
//! noise of the runs twice.
//!
//! Why not resample the runs with replacement: a resample repeats about a third of the runs,
//! and repeated inputs with identical outputs read as replicates that agree exactly, so the
//! refitted noise collapses (tests/refit.rs measures it), and duplicated rows make `K` singular
//! as the noise goes to zero.

use super::fit::{Problem, bounds};
use super::model::{Factor, Gp};
use super::optim::minimise;
use super::random::{derive, fill_normal, rng, stream};
use nalgebra::DVector;

impl Gp {
    /// `count` parametric-bootstrap refits' hyperparameters (`theta`, standardised log scale)
    /// after at most `max_iter` BFGS iterations each. Refits whose likelihood is undefined at
    /// the start are left out.
    pub(crate) fn refit_thetas(&self, count: usize, max_iter: usize, seed: u64) -> Vec<Vec<f64>> {
        if count == 0 {
            return vec![];
        }
        let d = self.dim();
        let theta = self.theta();
        let m = theta.len();
        let (lower, upper) = bounds(d, (!self.data.noise_estimated).then_some(self.f.sn2));
        let h0 = self.observed_information().and_then(|(free, hess)| {
            let inv = hess.cholesky()?.inverse();
            let mut h0: Vec<Vec<f64>> = (0..m).map(|i| (0..m).map(|j| f64::from(i == j)).collect()).collect();
            for (a, &i) in free.iter().enumerate() {
                for (b, &j) in free.iter().enumerate() {
                    h0[i][j] = inv[(a, b)];
                }
            }
            Some(h0)
        });
        let mean = &self.f.h * &self.f.beta;
        let n = self.n();
        let mut z = vec![0.0; n];
        (0..count)
            .filter_map(|b| {
                fill_normal(&mut rng(derive(seed, stream::REFIT, b as u64)), &mut z);
                let y = &mean + &self.f.l * DVector::from_column_slice(&z);
                let problem = Problem::new(self.data.kernel, self.data.mean, self.data.likelihood, &self.data.x, d, y);
                minimise(|t| problem.objective(t), &theta, &lower, &upper, max_iter, h0.clone()).map(|m| m.x)
            })
            .collect()
    }

    /// The factorisation of this model's own runs with the hyperparameters `theta`.
    pub(crate) fn factor_at(&self, theta: &[f64]) -> Option<Factor> {
        self.problem().evaluate(theta, false).map(|e| e.factor)
    }
}

impl Gp {
    /// The hyperparameters of `count` parametric-bootstrap refits (module doc), each after at
    /// most `max_iter` BFGS iterations, in units of `y`; the mean coefficients are those of the
    /// refitted hyperparameters conditioned on the original runs.
    pub fn bootstrap_hyperparameters(&self, count: usize, max_iter: usize, seed: u64) -> Vec<super::Hyperparameters> {
        let (m, s) = (self.data.y_mean, self.data.y_sd);
        let d = self.dim();
        self.refit_thetas(count, max_iter, seed)
            .iter()
            .filter_map(|t| {
                let f = self.factor_at(t)?;
                let mut mean_coefficients: Vec<f64> = f.beta.iter().map(|b| s * b).collect();
                mean_coefficients[0] += m;
                Some(super::Hyperparameters {
                    length_scales: t[..d].iter().map(|v| v.exp()).collect(),
                    signal_sd: s * f.sf2.sqrt(),
                    noise_sd: s * f.sn2.sqrt(),
                    mean_coefficients,
                })
            })
            .collect()
    }
}
