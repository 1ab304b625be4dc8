//! A plan that clamps one input by another runs `f(map(x))`: the surrogate's indices, main
//! effects and reach must be those of the clamped model, known in closed form here.
//!
//! The model is `y = 10 z2` at `z = map(x)`, `map: x2 <- min(x2, x1)`, with `x1`, `x2`
//! independent U(0, 1): so `y = 10 min(x1, x2)`. For `m = min(x1, x2)`: `Var m = 1/18`,
//! `E[m | x1] = x1 - x1^2 / 2` with variance `1/45`, so `S1 = 0.4` and `ST = 1 - S1 = 0.6` for
//! both inputs; `P(m >= 1/2) = 1/4`; the maximum is 10 at `x1 = x2 = 1`. Unmapped, the same
//! surrogate gives `S1 = (0, 1)`, a flat main effect of `x1` and a share of 1/2 above 5.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{Gp, MainEffectOptions, Marginal, PointMap, ReachOptions, SobolOptions, main_effects, reach, sobol};

fn clamp(x: &mut [f64]) {
    x[1] = x[1].min(x[0]);
}

/// 40 runs of the clamped plan: the training points are the moved ones, as a plan's are.
fn fitted() -> Gp {
    let (n, d) = (40, 2);
    let mut x = common::latin_hypercube(n, d, 71);
    PointMap(Some(&clamp)).apply(&mut x, d);
    let z = common::normals(n, 72);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| 10.0 * r[1] + 0.05 * e).collect();
    Gp::fit(&x, &y, d, &Default::default()).unwrap()
}

#[test]
fn the_indices_main_effects_and_reach_are_those_of_the_clamped_model() {
    let gp = fitted();
    let id = |u: f64| u;
    let laws: Vec<Marginal> = vec![&id; 2];
    let map = PointMap(Some(&clamp));

    // S1 and ST from 16384 base samples: Monte Carlo sd ~0.01 each; the fit of a linear
    // response from 40 runs at noise 0.05 adds far less. 0.03 is 3 of those sds; unmapped the
    // indices are 0.4 away.
    let s = sobol(&gp, &laws, &SobolOptions { seed: 1, refits: 0, point_map: map, ..SobolOptions::default() });
    for i in 0..2 {
        assert!((s.s1[i].value - 0.4).abs() < 0.03, "S1[{i}] {:?}", s.s1[i]);
        assert!((s.st[i].value - 0.6).abs() < 0.03, "ST[{i}] {:?}", s.st[i]);
    }
    assert!((s.variance.value - 100.0 / 18.0).abs() < 0.3, "variance {:?}", s.variance);
    let unmapped = sobol(&gp, &laws, &SobolOptions { seed: 1, refits: 0, ..SobolOptions::default() });
    assert!(unmapped.s1[1].value > 0.95, "the identity map gives the unclamped indices: {:?}", unmapped.s1);

    // The curve of x1 at 30 grid points from 500 base samples: sd of 10 min(x1, x2) given x1 is
    // below 2.9, so the curve's Monte Carlo sd is below 0.13; 0.4 is 3 of them.
    let me = main_effects(&gp, &laws, &MainEffectOptions { seed: 2, point_map: map, ..MainEffectOptions::default() });
    for (x, m) in me[0].x.iter().zip(&me[0].mean) {
        let exact = 10.0 * (x - x * x / 2.0);
        assert!((m - exact).abs() < 0.4, "E[y | x1 = {x}] = {m} against {exact}");
    }

    // 4096 candidates: the share's binomial sd is 0.007, so 0.03 is 4 of them
    let r = &reach(&gp, &laws, &[5.0], &ReachOptions { seed: 3, point_map: map, ..ReachOptions::default() })[0];
    assert!((r.share.value - 0.25).abs() < 0.03, "share above 5: {:?}", r.share);
    assert!((r.mean_max - 10.0).abs() < 0.3 && r.best_x.iter().all(|v| *v > 0.95), "{:?} at {:?}", r.mean_max, r.best_x);
    assert!(r.best_x[1] <= r.best_x[0], "the best setting is one the plan runs: {:?}", r.best_x);
    let region = r.region.as_ref().unwrap();
    assert!((region[1].0 - 0.5).abs() < 0.03 && (region[0].0 - 0.5).abs() < 0.03, "{region:?}");
}
