//! Two inputs of which the data fix only the sum: `m = theta1 + theta2`, uniform priors on
//! [0, 1], `D = 1 +/- 0.02`.
//!
//! The posterior is the likelihood's band `theta1 + theta2 = 1 +/- 0.02` across the unit square:
//! each marginal is close to uniform on [0, 1] (sd `1 / sqrt 12 = 0.289`, mean 0.5), the sum
//! has sd 0.0198 (the likelihood's 0.02, pinched a little by the triangular prior density of a
//! sum of two uniforms: `var = (s^2 - E|x|^3) / (1 - E|x|)` for `x ~ N(0, s^2)`), and the
//! correlation is `(var(sum) - 2 var1) / (2 var1) = -0.998`.

use uq_stats::posterior::*;

#[test]
fn only_a_combination_is_identified() {
    let priors = [Prior::Uniform { lo: 0.0, hi: 1.0 }, Prior::Uniform { lo: 0.0, hi: 1.0 }];
    let target = MeanTarget { mean: 1.0, se: 0.02 };
    let options = SamplerOptions { steps: 20_000, seed: 5, ..SamplerOptions::default() };
    let post =
        sample_posterior(&priors, |t: &[f64]| mean_log_likelihood(&target, t[0] + t[1], 0.0), &options)
            .unwrap();
    let s = summarize(&priors, &post).unwrap();
    let (m1, m2) = (s.marginals[0], s.marginals[1]);
    let r = s.correlation[0][1];
    let sums: Vec<f64> = post.samples.pooled().map(|t| t[0] + t[1]).collect();
    let n = sums.len() as f64;
    let mean_sum = sums.iter().sum::<f64>() / n;
    let sd_sum = (sums.iter().map(|v| (v - mean_sum).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    println!(
        "sd1 {:.4} sd2 {:.4} (exact ~0.289), means {:.4} {:.4}, corr {r:.5}, sum {mean_sum:.5} +/- {sd_sum:.5} (exact 0.0198), ESS {:.0} {:.0}, R-hat {:.4} {:.4}, acceptance {:.3}",
        m1.post_sd,
        m2.post_sd,
        m1.post_mean,
        m2.post_mean,
        m1.ess,
        m2.ess,
        m1.r_hat,
        m2.r_hat,
        post.acceptance
    );
    assert!(r < -0.9, "correlation {r}");
    // not a point: both marginals spread over the range, ten times the likelihood's width
    assert!(m1.post_sd > 0.2 && m2.post_sd > 0.2, "{} {}", m1.post_sd, m2.post_sd);
    // Monte Carlo error of a marginal sd of a near-uniform with ESS >= 1000: about
    // sd sqrt((kurtosis - 1) / 4) / sqrt(ESS) = 0.289 x 0.45 / 32 = 0.004, so 0.02 is 5 se.
    assert!(m1.ess > 1000.0 && m2.ess > 1000.0);
    for m in [m1, m2] {
        assert!((m.post_sd - 0.2887).abs() < 0.02, "{}", m.post_sd);
        assert!((m.post_mean - 0.5).abs() < 0.05, "{}", m.post_mean);
        assert!((m.shrinkage - 1.0).abs() < 0.07, "{}", m.shrinkage);
        assert!(m.r_hat < 1.01);
    }
    // the identified combination: sum fixed to the likelihood's width (5 % of it)
    assert!((mean_sum - 1.0).abs() < 0.002, "{mean_sum}");
    assert!((sd_sum / 0.01984 - 1.0).abs() < 0.05, "{sd_sum}");
}
