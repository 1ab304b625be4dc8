//! Stationary anisotropic kernels on inputs scaled to the unit cube, and their spectral densities.
//!
//! With length scales `l_i` and the scaled distance `r^2 = sum_i ((x_i - x'_i) / l_i)^2`, the
//! covariance is `k(x, x') = sf2 c(r)` with the correlation
//! - Matérn 5/2: `c(r) = (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r)`
//! - squared exponential: `c(r) = exp(-r^2 / 2)`
//!
//! (Rasmussen & Williams 2006, eqs. 4.9 and 4.17). Their derivatives in the log length scales,
//! used by the gradient of the likelihood, are `dc/d ln l_i = g(r) ((x_i - x'_i) / l_i)^2` with
//! `g(r) = 5/3 (1 + sqrt5 r) exp(-sqrt5 r)` (Matérn 5/2, finite at `r = 0`) and `g = c` (squared
//! exponential).
//!
//! Spectral densities (Bochner; R&W eq. 4.15): the squared exponential's frequencies are
//! `omega_i = z_i / l_i` with `z` standard normal; the Matérn `nu`'s are multivariate Student t
//! with `2 nu` degrees of freedom and scale `1 / l_i`, `omega_i = z_i / l_i sqrt(2 nu / u)` with
//! `u ~ chi^2(2 nu)` (here `2 nu = 5`). Random Fourier features (Rahimi & Recht 2007) built on
//! them draw functions from the prior.

use super::random::fill_normal;
use nalgebra::DMatrix;
use rand::Rng;
use serde::{Deserialize, Serialize};

const SQRT5: f64 = 2.236_067_977_499_79;

/// The kernel's family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Kernel {
    /// Matérn with smoothness 5/2: twice differentiable sample paths.
    #[default]
    Matern52,
    /// Squared exponential: infinitely differentiable sample paths.
    SquaredExponential,
}

impl Kernel {
    /// The correlation `c` at squared scaled distance `r2`.
    #[inline]
    pub fn correlation(self, r2: f64) -> f64 {
        match self {
            Kernel::Matern52 => {
                let s = SQRT5 * libm::sqrt(r2);
                (1.0 + s + s * s / 3.0) * libm::exp(-s)
            }
            Kernel::SquaredExponential => libm::exp(-0.5 * r2),
        }
    }

    /// The correlation `c` and the factor `g` of its log-length-scale derivatives at `r2`.
    #[inline]
    pub fn correlation_and_factor(self, r2: f64) -> (f64, f64) {
        match self {
            Kernel::Matern52 => {
                let s = SQRT5 * libm::sqrt(r2);
                let e = libm::exp(-s);
                ((1.0 + s + s * s / 3.0) * e, 5.0 / 3.0 * (1.0 + s) * e)
            }
            Kernel::SquaredExponential => {
                let c = libm::exp(-0.5 * r2);
                (c, c)
            }
        }
    }

    /// One frequency vector of the spectral density with inverse length scales `inv_ls`.
    pub fn frequency(self, rng: &mut impl Rng, inv_ls: &[f64], out: &mut [f64]) {
        fill_normal(rng, out);
        let scale = match self {
            Kernel::Matern52 => {
                let mut z = [0.0; 5];
                fill_normal(rng, &mut z);
                let u: f64 = z.iter().map(|v| v * v).sum();
                libm::sqrt(5.0 / u)
            }
            Kernel::SquaredExponential => 1.0,
        };
        for (o, s) in out.iter_mut().zip(inv_ls) {
            *o *= s * scale;
        }
    }
}

/// Points divided by the length scales, stored coordinate by coordinate (`coords[k][i]` is
/// coordinate `k` of point `i`) so the distance loops run down contiguous columns.
#[derive(Debug, Clone)]
pub struct Scaled {
    coords: Vec<Vec<f64>>,
    n: usize,
}

impl Scaled {
    /// Scales the row-major points `x` (`d` columns) by `inv_ls`.
    pub fn new(x: &[f64], inv_ls: &[f64]) -> Self {
        let d = inv_ls.len();
        let n = x.len() / d;
        let coords = (0..d).map(|k| (0..n).map(|i| x[i * d + k] * inv_ls[k]).collect()).collect();
        Scaled { coords, n }
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Coordinate `k` of every point.
    pub fn coord(&self, k: usize) -> &[f64] {
        &self.coords[k]
    }

    /// The number of coordinates.
    pub fn dim(&self) -> usize {
        self.coords.len()
    }

    /// Squared distances from every point to point `j` of `other`, into `r2`.
    pub fn distances_to(&self, other: &Scaled, j: usize, r2: &mut [f64]) {
        r2.fill(0.0);
        for k in 0..self.dim() {
            let b = other.coords[k][j];
            for (r, a) in r2.iter_mut().zip(&self.coords[k]) {
                let t = a - b;
                *r += t * t;
            }
        }
    }
}

/// The correlation matrix `c(a_i, b_j)` (`a.len() x b.len()`).
pub fn cross_correlation(kernel: Kernel, a: &Scaled, b: &Scaled) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.len(), b.len());
    let mut r2 = vec![0.0; a.len()];
    for j in 0..b.len() {
        a.distances_to(b, j, &mut r2);
        for (o, &r) in out.column_mut(j).iter_mut().zip(&r2) {
            *o = kernel.correlation(r);
        }
    }
    out
}

/// The symmetric correlation matrix of `s` with itself and, when `with_factor`, the matrix of
/// derivative factors `g(r_ij)` (zero diagonal: the derivatives vanish there).
pub fn gram(kernel: Kernel, s: &Scaled, with_factor: bool) -> (DMatrix<f64>, Option<DMatrix<f64>>) {
    let n = s.len();
    let mut c = DMatrix::zeros(n, n);
    let mut g = with_factor.then(|| DMatrix::zeros(n, n));
    let mut r2 = vec![0.0; n];
    for j in 0..n {
        let r2 = &mut r2[j..];
        r2.fill(0.0);
        for k in 0..s.dim() {
            let col = s.coord(k);
            let b = col[j];
            for (r, a) in r2.iter_mut().zip(&col[j..]) {
                let t = a - b;
                *r += t * t;
            }
        }
        match &mut g {
            Some(g) => {
                for (i, &r) in (j..n).zip(r2.iter()) {
                    let (cv, gv) = kernel.correlation_and_factor(r);
                    c[(i, j)] = cv;
                    g[(i, j)] = gv;
                }
            }
            None => {
                for (i, &r) in (j..n).zip(r2.iter()) {
                    c[(i, j)] = kernel.correlation(r);
                }
            }
        }
    }
    c.fill_upper_triangle_with_lower_triangle();
    if let Some(g) = &mut g {
        g.fill_diagonal(0.0);
        g.fill_upper_triangle_with_lower_triangle();
    }
    (c, g)
}
