//! Main effects of a known function against their closed form.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{Gp, MainEffectOptions, Marginal, main_effects};

#[test]
fn main_effects_follow_the_closed_form() {
    // y = 2 x1 + 3 x2^2 + N(0, 0.1^2), 100 runs, x1, x2 uniform: E[y | x1] = 2 x1 + 1 and
    // E[y | x2] = 1 + 3 x2^2
    let (n, d) = (100, 2);
    let x = common::latin_hypercube(n, d, 91);
    let z = common::normals(n, 92);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| 2.0 * r[0] + 3.0 * r[1] * r[1] + 0.1 * e).collect();
    let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; d];
    let effects = main_effects(&gp, &marginals, &MainEffectOptions::default());
    let exact = [|v: f64| 2.0 * v + 1.0, |v: f64| 1.0 + 3.0 * v * v];
    let mut inside = 0;
    for (i, e) in effects.iter().enumerate() {
        assert_eq!(e.x.len(), 30);
        for k in 0..30 {
            assert!((e.x[k] - (k as f64 + 0.5) / 30.0).abs() < 1e-15);
            let t = exact[i](e.x[k]);
            // the curve of the mean: 100 runs at noise 0.1 pin a smooth function to ~0.03, the
            // 500 base samples average the other input to ~0.04 (sd of 3 x2^2 / sqrt 500): 0.15
            assert!((e.mean[k] - t).abs() < 0.15, "x{} at {}: {} vs {t}", i + 1, e.x[k], e.mean[k]);
            assert!(e.lo[k] <= e.mean[k] && e.mean[k] <= e.hi[k]);
            inside += usize::from(e.lo[k] <= t && t <= e.hi[k]);
        }
    }
    // pointwise 95 % bands at 60 strongly correlated points (a miss comes in runs of grid
    // points): at least 50 inside (measured 53)
    eprintln!("exact curve inside the band at {inside}/60 grid points");
    assert!(inside >= 50, "{inside}/60");
}
