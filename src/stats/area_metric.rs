//! The area validation metric (Ferson, Oberkampf & Ginzburg 2008): the area between the
//! simulation's empirical CDF `F_n` and a reference CDF `G`, `d = int |F_n(x) - G(x)| dx`, in the
//! units of the output. It is zero only when the distributions agree, and at least `|mean_S - mean_D|`.
//!
//! Both forms are exact for the step function `F_n`: against an empirical reference by merging
//! the two sorted samples; against an analytic reference piece by piece, splitting each step at
//! the point where `G` crosses it and integrating `G` with its antiderivative
//! ([`Distribution::cdf_integral`]).

use crate::stats::Distribution;
use crate::stats::bootstrap::{Bootstrap, Estimate, bootstrap_weighted};

fn sorted(x: &[f64]) -> Vec<f64> {
    let mut s = x.to_vec();
    s.sort_unstable_by(f64::total_cmp);
    s
}

/// The area between the empirical CDFs of `sim` and `reference` (both non-empty).
pub fn area_metric_empirical(sim: &[f64], reference: &[f64]) -> f64 {
    let (s, r) = (sorted(sim), sorted(reference));
    let (ns, nr) = (s.len() as f64, r.len() as f64);
    let (mut i, mut j) = (0, 0);
    let mut area = 0.0;
    let mut x = f64::min(s[0], r[0]);
    // sweep the merged jump points; between two of them both CDFs are constant
    while i < s.len() || j < r.len() {
        let next = match (s.get(i), r.get(j)) {
            (Some(&a), Some(&b)) => a.min(b),
            (Some(&a), None) => a,
            (None, Some(&b)) => b,
            (None, None) => unreachable!(),
        };
        area += (i as f64 / ns - j as f64 / nr).abs() * (next - x);
        while s.get(i) == Some(&next) {
            i += 1;
        }
        while r.get(j) == Some(&next) {
            j += 1;
        }
        x = next;
    }
    area
}

/// The area between the empirical CDF of `sim` (non-empty) and the CDF of `reference`.
pub fn area_metric(sim: &[f64], reference: &Distribution) -> f64 {
    let s = sorted(sim);
    area_weighted(&s, &vec![1.0; s.len()], reference)
}

/// [`area_metric`] with a percentile-bootstrap interval (resampling the simulation's runs; the
/// reference is taken as known). Sorts once; each resample costs `O(n)`.
pub fn bootstrap_area_metric(sim: &[f64], reference: &Distribution, cfg: &Bootstrap) -> Estimate {
    let s = sorted(sim);
    let value = area_weighted(&s, &vec![1.0; s.len()], reference);
    let ci = bootstrap_weighted(s.len(), 1, cfg, |w, out| out[0] = area_weighted(&s, w, reference));
    Estimate::new(value, ci[0])
}

/// The area for the sample holding `sorted[i]` `w[i]` times. Between consecutive points the
/// empirical CDF is the constant `level`; the left tail is level 0 and the right tail level 1,
/// which the same piece formula covers.
fn area_weighted(sorted: &[f64], w: &[f64], reference: &Distribution) -> f64 {
    let total: f64 = w.iter().sum();
    let c = |x: f64| reference.cdf_integral(x);
    let (first, last) = (sorted[0], sorted[sorted.len() - 1]);
    // left of the first point F_n = 0: int G; right of the last F_n = 1:
    // int_x^inf (1 - G) = mean - x + C(x)
    let mut area = c(first) + (reference.mean() - last + c(last));
    let mut cumulative = 0.0;
    for (pair, &wk) in sorted.windows(2).zip(w) {
        cumulative += wk;
        let (x1, x2) = (pair[0], pair[1]);
        if x2 == x1 {
            continue;
        }
        let level = cumulative / total;
        // G < level left of xm, G > level right of it
        let xm = reference.quantile(level).clamp(x1, x2);
        area += level * (xm - x1) - (c(xm) - c(x1)) + (c(x2) - c(xm)) - level * (x2 - xm);
    }
    area
}
