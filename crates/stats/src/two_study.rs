//! Two independent samples side by side (two results folders): the difference of their means,
//! and the split of variance between initial placement and parameters that two one-factor
//! studies allow. Intervals come from a bootstrap that resamples each sample on its own (the two
//! studies are independent), percentile rule as in [`crate::bootstrap`].
//!
//! **Variance split from two studies.** Study `a` fixes every input and varies only the initial
//! placement; study `b` samples the inputs from one initial placement. With `s2_a`, `s2_b` their
//! `n - 1` variances, two readings of `s2_b` give two estimators, and the data of two such
//! studies cannot tell them apart (the nested study, placements within parameter samples, can):
//! - **additive** (`Y = m + P(params) + Q(placement)`, no interaction, and fixing the initial
//!   placement fixes its effect): `s2_a` estimates the placement's variance, `s2_b` the
//!   parameters', and the parameters' share is `s2_b / (s2_a + s2_b)`;
//! - **re-randomised** (the dynamics are chaotic: a change of parameters alone sends the heap
//!   along a trajectory as different as a new placement would, so every run of `b` carries the
//!   placement's variance too, whose size does not depend on the parameters): `b`'s variance is
//!   `s2_param + s2_a`, so `s2_param = max(0, s2_b - s2_a)` (the negative-variance rule of
//!   [`crate::variance_split`]) and its share of `b`'s variance is `s2_param / s2_b`.

use super::bootstrap::{Bootstrap, Estimate, Interval, percentile_interval};
use super::describe::{mean_sd, weighted_mean_sd};
use super::seed::{below, rng};

/// Bootstraps `k` statistics of two independent samples of sizes `n_a` and `n_b`: each resample
/// draws multiplicities for both (`w_a`, `w_b`, from one stream, `a`'s first) and
/// `stat(w_a, w_b, out)` writes the `k` statistics. One percentile interval per statistic.
pub fn bootstrap_two(
    n_a: usize,
    n_b: usize,
    k: usize,
    cfg: &Bootstrap,
    mut stat: impl FnMut(&[f64], &[f64], &mut [f64]),
) -> Vec<Interval> {
    let mut r = rng(cfg.seed);
    let (mut wa, mut wb) = (vec![0.0; n_a], vec![0.0; n_b]);
    let mut out = vec![0.0; k];
    let mut replicates: Vec<Vec<f64>> = vec![Vec::with_capacity(cfg.resamples); k];
    for _ in 0..cfg.resamples {
        for w in [&mut wa, &mut wb] {
            w.fill(0.0);
            let n = w.len();
            for _ in 0..n {
                w[below(&mut r, n as u64) as usize] += 1.0;
            }
        }
        stat(&wa, &wb, &mut out);
        for (rep, &v) in replicates.iter_mut().zip(&out) {
            rep.push(v);
        }
    }
    replicates.iter_mut().map(|rep| percentile_interval(rep, cfg.level)).collect()
}

/// `mean(b) - mean(a)` with its interval. NaN without at least one value in each.
pub fn mean_difference(a: &[f64], b: &[f64], cfg: &Bootstrap) -> Estimate {
    if a.is_empty() || b.is_empty() {
        return Estimate { value: f64::NAN, lo: f64::NAN, hi: f64::NAN };
    }
    let value = mean_sd(b).0 - mean_sd(a).0;
    let ci = bootstrap_two(a.len(), b.len(), 1, cfg, |wa, wb, out| {
        out[0] = weighted_mean_sd(b, wb).0 - weighted_mean_sd(a, wa).0;
    });
    Estimate::new(value, ci[0])
}

/// The variance split of a placement-only study and a one-placement parameter study (module
/// docs: the two estimators and their assumptions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoStudySplit {
    pub n_placement: usize,
    pub n_parameters: usize,
    /// `s2_a`: the placement-only study's variance.
    pub var_placement: Estimate,
    /// `s2_b`: the parameter study's variance (from one initial placement).
    pub var_parameters: Estimate,
    /// Additive reading: `s2_b / (s2_a + s2_b)`.
    pub additive_share: Estimate,
    /// Re-randomised reading: `max(0, s2_b - s2_a)`.
    pub net_var_parameters: Estimate,
    /// Re-randomised reading: `max(0, s2_b - s2_a) / s2_b`.
    pub net_share: Estimate,
    /// Whether `s2_b < s2_a` set the re-randomised estimate to 0.
    pub truncated: bool,
}

/// The split of `placement` (study `a`) and `parameters` (study `b`) values. Needs two values of
/// each, else the estimates are NaN.
pub fn two_study_split(placement: &[f64], parameters: &[f64], cfg: &Bootstrap) -> TwoStudySplit {
    let stats = |va: f64, vb: f64| {
        let net = (vb - va).max(0.0);
        [va, vb, vb / (va + vb), net, net / vb]
    };
    let var = |x: &[f64]| if x.len() < 2 { f64::NAN } else { mean_sd(x).1.powi(2) };
    let (va, vb) = (var(placement), var(parameters));
    let point = stats(va, vb);
    let ci = if va.is_finite() && vb.is_finite() {
        bootstrap_two(placement.len(), parameters.len(), 5, cfg, |wa, wb, out| {
            let v = |x: &[f64], w: &[f64]| weighted_mean_sd(x, w).1.powi(2);
            out.copy_from_slice(&stats(v(placement, wa), v(parameters, wb)));
        })
    } else {
        vec![Interval { lo: f64::NAN, hi: f64::NAN }; 5]
    };
    let e = |i: usize| Estimate::new(point[i], ci[i]);
    TwoStudySplit {
        n_placement: placement.len(),
        n_parameters: parameters.len(),
        var_placement: e(0),
        var_parameters: e(1),
        additive_share: e(2),
        net_var_parameters: e(3),
        net_share: e(4),
        truncated: vb < va,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_split_follows_its_formulas() {
        // a: variance 1 (values -1, 0, 1); b: variance 4 (values -2, 0, 2).
        let s = two_study_split(&[-1.0, 0.0, 1.0], &[-2.0, 0.0, 2.0], &Bootstrap { resamples: 50, ..Bootstrap::default() });
        assert_eq!((s.var_placement.value, s.var_parameters.value), (1.0, 4.0));
        assert_eq!(s.additive_share.value, 0.8);
        assert_eq!((s.net_var_parameters.value, s.net_share.value), (3.0, 0.75));
        assert!(!s.truncated);
        // b less variable than a: the re-randomised estimate is truncated at 0.
        let t = two_study_split(&[-2.0, 0.0, 2.0], &[-1.0, 0.0, 1.0], &Bootstrap { resamples: 50, ..Bootstrap::default() });
        assert_eq!((t.net_var_parameters.value, t.truncated), (0.0, true));
    }

    #[test]
    fn the_mean_difference_interval_covers_normal_theory() {
        // Two samples of 400 with sd 1 (a) and 2 (b), means 0 and 0.5: the standard error of the
        // difference is sqrt(1/400 + 4/400) = 0.1118, so the 95 % interval is about +-0.219 wide.
        let mut r = rng(5);
        let normal = |r: &mut _| crate::normal::quantile(crate::seed::uniform_open(r));
        let a: Vec<f64> = (0..400).map(|_| normal(&mut r)).collect();
        let b: Vec<f64> = (0..400).map(|_| 0.5 + 2.0 * normal(&mut r)).collect();
        let d = mean_difference(&a, &b, &Bootstrap::default());
        let half = (d.hi - d.lo) / 2.0;
        // The bootstrap's half-width estimates 1.96 * 0.1118 = 0.219 within ~10 % (B = 1000 and
        // the sample sds' own error); the point estimate is within 3 standard errors of 0.5.
        assert!((half / 0.219 - 1.0).abs() < 0.1, "half width {half}");
        assert!((d.value - 0.5).abs() < 3.0 * 0.1118, "{}", d.value);
        assert!(d.lo < d.value && d.value < d.hi);
    }
}
