//! The fitted surrogate: its stored form (plain numbers, what serde writes) and the
//! factorisation rebuilt from it (what predictions use).
//!
//! With the training inputs `X` (`n x d`), the standardised outputs `y = (y_raw - y_mean) / y_sd`,
//! the basis `H` of the mean (`n x p`: a column of ones, plus the inputs for a linear mean) and
//! `K = sf2 C + sn2 I`:
//! - `beta = (H^T K^-1 H)^-1 H^T K^-1 y` (generalised least squares),
//! - `alpha = K^-1 (y - H beta)`,
//! - `-ln p(y) = 1/2 (y - H beta)^T alpha + 1/2 ln|K| + n/2 ln(2 pi)` (the mean profiled out).
//!
//! A model is rebuilt from the stored numbers in every case, also right after fitting, so a
//! model read back from JSON predicts bit for bit what the fitted one did.

use super::kernel::{Kernel, Scaled, gram};
use super::linalg::{cholesky, lower_inverse, spd_inverse_from_inverse_factor};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// `ln(2 pi)`.
const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// The mean function `m(x)` the process varies around.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Mean {
    /// `m(x) = b0`.
    #[default]
    Constant,
    /// `m(x) = b0 + b . x`.
    Linear,
}

impl Mean {
    /// The number of coefficients with `d` inputs.
    pub fn coefficients(self, d: usize) -> usize {
        match self {
            Mean::Constant => 1,
            Mean::Linear => 1 + d,
        }
    }

    /// The basis at the row-major points `x` (`d` columns): `m x p`.
    pub fn basis(self, x: &[f64], d: usize) -> DMatrix<f64> {
        let m = x.len() / d;
        match self {
            Mean::Constant => DMatrix::from_element(m, 1, 1.0),
            Mean::Linear => DMatrix::from_fn(m, 1 + d, |i, j| if j == 0 { 1.0 } else { x[i * d + j - 1] }),
        }
    }
}

/// Which likelihood the hyperparameters maximise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Likelihood {
    /// The marginal likelihood with the mean coefficients profiled out (maximum likelihood).
    #[default]
    Profile,
    /// The restricted likelihood (REML): the likelihood of the residuals' contrasts, equivalently
    /// the marginal likelihood with the mean coefficients integrated out under a flat prior.
    /// It does not shrink the variances by the degrees of freedom the mean uses.
    Restricted,
}

impl Likelihood {
    /// Whether this is the default, [`Likelihood::Profile`] (kept out of stored models).
    pub fn is_profile(&self) -> bool {
        *self == Likelihood::Profile
    }
}

/// Why a surrogate could not be fitted or rebuilt.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GpError {
    /// What is wrong, e.g. `x has 10 values, not a multiple of d = 3`.
    pub message: String,
}

impl GpError {
    pub(crate) fn new(message: impl Into<String>) -> Self {
        GpError { message: message.into() }
    }
}

impl fmt::Display for GpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for GpError {}

/// The stored form of a surrogate: the training runs and the hyperparameters, in the caller's
/// units of `y` (inputs on the unit cube).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GpData {
    /// The number of inputs `d`.
    pub dim: usize,
    /// Training inputs, row-major `n x d`.
    pub x: Vec<f64>,
    /// Training outputs.
    pub y: Vec<f64>,
    /// The kernel family.
    pub kernel: Kernel,
    /// The mean function.
    pub mean: Mean,
    /// One length scale per input, in unit-cube units.
    pub length_scales: Vec<f64>,
    /// Signal standard deviation `sqrt(sf2)`.
    pub signal_sd: f64,
    /// Noise standard deviation `sqrt(sn2)`.
    pub noise_sd: f64,
    /// Whether the noise was estimated (refits re-estimate it) or held fixed.
    pub noise_estimated: bool,
    /// The likelihood the hyperparameters maximise (refits and the noise interval use it too).
    #[serde(default, skip_serializing_if = "Likelihood::is_profile")]
    pub likelihood: Likelihood,
    /// The mean of `y` the outputs were standardised with.
    pub y_mean: f64,
    /// The standard deviation of `y` (`n - 1` denominator) they were standardised with.
    pub y_sd: f64,
}

/// The factorisation of one covariance matrix with one set of hyperparameters, in standardised
/// units.
#[derive(Debug, Clone)]
pub(crate) struct Factor {
    pub inv_ls: Vec<f64>,
    pub sf2: f64,
    pub sn2: f64,
    pub scaled: Scaled,
    /// Mean basis at the training points, `n x p`.
    pub h: DMatrix<f64>,
    /// Lower Cholesky factor of `K`.
    pub l: DMatrix<f64>,
    pub kinv: DMatrix<f64>,
    /// `K^-1 H`.
    pub kinv_h: DMatrix<f64>,
    /// `(H^T K^-1 H)^-1`, the covariance of `beta` in units of the process.
    pub cov_beta: DMatrix<f64>,
    pub beta: DVector<f64>,
    pub alpha: DVector<f64>,
    /// `-ln p(y)` with the mean profiled out.
    pub nll: f64,
    /// `ln |H^T K^-1 H|`.
    pub log_det_a: f64,
}

impl Factor {
    /// Factorises `K = sf2 C + sn2 I` for the standardised outputs `y`; `None` when `K` or
    /// `H^T K^-1 H` is not numerically positive definite.
    pub fn new(
        scaled: Scaled,
        corr: &DMatrix<f64>,
        h: DMatrix<f64>,
        y: &DVector<f64>,
        inv_ls: Vec<f64>,
        sf2: f64,
        sn2: f64,
    ) -> Option<Factor> {
        let n = corr.nrows();
        let mut k = corr * sf2;
        for i in 0..n {
            k[(i, i)] += sn2;
        }
        let l = cholesky(k)?;
        let kinv = spd_inverse_from_inverse_factor(&lower_inverse(&l));
        // solves rather than kinv products for the vectors: they keep their accuracy when K is
        // ill-conditioned (interpolation with a jitter)
        let solve = |b: &DMatrix<f64>| {
            let mut z = b.clone();
            l.solve_lower_triangular_mut(&mut z);
            l.tr_solve_lower_triangular_mut(&mut z);
            z
        };
        let kinv_h = solve(&h);
        let a = h.transpose() * &kinv_h;
        let chol_a = a.cholesky()?;
        let log_det_a: f64 = 2.0 * chol_a.l_dirty().diagonal().iter().map(|v| libm::log(*v)).sum::<f64>();
        let cov_beta = chol_a.inverse();
        let kinv_y = solve(&DMatrix::from_column_slice(n, 1, y.as_slice()));
        let beta = &cov_beta * (h.transpose() * &kinv_y).column(0);
        let alpha = kinv_y.column(0) - &kinv_h * &beta;
        let resid = y - &h * &beta;
        let log_det: f64 = 2.0 * (0..n).map(|i| libm::log(l[(i, i)])).sum::<f64>();
        let nll = 0.5 * resid.dot(&alpha) + 0.5 * log_det + 0.5 * n as f64 * LN_2PI;
        if !nll.is_finite() {
            return None;
        }
        Some(Factor { inv_ls, sf2, sn2, scaled, h, l, kinv, kinv_h, cov_beta, beta, alpha, nll, log_det_a })
    }

    /// `-ln p_R(y) = -ln p(y) + 1/2 ln|H^T K^-1 H| - p/2 ln(2 pi)`: the restricted likelihood, the
    /// profile likelihood with the mean coefficients integrated out under a flat prior of one
    /// per unit of the coefficients.
    pub fn nll_restricted(&self) -> f64 {
        self.nll + 0.5 * self.log_det_a - 0.5 * self.h.ncols() as f64 * LN_2PI
    }

    /// The objective of `likelihood`.
    pub fn nll_of(&self, likelihood: Likelihood) -> f64 {
        match likelihood {
            Likelihood::Profile => self.nll,
            Likelihood::Restricted => self.nll_restricted(),
        }
    }
}

/// A fitted Gaussian-process surrogate. Build it with [`Gp::fit`] (or
/// [`Gp::from_data`]); serde writes only its [`GpData`].
#[derive(Debug, Clone)]
pub struct Gp {
    pub(crate) data: GpData,
    pub(crate) f: Factor,
    pub(crate) ystd: DVector<f64>,
}

/// The hyperparameters in the caller's units of `y`.
#[derive(Debug, Clone, PartialEq)]
pub struct Hyperparameters {
    /// One length scale per input (unit-cube units).
    pub length_scales: Vec<f64>,
    /// Signal standard deviation.
    pub signal_sd: f64,
    /// Noise standard deviation.
    pub noise_sd: f64,
    /// Mean coefficients: `b0`, then `b_1..b_d` for a linear mean (units of `y` per unit of `x`).
    pub mean_coefficients: Vec<f64>,
}

impl Gp {
    /// Rebuilds a surrogate from its stored form, checking it.
    pub fn from_data(data: GpData) -> Result<Gp, GpError> {
        let d = data.dim;
        let n = data.y.len();
        if d == 0 || data.x.len() != n * d {
            return Err(GpError::new(format!("x has {} values, not {n} runs x d = {d}", data.x.len())));
        }
        if data.length_scales.len() != d {
            return Err(GpError::new(format!("{} length scales for d = {d}", data.length_scales.len())));
        }
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !data.length_scales.iter().all(|&v| positive(v))
            || !positive(data.signal_sd)
            || !positive(data.noise_sd)
            || !positive(data.y_sd)
            || !data.y_mean.is_finite()
        {
            return Err(GpError::new("hyperparameters and y_sd must be finite and positive"));
        }
        if !data.x.iter().chain(&data.y).all(|v| v.is_finite()) {
            return Err(GpError::new("x and y must be finite"));
        }
        let ystd = standardise(&data.y, data.y_mean, data.y_sd);
        let inv_ls: Vec<f64> = data.length_scales.iter().map(|l| 1.0 / l).collect();
        let scaled = Scaled::new(&data.x, &inv_ls);
        let (corr, _) = gram(data.kernel, &scaled, false);
        let h = data.mean.basis(&data.x, d);
        let sf2 = (data.signal_sd / data.y_sd).powi(2);
        let sn2 = (data.noise_sd / data.y_sd).powi(2);
        let f = Factor::new(scaled, &corr, h, &ystd, inv_ls, sf2, sn2)
            .ok_or_else(|| GpError::new("the covariance matrix is not positive definite"))?;
        Ok(Gp { data, f, ystd })
    }

    /// The stored form.
    pub fn data(&self) -> &GpData {
        &self.data
    }

    /// The number of inputs.
    pub fn dim(&self) -> usize {
        self.data.dim
    }

    /// The number of training runs.
    pub fn n(&self) -> usize {
        self.data.y.len()
    }

    /// The noise standard deviation in units of `y`.
    pub fn noise_sd(&self) -> f64 {
        self.data.noise_sd
    }

    /// All hyperparameters in units of `y`.
    pub fn hyperparameters(&self) -> Hyperparameters {
        let (m, s) = (self.data.y_mean, self.data.y_sd);
        let mut mean_coefficients: Vec<f64> = self.f.beta.iter().map(|b| s * b).collect();
        mean_coefficients[0] += m;
        Hyperparameters {
            length_scales: self.data.length_scales.clone(),
            signal_sd: self.data.signal_sd,
            noise_sd: self.data.noise_sd,
            mean_coefficients,
        }
    }

    /// The log marginal likelihood `ln p(y)` of the training outputs in units of `y` (the mean
    /// coefficients profiled out).
    pub fn log_marginal_likelihood(&self) -> f64 {
        -self.f.nll - self.n() as f64 * libm::log(self.data.y_sd)
    }

    /// The restricted log likelihood `ln p_R(y)` (REML) at this model's hyperparameters, in
    /// standardised units: outputs `y / sd(y)` and inputs on the unit cube, the units in which
    /// its flat prior on the mean coefficients is one per unit. In units of `y` it is lower by
    /// `(n - p) ln sd(y)`; the standardised form is what compares mean bases of different sizes
    /// `p` whatever the units of `y` (see `select`).
    pub fn log_restricted_likelihood(&self) -> f64 {
        -self.f.nll_restricted()
    }
}

pub(crate) fn standardise(y: &[f64], mean: f64, sd: f64) -> DVector<f64> {
    DVector::from_iterator(y.len(), y.iter().map(|v| (v - mean) / sd))
}

impl Serialize for Gp {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.data.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Gp {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Gp, D::Error> {
        Gp::from_data(GpData::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}
