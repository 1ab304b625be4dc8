//! Calibration on a sweep: the input value at which the mean output reaches a target, by
//! monotone interpolation (PCHIP) between the levels, with a bootstrap interval.
//!
//! The level means are first made monotone in the direction of their least-squares slope by the
//! pool-adjacent-violators algorithm (isotonic regression weighted by the runs per level: noise
//! that bends a monotone response is pooled, never interpolated through), then the monotone
//! piecewise-cubic interpolant (PCHIP) through the fitted means is inverted at the target. A target beyond the fitted
//! means lies outside the swept range and is reported as such, never extrapolated. The interval
//! re-does the fit and the inversion on each bootstrap resample of the level means
//! ([`crate::level_means`]); a resample whose curve misses the target counts as beyond
//! the range on that side, so an interval end that reaches outside is reported as infinite.

use crate::bootstrap::{Bootstrap, Interval};
use crate::level_means::{LevelSamples, bootstrap_level_means, quantile_with_infinities};

/// Where the target is reached along the swept input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    /// At this input value, inside the swept range.
    At(f64),
    /// Below the smallest swept value (the curve would reach the target there).
    BelowRange,
    /// Above the largest swept value.
    AboveRange,
}

impl Crossing {
    /// The value, `-inf` below the range and `+inf` above it.
    pub fn value(self) -> f64 {
        match self {
            Crossing::At(x) => x,
            Crossing::BelowRange => f64::NEG_INFINITY,
            Crossing::AboveRange => f64::INFINITY,
        }
    }
}

/// The calibration of one input.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub target: f64,
    /// Whether the fitted response increases with the input.
    pub increasing: bool,
    /// The isotonic fit of the level means (equal to them when they are already monotone).
    pub fitted: Vec<f64>,
    /// Whether the fit pooled levels (their means were not monotone).
    pub pooled: bool,
    pub crossing: Crossing,
    /// The percentile interval of the crossing; an infinite end reaches beyond the swept range.
    pub interval: Interval,
    /// The fraction of resamples whose curve missed the target inside the range.
    pub outside_fraction: f64,
}

/// Isotonic regression of `y` (weights `w`) in the order given: non-decreasing when `increasing`,
/// else non-increasing (pool adjacent violators).
pub fn isotonic(y: &[f64], w: &[f64], increasing: bool) -> Vec<f64> {
    let sign = if increasing { 1.0 } else { -1.0 };
    // Blocks of pooled levels: (mean, weight, count), merged while the order is violated.
    let mut blocks: Vec<(f64, f64, usize)> = Vec::with_capacity(y.len());
    for (&v, &wt) in y.iter().zip(w) {
        blocks.push((sign * v, wt, 1));
        while blocks.len() >= 2 && blocks[blocks.len() - 2].0 > blocks[blocks.len() - 1].0 {
            let (m2, w2, c2) = blocks.pop().expect("two blocks");
            let (m1, w1, c1) = blocks.pop().expect("two blocks");
            blocks.push(((m1 * w1 + m2 * w2) / (w1 + w2), w1 + w2, c1 + c2));
        }
    }
    blocks.iter().flat_map(|&(m, _, c)| std::iter::repeat_n(sign * m, c)).collect()
}

/// The slopes of the monotone piecewise-cubic Hermite interpolant (PCHIP; Fritsch & Carlson
/// 1980, with the weighted harmonic mean of Fritsch & Butland 1984 inside and the shape-preserving
/// three-point formula at the ends, as SciPy's `PchipInterpolator`): on data that are monotone
/// the curve is monotone, and it is exact for data on a straight line.
pub fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    if n == 2 {
        return vec![delta[0]; 2];
    }
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (a, b) = (delta[k - 1], delta[k]);
        if a * b > 0.0 {
            let (w1, w2) = (2.0 * h[k] + h[k - 1], h[k] + 2.0 * h[k - 1]);
            d[k] = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
        let s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if s.signum() != d0.signum() || d0 == 0.0 {
            0.0
        } else if d0.signum() != d1.signum() && s.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            s
        }
    };
    d[0] = end(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

/// The cubic Hermite segment from `(x0, y0)` to `(x1, y1)` with slopes `d0`, `d1`, at `x`.
fn hermite(x0: f64, x1: f64, y0: f64, y1: f64, d0: f64, d1: f64, x: f64) -> f64 {
    let h = x1 - x0;
    let t = (x - x0) / h;
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * h * d0 + (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * h * d1
}

/// The first `x` at which the monotone interpolant (PCHIP) through `(x, y)` (`x` ascending, `y`
/// monotone in the direction `increasing`) reaches `target`: found by bisection on the segment
/// that brackets it, where the interpolant is monotone.
pub fn invert(x: &[f64], y: &[f64], target: f64, increasing: bool) -> Crossing {
    let (first, last) = (y[0], y[y.len() - 1]);
    let (lo, hi) = if increasing { (first, last) } else { (last, first) };
    if target < lo {
        return if increasing { Crossing::BelowRange } else { Crossing::AboveRange };
    }
    if target > hi {
        return if increasing { Crossing::AboveRange } else { Crossing::BelowRange };
    }
    let d = pchip_slopes(x, y);
    let sign = if increasing { 1.0 } else { -1.0 };
    for k in 0..x.len() - 1 {
        let (a, b) = (sign * y[k], sign * y[k + 1]);
        let t = sign * target;
        if !(a <= t && t <= b) {
            continue;
        }
        if a == b || t == a {
            return Crossing::At(x[k]);
        }
        if t == b {
            return Crossing::At(x[k + 1]);
        }
        let f = |v: f64| sign * hermite(x[k], x[k + 1], y[k], y[k + 1], d[k], d[k + 1], v) - t;
        let (mut l, mut r) = (x[k], x[k + 1]);
        for _ in 0..200 {
            let m = 0.5 * (l + r);
            if m <= l || m >= r {
                break;
            }
            if f(m) < 0.0 { l = m } else { r = m }
        }
        return Crossing::At(0.5 * (l + r));
    }
    Crossing::At(x[x.len() - 1])
}

/// The sign of the least-squares slope of `y` on `x`, weighted by `w`: the response's direction.
fn increasing(x: &[f64], y: &[f64], w: &[f64]) -> bool {
    let total: f64 = w.iter().sum();
    let mx = x.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / total;
    let my = y.iter().zip(w).map(|(a, b)| a * b).sum::<f64>() / total;
    x.iter().zip(y).zip(w).map(|((a, b), c)| c * (a - mx) * (b - my)).sum::<f64>() >= 0.0
}

/// The input value (levels at `x`, ascending, with samples `s` aligned) where the mean reaches
/// `target`, with its bootstrap interval. Levels without values are left out; `None` when fewer
/// than two levels have values.
pub fn calibrate(x: &[f64], s: &LevelSamples, target: f64, cfg: &Bootstrap) -> Option<Calibration> {
    let keep: Vec<usize> = (0..x.len()).filter(|&l| !s.values[l].is_empty()).collect();
    if keep.len() < 2 {
        return None;
    }
    let xs: Vec<f64> = keep.iter().map(|&l| x[l]).collect();
    let w: Vec<f64> = keep.iter().map(|&l| s.values[l].len() as f64).collect();
    let all_means = s.means();
    let means: Vec<f64> = keep.iter().map(|&l| all_means[l]).collect();
    let up = increasing(&xs, &means, &w);
    let fitted = isotonic(&means, &w, up);
    let crossing = invert(&xs, &fitted, target, up);
    let mut reps: Vec<f64> = bootstrap_level_means(s, cfg)
        .into_iter()
        .filter_map(|m| {
            let m: Vec<f64> = keep.iter().map(|&l| m[l]).collect();
            // A paired resample can miss a level's units altogether: it says nothing here.
            if m.iter().any(|v| !v.is_finite()) {
                return None;
            }
            Some(invert(&xs, &isotonic(&m, &w, up), target, up).value())
        })
        .collect();
    reps.sort_unstable_by(f64::total_cmp);
    let outside = reps.iter().filter(|v| v.is_infinite()).count();
    let tail = 0.5 * (1.0 - cfg.level);
    let interval = Interval { lo: quantile_with_infinities(&reps, tail), hi: quantile_with_infinities(&reps, 1.0 - tail) };
    let pooled = fitted.iter().zip(&means).any(|(a, b)| a != b);
    Some(Calibration {
        target,
        increasing: up,
        fitted,
        pooled,
        crossing,
        interval,
        outside_fraction: outside as f64 / reps.len().max(1) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotonic_pools_violators_by_weight() {
        // 1, 3, 2 (weights 1, 1, 3) -> the last two pool to (3 + 6) / 4 = 2.25.
        assert_eq!(isotonic(&[1.0, 3.0, 2.0], &[1.0, 1.0, 3.0], true), vec![1.0, 2.25, 2.25]);
        assert_eq!(isotonic(&[5.0, 6.0, 1.0], &[1.0, 1.0, 1.0], false), vec![5.5, 5.5, 1.0]);
        assert_eq!(isotonic(&[1.0, 2.0, 3.0], &[1.0; 3], true), vec![1.0, 2.0, 3.0]);
    }

    #[test]
    fn pchip_matches_scipy_and_preserves_monotonicity() {
        // scipy.interpolate.PchipInterpolator([0, 1, 2, 4], [0, 1, 4, 16]).derivative()(x) at the
        // knots: harmonic means inside, the three-point formula at the ends (worked by hand:
        // d0 = ((2+1)1 - 1*3)/2 = 0; d1 = 6/(3/1 + 3/3) = 1.5; d2 = 9/(5/3 + 4/6) = 27/7;
        // d3 = ((2*2+1)6 - 2*3)/3 = 8).
        let d = pchip_slopes(&[0.0, 1.0, 2.0, 4.0], &[0.0, 1.0, 4.0, 16.0]);
        for (got, want) in d.iter().zip([0.0, 1.5, 27.0 / 7.0, 8.0]) {
            assert!((got - want).abs() < 1e-12, "{d:?}");
        }
        // Straight lines are reproduced exactly, so their inverse is exact.
        let x = [0.0, 1.0, 2.0];
        assert_eq!(invert(&x, &[10.0, 20.0, 30.0], 25.0, true), Crossing::At(1.5));
        assert_eq!(invert(&x, &[30.0, 20.0, 10.0], 15.0, false), Crossing::At(1.5));
        // A convex monotone curve: the crossing lies between the knots that bracket the target
        // and reproduces the interpolant's value there.
        let (xs, ys) = ([0.0, 0.5, 1.0, 2.0], [0.0, 0.25, 1.0, 4.0]);
        let Crossing::At(c) = invert(&xs, &ys, 2.0, true) else { panic!() };
        assert!(c > 1.0 && c < 2.0, "{c}");
        let d = pchip_slopes(&xs, &ys);
        assert!((hermite(1.0, 2.0, 1.0, 4.0, d[2], d[3], c) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn inversion_says_when_outside() {
        let x = [0.0, 1.0, 2.0];
        assert_eq!(invert(&x, &[10.0, 20.0, 40.0], 5.0, true), Crossing::BelowRange);
        assert_eq!(invert(&x, &[40.0, 20.0, 10.0], 5.0, false), Crossing::AboveRange);
    }

    #[test]
    fn exact_linear_response_calibrates_to_its_inverse() {
        // y = 2 + 3x with offsets of +/- 0.1 that cancel within each level: the crossing of 8 is
        // x = 2 exactly (PCHIP reproduces a line).
        let x = [0.0, 1.0, 2.0, 3.0];
        let values: Vec<Vec<f64>> = x.iter().map(|&v| vec![2.0 + 3.0 * v - 0.1, 2.0 + 3.0 * v + 0.1]).collect();
        let c = calibrate(&x, &LevelSamples::independent(values), 8.0, &Bootstrap { resamples: 500, level: 0.95, seed: 9 }).unwrap();
        assert!(c.increasing && !c.pooled);
        assert_eq!(c.crossing, Crossing::At(2.0));
        // Each resampled mean is off by at most 0.1 where the slope is 3, so the crossing moves by
        // about 0.1 / 3 = 0.033 (more only through the resampled slopes): allow 0.05 each way.
        assert!(c.interval.lo >= 2.0 - 0.05 && c.interval.hi <= 2.0 + 0.05, "{:?}", c.interval);
        assert!(c.interval.lo < 2.0 && c.interval.hi > 2.0);
        let out = calibrate(&x, &LevelSamples::independent(vec![vec![1.0], vec![2.0], vec![3.0], vec![4.0]]), 9.0, &Bootstrap::default()).unwrap();
        assert_eq!(out.crossing, Crossing::AboveRange);
        assert_eq!(out.outside_fraction, 1.0);
        assert_eq!(out.interval.hi, f64::INFINITY);
    }
}
