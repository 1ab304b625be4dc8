//! Whether and where the surrogate reaches a target, against functions whose maximum, share
//! and region are known.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{Gp, Marginal, ReachOptions, candidates, candidates_in, reach, reach_in};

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
    // y = sin(3 x1) + x2 + N(0, 0.2^2), 60 runs (a DEM parameter study has 48-100): the maximum
    // 2 lies inside the box, at x1 = pi / 6, x2 = 1; the share above 1.5 is known by
    // quadrature. Over R = 200 independent data sets, the count of 95 % intervals holding their
    // truth is Binomial(200, 0.95) if they are right: its two-sided 99.9 % band is 179-198
    // (gp_noise_interval.rs), which an interval twice too wide (coverage 0.9999, 199-200)
    // leaves as surely as one half as wide (0.67). The intervals take the fitted
    // hyperparameters as known: at 30 runs, where those are uncertain, they covered 179
    // (maximum) and 176 (share) of 200 on these seeds.
    // The width, from the other side: the mean width within 15 % of 2 z times the sd of the
    // point estimate over the repeats, as a calibrated interval's is (the sd of 200 repeats is
    // itself within ~5 %). Measured on these seeds: 194 and 190 covered, widths 1.05 and 1.03.
    let (n, d) = (60, 2);
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; d];
    let (max, t) = (2.0, 1.5);
    let share = share_above(t);
    let reps = 200;
    let (mut max_inside, mut share_inside) = (0, 0);
    let (mut max_est, mut share_est, mut max_width, mut share_width) = (vec![], vec![], 0.0, 0.0);
    for k in 0..reps {
        let x = common::latin_hypercube(n, d, 400 + k);
        let z = common::normals(n, 500 + k);
        let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (3.0 * r[0]).sin() + r[1] + 0.2 * e).collect();
        let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
        let out = &reach(&gp, &marginals, &[t], &ReachOptions { candidates: 1024, seed: k, ..ReachOptions::default() })[0];
        max_inside += usize::from(out.max.lo <= max && max <= out.max.hi);
        share_inside += usize::from(out.share.lo <= share && share <= out.share.hi);
        max_est.push(out.max.value);
        share_est.push(out.share.value);
        max_width += out.max.hi - out.max.lo;
        share_width += out.share.hi - out.share.lo;
    }
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let r = reps as f64;
    let max_ratio = max_width / r / (2.0 * 1.959_964 * sd(&max_est));
    let share_ratio = share_width / r / (2.0 * 1.959_964 * sd(&share_est));
    eprintln!(
        "in their 95 % intervals over {reps} data sets: the maximum {max_inside} (width {max_ratio:.3} of 2 z sd), the share above {t} ({share:.4}) {share_inside} (width {share_ratio:.3} of 2 z sd)"
    );
    assert!((179..=198).contains(&max_inside), "maximum: {max_inside}/{reps}");
    assert!((179..=198).contains(&share_inside), "share: {share_inside}/{reps}");
    assert!((max_ratio - 1.0).abs() < 0.15, "maximum's width {max_ratio} of 2 z sd");
    assert!((share_ratio - 1.0).abs() < 0.15, "share's width {share_ratio} of 2 z sd");
}

/// Pure noise, sd 1, on 25 runs of the unit square: a flat latent function with a posterior
/// uncertain everywhere.
fn flat() -> Gp {
    let (n, d) = (25, 2);
    let x = common::latin_hypercube(n, d, 401);
    let y: Vec<f64> = common::normals(n, 402).iter().map(|z| 20.0 + z).collect();
    Gp::fit(&x, &y, d, &Default::default()).unwrap()
}

#[test]
fn the_maximum_is_the_median_of_the_realisations_maxima() {
    // the point and its interval describe one law, that of max_x f(x) over the candidates: the
    // point is checked against the median of exact joint posterior draws' maxima on the same
    // points (a second method: no Fourier features). The median of 200 realisations has sd
    // ~1.25 s / sqrt(200) for s the maxima's sd; 4 of those bounds the two estimates' difference
    // (each with that sd: 4 / sqrt(2) = 2.8 sd of the difference)
    let gp = flat();
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; 2];
    let opts = ReachOptions { candidates: 300, seed: 9, ..ReachOptions::default() };
    let out = &reach(&gp, &marginals, &[0.0], &opts)[0];
    eprintln!("{out:?}");
    let mut pts = candidates(&marginals, &opts);
    pts.extend_from_slice(&out.best_x);
    let draws = gp.sample_posterior(&pts, 2000, 10);
    let mut maxima: Vec<f64> = draws.iter().map(|d| d.iter().copied().fold(f64::NEG_INFINITY, f64::max)).collect();
    maxima.sort_by(f64::total_cmp);
    let median = maxima[maxima.len() / 2];
    let mean = maxima.iter().sum::<f64>() / maxima.len() as f64;
    let sd = (maxima.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (maxima.len() - 1) as f64).sqrt();
    let tol = 4.0 * 1.25 * sd / 200f64.sqrt();
    assert!((out.max.value - median).abs() < tol, "max {:?} vs exact draws' median {median} (tolerance {tol})", out.max);
    assert!(out.max.lo <= out.max.value && out.max.value <= out.max.hi, "{:?}", out.max);
    // where the surrogate is uncertain the mean's own maximum is below the maximum's law: the
    // mean is the average of realisations that each peak somewhere else. Reported as the point
    // with that interval, it sat below the interval's lower end here
    assert!(out.mean_max < out.max.lo, "mean's maximum {} vs {:?}", out.mean_max, out.max);
    // and the share of realisations reaching the point is one half, by what a median is
    let at = &reach(&gp, &marginals, &[out.max.value], &opts)[0];
    assert!((at.p_somewhere - 0.5).abs() <= 0.01, "{}", at.p_somewhere);
}

#[test]
fn a_box_keeps_the_search_inside_the_planned_ranges() {
    // the ramp's maximum over x1 <= 0.8 is 8, at x1 = 0.8; over the unit cube it is 10. With
    // the box, no candidate, best point or region lies outside it, and 9 is out of reach
    let gp = ramp();
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; 2];
    let bounds = [(0.0, 0.8), (0.0, 1.0)];
    let opts = ReachOptions { seed: 3, ..ReachOptions::default() };
    let cands = candidates_in(&marginals, &bounds, &opts);
    assert_eq!(cands.len(), opts.candidates * 2);
    assert!(cands.chunks(2).all(|p| p[0] <= 0.8));
    let out = reach_in(&gp, &marginals, &bounds, &[7.0, 9.0], &opts);
    let (seven, nine) = (&out[0], &out[1]);
    eprintln!("{seven:?}\n{nine:?}");
    // as in the ramp test: the fit's mean is pinned to +/- 0.3 by the runs near x1 = 0.8
    assert!(seven.best_x[0] <= 0.8 && seven.best_x[0] > 0.79, "{:?}", seven.best_x);
    assert!((seven.mean_max - 8.0).abs() < 0.3, "{}", seven.mean_max);
    assert!(seven.max.lo <= 8.0 && 8.0 <= seven.max.hi, "{:?}", seven.max);
    // y >= 7 on x1 in [0.7, 0.8]: an eighth of the box (conditional on the box)
    assert!((seven.share.value - 0.125).abs() < 0.03, "{:?}", seven.share);
    let region = seven.region.as_ref().expect("7 is reached");
    assert!(region[0].1 <= 0.8, "{region:?}");
    // 9 is 1 above the box's maximum, ~10 of the surrogate's sds
    assert!(nine.p_somewhere < 0.01, "{}", nine.p_somewhere);
}
