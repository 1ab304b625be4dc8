//! Inputs whose posterior scales differ by a factor of 100.
//!
//! Five independent normal likelihoods with sds 0.01, 0.1, 1, 0.5 and 0.05 on uniform priors
//! over [-10, 10]: the sharpest is 0.05 % of its range. Chains start from prior draws (up to
//! 1000 sharpest-input sds away), so the burn-in must find each input's step on its own; a
//! joint random walk from the start adapts to the sharpest input and can leave a chain in a
//! tail of the widest.

use uq_stats::posterior::*;

#[test]
fn inputs_of_very_different_scales_mix_together() {
    let scales = [0.01, 0.1, 1.0, 0.5, 0.05];
    let priors: Vec<Prior> = scales.iter().map(|_| Prior::Uniform { lo: -10.0, hi: 10.0 }).collect();
    let ll = |t: &[f64]| -0.5 * t.iter().zip(&scales).map(|(x, s)| (x / s).powi(2)).sum::<f64>();
    for seed in 0..3 {
        let post =
            sample_posterior(&priors, ll, &SamplerOptions { seed, ..SamplerOptions::default() }).unwrap();
        let s = summarize(&priors, &post).unwrap();
        for (m, sc) in s.marginals.iter().zip(&scales) {
            println!(
                "seed {seed}, sd {sc}: sampled sd {:.4} mean {:.4} (in sds), R-hat {:.4}, ESS {:.0}",
                m.post_sd / sc,
                m.post_mean / sc,
                m.r_hat,
                m.ess
            );
            // ESS > 500: MC sd of the mean 4.5 % of a sd, of the sd about 3 %; allow 3 of them
            assert!(m.ess > 500.0, "{m:?}");
            assert!(m.r_hat < 1.02, "{m:?}");
            assert!((m.post_sd / sc - 1.0).abs() < 0.1, "{m:?}");
            assert!((m.post_mean / sc).abs() < 0.14, "{m:?}");
        }
    }
}
