//! Descriptive statistics: the table-2 layout (n, min, max, mean, sd) and quantiles.
//!
//! Conventions: `sd` uses the `n - 1` denominator; quantiles use Hyndman & Fan's type 7 (the
//! default of R and NumPy): for sorted `x_0..x_{n-1}`, `h = (n - 1) p` and
//! `Q(p) = x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h))`.
//! Inputs are the finite values to describe; the caller drops failed runs first.

use crate::bootstrap::{Bootstrap, Estimate, bootstrap_weighted};

/// The table-2 layout of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Describe {
    /// Sample size.
    pub n: usize,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Arithmetic mean.
    pub mean: f64,
    /// Standard deviation with the `n - 1` denominator (NaN for `n < 2`).
    pub sd: f64,
}

/// `n, min, max, mean, sd` of `x` (NaN fields for an empty sample).
pub fn describe(x: &[f64]) -> Describe {
    let n = x.len();
    let (min, max) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let (mean, sd) = mean_sd(x);
    if n == 0 {
        return Describe { n, min: f64::NAN, max: f64::NAN, mean, sd };
    }
    Describe { n, min, max, mean, sd }
}

/// The mean and the `n - 1` standard deviation, two-pass (no cancellation for large offsets).
pub fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let ss: f64 = x.iter().map(|v| (v - mean) * (v - mean)).sum();
    (mean, (ss / (n - 1.0)).sqrt())
}

/// The weighted mean and sd where `w[i]` counts how often `x[i]` occurs (a bootstrap resample):
/// the same numbers as [`mean_sd`] of the expanded sample.
pub fn weighted_mean_sd(x: &[f64], w: &[f64]) -> (f64, f64) {
    let n: f64 = w.iter().sum();
    let mean = weighted_sum(x, w) / n;
    (mean, (centred_dot(x, x, w, mean, mean) / (n - 1.0)).sqrt())
}

/// `sum_i w_i (x_i - mx)(y_i - my)`, with four partial sums so the loop vectorises (a single
/// running sum would serialise on the floating-point add).
pub(crate) fn centred_dot(x: &[f64], y: &[f64], w: &[f64], mx: f64, my: f64) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, yc, wc) = (x.chunks_exact(4), y.chunks_exact(4), w.chunks_exact(4));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .zip(wc.remainder())
        .map(|((a, b), w)| w * (a - mx) * (b - my))
        .sum();
    for ((a, b), w) in xc.zip(yc).zip(wc) {
        for k in 0..4 {
            acc[k] += w[k] * (a[k] - mx) * (b[k] - my);
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// `sum_i w_i x_i`, vectorised like [`centred_dot`].
pub(crate) fn weighted_sum(x: &[f64], w: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, wc) = (x.chunks_exact(4), w.chunks_exact(4));
    let tail: f64 = xc.remainder().iter().zip(wc.remainder()).map(|(a, w)| w * a).sum();
    for (a, w) in xc.zip(wc) {
        for k in 0..4 {
            acc[k] += w[k] * a[k];
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// The type-7 quantile at `p` in [0, 1] of `sorted` (ascending; NaN when empty).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Type-7 quantiles of `x` at each of `probs` (sorts a copy once).
pub fn quantiles(x: &[f64], probs: &[f64]) -> Vec<f64> {
    let mut sorted = x.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    probs.iter().map(|&p| quantile_sorted(&sorted, p)).collect()
}

/// Type-7 quantiles of the sample that holds `sorted[i]` `w[i]` times (a bootstrap resample of a
/// sorted sample), written to `out[k]` for `probs[k]`. One forward scan: `O(n)`, no sort of `x`.
pub fn weighted_quantiles_sorted(sorted: &[f64], w: &[f64], probs: &[f64], out: &mut [f64]) {
    let total: f64 = w.iter().sum();
    if total == 0.0 {
        out.fill(f64::NAN);
        return;
    }
    let mut order: Vec<usize> = (0..probs.len()).collect();
    order.sort_unstable_by(|&a, &b| probs[a].total_cmp(&probs[b]));
    // item `i` fills the 0-based positions `below .. below + w[i]` of the expanded sample
    let mut i = 0;
    let mut below = 0.0;
    for k in order {
        let h = (total - 1.0) * probs[k].clamp(0.0, 1.0);
        let lo = h.floor();
        while below + w[i] <= lo {
            below += w[i];
            i += 1;
        }
        let x_lo = sorted[i];
        let x_hi = if lo + 1.0 >= total || below + w[i] > lo + 1.0 {
            x_lo
        } else {
            // the next item that was drawn at all
            sorted[i + 1 + w[i + 1..].iter().position(|&c| c > 0.0).expect("positions beyond lo exist")]
        };
        out[k] = x_lo + (h - lo) * (x_hi - x_lo);
    }
}

/// Bootstrap intervals for the mean, the sd and quantiles of one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct DescribeIntervals {
    /// The mean with its interval.
    pub mean: Estimate,
    /// The `n - 1` sd with its interval.
    pub sd: Estimate,
    /// `(p, estimate)` for each requested probability.
    pub quantiles: Vec<(f64, Estimate)>,
}

/// Percentile-bootstrap intervals for the mean, sd and the type-7 quantiles at `probs` of `x`.
/// Sorts once; each resample then costs `O(n)`.
pub fn bootstrap_describe(x: &[f64], probs: &[f64], cfg: &Bootstrap) -> DescribeIntervals {
    let mut sorted = x.to_vec();
    sorted.sort_unstable_by(f64::total_cmp);
    let (mean, sd) = mean_sd(&sorted);
    let k = probs.len();
    let ci = bootstrap_weighted(sorted.len(), 2 + k, cfg, |w, out| {
        let (m, s) = weighted_mean_sd(&sorted, w);
        out[0] = m;
        out[1] = s;
        weighted_quantiles_sorted(&sorted, w, probs, &mut out[2..]);
    });
    DescribeIntervals {
        mean: Estimate::new(mean, ci[0]),
        sd: Estimate::new(sd, ci[1]),
        quantiles: probs
            .iter()
            .zip(&ci[2..])
            .map(|(&p, &c)| (p, Estimate::new(quantile_sorted(&sorted, p), c)))
            .collect(),
    }
}
