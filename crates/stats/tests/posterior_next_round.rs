//! The next round's design: inside the priors, seeded, and spread.

use uq_stats::posterior::random::{below, rng};
use uq_stats::posterior::*;

/// The smallest pairwise distance of `points`, in units of `scale` per input.
fn min_distance(points: &[Vec<f64>], scale: &[f64]) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..points.len() {
        for j in 0..i {
            let d: f64 =
                points[i].iter().zip(&points[j]).zip(scale).map(|((a, b), s)| ((a - b) / s).powi(2)).sum();
            best = best.min(d.sqrt());
        }
    }
    best
}

#[test]
fn design_points_are_inside_seeded_and_spread() {
    // a correlated posterior against the lower bound of one input: the design must stay in the box
    let priors = [
        Prior::Uniform { lo: 0.0, hi: 0.1 },
        Prior::TruncatedNormal { mean: 0.3, sd: 0.1, lo: 0.2, hi: 0.5 },
    ];
    let target = MeanTarget { mean: 38.0, se: 0.5 };
    let ll = |t: &[f64]| mean_log_likelihood(&target, 30.0 + 150.0 * t[0] + 20.0 * t[1], 0.5);
    let post =
        sample_posterior(&priors, ll, &SamplerOptions { seed: 4, ..SamplerOptions::default() }).unwrap();
    let s = summarize(&priors, &post).unwrap();
    let scale: Vec<f64> = s.marginals.iter().map(|m| m.post_sd).collect();
    let k = 12;

    let design = next_round_design(&priors, &post.samples, k, 1).unwrap();
    assert_eq!(design.len(), k);
    for x in &design {
        for (v, p) in x.iter().zip(&priors) {
            let (lo, hi) = p.bounds();
            assert!(lo <= *v && *v <= hi, "{x:?}");
        }
        // each point is one of the posterior draws
        assert!(post.samples.pooled().any(|d| d == x.as_slice()));
    }
    assert_eq!(next_round_design(&priors, &post.samples, k, 1).unwrap(), design);
    assert_ne!(next_round_design(&priors, &post.samples, k, 2).unwrap(), design);

    // Spread: the design's smallest pairwise distance against that of plain random k-subsets of
    // the same draws, averaged over 20 design seeds and 200 random subsets.
    let draws: Vec<&[f64]> = post.samples.pooled().collect();
    let mut r = rng(99);
    let random_mean = (0..200)
        .map(|_| {
            // k distinct draws: a partial Fisher-Yates over their indices
            let mut idx: Vec<usize> = (0..draws.len()).collect();
            for i in 0..k {
                let j = i + below(&mut r, (draws.len() - i) as u64) as usize;
                idx.swap(i, j);
            }
            let pick: Vec<Vec<f64>> = idx[..k].iter().map(|&i| draws[i].to_vec()).collect();
            min_distance(&pick, &scale)
        })
        .sum::<f64>()
        / 200.0;
    let design_mean = (0..20)
        .map(|seed| min_distance(&next_round_design(&priors, &post.samples, k, seed).unwrap(), &scale))
        .sum::<f64>()
        / 20.0;
    let worst = (0..20)
        .map(|seed| min_distance(&next_round_design(&priors, &post.samples, k, seed).unwrap(), &scale))
        .fold(f64::INFINITY, f64::min);
    println!(
        "posterior sds {scale:?}, correlation {:.3}; min pairwise distance (posterior sds): design {design_mean:.3} on average (worst of 20 seeds {worst:.3}), random subsets {random_mean:.3}",
        s.correlation[0][1]
    );
    // every seed's design beats the random average, and on average by a factor of 2 or more
    assert!(worst > random_mean, "{worst} vs {random_mean}");
    assert!(design_mean > 2.0 * random_mean, "{design_mean} vs {random_mean}");
}

#[test]
fn a_pool_with_few_distinct_draws_gives_fewer_points() {
    let priors = [Prior::Uniform { lo: 0.0, hi: 1.0 }];
    // three distinct values, each repeated
    let samples = Samples { dim: 1, chains: vec![vec![0.2, 0.2, 0.5, 0.5, 0.8, 0.8, 0.2, 0.5]] };
    let design = next_round_design(&priors, &samples, 5, 0).unwrap();
    let mut values: Vec<f64> = design.iter().map(|x| x[0]).collect();
    values.sort_by(f64::total_cmp);
    assert_eq!(values, [0.2, 0.5, 0.8]);
    assert!(next_round_design(&priors, &samples, 0, 0).unwrap().is_empty());
    assert!(next_round_design(&[priors[0], priors[0]], &samples, 2, 0).is_err());
}
