//! Standardized regression coefficients (SRC) and the R^2 of the linear fit.
//!
//! The least-squares fit of standardized `y` on standardized inputs has coefficients
//! `beta = R_xx^-1 r_xy` (the normal equations in correlation form, solved by a Cholesky
//! factorisation in nalgebra) and `R^2 = r_xy . beta`. For the near-orthogonal inputs of a
//! sampling design `R_xx` is close to the identity, so the normal equations lose nothing; the
//! correlation form lets a bootstrap resample reuse the one-pass weighted correlation matrix.
//! `SRC_i^2` is the share of `var(y)` carried by `x_i` when the model is linear (`R^2` near 1).

use crate::correlation::correlation_matrix;
use nalgebra::{DMatrix, DVector};

/// SRCs of the inputs and the fit's R^2.
#[derive(Debug, Clone, PartialEq)]
pub struct Src {
    /// One per input; NaN for a constant input (left out of the fit).
    pub coefficients: Vec<f64>,
    /// The R^2 of the linear fit on the inputs that vary.
    pub r2: f64,
}

/// The SRCs and R^2 from a correlation matrix whose last variable is `y`.
pub(crate) fn src_from_correlation(corr: &DMatrix<f64>, varies: &[bool]) -> Src {
    let m = corr.nrows();
    let mut coefficients = vec![f64::NAN; m - 1];
    let keep: Vec<usize> = (0..m - 1).filter(|&a| varies[a]).collect();
    if !varies[m - 1] {
        return Src { coefficients, r2: f64::NAN };
    }
    let rxx = corr.select_rows(&keep).select_columns(&keep);
    let rxy = DVector::from_iterator(keep.len(), keep.iter().map(|&a| corr[(a, m - 1)]));
    let Some(chol) = rxx.cholesky() else {
        return Src { coefficients, r2: f64::NAN };
    };
    let beta = chol.solve(&rxy);
    for (k, &a) in keep.iter().enumerate() {
        coefficients[a] = beta[k];
    }
    Src { coefficients, r2: rxy.dot(&beta) }
}

/// SRCs of each input with `y` and the R^2 of the linear fit.
pub fn src(inputs: &[&[f64]], y: &[f64]) -> Src {
    let cols: Vec<&[f64]> = inputs.iter().copied().chain([y]).collect();
    let (corr, varies) = correlation_matrix(&cols, &vec![1.0; y.len()]);
    src_from_correlation(&corr, &varies)
}
