//! The experiment's sd as a second target.
//!
//! Two inputs: `theta1` moves only the mean, `m = 30 + 10 theta1` (`s_m = 0.3`, `D = 35 +/- 0.4`),
//! `theta2` moves only the sd, `sigma = 0.5 + 4 theta2`, with `s_D = 1.3` from `n_D = 20`
//! trials; uniform priors on [0, 1]. The posterior factorises:
//!
//! - `theta1 ~ N(0.5, 0.05^2)` (the likelihood, 10 sd from either bound);
//! - `sigma` has density `∝ sigma^-k exp(-k s_D^2 / (2 sigma^2))` (`k = 19`) on [0.5, 4.5], that
//!   is `sigma^2 ~ InvGamma(alpha = (k - 1) / 2, beta = k s_D^2 / 2)`, with
//!   `E sigma = sqrt(beta) Gamma(alpha - 1/2) / Gamma(alpha)` and `E sigma^2 = beta / (alpha - 1)`;
//!   the range cuts off less than 1e-5 of it. Its mode is `sigma = s_D` exactly, i.e.
//!   `theta2 = 0.2`: the theta that gives the target sd.

use uq_stats::posterior::*;

const SD_D: f64 = 1.3;
const TRIALS: usize = 20;

fn sigma_of(t: f64) -> f64 {
    0.5 + 4.0 * t
}

fn run(s_sigma: f64, seed: u64) -> (Posterior, Summary) {
    let priors = [Prior::Uniform { lo: 0.0, hi: 1.0 }, Prior::Uniform { lo: 0.0, hi: 1.0 }];
    let mean = MeanTarget { mean: 35.0, se: 0.4 };
    let sd = SdTarget { sd: SD_D, trials: TRIALS };
    let ll = |t: &[f64]| {
        mean_log_likelihood(&mean, 30.0 + 10.0 * t[0], 0.3) + sd_log_likelihood(&sd, sigma_of(t[1]), s_sigma)
    };
    let options = SamplerOptions { steps: 20_000, seed, ..SamplerOptions::default() };
    let post = sample_posterior(&priors, ll, &options).unwrap();
    let s = summarize(&priors, &post).unwrap();
    (post, s)
}

fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

#[test]
fn the_sd_target_recovers_the_theta_of_the_target_sd() {
    let (post, s) = run(0.0, 21);
    let (m1, m2) = (s.marginals[0], s.marginals[1]);
    let k = (TRIALS - 1) as f64;
    let (alpha, beta) = (0.5 * (k - 1.0), 0.5 * k * SD_D * SD_D);
    let e_sigma = beta.sqrt() * (ln_gamma(alpha - 0.5) - ln_gamma(alpha)).exp();
    let sd_sigma = (beta / (alpha - 1.0) - e_sigma * e_sigma).sqrt();
    let (exact_mean2, exact_sd2) = ((e_sigma - 0.5) / 4.0, sd_sigma / 4.0);
    // the mode of theta2 from a histogram of the draws (bins of 0.01)
    let mut bins = vec![0usize; 100];
    for t in post.samples.pooled() {
        bins[((t[1] * 100.0) as usize).min(99)] += 1;
    }
    let mode = (bins.iter().enumerate().max_by_key(|(_, c)| **c).unwrap().0 as f64 + 0.5) / 100.0;
    println!(
        "theta1 {:.5} +/- {:.5} (exact 0.5 +/- 0.05); theta2 {:.5} +/- {:.5} (exact {exact_mean2:.5} +/- {exact_sd2:.5}), mode {mode:.3} (exact 0.2); ESS {:.0} {:.0}; correlation {:.4}",
        m1.post_mean, m1.post_sd, m2.post_mean, m2.post_sd, m1.ess, m2.ess, s.correlation[0][1]
    );
    // ESS >= 8000: MC error of a mean 1.1 % of its sd, of an sd about 1 % (the sigma posterior
    // is skewed: its kurtosis raises the sd's error a little): 5 % is 4 or more of them.
    assert!(m1.ess > 8000.0 && m2.ess > 8000.0);
    assert!((m1.post_mean - 0.5).abs() < 0.05 * 0.05);
    assert!((m1.post_sd / 0.05 - 1.0).abs() < 0.05);
    assert!((m2.post_mean - exact_mean2).abs() < 0.05 * exact_sd2, "{} {exact_mean2}", m2.post_mean);
    assert!((m2.post_sd / exact_sd2 - 1.0).abs() < 0.05, "{} {exact_sd2}", m2.post_sd);
    // the histogram's mode within two bins of 0.2 (the density is flat at its top: a bin holds
    // about 1 % of the 80 000 draws, its count's MC error a few %)
    assert!((mode - 0.2).abs() <= 0.02, "{mode}");
    assert!(m2.post_q05 < 0.2 && 0.2 < m2.post_q95);
    // independent inputs stay uncorrelated (|r| below 4 / sqrt(ESS))
    assert!(s.correlation[0][1].abs() < 0.05);
}

#[test]
fn the_emulators_uncertainty_in_sigma_widens_the_posterior() {
    // sigma's emulator sd 0.15: against a posterior on a grid of theta2 with the same
    // likelihood (the quadrature inside it is tested on its own in likelihood.rs)
    let s_sigma = 0.15;
    let (_, s) = run(s_sigma, 22);
    let m2 = s.marginals[1];
    let target = SdTarget { sd: SD_D, trials: TRIALS };
    let n = 20_000;
    let grid: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64;
            (t, sd_log_likelihood(&target, sigma_of(t), s_sigma))
        })
        .collect();
    let top = grid.iter().map(|g| g.1).fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = grid.iter().map(|g| (g.1 - top).exp()).collect();
    let total: f64 = w.iter().sum();
    let mean = grid.iter().zip(&w).map(|(g, w)| g.0 * w).sum::<f64>() / total;
    let sd = (grid.iter().zip(&w).map(|(g, w)| (g.0 - mean).powi(2) * w).sum::<f64>() / total).sqrt();
    let (_, exact) = run(0.0, 22);
    println!(
        "s_sigma {s_sigma}: theta2 {:.5} +/- {:.5}, grid {mean:.5} +/- {sd:.5}; without it {:.5} +/- {:.5}; ESS {:.0}",
        m2.post_mean, m2.post_sd, exact.marginals[1].post_mean, exact.marginals[1].post_sd, m2.ess
    );
    assert!(m2.ess > 8000.0);
    assert!((m2.post_mean - mean).abs() < 0.05 * sd);
    assert!((m2.post_sd / sd - 1.0).abs() < 0.05);
    // the emulator's doubt adds to the data's: sd^2 about adds, (0.15 / 4)^2 on theta2
    assert!(m2.post_sd > exact.marginals[1].post_sd * 1.1);
}
