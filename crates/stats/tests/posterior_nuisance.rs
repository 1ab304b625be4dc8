//! A calibrated input beside a nuisance with a normal (non-uniform) law: a linear emulator
//! `m = a + b theta + c nu` under normal priors has a normal posterior in closed form.
//!
//! With `theta ~ N(mu0, sd0^2)`, `nu ~ N(mu_nu, sd_nu^2)` (both truncated 8 sd away: mass outside
//! `2 Q(8) = 1.2e-15`) and the mean likelihood `N(D | m, u_D^2 + s_m^2)`, integrating `nu` out
//! gives the likelihood `N(D | a + b theta + c mu_nu, u_D^2 + s_m^2 + c^2 sd_nu^2)` in `theta`,
//! and the posterior of `theta` is the conjugate normal; `nu`'s posterior is normal too, with
//! `Cov(theta, nu | D)` from the joint Gaussian's conditioning.

use uq_stats::posterior::*;

#[test]
fn a_normal_nuisance_widens_the_calibrated_posterior_as_the_closed_form_says() {
    let (a, b, c, s_m) = (30.0, 300.0, 4.0, 0.3);
    let target = MeanTarget { mean: 40.9, se: 0.4 };
    let (mu0, sd0) = (0.03, 0.01);
    let (mu_nu, sd_nu) = (0.5, 0.15);
    let trunc = |m: f64, s: f64| Prior::TruncatedNormal { mean: m, sd: s, lo: m - 8.0 * s, hi: m + 8.0 * s };
    let priors = [trunc(mu0, sd0), trunc(mu_nu, sd_nu)];

    // the joint Gaussian of (theta, nu, D): D = a + b theta + c nu + e, Var e = u_D^2 + s_m^2
    let ve = target.se * target.se + s_m * s_m;
    let var_d = b * b * sd0 * sd0 + c * c * sd_nu * sd_nu + ve;
    let mean_d = a + b * mu0 + c * mu_nu;
    let (cov_td, cov_nd) = (b * sd0 * sd0, c * sd_nu * sd_nu);
    let exact_theta = (mu0 + cov_td / var_d * (target.mean - mean_d), (sd0 * sd0 - cov_td * cov_td / var_d).sqrt());
    let exact_nu = (mu_nu + cov_nd / var_d * (target.mean - mean_d), (sd_nu * sd_nu - cov_nd * cov_nd / var_d).sqrt());
    // the nuisance matters: without it the posterior sd of theta would be this much smaller
    let without = (1.0 / (1.0 / (sd0 * sd0) + b * b / ve)).sqrt();
    assert!(exact_theta.1 / without > 1.5, "{} vs {without}", exact_theta.1);

    let options = SamplerOptions { steps: 25_000, seed: 12, ..SamplerOptions::default() };
    let post = sample_posterior(&priors, |t: &[f64]| mean_log_likelihood(&target, a + b * t[0] + c * t[1], s_m), &options)
        .unwrap();
    let s = summarize(&priors, &post).unwrap();
    for (k, (m, sd)) in [exact_theta, exact_nu].into_iter().enumerate() {
        let got = s.marginals[k];
        println!("input {k}: exact mean {m:.6} sd {sd:.6}; sampled {:.6} sd {:.6}; ESS {:.0}", got.post_mean, got.post_sd, got.ess);
        // tolerances in posterior sds: with ESS >= 5000 the sampled mean's Monte Carlo sd is
        // <= 1.4 % of the posterior sd and the sampled sd's ~1 %, so 0.1 sd and 5 % are 7 and 5
        // standard errors: a failure is a bias (leaving the nuisance out would make the sd of
        // theta 35 % smaller), not bad luck
        assert!(got.ess >= 5000.0, "ESS {}", got.ess);
        assert!((got.post_mean - m).abs() < 0.1 * sd, "input {k}: mean {} vs {m}", got.post_mean);
        assert!((got.post_sd / sd - 1.0).abs() < 0.05, "input {k}: sd {} vs {sd}", got.post_sd);
    }
}
