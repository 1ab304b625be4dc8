//! A linear model with known noise: the noise is recovered and the indices are the regression's.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{FitOptions, Gp, Marginal, Mean, SobolOptions, sobol};

#[test]
fn linear_model_noise_and_indices() {
    // y = 1 x1 + 2 x2 + 3 x3 + N(0, 0.2^2) on 300 Latin-hypercube runs; the indices are taken
    // over x1 = u^2 (not uniform: var 4/45) and x2, x3 uniform (var 1/12), so they also check
    // that the marginals are used: S1_i = ST_i = b_i^2 var(x_i) / sum_j b_j^2 var(x_j)
    let (n, d, sd) = (300, 3, 0.2);
    let b = [1.0, 2.0, 3.0];
    let x = common::latin_hypercube(n, d, 71);
    let z = common::normals(n, 72);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (0..d).map(|i| b[i] * r[i]).sum::<f64>() + sd * e).collect();
    let var = [4.0 / 45.0, 1.0 / 12.0, 1.0 / 12.0];
    let total: f64 = (0..d).map(|i| b[i] * b[i] * var[i]).sum();
    let exact: Vec<f64> = (0..d).map(|i| b[i] * b[i] * var[i] / total).collect();
    let share = sd * sd / (sd * sd + total);
    let square = |u: f64| u * u;
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&square, &id, &id];
    for mean in [Mean::Linear, Mean::Constant] {
        let gp = Gp::fit(&x, &y, d, &FitOptions { mean, ..Default::default() }).unwrap();
        let s = sobol(&gp, &marginals, &SobolOptions::default());
        let (lo, hi) = gp.noise_sd_interval(0.95);
        eprintln!("{mean:?}: noise sd {:.4} [{lo:.4}, {hi:.4}], {:?}", gp.noise_sd(), gp.hyperparameters());
        // the noise estimate's sd is 0.2 / sqrt(2 * 300) = 4 %: 15 % is 3.7 sd
        assert!((gp.noise_sd() / sd - 1.0).abs() < 0.15, "{mean:?}: noise sd {}", gp.noise_sd());
        assert!(lo <= sd && sd <= hi);
        for (i, &e) in exact.iter().enumerate() {
            eprintln!("  x{}: S1 {:?} ST {:?} exact {e:.4}", i + 1, s.s1[i], s.st[i]);
            // the surrogate is the fitted plane, whose coefficients have sd 0.2 / sqrt(300 / 12)
            // = 0.04, which moves S_i by up to ~0.012 (sd); the Monte Carlo error of 8192 base
            // samples adds sd ~0.005: 0.04 is ~3 sd of the two together
            assert!((s.s1[i].value - e).abs() < 0.04, "{mean:?} S1_{i}");
            assert!((s.st[i].value - e).abs() < 0.04, "{mean:?} ST_{i}");
            assert!(s.s1[i].contains(e) && s.st[i].contains(e), "{mean:?} x{i}: {:?} {:?}", s.s1[i], s.st[i]);
        }
        eprintln!("  noise share {:?} exact {share:.4}", s.noise_share);
        assert!(s.noise_share.contains(share));
    }
}
