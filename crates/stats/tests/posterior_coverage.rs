//! Interval coverage over the prior predictive of a conjugate normal model.
//!
//! `theta ~ N(0, 1)` (truncated 8 sd away: nothing lost), `D | theta ~ N(theta, 0.5^2)`,
//! `m(theta) = theta`, `s_m = 0`. For each of 100 seeded datasets `(theta_true, D)` drawn from
//! the prior predictive, the sampler's 90 % interval `[q05, q95]` should hold `theta_true`: a
//! calibrated posterior covers the truth with exactly its nominal probability when the truth is
//! drawn from the prior (Cook, Gelman & Rubin 2006). The count is then Binomial(100, 0.9):
//! mean 90, sd 3; the test allows 3 sd, 81 to 99.
//!
//! The exact posterior is `N(D / (1 + u^2), u^2 / (1 + u^2))`; the sampler's interval ends are
//! also checked against it, so that a lucky count cannot hide a wrong posterior.

use uq_stats::posterior::random::{rng, standard_normal};
use uq_stats::posterior::*;

#[test]
fn ninety_percent_intervals_cover_ninety_percent_of_the_time() {
    let prior = Prior::TruncatedNormal { mean: 0.0, sd: 1.0, lo: -8.0, hi: 8.0 };
    let u = 0.5;
    let mut r = rng(2024);
    let (mut covered, mut exact_covered) = (0, 0);
    let mut worst_end: f64 = 0.0;
    let datasets = 100;
    for i in 0..datasets {
        let truth = prior.sample(&mut r);
        let d = truth + u * standard_normal(&mut r);
        let target = MeanTarget { mean: d, se: u };
        let options =
            SamplerOptions { burn_in: 1000, steps: 4000, seed: 1000 + i, ..SamplerOptions::default() };
        let post = sample_posterior(&[prior], |t: &[f64]| mean_log_likelihood(&target, t[0], 0.0), &options)
            .unwrap();
        let m = summarize(&[prior], &post).unwrap().marginals[0];
        if m.post_q05 <= truth && truth <= m.post_q95 {
            covered += 1;
        }
        let (mean, sd) = (d / (1.0 + u * u), (u * u / (1.0 + u * u)).sqrt());
        let (lo, hi) = (mean - 1.644_853_626_951_472 * sd, mean + 1.644_853_626_951_472 * sd);
        if lo <= truth && truth <= hi {
            exact_covered += 1;
        }
        worst_end = worst_end.max((m.post_q05 - lo).abs().max((m.post_q95 - hi).abs()) / sd);
    }
    println!(
        "covered {covered} / {datasets} (exact intervals: {exact_covered}); worst interval end off by {worst_end:.3} posterior sd"
    );
    assert!((81..=99).contains(&covered), "{covered}");
    // With ESS about 3700 per run (16 000 draws, tau about 4.3) the MC sd of a 5 % quantile is
    // 2.1 / sqrt(3700) = 0.035 posterior sd; the largest of 200 such errors is typically about 3
    // of them (0.10); allow 0.15.
    assert!(worst_end < 0.15, "{worst_end}");
}
