//! Sampling-based sensitivity with bootstrap intervals: Spearman, PRCC and SRC (with R^2) of every
//! input from any design, in one bootstrap loop.

use crate::bootstrap::{Bootstrap, Estimate, bootstrap_weighted};
use crate::correlation::{correlation_matrix, partial_correlations_with_last, weighted_ranks};
use crate::rank::RankOrder;
use crate::regression::src_from_correlation;

/// Spearman, PRCC and SRC of each input (in input order) and R^2 of the linear fit.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrelationSensitivity {
    /// Spearman's rank correlation of each input with the output.
    pub spearman: Vec<Estimate>,
    /// Partial rank correlation of each input with the output.
    pub prcc: Vec<Estimate>,
    /// Standardized regression coefficient of each input.
    pub src: Vec<Estimate>,
    /// R^2 of the linear fit behind the SRCs.
    pub r2: Estimate,
}

/// Writes spearman (k), prcc (k), src (k), r2 (1) of the resample with weights `w` into `out`.
fn statistics(raw: &[&[f64]], orders: &[RankOrder], ranked: &mut [Vec<f64>], w: &[f64], out: &mut [f64]) {
    let k = raw.len() - 1;
    weighted_ranks(orders, w, ranked);
    let rank_cols: Vec<&[f64]> = ranked.iter().map(Vec::as_slice).collect();
    let (rank_corr, rank_varies) = correlation_matrix(&rank_cols, w);
    for (a, o) in out[..k].iter_mut().enumerate() {
        *o = rank_corr[(a, k)];
    }
    out[k..2 * k].copy_from_slice(&partial_correlations_with_last(&rank_corr, &rank_varies));
    let (corr, varies) = correlation_matrix(raw, w);
    let src = src_from_correlation(&corr, &varies);
    out[2 * k..3 * k].copy_from_slice(&src.coefficients);
    out[3 * k] = src.r2;
}

/// Spearman, PRCC, SRC and R^2 of `inputs` (columns) against `y`, each with its percentile
/// bootstrap interval (resampling runs). Costs `O(n k^2)` per resample after one sort per column.
pub fn correlation_sensitivity(inputs: &[&[f64]], y: &[f64], cfg: &Bootstrap) -> CorrelationSensitivity {
    let k = inputs.len();
    let n = y.len();
    let raw: Vec<&[f64]> = inputs.iter().copied().chain([y]).collect();
    let orders: Vec<RankOrder> = raw.iter().map(|c| RankOrder::new(c)).collect();
    let mut ranked = vec![vec![0.0; n]; k + 1];
    let mut point = vec![0.0; 3 * k + 1];
    statistics(&raw, &orders, &mut ranked, &vec![1.0; n], &mut point);
    let ci = bootstrap_weighted(n, 3 * k + 1, cfg, |w, out| statistics(&raw, &orders, &mut ranked, w, out));
    let est =
        |range: std::ops::Range<usize>| range.map(|i| Estimate::new(point[i], ci[i])).collect::<Vec<_>>();
    CorrelationSensitivity {
        spearman: est(0..k),
        prcc: est(k..2 * k),
        src: est(2 * k..3 * k),
        r2: Estimate::new(point[3 * k], ci[3 * k]),
    }
}
