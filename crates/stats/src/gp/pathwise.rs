//! Posterior realisations as functions, by pathwise conditioning: a prior draw from random
//! Fourier features corrected by the kriging of its residuals at the runs (Matheron's rule;
//! Journel 1974 for kriging with an estimated mean; Wilson et al. 2020, "Efficiently sampling
//! functions from Gaussian process posteriors").
//!
//! With a prior draw `g ~ GP(0, k)` and noise `e ~ N(0, sn2 I)` at the runs, and `beta(v)`,
//! `alpha(v)` the GLS coefficients and weights of data `v`, the function
//!
//! `f(x) = h(x)^T (beta - beta(v)) + k(x, X) (alpha - alpha(v)) + g(x)`, `v = g(X) + e`,
//!
//! has exactly the posterior law of the latent function given the runs (the mean coefficients
//! under a flat prior, as in `predict`), for any `g` drawn from the prior. The prior draw is
//! `g(x) = sqrt(sf2 / F) sum_f [w_f cos(omega_f . x) + w'_f sin(omega_f . x)]` with `F`
//! frequencies from the kernel's spectral density (Rahimi & Recht 2007) and standard normal
//! weights. Given its frequencies, its covariance is the kernel's up to an error of order
//! `sf2 / sqrt(F)`; over the frequencies, which each realisation draws afresh, it is the kernel's
//! exactly (Rahimi & Recht's estimator is unbiased), so independent realisations have the
//! posterior's covariance and their spread measures the posterior's without a shared error. A realisation is then evaluated at any number of points
//! for `O(n + F)` each, which exact joint sampling (`O(m^3)` for `m` points) cannot do for the
//! tens of thousands of points of a Sobol design.

use super::kernel::{Kernel, Scaled};
use super::model::{Factor, Mean};
use super::random::{derive, fill_normal, rng, stream};
use nalgebra::DMatrix;

/// Rows evaluated at once.
const CHUNK: usize = 1024;

/// `count` realisations in standardised units, either each with its own frequencies
/// ([`Realisations::draw`]) or all sharing one set ([`Realisations::draw_shared`]).
///
/// Own frequencies make the realisations independent draws: with one set shared by all, every
/// realisation carries the same error of the finite-feature prior covariance (of order
/// `sf2 / sqrt(F)`), which then averages out neither over the realisations nor over anything
/// built on them (main effects, reach). Shared frequencies cost a matrix product where own ones
/// cost `m F` sines and cosines per realisation; the Sobol intervals use them, one set per
/// parametric-bootstrap refit, so the error averages over the refits' 30 sets.
pub(crate) struct Realisations {
    d: usize,
    /// Frequencies, `F x d`: one block per realisation, or a single block shared by all.
    omega: Vec<DMatrix<f64>>,
    /// Feature weights, `2F x count` (cosines then sines), scaled by `sqrt(sf2 / F)`.
    w: DMatrix<f64>,
    /// `alpha - alpha(v)` per realisation, `n x count`.
    a: DMatrix<f64>,
    /// `beta - beta(v)` per realisation, `p x count`.
    b: DMatrix<f64>,
}

fn frequencies(kernel: Kernel, inv_ls: &[f64], features: usize, d: usize, rng: &mut impl rand::Rng) -> DMatrix<f64> {
    let mut omega = DMatrix::zeros(features, d);
    let mut row = vec![0.0; d];
    for i in 0..features {
        kernel.frequency(rng, inv_ls, &mut row);
        for (k, val) in row.iter().enumerate() {
            omega[(i, k)] = *val;
        }
    }
    omega
}

impl Realisations {
    /// Draws `count` realisations of the posterior `f` fitted to the runs `x` (row-major, `d`
    /// columns) with `features` frequencies each; realisation `r` draws its frequencies,
    /// weights and noise from `derive(seed, REALISATION, r)`.
    pub fn draw(f: &Factor, kernel: Kernel, x: &[f64], d: usize, count: usize, features: usize, seed: u64) -> Self {
        let n = x.len() / d;
        let mut omegas = Vec::with_capacity(count);
        let mut w = DMatrix::zeros(2 * features, count);
        let mut v = DMatrix::zeros(n, count);
        let mut e = vec![0.0; n];
        for r in 0..count {
            let mut rng = rng(derive(seed, stream::REALISATION, r as u64));
            let omega = frequencies(kernel, &f.inv_ls, features, d, &mut rng);
            fill_normal(&mut rng, w.column_mut(r).as_mut_slice());
            fill_normal(&mut rng, &mut e);
            let mut wr = w.column_mut(r);
            wr *= (f.sf2 / features as f64).sqrt();
            let prior = features_at(&omega, x, d) * &wr;
            for i in 0..n {
                v[(i, r)] = prior[i] + e[i] * f.sn2.sqrt();
            }
            omegas.push(omega);
        }
        Self::condition(f, d, omegas, w, v)
    }

    /// Draws `count` realisations sharing one set of `features` frequencies (independent
    /// weights and noise), all from `rng`.
    pub fn draw_shared(
        f: &Factor,
        kernel: Kernel,
        x: &[f64],
        d: usize,
        count: usize,
        features: usize,
        rng: &mut impl rand::Rng,
    ) -> Self {
        let n = x.len() / d;
        let omega = frequencies(kernel, &f.inv_ls, features, d, rng);
        let mut w = DMatrix::zeros(2 * features, count);
        fill_normal(rng, w.as_mut_slice());
        w *= (f.sf2 / features as f64).sqrt();
        let mut e = DMatrix::zeros(n, count);
        fill_normal(rng, e.as_mut_slice());
        let mut v = features_at(&omega, x, d) * &w;
        v += e * f.sn2.sqrt();
        Self::condition(f, d, vec![omega], w, v)
    }

    /// The kriging of the prior draws' residuals `v` (`n x count`) at the runs.
    fn condition(f: &Factor, d: usize, omega: Vec<DMatrix<f64>>, w: DMatrix<f64>, v: DMatrix<f64>) -> Self {
        let (n, count) = v.shape();
        // K^-1 v by the Cholesky factor's two triangular solves
        let mut kinv_v = v.clone();
        f.l.solve_lower_triangular_mut(&mut kinv_v);
        f.l.tr_solve_lower_triangular_mut(&mut kinv_v);
        let beta_v = &f.cov_beta * (f.kinv_h.transpose() * &v);
        let alpha_v = kinv_v - &f.kinv_h * &beta_v;
        let a = DMatrix::from_fn(n, count, |i, r| f.alpha[i] - alpha_v[(i, r)]);
        let b = DMatrix::from_fn(beta_v.nrows(), count, |i, r| f.beta[i] - beta_v[(i, r)]);
        Realisations { d, omega, w, a, b }
    }

    /// The realisations at the row-major points `x`: `m x count`, standardised units.
    pub fn at(&self, f: &Factor, kernel: Kernel, mean: Mean, x: &[f64]) -> DMatrix<f64> {
        let d = self.d;
        let m = x.len() / d;
        let mut out = DMatrix::zeros(m, self.w.ncols());
        for (c, rows) in x.chunks(CHUNK * d).enumerate() {
            let ks = f.cross(kernel, &Scaled::new(rows, &f.inv_ls));
            let mut block = ks * &self.a;
            block += mean.basis(rows, d) * &self.b;
            if let [omega] = self.omega.as_slice() {
                block += features_at(omega, rows, d) * &self.w;
            } else {
                for (r, omega) in self.omega.iter().enumerate() {
                    let prior = features_at(omega, rows, d) * self.w.column(r);
                    let mut col = block.column_mut(r);
                    col += prior;
                }
            }
            out.rows_mut(c * CHUNK, block.nrows()).copy_from(&block);
        }
        out
    }
}

/// `[cos(X omega^T), sin(X omega^T)]` (`m x 2F`) at the row-major points `x`.
fn features_at(omega: &DMatrix<f64>, x: &[f64], d: usize) -> DMatrix<f64> {
    let m = x.len() / d;
    let xm = DMatrix::from_row_slice(m, d, x);
    let phase = xm * omega.transpose();
    let nf = omega.nrows();
    let mut out = DMatrix::zeros(m, 2 * nf);
    for j in 0..nf {
        for i in 0..m {
            let (s, c) = libm::sincos(phase[(i, j)]);
            out[(i, j)] = c;
            out[(i, nf + j)] = s;
        }
    }
    out
}

impl super::model::Gp {
    /// `count` realisations of the latent function at the row-major points `x`, by pathwise
    /// conditioning with `features` random Fourier frequencies (one `Vec` of `m` values each, in
    /// units of `y`). Each has its own frequencies, drawn from the stream of its index under
    /// `seed`, so the realisations are independent and their covariance is the posterior's
    /// exactly (module doc), though each alone is not Gaussian; each costs
    /// `O(m (n + features d))`, against `O(m^3)` for the exact `sample_posterior`.
    pub fn sample_paths(&self, x: &[f64], count: usize, features: usize, seed: u64) -> Vec<Vec<f64>> {
        let d = self.dim();
        assert!(x.len().is_multiple_of(d), "x has {} values, not a multiple of d = {d}", x.len());
        let real = Realisations::draw(&self.f, self.data.kernel, &self.data.x, d, count, features, seed);
        let values = real.at(&self.f, self.data.kernel, self.data.mean, x);
        let (ym, ys) = (self.data.y_mean, self.data.y_sd);
        values.column_iter().map(|c| c.iter().map(|v| ym + ys * v).collect()).collect()
    }
}
