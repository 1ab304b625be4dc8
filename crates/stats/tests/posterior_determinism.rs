//! Same seed, same bits; R-hat near 1 when the chains mix and far above 1.1 when they cannot.

use uq_stats::posterior::*;

fn correlated_normal(t: &[f64]) -> f64 {
    // N(0, [[1, 0.8], [0.8, 1]]) in its precision form
    let (x, y) = (t[0], t[1]);
    -(x * x - 1.6 * x * y + y * y) / (2.0 * 0.36)
}

fn priors() -> [Prior; 2] {
    [
        Prior::Uniform { lo: -10.0, hi: 10.0 },
        Prior::TruncatedNormal { mean: 0.0, sd: 5.0, lo: -10.0, hi: 10.0 },
    ]
}

fn bits(s: &Samples) -> Vec<Vec<u64>> {
    s.chains.iter().map(|c| c.iter().map(|v| v.to_bits()).collect()).collect()
}

#[test]
fn the_same_seed_gives_bit_identical_samples() {
    let p = priors();
    for start in [Start::Prior, Start::BestOfPrior(20), Start::At(vec![vec![1.0, -1.0], vec![0.5, 0.5]])] {
        let options = SamplerOptions {
            burn_in: 500,
            steps: 1000,
            thin: 2,
            start,
            seed: 77,
            ..SamplerOptions::default()
        };
        let a = sample_posterior(&p, correlated_normal, &options).unwrap();
        let b = sample_posterior(&p, correlated_normal, &options).unwrap();
        assert_eq!(bits(&a.samples), bits(&b.samples));
        assert_eq!(a.acceptance.to_bits(), b.acceptance.to_bits());
        assert_eq!(a.samples.draws_per_chain(), 500);
        assert_eq!(a.samples.chains.len(), 4);
        let c =
            sample_posterior(&p, correlated_normal, &SamplerOptions { seed: 78, ..options.clone() }).unwrap();
        assert_ne!(bits(&a.samples), bits(&c.samples));
    }
}

#[test]
fn r_hat_is_near_one_when_the_chains_mix() {
    let p = priors();
    let options = SamplerOptions { seed: 3, ..SamplerOptions::default() };
    let post = sample_posterior(&p, correlated_normal, &options).unwrap();
    let s = summarize(&p, &post).unwrap();
    println!(
        "well mixed: R-hat {:?}, ESS {:?}, acceptance {:.3}, correlation {:.4}, evaluations {}",
        post.diagnostics.r_hat, post.diagnostics.ess, post.acceptance, s.correlation[0][1], post.evaluations
    );
    // 4 chains x 5000 draws with ESS > 1000: R-hat - 1 is O(1 / ESS per chain); 1.01 is the
    // threshold of Vehtari et al. (2021)
    for (&r, &e) in post.diagnostics.r_hat.iter().zip(&post.diagnostics.ess) {
        assert!(r < 1.01, "{r}");
        assert!(e > 1000.0, "{e}");
    }
    // the defaults as documented: 4 x (20 + 1 + 2000 + 5000) calls
    assert_eq!(post.evaluations, 4 * (20 + 1 + 2000 + 5000));
    // the correlation of the target, 0.8, within 4 MC sd (about (1 - r^2) / sqrt(ESS) = 0.011)
    assert!((s.correlation[0][1] - 0.8).abs() < 0.045, "{}", s.correlation[0][1]);
    for m in &s.marginals {
        assert!((m.post_sd - 1.0).abs() < 0.1 && m.post_mean.abs() < 0.15, "{m:?}");
    }
}

#[test]
fn r_hat_flags_a_short_run_on_two_modes() {
    // modes at -3 and 3, sd 0.2: 30 sd apart, far beyond a random walk's reach in a short run;
    // two chains start in each
    let p = [Prior::Uniform { lo: -5.0, hi: 5.0 }];
    let bimodal = |t: &[f64]| {
        let a = -0.5 * ((t[0] + 3.0) / 0.2).powi(2);
        let b = -0.5 * ((t[0] - 3.0) / 0.2).powi(2);
        a.max(b) + (-(a - b).abs()).exp().ln_1p()
    };
    let options = SamplerOptions {
        burn_in: 200,
        steps: 400,
        start: Start::At(vec![vec![-3.0], vec![3.0]]),
        seed: 9,
        ..SamplerOptions::default()
    };
    let post = sample_posterior(&p, bimodal, &options).unwrap();
    let r = post.diagnostics.r_hat[0];
    println!("bimodal: R-hat {r:.2}, ESS {:.1}", post.diagnostics.ess[0]);
    // halves' means -3 and 3 against a within-sd of 0.2: R-hat about 3 / 0.2 = 15
    assert!(r > 2.0, "{r}");
    // The default start (each chain the best of its own 20 prior draws) keeps the chains spread:
    // with this seed two land in each mode, and R-hat says so as well.
    let post =
        sample_posterior(&p, bimodal, &SamplerOptions { start: Start::BestOfPrior(20), ..options }).unwrap();
    let sides: Vec<bool> = (0..4).map(|c| post.samples.draw(c, 0)[0] > 0.0).collect();
    println!("default start: chains on the positive side {sides:?}, R-hat {:.2}", post.diagnostics.r_hat[0]);
    assert_eq!(sides, [false, true, true, false]);
    assert!(post.diagnostics.r_hat[0] > 2.0);
}
