//! The next round's design: `k` points for new simulations, drawn from the posterior and spread
//! over it.
//!
//! 1. A candidate pool of `min(N, 10 k)` of the `N` pooled draws, chosen uniformly without
//!    replacement (seeded, stream `DESIGN`). Being posterior draws, the candidates follow the
//!    posterior's density; keeping the pool at ten per point keeps the far tails out, which a
//!    spread-maximising choice among all `N` draws would favour.
//! 2. From the pool, greedy maximin (Kennard & Stone 1969): first the candidate nearest the
//!    posterior mean, then, `k - 1` times, the candidate whose distance to the nearest chosen
//!    point is largest. Distances are Euclidean in each input's posterior sd (an input the data
//!    fixed and one they left loose count alike); an input that never moved is measured in
//!    its prior width instead.
//!
//! Every point is a posterior draw, so it lies inside the priors' ranges. Draws repeat (a
//! rejected step repeats the state), so a pool may hold fewer than `k` distinct points: the
//! design then stops at the distinct ones rather than repeat a run.

use crate::posterior::error::PosteriorError;
use crate::posterior::metropolis::Samples;
use crate::posterior::prior::Prior;
use crate::posterior::random::{below, derive_seed, rng, stream};

/// Candidates in the pool per design point.
pub const POOL_PER_POINT: usize = 10;

/// `k` design points (physical values, one `Vec` per point, in the order chosen) drawn from
/// `samples` under `priors`, seeded by `seed`. Fewer than `k` only if the pool has fewer distinct
/// draws.
pub fn next_round_design(
    priors: &[Prior],
    samples: &Samples,
    k: usize,
    seed: u64,
) -> Result<Vec<Vec<f64>>, PosteriorError> {
    let d = samples.dim;
    if priors.len() != d {
        return Err(PosteriorError::Dimension { expected: priors.len(), found: d });
    }
    let draws: Vec<&[f64]> = samples.pooled().collect();
    if k == 0 || draws.is_empty() {
        return Ok(Vec::new());
    }
    // partial Fisher-Yates: the first `m` of a seeded permutation of the draws
    let m = draws.len().min(POOL_PER_POINT * k);
    let mut order: Vec<usize> = (0..draws.len()).collect();
    let mut r = rng(derive_seed(seed, stream::DESIGN, 0));
    for i in 0..m {
        let j = i + below(&mut r, (draws.len() - i) as u64) as usize;
        order.swap(i, j);
    }
    let pool: Vec<&[f64]> = order[..m].iter().map(|&i| draws[i]).collect();

    let n = draws.len() as f64;
    let mut mean = vec![0.0; d];
    for x in &draws {
        for (a, v) in mean.iter_mut().zip(x.iter()) {
            *a += v / n;
        }
    }
    let scale: Vec<f64> = (0..d)
        .map(|i| {
            let var = draws.iter().map(|x| (x[i] - mean[i]).powi(2)).sum::<f64>() / (n - 1.0);
            let sd = var.sqrt();
            if sd > 0.0 && sd.is_finite() { sd } else { priors[i].width() }
        })
        .collect();
    let dist2 = |a: &[f64], b: &[f64]| -> f64 {
        a.iter().zip(b).zip(&scale).map(|((x, y), s)| ((x - y) / s).powi(2)).sum()
    };

    let first = (0..m).min_by(|&a, &b| dist2(pool[a], &mean).total_cmp(&dist2(pool[b], &mean))).unwrap_or(0);
    let mut chosen = vec![first];
    let mut nearest: Vec<f64> = pool.iter().map(|c| dist2(c, pool[first])).collect();
    while chosen.len() < k {
        // the first of the farthest, so ties break the same way every time
        let (next, far) = nearest
            .iter()
            .enumerate()
            .fold((0, -1.0), |best, (i, &v)| if v > best.1 { (i, v) } else { best });
        if far <= 0.0 {
            break;
        }
        chosen.push(next);
        for (v, c) in nearest.iter_mut().zip(&pool) {
            *v = v.min(dist2(c, pool[next]));
        }
    }
    Ok(chosen.into_iter().map(|i| pool[i].to_vec()).collect())
}
