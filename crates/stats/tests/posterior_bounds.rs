//! The bound warning and the convergence rule between rounds.

use uq_stats::posterior::*;

/// `m(theta) = theta`: a likelihood `N(theta; D, u^2)` under a uniform prior on [0, 1] makes the
/// posterior exactly `N(D, u^2)` truncated to [0, 1], whose moments the prior type computes in
/// closed form.
fn run(prior: Prior, d: f64, u: f64, seed: u64) -> (Posterior, Summary) {
    let priors = [prior];
    let target = MeanTarget { mean: d, se: u };
    let options = SamplerOptions { steps: 10_000, seed, ..SamplerOptions::default() };
    let post =
        sample_posterior(&priors, |t: &[f64]| mean_log_likelihood(&target, t[0], 0.0), &options).unwrap();
    let s = summarize(&priors, &post).unwrap();
    (post, s)
}

#[test]
fn a_prior_that_excludes_the_truth_warns() {
    let unit = Prior::Uniform { lo: 0.0, hi: 1.0 };
    // truth at -0.2, 4 likelihood sds below the prior's lower bound
    let (post, s) = run(unit, -0.2, 0.05, 1);
    let m = s.marginals[0];
    let exact = Prior::TruncatedNormal { mean: -0.2, sd: 0.05, lo: 0.0, hi: 1.0 };
    println!(
        "lower: mean {:.5} (exact {:.5}), sd {:.5} (exact {:.5}), q05 {:.5} q95 {:.5}, ESS {:.0}, R-hat {:.4}, acceptance {:.3}",
        m.post_mean,
        exact.mean(),
        m.post_sd,
        exact.sd(),
        m.post_q05,
        m.post_q95,
        m.ess,
        m.r_hat,
        post.acceptance
    );
    assert_eq!(m.at_bound, Some(BoundSide::Lower));
    // The sampler reaches into the pile: posterior mean 0.0117 and sd 0.0108 (an
    // exponential-like tail of rate ~80 against the bound), to 5 % of the sd (ESS >= 5000: the
    // mean's MC error is 1.4 % of the sd, the sd's about 2 %).
    assert!(m.ess > 5000.0, "{}", m.ess);
    assert!((m.post_mean - exact.mean()).abs() < 0.05 * exact.sd());
    assert!((m.post_sd / exact.sd() - 1.0).abs() < 0.05);
    assert!(m.post_q95 < 0.05, "{}", m.post_q95);
    let lines = s.warnings(&[unit], &["mu_r"]);
    assert_eq!(lines.len(), 1);
    assert!(lines[0].starts_with("mu_r: the posterior piles at the lower bound 0"), "{}", lines[0]);

    // and at the upper bound, with a truncated normal prior
    let tn = Prior::TruncatedNormal { mean: 0.5, sd: 0.3, lo: 0.0, hi: 1.0 };
    let (_, s) = run(tn, 1.1, 0.05, 2);
    assert_eq!(s.marginals[0].at_bound, Some(BoundSide::Upper), "{:?}", s.marginals[0]);
}

#[test]
fn a_flat_posterior_does_not_warn() {
    // a likelihood 10 prior widths wide: the posterior is the uniform prior, q05 at 5 % of the
    // width and a posterior-to-prior ratio of 1 at both bounds
    let unit = Prior::Uniform { lo: 0.0, hi: 1.0 };
    let (_, s) = run(unit, 0.5, 10.0, 3);
    let m = s.marginals[0];
    println!("flat: q05 {:.4} q95 {:.4} shrinkage {:.3}", m.post_q05, m.post_q95, m.shrinkage);
    assert_eq!(m.at_bound, None);
    assert!((m.shrinkage - 1.0).abs() < 0.05);
    assert!(s.warnings(&[unit], &["x"]).is_empty());

    // A prior that piles at its own bound (a half normal on [0, 1]) with no information in the
    // data: q05 = 0.1 x Phi^-1(0.525) = 0.0063 lies within the 2 % band, but the posterior is
    // the prior and the ratio of their shares of the band is 1, so no warning.
    let half = Prior::TruncatedNormal { mean: 0.0, sd: 0.1, lo: 0.0, hi: 1.0 };
    let (_, s) = run(half, 0.5, 10.0, 4);
    let m = s.marginals[0];
    println!(
        "half normal prior: q05 {:.4}, prior sd {:.4}, post sd {:.4}",
        m.post_q05, m.prior_sd, m.post_sd
    );
    assert!(m.post_q05 < 0.02);
    assert_eq!(m.at_bound, None);
}

#[test]
fn the_rule_on_hand_made_draws() {
    let unit = Prior::Uniform { lo: 0.0, hi: 1.0 };
    // evenly spread: no warning
    let even: Vec<f64> = (0..1000).map(|i| (i as f64 + 0.5) / 1000.0).collect();
    assert_eq!(bound_warning(&unit, &even), None);
    // 10 % of the draws in each 2 % band, the rest even: both bounds
    let mut both: Vec<f64> = (0..800).map(|i| 0.02 + 0.96 * (i as f64 + 0.5) / 800.0).collect();
    both.extend((0..100).map(|i| 0.02 * i as f64 / 100.0));
    both.extend((0..100).map(|i| 1.0 - 0.02 * i as f64 / 100.0));
    assert_eq!(bound_warning(&unit, &both), Some(BoundSide::Both));
    // 4 % in the lower band: q05 above it, no warning
    let mut few: Vec<f64> = (0..960).map(|i| 0.02 + 0.98 * (i as f64 + 0.5) / 960.0).collect();
    few.extend((0..40).map(|i| 0.02 * i as f64 / 40.0));
    assert_eq!(bound_warning(&unit, &few), None);
}

fn marginal(mean: f64, sd: f64) -> Marginal {
    Marginal {
        post_mean: mean,
        post_sd: sd,
        post_q05: mean - 1.645 * sd,
        post_q95: mean + 1.645 * sd,
        prior_mean: 0.5,
        prior_sd: 0.289,
        shrinkage: sd / 0.289,
        r_hat: 1.0,
        ess: 4000.0,
        mcse_mean: sd / 4000f64.sqrt(),
        at_bound: None,
    }
}

#[test]
fn rounds_converge_when_every_mean_and_sd_moves_less_than_the_tolerance() {
    // widths 1 and 10: a tolerance of 0.01 allows 0.01 and 0.1
    let priors = [Prior::Uniform { lo: 0.0, hi: 1.0 }, Prior::Uniform { lo: 0.0, hi: 10.0 }];
    let before = [marginal(0.30, 0.05), marginal(4.0, 0.5)];
    let small = [marginal(0.305, 0.052), marginal(4.09, 0.45)];
    let c = round_convergence(&priors, &before, &small, 0.01).unwrap();
    assert!(c.converged, "{c:?}");
    assert!((c.shifts[1].mean_shift - 0.009).abs() < 1e-12);
    // the second input's mean moves 0.11 > 0.1
    let moved = [marginal(0.305, 0.052), marginal(4.11, 0.45)];
    assert!(!round_convergence(&priors, &before, &moved, 0.01).unwrap().converged);
    // only the sd moves (the round narrowed the posterior): not converged either
    let narrowed = [marginal(0.30, 0.03), marginal(4.0, 0.5)];
    assert!(!round_convergence(&priors, &before, &narrowed, 0.01).unwrap().converged);
    assert!(round_convergence(&priors, &before, &small[..1], 0.01).is_err());
}
