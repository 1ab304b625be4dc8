//! The noise sd's interval where the likelihood is flat along a direction that involves the
//! noise: runs so far apart that the process is uncorrelated between them, so only the sum of
//! the signal and noise variances is identified.

use uq_stats::gp::{Gp, GpData, Kernel, Likelihood, Mean};

#[path = "gp_common/mod.rs"]
mod common;

#[test]
fn noise_interval_spans_a_flat_direction() {
    // the 32 corners of the unit 5-cube, length scales on their lower bound 0.1: the squared
    // exponential correlation between corners is at most exp(-50), below double precision's
    // resolution of 1, so K = (sf2 + sn2) I. At sf2 + sn2 = the profile optimum s = (n - 1) / n
    // (standardised units) every split is a maximum: any noise sd from 0 to sqrt(s) sd(y) is as
    // likely as any other, and an interval must span it. The conditional variance 1 / H_pp that
    // a failed Cholesky used to fall back on gives a finite, narrow interval instead; a nearly
    // singular H that factorises gives exp(+-1e5): (0, inf), outside the parameter space
    let (n, d) = (32, 5);
    let x: Vec<f64> = (0..n).flat_map(|i| (0..d).map(move |k| f64::from(((i >> k) & 1) as u8))).collect();
    let y: Vec<f64> = common::normals(n, 17).iter().map(|z| 30.0 + 0.7 * z).collect();
    let y_mean = y.iter().sum::<f64>() / n as f64;
    let y_sd = (y.iter().map(|v| (v - y_mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let s = (n - 1) as f64 / n as f64;
    let data = GpData {
        dim: d,
        x,
        y,
        kernel: Kernel::SquaredExponential,
        mean: Mean::Constant,
        length_scales: vec![0.1; d],
        signal_sd: y_sd * (0.5 * s).sqrt(),
        noise_sd: y_sd * (0.5 * s).sqrt(),
        noise_estimated: true,
        likelihood: Likelihood::Profile,
        y_mean,
        y_sd,
    };
    let gp = Gp::from_data(data).unwrap();
    // the point is a stationary point of the likelihood: the gradient vanishes
    for g in gp.log_marginal_likelihood_gradient() {
        assert!(g.abs() < 1e-8, "{:?}", gp.log_marginal_likelihood_gradient());
    }
    let (lo, hi) = gp.noise_sd_interval(0.95);
    eprintln!("noise sd {:.4}, interval ({lo:.4}, {hi:.4}); total sd {:.4}", gp.noise_sd(), y_sd * s.sqrt());
    // the profile is flat down to the noise variance's lower bound, so the lower end is 0
    assert_eq!(lo, 0.0, "({lo}, {hi})");
    // above sqrt(s) sd(y) the signal variance cannot shrink further and the profile falls: the
    // upper end is where n/2 (ln(v / s) + s / v - 1) = chi2_1(0.95) / 2 for the noise variance
    // v, v = 1.705 s at n = 32 (the profile has sf2 on its bound there, K = v I); the end is
    // found to 1e-3 in ln v, 0.002 in v
    let v = (hi / y_sd).powi(2) / s;
    assert!((v - 1.705).abs() < 0.01, "({lo}, {hi}): upper end at {v} s");
    // the profile route agrees with itself when called directly
    assert_eq!(gp.noise_sd_profile_interval(0.95), (lo, hi));
}
