//! The area metric and the ASME V&V 20 comparison.

use uq_stats::bootstrap::bootstrap;
use uq_stats::{
    Bootstrap, Distribution, Normal, Uniform, Vv20Input, area_metric, area_metric_empirical,
    bootstrap_area_metric, vv20,
};

#[test]
fn area_metric_by_hand() {
    // F_sim steps 1/3 at 1, 2, 3; F_ref steps 2/3 at 2 and 1/3 at 4:
    // [1,2): |1/3 - 0| = 1/3; [2,3): |2/3 - 2/3| = 0; [3,4): |1 - 2/3| = 1/3 -> 2/3
    let a = area_metric_empirical(&[3.0, 1.0, 2.0], &[2.0, 4.0, 2.0]);
    assert!((a - 2.0 / 3.0).abs() < 1e-15, "{a}");
    assert_eq!(area_metric_empirical(&[1.0, 5.0], &[5.0, 1.0]), 0.0);
    // one point at 0 against U(-1, 1): int_{-1}^0 (x+1)/2 + int_0^1 (1-x)/2 = 1/4 + 1/4
    let u = Distribution::from(Uniform::new("u", -1.0, 1.0).unwrap());
    assert!((area_metric(&[0.0], &u) - 0.5).abs() < 1e-15);
    // two points at -1 and 1 against the same: each half contributes int_0^1 |1/2 - (x+1)/2| = 1/4
    assert!((area_metric(&[-1.0, 1.0], &u) - 0.5).abs() < 1e-15);
    // nothing to compare
    assert!(area_metric(&[], &u).is_nan() && area_metric_empirical(&[1.0], &[]).is_nan());
}

/// A stratified sample of N(0, 1) (quantiles at (i - 1/2)/n) against analytic normals:
/// N(0.5, 1) gives |delta mu| = 0.5 (equal sds: the CDFs never cross), N(0, 2) gives
/// |s1 - s2| sqrt(2/pi) = 0.7979 (equal means). The sample's own discreteness adds O(1/n).
#[test]
fn area_metric_against_two_normals_matches_the_analytic_values() {
    let n = 100_000;
    let x: Vec<f64> = (0..n).map(|i| uq_stats::normal::quantile((i as f64 + 0.5) / n as f64)).collect();
    let shifted = Distribution::from(Normal::new("r", 0.5, 1.0).unwrap());
    let wide = Distribution::from(Normal::new("r", 0.0, 2.0).unwrap());
    let a = area_metric(&x, &shifted);
    assert!((a - 0.5).abs() < 1e-3, "{a}");
    let a = area_metric(&x, &wide);
    assert!((a - (2.0 / std::f64::consts::PI).sqrt()).abs() < 1e-3, "{a}");
    // against itself only the discreteness remains
    assert!(area_metric(&x, &Distribution::from(Normal::new("r", 0.0, 1.0).unwrap())) < 1e-3);
    // empirical against a stratified sample of the reference agrees with the analytic form
    let y: Vec<f64> = x.iter().map(|v| 0.5 + v).collect();
    assert!((area_metric_empirical(&x, &y) - 0.5).abs() < 1e-9);
}

/// The weighted O(n) resample path gives the same interval as materialising each resample (of
/// the sorted sample, which is what it resamples) and calling `area_metric` on it.
#[test]
fn bootstrap_area_metric_matches_the_materialised_bootstrap() {
    let mut x: Vec<f64> = (0..300).map(|i| ((i * 37) % 300) as f64 / 30.0).collect();
    x.sort_unstable_by(f64::total_cmp);
    let reference = Distribution::from(Normal::new("r", 5.0, 3.0).unwrap());
    let cfg = Bootstrap { resamples: 200, level: 0.9, seed: 4 };
    let fast = bootstrap_area_metric(&x, &reference, &cfg);
    let slow = bootstrap(&x, &cfg, |s| area_metric(s, &reference));
    assert!((fast.value - area_metric(&x, &reference)).abs() < 1e-15);
    assert!((fast.lo - slow.lo).abs() < 1e-12 && (fast.hi - slow.hi).abs() < 1e-12, "{fast:?} {slow:?}");
    assert!(fast.lo < fast.value && fast.value < fast.hi);
}

#[test]
fn vv20_arithmetic_and_missing_components() {
    // E = 35.2 - 33.0 = 2.2; u_val = sqrt(0.3^2 + 1.2^2 + 0.4^2) = sqrt(1.69) = 1.3
    let full = vv20(&Vv20Input { s: 35.2, d: 33.0, u_num: Some(0.3), u_input: Some(1.2), u_d: Some(0.4) });
    assert!((full.e - 2.2).abs() < 1e-12);
    assert!((full.u_val - 1.3).abs() < 1e-12);
    assert!((full.e_over_u_val - 2.2 / 1.3).abs() < 1e-12);
    assert!(full.complete && full.missing.is_empty());
    // table 2: the parameter study against the experiment, no numerical study yet
    let part = vv20(&Vv20Input { s: 39.2, d: 40.9, u_num: None, u_input: Some(1.39), u_d: Some(1.65) });
    assert!((part.e + 1.7).abs() < 1e-12);
    assert!((part.u_val - (1.39f64.powi(2) + 1.65f64.powi(2)).sqrt()).abs() < 1e-12);
    assert_eq!(part.missing, vec!["u_num"]);
    assert!(!part.complete);
    assert!(vv20(&Vv20Input { s: 1.0, d: 0.0, ..Default::default() }).u_val.is_nan());
}
