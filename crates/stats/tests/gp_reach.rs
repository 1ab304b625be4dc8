//! Whether and where the surrogate reaches a target, against functions whose maximum, share
//! and region are known.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{Gp, Marginal, ReachOptions, candidates, reach};

/// `y = 10 x1 + N(0, 0.3^2)` on the unit square, `x2` inert, fitted to 60 runs.
fn ramp() -> Gp {
    let (n, d) = (60, 2);
    let x = common::latin_hypercube(n, d, 301);
    let z = common::normals(n, 302);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| 10.0 * r[0] + 0.3 * e).collect();
    Gp::fit(&x, &y, d, &Default::default()).unwrap()
}

#[test]
fn a_ramp_reaches_what_it_reaches_where_it_does() {
    // the maximum is 10 at x1 = 1; y >= 7 on x1 >= 0.7 (a share of 0.3 of the square, the whole
    // range of x2); 12 is reached nowhere
    let gp = ramp();
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; 2];
    let out = reach(&gp, &marginals, &[7.0, 12.0], &ReachOptions { seed: 3, ..ReachOptions::default() });
    let (seven, twelve) = (&out[0], &out[1]);
    eprintln!("{seven:?}\n{twelve:?}");
    // the fit's mean at the edge is pinned by ~6 runs within 0.1 of it at noise 0.3: +/- 0.3
    assert!((seven.max.value - 10.0).abs() < 0.3, "{:?}", seven.max);
    assert!(seven.max.lo <= 10.0 && 10.0 <= seven.max.hi, "{:?}", seven.max);
    assert!(seven.best_x[0] > 0.97, "{:?}", seven.best_x);
    // 4096 candidates: binomial sd of the share 0.007; the fit moves the crossing by ~0.02
    assert!((seven.share.value - 0.3).abs() < 0.03, "{:?}", seven.share);
    assert!(seven.share.lo <= seven.share.value && seven.share.value <= seven.share.hi, "{:?}", seven.share);
    assert!(seven.p_somewhere > 0.99);
    let region = seven.region.as_ref().expect("7 is reached");
    assert!((region[0].0 - 0.7).abs() < 0.03 && region[0].1 > 0.99, "{region:?}");
    assert!(region[1].0 < 0.01 && region[1].1 > 0.99, "x2 does not matter: {region:?}");
    // 12 is 2 above the maximum, ~20 of the surrogate's sds at the edge
    assert_eq!(twelve.p_somewhere, 0.0);
    assert!(twelve.share.value < 1e-9 && twelve.share.hi == 0.0, "{:?}", twelve.share);
    assert!(twelve.region.is_none());
}

#[test]
fn a_target_only_the_refined_maximum_reaches_has_a_region_around_it() {
    // 8 candidates: y >= 9.8 on x1 >= 0.98, a share of 0.02, so no candidate reaches it
    // (0.98^8 = 0.85; the seed is one where none does), but the compass search from the best
    // candidate climbs to the edge, and the region must hold that point
    let gp = ramp();
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; 2];
    let opts = ReachOptions { candidates: 8, seed: 5, ..ReachOptions::default() };
    let target = 9.8;
    let out = &reach(&gp, &marginals, &[target], &opts)[0];
    eprintln!("{out:?}");
    // the candidates' largest mean: below the target, or this seed tests nothing
    let best_candidate = gp.predict_mean(&candidates(&marginals, &opts)).into_iter().fold(f64::NEG_INFINITY, f64::max);
    assert!(best_candidate < target, "a candidate reaches {target}: pick another seed ({best_candidate})");
    assert!(out.max.value >= target, "{:?}", out.max);
    let region = out.region.as_ref().expect("the refined maximum reaches the target");
    for (i, (lo, hi)) in region.iter().enumerate() {
        assert!(*lo <= out.best_x[i] && out.best_x[i] <= *hi, "input {i}: {region:?} against {:?}", out.best_x);
    }
    assert!(region[0].0 > 0.97, "{region:?}");
}

/// The share of the unit square where `sin(3 x1) + x2 >= t`: `x2 >= t - sin(3 x1)`, integrated
/// over `x1` by the midpoint rule.
fn share_above(t: f64) -> f64 {
    let m = 100_000;
    (0..m).map(|i| (1.0 - (t - (3.0 * (i as f64 + 0.5) / m as f64).sin())).clamp(0.0, 1.0)).sum::<f64>() / m as f64
}

#[test]
fn the_intervals_of_the_maximum_and_the_share_cover_them() {
    // y = sin(3 x1) + x2 + N(0, 0.2^2), 30 runs: the maximum 2 lies inside the box, at
    // x1 = pi / 6, x2 = 1; the share above 1.5 is known by quadrature. Over 60 independent data
    // sets each 95 % interval must hold its truth in at least 51 (binomial(60, 0.95) falls below
    // 52 with probability 0.05; one more for the fitted hyperparameters the intervals take as
    // known).
    let (n, d) = (30, 2);
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; d];
    let (max, t) = (2.0, 1.5);
    let share = share_above(t);
    let (mut max_inside, mut share_inside) = (0, 0);
    let reps = 60;
    for k in 0..reps {
        let x = common::latin_hypercube(n, d, 400 + k);
        let z = common::normals(n, 500 + k);
        let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (3.0 * r[0]).sin() + r[1] + 0.2 * e).collect();
        let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
        let out = reach(&gp, &marginals, &[t], &ReachOptions { candidates: 2048, seed: k, ..ReachOptions::default() });
        max_inside += usize::from(out[0].max.lo <= max && max <= out[0].max.hi);
        share_inside += usize::from(out[0].share.lo <= share && share <= out[0].share.hi);
    }
    eprintln!("in their 95 % intervals over {reps} data sets: the maximum {max_inside}, the share above {t} ({share:.4}) {share_inside}");
    assert!(max_inside >= 51, "maximum: {max_inside}/{reps}");
    assert!(share_inside >= 51, "share: {share_inside}/{reps}");
}
