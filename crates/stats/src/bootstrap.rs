//! The nonparametric bootstrap (Efron 1979) with percentile intervals.
//!
//! A resample is drawn as multiplicities: `w[i]` counts how often item `i` was drawn (the `w`
//! sum to `n`). Estimators that accept weights then cost `O(n)` per resample with no copying, and
//! a resample of *units* (a Saltelli sample index with all its blocks, a parameter sample with all
//! its placements) is the same thing with one weight per unit. Resamples are drawn from
//! `Pcg64Mcg` seeded by [`Bootstrap::seed`], so intervals are reproducible.
//!
//! Interval rule: the percentile interval, the type-7 quantiles at `(1 - level)/2` and
//! `(1 + level)/2` of the replicates; replicates that are not finite (a degenerate resample) are
//! left out.

use crate::describe::quantile_sorted;
use crate::seed::{below, rng};

/// How to bootstrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Number of resamples `B`.
    pub resamples: usize,
    /// Coverage of the percentile interval, e.g. 0.95.
    pub level: f64,
    /// Seed of the resampling stream (e.g. `derive_seed(study_seed, stream::BOOTSTRAP, k)`).
    pub seed: u64,
}

impl Default for Bootstrap {
    /// 1000 resamples, 95 % intervals, seed 0.
    fn default() -> Self {
        Bootstrap { resamples: 1000, level: 0.95, seed: 0 }
    }
}

/// A percentile interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// Whether `x` lies in `[lo, hi]`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

/// A point estimate with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// The estimate from the full sample.
    pub value: f64,
    /// Lower end of its percentile interval.
    pub lo: f64,
    /// Upper end of its percentile interval.
    pub hi: f64,
}

impl Estimate {
    /// An estimate with the interval `ci`.
    pub fn new(value: f64, ci: Interval) -> Self {
        Estimate { value, lo: ci.lo, hi: ci.hi }
    }

    /// Whether `x` lies in the interval `[lo, hi]`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

/// The percentile interval of `replicates` at `level` (reorders the slice).
pub fn percentile_interval(replicates: &mut Vec<f64>, level: f64) -> Interval {
    replicates.retain(|x| x.is_finite());
    replicates.sort_unstable_by(f64::total_cmp);
    let tail = 0.5 * (1.0 - level);
    Interval { lo: quantile_sorted(replicates, tail), hi: quantile_sorted(replicates, 1.0 - tail) }
}

/// Bootstraps `k` statistics of `n` units at once: for each resample, `stat(w, out)` writes the
/// `k` statistics of the resample with multiplicities `w` into `out`. Returns one interval per
/// statistic. Draws `B n` integers; the statistic's cost is the caller's.
pub fn bootstrap_weighted(
    n: usize,
    k: usize,
    cfg: &Bootstrap,
    mut stat: impl FnMut(&[f64], &mut [f64]),
) -> Vec<Interval> {
    let mut r = rng(cfg.seed);
    let mut w = vec![0.0; n];
    let mut out = vec![0.0; k];
    let mut replicates: Vec<Vec<f64>> = vec![Vec::with_capacity(cfg.resamples); k];
    for _ in 0..cfg.resamples {
        w.fill(0.0);
        for _ in 0..n {
            w[below(&mut r, n as u64) as usize] += 1.0;
        }
        stat(&w, &mut out);
        for (rep, &v) in replicates.iter_mut().zip(&out) {
            rep.push(v);
        }
    }
    replicates.iter_mut().map(|rep| percentile_interval(rep, cfg.level)).collect()
}

/// Bootstraps any statistic of a sample: each resample is materialised (grouped by item, not in
/// draw order, which a statistic of a sample cannot see) and passed to `stat`. Use
/// [`bootstrap_weighted`] when the statistic accepts weights (no copy per resample).
pub fn bootstrap(data: &[f64], cfg: &Bootstrap, stat: impl Fn(&[f64]) -> f64) -> Interval {
    let mut buffer = Vec::with_capacity(data.len());
    bootstrap_weighted(data.len(), 1, cfg, |w, out| {
        buffer.clear();
        for (&x, &c) in data.iter().zip(w) {
            for _ in 0..c as usize {
                buffer.push(x);
            }
        }
        out[0] = stat(&buffer);
    })[0]
}
