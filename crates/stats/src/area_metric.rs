//! The area validation metric (Ferson, Oberkampf & Ginzburg 2008): the area between the
//! simulation's empirical CDF `F_n` and a reference CDF `G`, `d = int |F_n(x) - G(x)| dx`, in the
//! units of the output. It is zero only when the distributions agree, and at least `|mean_S - mean_D|`.
//!
//! Both forms are exact for the step function `F_n`: against an empirical reference by merging
//! the two sorted samples; against an analytic reference piece by piece, splitting each step at
//! the point where `G` crosses it and integrating `G` with its antiderivative
//! ([`Distribution::cdf_integral`]).

use crate::Distribution;
use crate::bootstrap::{Bootstrap, Estimate, bootstrap_weighted};

fn sorted(x: &[f64]) -> Vec<f64> {
    let mut s = x.to_vec();
    s.sort_unstable_by(f64::total_cmp);
    s
}

/// The area between the empirical CDFs of `sim` and `reference` (NaN if either is empty).
pub fn area_metric_empirical(sim: &[f64], reference: &[f64]) -> f64 {
    if sim.is_empty() || reference.is_empty() {
        return f64::NAN;
    }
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

/// The area between the empirical CDF of `sim` and the CDF of `reference` (NaN if `sim` is empty).
pub fn area_metric(sim: &[f64], reference: &Distribution) -> f64 {
    if sim.is_empty() {
        return f64::NAN;
    }
    let steps = Steps::new(sim, reference);
    steps.area(&vec![1.0; steps.x.len()], reference)
}

/// [`area_metric`] with a percentile-bootstrap interval (resampling the simulation's runs; the
/// reference is taken as known). The reference is evaluated at the sorted runs once; a resample
/// then costs `O(n)` arithmetic plus one quantile per crossing of the two CDFs.
pub fn bootstrap_area_metric(sim: &[f64], reference: &Distribution, cfg: &Bootstrap) -> Estimate {
    if sim.is_empty() {
        return Estimate { value: f64::NAN, lo: f64::NAN, hi: f64::NAN };
    }
    let steps = Steps::new(sim, reference);
    let value = steps.area(&vec![1.0; steps.x.len()], reference);
    let ci = bootstrap_weighted(steps.x.len(), 1, cfg, |w, out| out[0] = steps.area(w, reference));
    Estimate::new(value, ci[0])
}

/// The sorted runs with the reference's CDF `G` and its antiderivative `C` at each.
struct Steps {
    x: Vec<f64>,
    g: Vec<f64>,
    c: Vec<f64>,
}

impl Steps {
    fn new(sim: &[f64], reference: &Distribution) -> Steps {
        let x = sorted(sim);
        let g = x.iter().map(|&v| reference.cdf(v)).collect();
        let c = x.iter().map(|&v| reference.cdf_integral(v)).collect();
        Steps { x, g, c }
    }

    /// The area for the sample holding `x[i]` `w[i]` times. Between consecutive points the
    /// empirical CDF is the constant `level`; where `G` crosses it inside the piece, the piece is
    /// split at the crossing `xm = G^-1(level)`.
    fn area(&self, w: &[f64], reference: &Distribution) -> f64 {
        let total: f64 = w.iter().sum();
        let n = self.x.len();
        // left of the first point F_n = 0: int G = C(x_0); right of the last F_n = 1:
        // int_x^inf (1 - G) = mean - x + C(x)
        let mut area = self.c[0] + (reference.mean() - self.x[n - 1] + self.c[n - 1]);
        let mut cumulative = 0.0;
        for (k, &wk) in w[..n - 1].iter().enumerate() {
            cumulative += wk;
            let (x1, x2, c1, c2) = (self.x[k], self.x[k + 1], self.c[k], self.c[k + 1]);
            if x2 == x1 {
                continue;
            }
            let level = cumulative / total;
            area += if self.g[k + 1] <= level {
                level * (x2 - x1) - (c2 - c1)
            } else if self.g[k] >= level {
                (c2 - c1) - level * (x2 - x1)
            } else {
                let xm = reference.quantile(level).clamp(x1, x2);
                let cm = reference.cdf_integral(xm);
                level * (xm - x1) - (cm - c1) + (c2 - cm) - level * (x2 - xm)
            };
        }
        area
    }
}
