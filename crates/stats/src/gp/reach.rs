//! Whether, and where, the surrogate's latent function reaches a target value over the inputs'
//! laws: the question "can any setting of these inputs give the measured value?" asked of the
//! emulator instead of answered by eye from a scatter plot.
//!
//! Candidates are drawn from the inputs' laws (so a share of candidates is a share of the input
//! distribution; for uniform inputs, of the box's volume). On them:
//! - the **largest value** `max`: the posterior law of the latent function's maximum over the
//!   candidates (and the refined best point), from each posterior realisation's own maximum:
//!   their median, with their quantiles as its interval, so the point and its interval are of
//!   one quantity. The realisations' maxima carry the surrogate's uncertainty where it is
//!   largest, which a pointwise interval at the mean's argmax would not. Beside it, `mean_max`
//!   is the posterior mean's maximum, found on the candidates and refined by a compass search on
//!   the mean, at `best_x`: the maximum of the best guess, which is lower than the maximum's
//!   median wherever the surrogate is uncertain (a maximum of a random function exceeds the
//!   function's mean at any fixed point), so it does not belong with that interval.
//! - `p_somewhere`: the share of realisations whose maximum reaches the target, the posterior
//!   probability (given the fitted hyperparameters) that some candidate reaches it;
//! - `share`: the share of the inputs' law where the latent function reaches the target: its
//!   posterior expectation (the average over the candidates of `P(f(x) >= target)`), with the
//!   interval of the realisations' shares, each on a bootstrap resample of the candidates so the
//!   candidates' Monte Carlo error is in it;
//! - `region`: each input's range over the candidates and the refined best point where the
//!   posterior mean reaches the target (where a point's posterior median does), the settings it
//!   takes; `None` exactly when the largest value falls short of the target.
//!
//! The candidates are the inputs' laws restricted to a box ([`reach_in`]; [`reach`] takes the
//! unit cube): a caller whose unit cube is not the planned ranges (the runs' observed minimum
//! and maximum, say) passes the planned ranges in unit-cube coordinates, so nothing is reported
//! at a setting outside them. The compass search stays in the box too.
//!
//! A candidate set is finite, so a realisation's maximum is a slight underestimate of its
//! supremum; with thousands of candidates over a few inputs and length scales of a fraction of
//! the range, the gap is far below the surrogate's own uncertainty.

use crate::bootstrap::{Estimate, percentile_interval};
use super::model::Gp;
use super::pathwise::Realisations;
use super::random::{below, derive, rng, stream, uniform_open};
use crate::normal;
use super::sobol::{Marginal, PointMap};

/// How to search for a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachOptions<'a> {
    /// Candidate points drawn from the inputs' laws. Default 4096.
    pub candidates: usize,
    /// Posterior realisations behind the intervals and `p_somewhere`. Default 200.
    pub realisations: usize,
    /// Random Fourier frequencies of the realisations' prior draws. Default 300.
    pub features: usize,
    /// Coverage of the intervals. Default 0.95.
    pub level: f64,
    /// Seed of every draw.
    pub seed: u64,
    /// What the model does to a drawn point before it runs it: candidates, the compass search's
    /// trials and so `best_x` and `region` are moved points, settings the model runs. Default
    /// the identity.
    pub point_map: PointMap<'a>,
}

impl Default for ReachOptions<'_> {
    fn default() -> Self {
        ReachOptions { candidates: 4096, realisations: 200, features: 300, level: 0.95, seed: 0, point_map: PointMap::default() }
    }
}

/// What the surrogate says of one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    pub target: f64,
    /// Unit-cube point of the largest posterior mean found.
    pub best_x: Vec<f64>,
    /// The largest posterior mean found: the posterior mean at `best_x`.
    pub mean_max: f64,
    /// The largest value of the latent function: the median of the realisations' maxima, with
    /// their quantiles as its interval.
    pub max: Estimate,
    /// Share of realisations whose maximum reaches the target.
    pub p_somewhere: f64,
    /// Share of the inputs' law where the latent function reaches the target: the posterior
    /// expectation, with the interval of the realisations' shares.
    pub share: Estimate,
    /// Per input, the unit-cube range of the points (candidates and `best_x`) where the
    /// posterior mean reaches the target; `None` where it reaches it nowhere.
    pub region: Option<Vec<(f64, f64)>>,
}

/// Compass-search steps: the first is a tenth of the cube, each failure halves it, down to this.
const SMALLEST_STEP: f64 = 1e-4;

/// The candidate points of [`reach`], row-major in the unit cube: `opts.candidates` draws from
/// the inputs' laws, a function of `opts.seed` alone.
pub fn candidates(marginals: &[Marginal], opts: &ReachOptions) -> Vec<f64> {
    candidates_in(marginals, &vec![(0.0, 1.0); marginals.len()], opts)
}

/// The candidate points of [`reach_in`]: `opts.candidates` draws from the inputs' laws
/// restricted to the box `bounds` (per input `(lo, hi)` in unit-cube coordinates), by rejection,
/// each then moved by `opts.point_map`. Panics when a million draws in a row fall outside (a box the laws give no weight to).
pub fn candidates_in(marginals: &[Marginal], bounds: &[(f64, f64)], opts: &ReachOptions) -> Vec<f64> {
    assert_eq!(bounds.len(), marginals.len(), "one bound per input");
    let mut r = rng(derive(opts.seed, stream::DESIGN, 0));
    let mut out = Vec::with_capacity(opts.candidates * marginals.len());
    let mut point = vec![0.0; marginals.len()];
    let mut misses = 0;
    while out.len() < opts.candidates * marginals.len() {
        for (p, f) in point.iter_mut().zip(marginals) {
            *p = f(uniform_open(&mut r));
        }
        if point.iter().zip(bounds).all(|(p, (lo, hi))| lo <= p && p <= hi) {
            opts.point_map.apply(&mut point, marginals.len());
            out.extend_from_slice(&point);
            misses = 0;
        } else {
            misses += 1;
            assert!(misses < 1_000_000, "the inputs' laws give the box {bounds:?} no weight");
        }
    }
    out
}

/// Each target's reach (module doc), in units of `y`, over the unit cube; one candidate set and
/// one set of realisations serve all targets.
pub fn reach(gp: &Gp, marginals: &[Marginal], targets: &[f64], opts: &ReachOptions) -> Vec<Reach> {
    reach_in(gp, marginals, &vec![(0.0, 1.0); marginals.len()], targets, opts)
}

/// Each target's reach (module doc) over the box `bounds` (per input `(lo, hi)` in unit-cube
/// coordinates, e.g. the planned ranges), in units of `y`.
pub fn reach_in(gp: &Gp, marginals: &[Marginal], bounds: &[(f64, f64)], targets: &[f64], opts: &ReachOptions) -> Vec<Reach> {
    let d = gp.dim();
    assert_eq!(marginals.len(), d, "one marginal per input");
    assert!(opts.candidates > 0 && opts.realisations > 0, "reach needs candidates and realisations");
    let x = candidates_in(marginals, bounds, opts);
    let mean = gp.predict_mean(&x);
    let first = (0..mean.len()).max_by(|&a, &b| mean[a].total_cmp(&mean[b])).expect("candidates");
    let (best_x, best) = climb(gp, x[first * d..(first + 1) * d].to_vec(), mean[first], bounds, opts.point_map);

    let (kernel, basis) = (gp.data.kernel, gp.data.mean);
    let (ym, ys) = (gp.data.y_mean, gp.data.y_sd);
    let real = Realisations::draw(&gp.f, kernel, &gp.data.x, d, opts.realisations, opts.features, derive(opts.seed, stream::REALISATION, 0));
    // the refined best point is a candidate of the maxima too, so the mean's maximum and the
    // realisations' are taken over the same points
    let mut points = x.clone();
    points.extend_from_slice(&best_x);
    let all = real.at(&gp.f, kernel, basis, &points);
    let maxima: Vec<f64> = all.column_iter().map(|c| ym + ys * c.iter().copied().fold(f64::NEG_INFINITY, f64::max)).collect();
    let paths = all.rows(0, mean.len());

    // each realisation's share is taken on a bootstrap resample of the candidates, so the
    // candidates' own Monte Carlo error is in the share's interval too
    let mut r = rng(derive(opts.seed, stream::RESAMPLE, 0));
    let m = mean.len();
    let resamples: Vec<Vec<usize>> = (0..opts.realisations).map(|_| (0..m).map(|_| below(&mut r, m as u64) as usize).collect()).collect();
    let sd = gp.predict(&x).sd;
    let ci = percentile_interval(&mut maxima.clone(), opts.level);
    let median = crate::describe::quantiles(&maxima, &[0.5])[0];
    let max = Estimate { value: median, lo: ci.lo, hi: ci.hi };
    targets
        .iter()
        .map(|&target| {
            let p_somewhere = maxima.iter().filter(|&&v| v >= target).count() as f64 / maxima.len() as f64;
            let mut shares: Vec<f64> = paths
                .column_iter()
                .zip(&resamples)
                .map(|(c, idx)| idx.iter().filter(|&&k| ym + ys * c[k] >= target).count() as f64 / m as f64)
                .collect();
            let ci = percentile_interval(&mut shares, opts.level);
            let expected = (0..m).map(|k| if sd[k] > 0.0 { normal::cdf((mean[k] - target) / sd[k]) } else { f64::from(u8::from(mean[k] >= target)) }).sum::<f64>() / m as f64;
            let share = Estimate { value: expected, lo: ci.lo, hi: ci.hi };
            // the refined best point belongs to the region too: a narrow region can hold it and
            // no candidate
            let mut inside: Vec<&[f64]> = (0..m).filter(|&k| mean[k] >= target).map(|k| &x[k * d..(k + 1) * d]).collect();
            if best >= target {
                inside.push(&best_x);
            }
            let region = (!inside.is_empty()).then(|| {
                (0..d)
                    .map(|i| {
                        let v = inside.iter().map(|p| p[i]);
                        (v.clone().fold(f64::INFINITY, f64::min), v.fold(f64::NEG_INFINITY, f64::max))
                    })
                    .collect()
            });
            Reach { target, best_x: best_x.clone(), mean_max: best, max, p_somewhere, share, region }
        })
        .collect()
}

/// Compass search for a larger posterior mean from `x` (value `value`), inside `bounds`, over
/// points moved by `map`.
fn climb(gp: &Gp, mut x: Vec<f64>, mut value: f64, bounds: &[(f64, f64)], map: PointMap) -> (Vec<f64>, f64) {
    let d = x.len();
    let mut step = 0.1;
    while step >= SMALLEST_STEP {
        let mut trials: Vec<f64> = (0..2 * d)
            .flat_map(|k| {
                let mut p = x.clone();
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                let (lo, hi) = bounds[k / 2];
                p[k / 2] = (p[k / 2] + sign * step).clamp(lo, hi);
                p
            })
            .collect();
        map.apply(&mut trials, d);
        let m = gp.predict_mean(&trials);
        let k = (0..m.len()).max_by(|&a, &b| m[a].total_cmp(&m[b])).expect("2d trials");
        if m[k] > value {
            value = m[k];
            x.copy_from_slice(&trials[k * d..(k + 1) * d]);
        } else {
            step *= 0.5;
        }
    }
    (x, value)
}
