//! Descriptive statistics, quantiles and the bootstrap.

use uq_stats::bootstrap::{bootstrap, bootstrap_weighted};
use uq_stats::describe::{bootstrap_describe, quantiles, weighted_quantiles_sorted};
use uq_stats::design::latin_hypercube;
use uq_stats::{Bootstrap, Distribution, Normal, describe};

#[test]
fn describe_gives_the_table_2_layout() {
    // x = 1..=5: mean 3, sd = sqrt(10/4) = 1.5811388300841898
    let d = describe(&[3.0, 1.0, 5.0, 2.0, 4.0]);
    assert_eq!((d.n, d.min, d.max, d.mean), (5, 1.0, 5.0, 3.0));
    assert!((d.sd - 2.5f64.sqrt()).abs() < 1e-15);
    // a large offset does not cost precision (two-pass)
    let d = describe(&[1e9 + 1.0, 1e9 + 2.0, 1e9 + 3.0]);
    assert!((d.sd - 1.0).abs() < 1e-12);
    assert!(describe(&[]).mean.is_nan());
}

#[test]
fn quantiles_follow_type_7() {
    // R: quantile(c(1, 2, 4, 8), c(0, 0.1, 0.5, 0.9, 1)) = 1.0 1.3 3.0 6.8 8.0
    let q = quantiles(&[8.0, 1.0, 4.0, 2.0], &[0.0, 0.1, 0.5, 0.9, 1.0]);
    for (a, b) in q.iter().zip([1.0, 1.3, 3.0, 6.8, 8.0]) {
        assert!((a - b).abs() < 1e-12, "{q:?}");
    }
}

#[test]
fn weighted_quantiles_equal_quantiles_of_the_expanded_sample() {
    let sorted = [1.0, 2.0, 3.0, 5.0, 8.0, 13.0];
    let w = [0.0, 3.0, 0.0, 1.0, 2.0, 0.0];
    let expanded = [2.0, 2.0, 2.0, 5.0, 8.0, 8.0];
    let probs = [0.9, 0.0, 0.25, 0.5, 0.62, 1.0];
    let mut out = [0.0; 6];
    weighted_quantiles_sorted(&sorted, &w, &probs, &mut out);
    assert_eq!(out.to_vec(), quantiles(&expanded, &probs));
}

/// For n = 4000 normal draws the percentile interval of the mean approaches the normal-theory
/// `mean +/- 1.96 s / sqrt(n)`: half-widths agree within 10 % (the bootstrap's own Monte Carlo
/// error with B = 2000 is about 3 %).
#[test]
fn bootstrap_interval_of_the_mean_matches_normal_theory() {
    let n = 4000;
    let dist = Distribution::from(Normal::new("x", 10.0, 2.0).unwrap());
    let x: Vec<f64> = latin_hypercube(n, 1, 8).as_slice().iter().map(|&u| dist.quantile(u)).collect();
    let cfg = Bootstrap { resamples: 2000, level: 0.95, seed: 1 };
    let d = describe(&x);
    let half = 1.959964 * d.sd / (n as f64).sqrt();
    let ci = bootstrap(&x, &cfg, |s| s.iter().sum::<f64>() / s.len() as f64);
    assert!(((ci.hi - ci.lo) / 2.0 / half - 1.0).abs() < 0.1, "{ci:?} vs +/- {half}");
    assert!(ci.contains(d.mean));
    // the weighted path gives the same numbers as the materialised one (on the sorted sample,
    // which bootstrap_describe resamples)
    let full = bootstrap_describe(&x, &[0.5], &cfg);
    let mut sorted = x.clone();
    sorted.sort_unstable_by(f64::total_cmp);
    let ci = bootstrap(&sorted, &cfg, |s| s.iter().sum::<f64>() / s.len() as f64);
    assert!((full.mean.lo - ci.lo).abs() < 1e-12 && (full.mean.hi - ci.hi).abs() < 1e-12);
    // sd of a normal sample: se(s) ~ s / sqrt(2 (n - 1)); the interval's half-width matches within 15 %
    let half_sd = 1.959964 * d.sd / (2.0 * (n - 1) as f64).sqrt();
    assert!(((full.sd.hi - full.sd.lo) / 2.0 / half_sd - 1.0).abs() < 0.15, "{:?}", full.sd);
    // the median's interval contains the sample median and the true median 10
    let (p, med) = full.quantiles[0];
    assert_eq!(p, 0.5);
    assert!(med.lo <= med.value && med.value <= med.hi && med.lo < 10.0 && 10.0 < med.hi, "{med:?}");
}

#[test]
fn bootstrap_is_reproducible_and_resamples_sum_to_n() {
    let cfg = Bootstrap { resamples: 50, level: 0.9, seed: 3 };
    let run = || {
        bootstrap_weighted(100, 1, &cfg, |w, out| {
            assert_eq!(w.iter().sum::<f64>(), 100.0);
            out[0] = w[0];
        })
    };
    assert_eq!(run(), run());
}
