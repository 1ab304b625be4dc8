//! Samples at the levels of a sweep (a grid design with placement replicates), and the bootstrap
//! of their means that bias, convergence and calibration estimates are built from.
//!
//! A resample redraws every level at once and returns the vector of level means, so any function
//! of several means (a difference against a reference level, an observed order, an inverse
//! interpolation) gets its interval from the same resamples. Two resampling schemes:
//! - independent levels (placements nested in levels): each level's runs are redrawn on their own;
//! - paired levels (placements shared by the levels): the shared *units* (placements) are drawn,
//!   once per resample, and every level weights its runs by the draw of their unit, so the
//!   differences between levels keep their pairing and lose the common placement noise.

use crate::bootstrap::Bootstrap;
use crate::seed::{below, rng};

/// The values observed at each level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSamples {
    /// `values[l]`: the finite values at level `l`.
    pub values: Vec<Vec<f64>>,
    /// For paired levels: the number of units and, aligned with `values`, each value's unit in
    /// `0..n_units`. `None`: the levels are independent.
    pub units: Option<(usize, Vec<Vec<usize>>)>,
}

impl LevelSamples {
    /// Independent levels.
    pub fn independent(values: Vec<Vec<f64>>) -> LevelSamples {
        LevelSamples { values, units: None }
    }

    /// The mean of each level (NaN for an empty one).
    pub fn means(&self) -> Vec<f64> {
        self.values.iter().map(|v| v.iter().sum::<f64>() / v.len() as f64).collect()
    }
}

/// `cfg.resamples` bootstrap replicates of the level means: `out[b][l]` is the mean of level `l`
/// in resample `b` (NaN when a paired resample drew none of that level's units).
pub fn bootstrap_level_means(s: &LevelSamples, cfg: &Bootstrap) -> Vec<Vec<f64>> {
    let mut r = rng(cfg.seed);
    let mut out = Vec::with_capacity(cfg.resamples);
    match &s.units {
        None => {
            for _ in 0..cfg.resamples {
                let means = s
                    .values
                    .iter()
                    .map(|v| {
                        let n = v.len() as u64;
                        if n == 0 {
                            return f64::NAN;
                        }
                        (0..n).map(|_| v[below(&mut r, n) as usize]).sum::<f64>() / n as f64
                    })
                    .collect();
                out.push(means);
            }
        }
        Some((n_units, units)) => {
            let mut w = vec![0.0; *n_units];
            for _ in 0..cfg.resamples {
                w.fill(0.0);
                for _ in 0..*n_units {
                    w[below(&mut r, *n_units as u64) as usize] += 1.0;
                }
                let means = s
                    .values
                    .iter()
                    .zip(units)
                    .map(|(v, u)| {
                        let (sum, weight) =
                            v.iter().zip(u).fold((0.0, 0.0), |(s, t), (&x, &k)| (s + w[k] * x, t + w[k]));
                        if weight > 0.0 { sum / weight } else { f64::NAN }
                    })
                    .collect();
                out.push(means);
            }
        }
    }
    out
}

/// The type-7 quantile at `p` of ascending `sorted`, which may hold infinities: an end that
/// falls on or next to an infinite replicate is that infinity (the interval reaches beyond).
pub fn quantile_with_infinities(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let frac = h - lo as f64;
    if frac == 0.0 || sorted[lo] == sorted[hi] || sorted[lo].is_infinite() {
        sorted[lo]
    } else if sorted[hi].is_infinite() {
        sorted[hi]
    } else {
        sorted[lo] + frac * (sorted[hi] - sorted[lo])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn independent_resamples_average_to_the_level_means() {
        let s = LevelSamples::independent(vec![vec![1.0, 2.0, 3.0], vec![10.0, 30.0]]);
        let reps = bootstrap_level_means(&s, &Bootstrap { resamples: 4000, level: 0.95, seed: 3 });
        let avg = |l: usize| reps.iter().map(|m| m[l]).sum::<f64>() / reps.len() as f64;
        // The bootstrap mean of a sample mean is the sample mean; sd of the average over 4000
        // resamples is sd/sqrt(n)/sqrt(4000): 0.009 and 0.16, so 5 of those.
        assert!((avg(0) - 2.0).abs() < 0.05, "{}", avg(0));
        assert!((avg(1) - 20.0).abs() < 0.8, "{}", avg(1));
    }

    #[test]
    fn paired_levels_keep_their_differences() {
        // Level 1 is level 0 shifted by 5 unit by unit: every resampled difference is exactly 5.
        let base = vec![0.3, -1.2, 2.5, 0.7];
        let shifted: Vec<f64> = base.iter().map(|x| x + 5.0).collect();
        let units = vec![vec![0, 1, 2, 3], vec![0, 1, 2, 3]];
        let s = LevelSamples { values: vec![base, shifted], units: Some((4, units)) };
        for m in bootstrap_level_means(&s, &Bootstrap { resamples: 200, level: 0.95, seed: 1 }) {
            assert!((m[1] - m[0] - 5.0).abs() < 1e-12, "{m:?}");
        }
    }

    #[test]
    fn quantiles_reach_infinite_ends() {
        let v = [f64::NEG_INFINITY, 1.0, 2.0, 3.0, f64::INFINITY];
        assert_eq!(quantile_with_infinities(&v, 0.1), f64::NEG_INFINITY);
        assert_eq!(quantile_with_infinities(&v, 0.5), 2.0);
        assert_eq!(quantile_with_infinities(&v, 0.375), 1.5);
        assert_eq!(quantile_with_infinities(&v, 0.9), f64::INFINITY);
    }
}
