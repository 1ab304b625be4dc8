//! Correlation measures of sensitivity: Pearson, Spearman (Pearson of mid-ranks) and the partial
//! rank correlation coefficient PRCC (Iman & Conover 1980; Marino et al. 2008).
//!
//! All go through one weighted correlation matrix, so a bootstrap resample (weights = counts)
//! costs one pass over the data. PRCC of input `i` is the correlation of the rank-transformed
//! `x_i` and `y` after removing the linear effect of the other ranked inputs; it is read off the
//! inverse `P` of the correlation matrix of `(ranked inputs, ranked y)`:
//! `PRCC_i = -P_iy / sqrt(P_ii P_yy)`, the textbook identity for partial correlations.

use crate::describe::{centred_dot, weighted_sum};
use crate::rank::RankOrder;
use nalgebra::DMatrix;

/// The weighted correlation matrix of `cols` (each of length `n`, weights `w`), and which columns
/// vary at all (a constant column has no correlation; its row and column are NaN). Two passes
/// (means, then centred cross products), one vectorised dot product per pair of columns.
pub(crate) fn correlation_matrix(cols: &[&[f64]], w: &[f64]) -> (DMatrix<f64>, Vec<bool>) {
    let m = cols.len();
    let total: f64 = w.iter().sum();
    let means: Vec<f64> = cols.iter().map(|c| weighted_sum(c, w) / total).collect();
    let mut cov = DMatrix::<f64>::zeros(m, m);
    for a in 0..m {
        for b in a..m {
            cov[(a, b)] = centred_dot(cols[a], cols[b], w, means[a], means[b]);
        }
    }
    let sd: Vec<f64> = (0..m).map(|a| cov[(a, a)].sqrt()).collect();
    // a column varies if its spread is above rounding noise relative to its magnitude
    let varies: Vec<bool> = (0..m)
        .map(|a| {
            let scale = means[a].abs().max(sd[a] / total.sqrt()).max(f64::MIN_POSITIVE);
            sd[a] > 1e-12 * scale * total.sqrt()
        })
        .collect();
    let mut corr = DMatrix::<f64>::from_element(m, m, f64::NAN);
    for a in 0..m {
        for b in a..m {
            if varies[a] && varies[b] {
                let r = if a == b { 1.0 } else { (cov[(a, b)] / (sd[a] * sd[b])).clamp(-1.0, 1.0) };
                corr[(a, b)] = r;
                corr[(b, a)] = r;
            }
        }
    }
    (corr, varies)
}

/// The Pearson correlation of `x` and `y` (NaN if either is constant).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    correlation_matrix(&[x, y], &vec![1.0; x.len()]).0[(0, 1)]
}

/// Spearman's rank correlation: Pearson's of the mid-ranks (ties by average rank).
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let rx = crate::rank::ranks(x);
    let ry = crate::rank::ranks(y);
    pearson(&rx, &ry)
}

/// Partial correlations of each of the first `m - 1` variables with the last, given all the
/// others, from a correlation matrix. Constant variables get NaN and are left out of the
/// conditioning; a singular matrix (collinear inputs) gives NaN everywhere.
pub(crate) fn partial_correlations_with_last(corr: &DMatrix<f64>, varies: &[bool]) -> Vec<f64> {
    let m = corr.nrows();
    let mut out = vec![f64::NAN; m - 1];
    if !varies[m - 1] {
        return out;
    }
    let keep: Vec<usize> = (0..m).filter(|&a| varies[a]).collect();
    let sub = corr.select_rows(&keep).select_columns(&keep);
    let Some(p) = sub.cholesky().map(|c| c.inverse()) else {
        return out;
    };
    let y = keep.len() - 1;
    for (k, &a) in keep[..y].iter().enumerate() {
        out[a] = (-p[(k, y)] / (p[(k, k)] * p[(y, y)]).sqrt()).clamp(-1.0, 1.0);
    }
    out
}

/// The mid-ranks of every column of a resample with weights `w`, into `out` (one buffer per column).
pub(crate) fn weighted_ranks(orders: &[RankOrder], w: &[f64], out: &mut [Vec<f64>]) {
    for (order, buf) in orders.iter().zip(out.iter_mut()) {
        order.weighted_ranks(w, buf);
    }
}

/// PRCC of each input with `y` (each input a column of the same length as `y`).
pub fn prcc(inputs: &[&[f64]], y: &[f64]) -> Vec<f64> {
    let ranked: Vec<Vec<f64>> = inputs.iter().chain([&y]).map(|c| crate::rank::ranks(c)).collect();
    let cols: Vec<&[f64]> = ranked.iter().map(Vec::as_slice).collect();
    let (corr, varies) = correlation_matrix(&cols, &vec![1.0; y.len()]);
    partial_correlations_with_last(&corr, &varies)
}
