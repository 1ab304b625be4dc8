//! Predictions of the latent function: pointwise, joint, and exact joint realisations.
//!
//! At new points `X*` with cross-covariances `K* = sf2 C(X*, X)` and basis `H*` (R&W eq. 2.41
//! and 2.42, the mean coefficients under a flat prior, i.e. universal kriging):
//! - mean `H* beta + K* alpha`,
//! - covariance `sf2 C(X*, X*) - K* K^-1 K*^T + U (H^T K^-1 H)^-1 U^T`, `U = H* - K* K^-1 H`.
//!
//! The last term is the uncertainty of the estimated mean coefficients; the noise is never in
//! these (add `noise_sd^2` for a new observation). Everything is returned in units of `y`.

use super::kernel::{Scaled, cross_correlation};
use super::model::{Factor, Gp};
use super::random::{fill_normal, rng};
use nalgebra::DMatrix;

/// Rows evaluated at once: bounds the `rows x n` cross-covariance held in memory.
const CHUNK: usize = 1024;

/// Pointwise predictions of the latent function.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Posterior mean.
    pub mean: Vec<f64>,
    /// Posterior standard deviation of the latent function (no noise).
    pub sd: Vec<f64>,
}

/// The joint posterior of the latent function at a set of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Posterior {
    /// Posterior mean, one per point.
    pub mean: Vec<f64>,
    /// Posterior covariance, row-major `m x m`.
    pub cov: Vec<f64>,
}

impl Factor {
    /// `L^-1 ks^T` (`n x m`) for cross-covariances `ks` (`m x n`): `ks K^-1 ks^T` is its Gram
    /// matrix, by one triangular solve rather than a product with an explicit `K^-1`.
    pub(crate) fn whiten(&self, ks: &DMatrix<f64>) -> DMatrix<f64> {
        let mut v = ks.transpose();
        self.l.solve_lower_triangular_mut(&mut v);
        v
    }

    /// `sf2 C(X*, X)` at the scaled points `xs` (`m x n`).
    pub(crate) fn cross(&self, kernel: super::Kernel, xs: &Scaled) -> DMatrix<f64> {
        cross_correlation(kernel, xs, &self.scaled) * self.sf2
    }

    /// Standardised latent mean at the row-major points `x`.
    pub(crate) fn mean_std(&self, kernel: super::Kernel, mean: super::Mean, x: &[f64], d: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(x.len() / d);
        for rows in x.chunks(CHUNK * d) {
            let ks = self.cross(kernel, &Scaled::new(rows, &self.inv_ls));
            let m = mean.basis(rows, d) * &self.beta + ks * &self.alpha;
            out.extend_from_slice(m.as_slice());
        }
        out
    }
}

impl Gp {
    fn check(&self, x: &[f64]) {
        assert!(x.len().is_multiple_of(self.dim()), "x has {} values, not a multiple of d = {}", x.len(), self.dim());
    }

    /// The latent mean and standard deviation at the row-major points `x` (`d` columns, unit
    /// cube). Costs `O(m n (d + n))`.
    pub fn predict(&self, x: &[f64]) -> Prediction {
        self.check(x);
        let (d, f) = (self.dim(), &self.f);
        let (ym, ys) = (self.data.y_mean, self.data.y_sd);
        let mut mean = Vec::with_capacity(x.len() / d);
        let mut sd = Vec::with_capacity(x.len() / d);
        for rows in x.chunks(CHUNK * d) {
            let ks = f.cross(self.data.kernel, &Scaled::new(rows, &f.inv_ls));
            let hs = self.data.mean.basis(rows, d);
            let m = &hs * &f.beta + &ks * &f.alpha;
            // ks K^-1 ks^T by the factor: |L^-1 ks_i^T|^2, no inverse formed
            let v = f.whiten(&ks);
            let u = hs - &ks * &f.kinv_h;
            let uc = &u * &f.cov_beta;
            for i in 0..ks.nrows() {
                let explained = v.column(i).norm_squared();
                let var = f.sf2 - explained + uc.row(i).dot(&u.row(i));
                mean.push(ym + ys * m[i]);
                sd.push(ys * var.max(0.0).sqrt());
            }
        }
        Prediction { mean, sd }
    }

    /// The latent mean alone at the row-major points `x`: `O(m n d)`, no `n^2` term.
    pub fn predict_mean(&self, x: &[f64]) -> Vec<f64> {
        self.check(x);
        let (ym, ys) = (self.data.y_mean, self.data.y_sd);
        let mut out = self.f.mean_std(self.data.kernel, self.data.mean, x, self.dim());
        for v in &mut out {
            *v = ym + ys * *v;
        }
        out
    }

    /// The joint latent posterior at the row-major points `x`.
    pub fn posterior(&self, x: &[f64]) -> Posterior {
        self.check(x);
        let (d, f) = (self.dim(), &self.f);
        let (ym, ys) = (self.data.y_mean, self.data.y_sd);
        let xs = Scaled::new(x, &f.inv_ls);
        let ks = f.cross(self.data.kernel, &xs);
        let hs = self.data.mean.basis(x, d);
        let m = &hs * &f.beta + &ks * &f.alpha;
        let u = hs - &ks * &f.kinv_h;
        let mut cov = cross_correlation(self.data.kernel, &xs, &xs) * f.sf2;
        let v = f.whiten(&ks);
        cov -= v.transpose() * &v;
        cov += &u * &f.cov_beta * u.transpose();
        cov = (&cov + cov.transpose()) * (0.5 * ys * ys);
        Posterior { mean: m.iter().map(|v| ym + ys * v).collect(), cov: cov.transpose().as_slice().to_vec() }
    }

    /// `count` exact joint realisations of the latent function at the row-major points `x`
    /// (one `Vec` of `m` values each), drawn as `mean + L z` with `L` the Cholesky factor of the
    /// posterior covariance. A covariance that is singular in floating point (points repeated or
    /// on training runs without noise) gets the smallest jitter `1e-12 * 10^k sf2` that makes it
    /// factorise. Costs `O(m^3)`: for many points, Sobol indices use pathwise realisations
    /// instead (see `sobol`).
    pub fn sample_posterior(&self, x: &[f64], count: usize, seed: u64) -> Vec<Vec<f64>> {
        let post = self.posterior(x);
        let m = post.mean.len();
        let cov = DMatrix::from_row_slice(m, m, &post.cov);
        let scale = self.data.signal_sd.powi(2);
        let mut jitter = 0.0;
        let l = loop {
            let mut c = cov.clone();
            for i in 0..m {
                c[(i, i)] += jitter;
            }
            if let Some(l) = super::linalg::cholesky(c) {
                break l;
            }
            jitter = if jitter == 0.0 { 1e-12 * scale } else { 10.0 * jitter };
        };
        let mut r = rng(seed);
        let mut z = vec![0.0; m];
        (0..count)
            .map(|_| {
                fill_normal(&mut r, &mut z);
                let lz = &l * nalgebra::DVector::from_column_slice(&z);
                post.mean.iter().zip(lz.iter()).map(|(a, b)| a + b).collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{FitOptions, Gp};
    use super::Scaled;

    // The triangular solves against the explicit inverse they replaced: the same variances and
    // covariances to 1e-10 relative on a well-conditioned fit (noise ~0.1 of the signal), where
    // rounding differences are ~1e-13; a wrong transpose or factor is off by O(1).
    #[test]
    fn solves_agree_with_the_explicit_inverse() {
        let (n, d) = (40, 2);
        let x: Vec<f64> = crate::design::latin_hypercube(n, d, 3).rows().flatten().copied().collect();
        let y: Vec<f64> = x.chunks(d).enumerate().map(|(i, r)| (4.0 * r[0]).sin() + r[1] + 0.1 * ((i * 7919) % 13) as f64 / 13.0).collect();
        let gp = Gp::fit(&x, &y, d, &FitOptions::default()).unwrap();
        let pts = [0.1, 0.2, 0.5, 0.5, 0.93, 0.04, 1.1, -0.05];
        let f = &gp.f;
        let ks = f.cross(gp.data.kernel, &Scaled::new(&pts, &f.inv_ls));
        let explicit = &ks * &f.kinv * ks.transpose();
        let v = f.whiten(&ks);
        let solved = v.transpose() * &v;
        for (a, b) in explicit.iter().zip(solved.iter()) {
            assert!((a - b).abs() <= 1e-10 * a.abs().max(f.sf2), "{a} vs {b}");
        }
        let post = gp.posterior(&pts);
        let p = gp.predict(&pts);
        for i in 0..4 {
            assert!((post.cov[i * 4 + i].sqrt() - p.sd[i]).abs() <= 1e-10 * p.sd[i].max(1e-3));
        }
    }
}
