//! A linear emulator under a normal prior: the posterior is normal in closed form.
//!
//! `m(theta) = a + b theta` with constant `s_m`, the mean likelihood `N(D | m, u_D^2 + s_m^2)`
//! and a normal prior `N(mu0, sd0^2)` truncated 8 sd away on each side (mass outside
//! `2 Q(8) = 1.2e-15`, nothing at this precision). The likelihood in `theta` is
//! `N((D - a) / b, (u_D^2 + s_m^2) / b^2)`, and the posterior is normal with precision
//! `1 / sd0^2 + b^2 / (u_D^2 + s_m^2)`, mean the precision-weighted mean of the two.

use uq_stats::posterior::*;

#[test]
fn linear_emulator_gives_the_conjugate_normal_posterior() {
    let (a, b, s_m) = (30.0, 300.0, 0.8);
    let target = MeanTarget { mean: 40.9, se: 0.5 };
    let (mu0, sd0) = (0.03, 0.01);
    let priors = [Prior::TruncatedNormal { mean: mu0, sd: sd0, lo: mu0 - 8.0 * sd0, hi: mu0 + 8.0 * sd0 }];

    let like_mean = (target.mean - a) / b;
    let like_var = (target.se * target.se + s_m * s_m) / (b * b);
    let precision = 1.0 / (sd0 * sd0) + 1.0 / like_var;
    let exact_mean = (mu0 / (sd0 * sd0) + like_mean / like_var) / precision;
    let exact_sd = precision.powf(-0.5);

    let options = SamplerOptions { steps: 25_000, seed: 11, ..SamplerOptions::default() };
    let post =
        sample_posterior(&priors, |t: &[f64]| mean_log_likelihood(&target, a + b * t[0], s_m), &options)
            .unwrap();
    let s = summarize(&priors, &post).unwrap();
    let m = s.marginals[0];
    println!(
        "exact mean {exact_mean:.6} sd {exact_sd:.6}; sampled mean {:.6} sd {:.6}; ESS {:.0}, R-hat {:.4}, acceptance {:.3}",
        m.post_mean, m.post_sd, m.ess, m.r_hat, post.acceptance
    );
    // Monte Carlo error: with ESS >= 10 000 the sampled mean's sd is <= 1 % of the posterior sd
    // and the sampled sd's is about sd / sqrt(2 ESS) <= 0.7 %, so the 5 % bounds below are 5
    // and 7 standard errors: a failure is a bias, not bad luck.
    assert!(m.ess >= 10_000.0, "ESS {}", m.ess);
    assert!((m.post_mean - exact_mean).abs() < 0.05 * exact_sd, "mean {} vs {exact_mean}", m.post_mean);
    assert!((m.post_sd / exact_sd - 1.0).abs() < 0.05, "sd {} vs {exact_sd}", m.post_sd);
    // the normal quantiles +/- 1.645 sd, to 8 % of a sd: the Monte Carlo sd of a 5 % quantile
    // is sqrt(0.05 x 0.95) / phi(1.645) = 2.1 sd / sqrt(ESS) <= 2.1 % of a sd (4 of them)
    for (q, z) in [(m.post_q05, -1.644_853_626_951_472_2), (m.post_q95, 1.644_853_626_951_472_2)] {
        assert!((q - (exact_mean + z * exact_sd)).abs() < 0.08 * exact_sd, "quantile {q}");
    }
    assert!((m.shrinkage - exact_sd / sd0).abs() < 0.05 * exact_sd / sd0);
    assert!(m.r_hat < 1.01);
    assert_eq!(m.at_bound, None);
    // one input: the textbook 0.44 target of the scale adaptation, give or take
    assert!(post.acceptance > 0.3 && post.acceptance < 0.6, "{}", post.acceptance);
}
