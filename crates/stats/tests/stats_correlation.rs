//! Spearman, PRCC and SRC on constructed data with known answers.

use uq_stats::design::{latin_hypercube, monte_carlo};
use uq_stats::normal;
use uq_stats::rank::ranks;
use uq_stats::{Bootstrap, correlation_sensitivity, pearson, prcc, spearman, src};

#[test]
fn ranks_average_ties() {
    assert_eq!(ranks(&[10.0, 20.0, 20.0, 5.0, 20.0]), vec![2.0, 4.0, 4.0, 1.0, 4.0]);
}

#[test]
fn spearman_known_answers() {
    let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.1 - 2.0).collect();
    // any increasing (decreasing) transform: +1 (-1)
    assert!((spearman(&x, &x.iter().map(|v| v.exp()).collect::<Vec<_>>()) - 1.0).abs() < 1e-15);
    assert!((spearman(&x, &x.iter().map(|v| -v.powi(3)).collect::<Vec<_>>()) + 1.0).abs() < 1e-15);
    // by hand with a tie: ranks x = (1, 2.5, 2.5, 4), y = (1, 3, 2, 4) -> r = 4.5 / sqrt(4.5 * 5) = sqrt(0.9)
    let r = spearman(&[1.0, 2.0, 2.0, 3.0], &[1.0, 3.0, 2.0, 4.0]);
    assert!((r - 0.9f64.sqrt()).abs() < 1e-15, "{r}");
    assert!(spearman(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_nan());
}

/// With inputs that are already ranks (permutations of 1..n) PRCC is the ordinary partial
/// correlation of the data, `r_12.3 = (r_12 - r_13 r_23) / sqrt((1 - r_13^2)(1 - r_23^2))`.
#[test]
fn prcc_equals_the_textbook_partial_correlation_on_rank_data() {
    let x1 = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
    let x2 = [3.0, 1.0, 4.0, 8.0, 5.0, 2.0, 7.0, 6.0];
    let y = [2.0, 1.0, 3.0, 6.0, 4.0, 5.0, 8.0, 7.0];
    let p = prcc(&[&x1, &x2], &y);
    let (r1y, r2y, r12) = (pearson(&x1, &y), pearson(&x2, &y), pearson(&x1, &x2));
    let partial =
        |rxy: f64, rxz: f64, ryz: f64| (rxy - rxz * ryz) / ((1.0 - rxz * rxz) * (1.0 - ryz * ryz)).sqrt();
    assert!((p[0] - partial(r1y, r12, r2y)).abs() < 1e-12, "{p:?}");
    assert!((p[1] - partial(r2y, r12, r1y)).abs() < 1e-12, "{p:?}");
}

/// y depends on x1 monotonically (through a nonlinear map) and on x2 not at all, plus noise:
/// PRCC(x1) near 1 well above PRCC's noise, PRCC(x2) within 4 / sqrt(n) of 0 (its sd under
/// independence is about 1 / sqrt(n)); a constant input gets NaN and leaves the others unchanged.
#[test]
fn prcc_separates_a_monotone_input_from_an_irrelevant_one() {
    let n = 5000;
    let u = monte_carlo(n, 3, 4);
    let x1: Vec<f64> = u.column(0).collect();
    let x2: Vec<f64> = u.column(1).collect();
    let y: Vec<f64> =
        x1.iter().zip(u.column(2)).map(|(a, e)| (5.0 * a).exp() + 5.0 * normal::quantile(e)).collect();
    let constant = vec![1.0; n];
    let p = prcc(&[&x1, &x2, &constant], &y);
    assert!(p[0] > 0.9, "{p:?}");
    assert!(p[1].abs() < 4.0 / (n as f64).sqrt(), "{p:?}");
    assert!(p[2].is_nan());
    let q = prcc(&[&x1, &x2], &y);
    assert!((q[0] - p[0]).abs() < 1e-12 && (q[1] - p[1]).abs() < 1e-12);
}

/// y = 2 x1 + x2 + e with x ~ U(0, 1) independent and var(e) = 5/12: var(y) = 10/12, so
/// SRC = (2, 1) sqrt(1/12) / sqrt(10/12) = (2, 1) / sqrt(10) and R^2 = 1/2. Monte Carlo error at
/// n = 40000 is about 0.004; tolerance 0.015.
#[test]
fn src_and_r2_match_a_linear_model_with_noise() {
    let n = 40_000;
    let u = latin_hypercube(n, 3, 6);
    let x1: Vec<f64> = u.column(0).collect();
    let x2: Vec<f64> = u.column(1).collect();
    let sd_e = (5.0f64 / 12.0).sqrt();
    let y: Vec<f64> = (0..n).map(|i| 2.0 * x1[i] + x2[i] + sd_e * normal::quantile(u.row(i)[2])).collect();
    let s = src(&[&x1, &x2], &y);
    assert!((s.coefficients[0] - 2.0 / 10f64.sqrt()).abs() < 0.015, "{s:?}");
    assert!((s.coefficients[1] - 1.0 / 10f64.sqrt()).abs() < 0.015, "{s:?}");
    assert!((s.r2 - 0.5).abs() < 0.015, "{s:?}");
}

/// Without noise the fit is exact: SRC_i = b_i sd(x_i) / sd(y) and R^2 = 1 to rounding, and the
/// coefficients agree with an independent least-squares solve (nalgebra's SVD on the raw design
/// matrix with an intercept).
#[test]
fn src_agrees_with_a_direct_least_squares_fit() {
    let n = 300;
    let u = monte_carlo(n, 3, 9);
    let cols: Vec<Vec<f64>> =
        (0..3).map(|j| u.column(j).map(|v| v + 0.3 * j as f64 * v * v).collect()).collect();
    let b = [1.5, -0.7, 0.2];
    let y: Vec<f64> = (0..n).map(|i| 4.0 + (0..3).map(|j| b[j] * cols[j][i]).sum::<f64>()).collect();
    let inputs: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
    let s = src(&inputs, &y);
    assert!((s.r2 - 1.0).abs() < 1e-10);
    let sd = |v: &[f64]| uq_stats::describe(v).sd;
    let design = nalgebra::DMatrix::from_fn(n, 4, |i, j| if j == 0 { 1.0 } else { cols[j - 1][i] });
    let coef = design.svd(true, true).solve(&nalgebra::DVector::from_vec(y.clone()), 1e-14).unwrap();
    for j in 0..3 {
        assert!((s.coefficients[j] - b[j] * sd(&cols[j]) / sd(&y)).abs() < 1e-9);
        assert!((s.coefficients[j] - coef[j + 1] * sd(&cols[j]) / sd(&y)).abs() < 1e-9);
    }
}

#[test]
fn sensitivity_table_bootstraps_every_measure() {
    let n = 2000;
    let u = latin_hypercube(n, 2, 2);
    let x1: Vec<f64> = u.column(0).collect();
    let x2: Vec<f64> = u.column(1).collect();
    let y: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| 3.0 * a + b * b).collect();
    let s = correlation_sensitivity(&[&x1, &x2], &y, &Bootstrap { resamples: 200, level: 0.95, seed: 1 });
    assert!((s.spearman[0].value - spearman(&x1, &y)).abs() < 1e-12);
    assert!((s.prcc[1].value - prcc(&[&x1, &x2], &y)[1]).abs() < 1e-12);
    assert!((s.src[0].value - src(&[&x1, &x2], &y).coefficients[0]).abs() < 1e-12);
    for e in s.spearman.iter().chain(&s.prcc).chain(&s.src).chain([&s.r2]) {
        assert!(e.lo <= e.value && e.value <= e.hi && e.hi - e.lo < 0.1, "{e:?}");
    }
}
