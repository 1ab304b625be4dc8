//! The placement/parameter variance split of a nested design.

use uq_stats::design::{Sharing, monte_carlo, replicate};
use uq_stats::normal;
use uq_stats::{Bootstrap, variance_split, variance_split_bootstrap};

#[test]
fn variance_split_by_hand() {
    // groups (1, 3) and (5, 7): means 2 and 6, grand 4
    // SSW = 2 + 2 = 4, MSW = 4 / (4 - 2) = 2; SSB = 2 (4 + 4) = 16, MSB = 16; n0 = 2
    // parameter var = (16 - 2) / 2 = 7, fraction 7 / 9
    let s = variance_split(&[0, 0, 1, 1], &[1.0, 3.0, 5.0, 7.0]);
    assert_eq!((s.groups, s.n), (2, 4));
    assert!((s.ms_within - 2.0).abs() < 1e-12 && (s.ms_between - 16.0).abs() < 1e-12);
    assert!((s.parameter_var - 7.0).abs() < 1e-12 && (s.placement_var - 2.0).abs() < 1e-12);
    assert!((s.parameter_fraction - 7.0 / 9.0).abs() < 1e-12);
    assert!(!s.truncated);
    // group means equal: MSB = 0 < MSW, the negative estimate is set to 0
    let s = variance_split(&[0, 0, 1, 1], &[1.0, 3.0, 3.0, 1.0]);
    assert!(s.truncated && s.parameter_var == 0.0 && s.parameter_fraction == 0.0);
    // unbalanced groups (sizes 1, 2, 3): n0 = (6 - 14/6) / 2 = 11/6
    let s = variance_split(&[7, 2, 2, 9, 9, 9], &[0.0, 1.0, 3.0, 4.0, 5.0, 6.0]);
    // means 0, 2, 5, grand 19/6: SSB = (361 + 2 * 49 + 3 * 121) / 36 = 822/36, MSB = 137/12;
    // SSW = 0 + 2 + 2, MSW = 4 / (6 - 3)
    let (msw, msb) = (4.0 / 3.0, 137.0 / 12.0);
    assert!((s.ms_within - msw).abs() < 1e-12 && (s.ms_between - msb).abs() < 1e-12);
    assert!((s.parameter_var - (msb - msw) / (11.0 / 6.0)).abs() < 1e-12);
}

/// y = P_g + Q_gr with sd(P) = 2 (parameters), sd(Q) = 1 (placement): 400 groups of 10.
/// Standard errors: var(MSW) = 2 s_Q^4 / (N - G), so se(s2_place) ~ 0.024; for s2_param
/// ~ sqrt(2/(G-1)) (s2_P + s2_Q/n) ~ 0.29. Estimates must lie within 4 se; the cluster
/// bootstrap's 95 % half-widths must match 1.96 se within 25 %.
#[test]
fn variance_split_recovers_known_components() {
    let (g, r) = (400, 10);
    let runs = replicate(g, r, Sharing::Nested).unwrap();
    let u = monte_carlo(g + g * r, 1, 12);
    let z: Vec<f64> = u.as_slice().iter().map(|&u| normal::quantile(u)).collect();
    let group: Vec<usize> = runs.iter().map(|x| x.param).collect();
    let y: Vec<f64> = runs.iter().map(|x| 2.0 * z[x.param] + z[g + x.placement]).collect();
    let cfg = Bootstrap { resamples: 400, level: 0.95, seed: 2 };
    let s = variance_split_bootstrap(&group, &y, &cfg);
    assert!((s.placement_var.value - 1.0).abs() < 4.0 * 0.024, "{s:?}");
    assert!((s.parameter_var.value - 4.0).abs() < 4.0 * 0.29, "{s:?}");
    assert!((s.parameter_fraction.value - 0.8).abs() < 0.05, "{s:?}");
    let half = |e: uq_stats::Estimate| (e.hi - e.lo) / 2.0;
    assert!((half(s.placement_var) / (1.96 * 0.0236) - 1.0).abs() < 0.25, "{s:?}");
    assert!((half(s.parameter_var) / (1.96 * 0.290) - 1.0).abs() < 0.25, "{s:?}");
}

/// A crossed design (every parameter sample with the same placements):
/// y = 2 P_i + Q_j + 0.5 E_ij, so s2_P = 4, s2_Q = 1, s2_PQ = 0.25, over 200 x 40.
/// Standard errors (normal theory): se(MS_E) = s2_PQ sqrt(2 / ((a-1)(b-1))) ~ 0.004;
/// se(s2_Q) ~ sqrt(2/(b-1)) (s2_Q + s2_PQ/a) ~ 0.23; se(s2_P) ~ sqrt(2/(a-1)) (s2_P + s2_PQ/b) ~ 0.40.
/// Tolerance 4 se. A parameter sample missing one placement is dropped whole.
#[test]
fn crossed_split_recovers_known_components() {
    let (a, b) = (200, 40);
    let runs = replicate(a, b, Sharing::Shared).unwrap();
    let u = monte_carlo(a + b + a * b, 1, 21);
    let z: Vec<f64> = u.as_slice().iter().map(|&u| normal::quantile(u)).collect();
    let mut param: Vec<usize> = runs.iter().map(|r| r.param).collect();
    let mut placement: Vec<usize> = runs.iter().map(|r| r.placement).collect();
    let mut y: Vec<f64> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| 2.0 * z[r.param] + z[a + r.placement] + 0.5 * z[a + b + k])
        .collect();
    // drop one run of parameter sample 7
    let gone = runs.iter().position(|r| r.param == 7 && r.placement == 3).unwrap();
    param.remove(gone);
    placement.remove(gone);
    y.remove(gone);
    let cfg = Bootstrap { resamples: 300, level: 0.95, seed: 8 };
    let s = uq_stats::variance_split_crossed_bootstrap(&param, &placement, &y, &cfg);
    assert_eq!((s.split.params, s.split.placements, s.split.dropped), (a - 1, b, 1));
    assert!((s.interaction_var.value - 0.25).abs() < 4.0 * 0.004, "{s:?}");
    assert!((s.placement_var.value - 1.0).abs() < 4.0 * 0.23, "{s:?}");
    assert!((s.parameter_var.value - 4.0).abs() < 4.0 * 0.40, "{s:?}");
    for e in [s.parameter_var, s.placement_var, s.interaction_var, s.parameter_fraction] {
        assert!(e.lo <= e.value && e.value <= e.hi, "{e:?}");
    }
    // by hand: the 2 x 2 table [[1, 2], [3, 6]]: row means 1.5, 4.5; column means 2, 4; grand 3
    // MS_P = 2 * (2.25 + 2.25) = 9; MS_Q = 2 * (1 + 1) = 4; residuals +-0.5: MS_E = 1
    // s2_P = (9 - 1)/2 = 4, s2_Q = (4 - 1)/2 = 1.5, s2_PQ = 1
    let h = uq_stats::variance_split_crossed(&[0, 0, 1, 1], &[0, 1, 0, 1], &[1.0, 2.0, 3.0, 6.0]);
    assert!((h.parameter_var - 4.0).abs() < 1e-12 && (h.placement_var - 1.5).abs() < 1e-12, "{h:?}");
    assert!((h.interaction_var - 1.0).abs() < 1e-12 && (h.parameter_fraction - 4.0 / 6.5).abs() < 1e-12);
}
