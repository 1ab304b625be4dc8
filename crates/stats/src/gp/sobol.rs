//! Sobol indices of the surrogate's latent function over given input laws, with intervals
//! from the surrogate's own uncertainty.
//!
//! **Estimators.** On a pick-freeze design of `N` base samples (independent blocks `A`, `B`, and
//! `AB_i` = `A` with column `i` from `B`), with `f` centred on the mean of `f_A`, `f_B` and `V`
//! their pooled variance: `S1_i = mean[f_B (f_ABi - f_A)] / V` (Saltelli et al. 2010, table 2
//! (b)) and `ST_i = mean[(f_A - f_ABi)^2] / (2 V)` (Jansen 1999), the crate's `sobol_indices`
//! rules. Both errors vanish with the input's effect (an inert input gets `+/-0.002` at
//! `N = 8192`), where Janon et al.'s (2014) efficient `S1` keeps an error of `1/sqrt(N)` (`0.011`):
//! screening out inert inputs matters more here than the last digit of the large indices.
//!
//! **Point values** are these on the posterior mean `m(x)` (the explained part of the output),
//! on a large design (`base_samples`). The **noise share** is `sn2 / (sn2 + V)`.
//!
//! **Intervals** come from replicates that combine three uncertainties:
//! 1. the latent function given the hyperparameters: posterior realisations `f_r` (Le Gratiet,
//!    Cannamela & Iooss 2014; R's `sensitivity::sobolGP`), drawn by pathwise conditioning
//!    (`pathwise`) so that each is a function that can be evaluated on a whole design; the
//!    realisations of one refit share one set of random Fourier frequencies, so the features'
//!    error is common to a refit's realisations and averages over the refits' sets (own
//!    frequencies per realisation, as main effects and reach draw them, would cost
//!    `m F` sines and cosines for each of the 1200 realisations). Without refits there is one
//!    set, whose error would not average: each realisation then draws its own frequencies. One
//!    shared set narrowed the intervals by up to 40 % (`ST_3` of noisy Ishigami, Matérn 5/2:
//!    1.19 against 1.96 of `2 z` sd over 20 repeats, the width 30 sets give with or without
//!    refitted hyperparameters);
//! 2. the hyperparameters: the realisations are drawn under each of `refits` parametric-bootstrap
//!    refits (`refit`), each conditioned on the original runs;
//! 3. the Monte Carlo error of the point values: each replicate uses a bootstrap resample of the
//!    large design's base samples (as `sobolGP`'s `nboot`).
//!
//! Each refit `b` gets its own small design (`realisation_samples` base samples), on which both
//! its realisations and the fitted mean `m` are evaluated, and a replicate is the control
//! variate `S(m; large design, resampled) + S(f_r; small design) - S(m; small design)`: the
//! small design's Monte Carlo error is nearly the same for `f_r` and `m`, which differ only by
//! the posterior deviation, and cancels, so the replicates vary by the posterior spread and not
//! by the sampling error of a small design. Variances and the noise share are replicated the
//! same way, with the refit's own noise variance.
//!
//! **The interval rule.** The indices' and the variance's intervals are the replicates'
//! percentile intervals ([`IntervalRule::Percentile`], the default): the posterior (credible)
//! intervals of Le Gratiet et al. and of `sobolGP`. They are calibrated where the truth is a draw
//! of the surrogate's prior (`tests/gp_sobol_coverage.rs`: 200 fresh squared-exponential draws
//! at 100 runs, the kernel chosen by evidence, covered 191-194 times, mean widths 1.03-1.17 of
//! `2 z` times the point's root mean square error; the hyperparameter refits overstate their
//! part a little, since without them the widths are 0.77-0.90). Where the truth is smoother
//! than the prior's draws they are wider than the point's error and still cover: 1.4-1.5 times
//! on a plane plus noise (58-59 of 60). Where an input has no interaction they sit too high: a realisation
//! adds small-scale variation in every direction, so its total index lies above the mean's,
//! and on noisy Ishigami (400 runs, squared exponential) the interval of `ST_2 = S1_2` held the
//! exact value 15 times in 20 (its point is 0.016 high), every other index 19-20 times at
//! 1.00-1.23 of `2 z` rmse. [`IntervalRule::Symmetric`] takes the longer side of the
//! percentile interval on both sides of the point value, which covers that case too, at
//! 10-40 % more width everywhere (1.16-1.28 of `2 z` rmse on the prior draws). The noise share
//! always takes the symmetric rule: its replicates' percentile interval is too narrow on the
//! prior draws (176 of 200, 0.77 of `2 z` rmse), and symmetric it covers 181 at 0.91 (on the
//! plane it is then 1.9 times wider than it needs to be, and covers 57 of 60).
//!
//! **Costs** (`n` runs, `d` inputs): the large design needs `N (d + 2)` evaluations of the mean,
//! `O(n d)` each; the refits cost the observed information once (`2 (d + 2)` likelihood
//! gradients) and at most `refit_iter` BFGS iterations each (a factorisation and inverse,
//! `O(n^3)`, per evaluation); each refit's realisations cost `O(m (n + F) R)` on its
//! `m = realisation_samples (d + 2)` points.

use crate::bootstrap::{Estimate, percentile_interval};
use super::model::{Factor, Gp};
use super::pathwise::Realisations;
use super::random::{below, derive, rng, stream, uniform_open};

/// One input's law as a map from `u` in (0, 1) to its unit-cube coordinate: the inverse CDF
/// composed with the caller's scaling.
pub type Marginal<'a> = &'a dyn Fn(f64) -> f64;

/// A map the model applies to each drawn point before it runs it, in unit-cube coordinates: a
/// plan that clamps one input by another (`dynamic <= static`) runs `f(map(x))`, never `f` at a
/// point the map moves. The indices, main effects and reach are then those of `f(map(x))` over
/// the laws of `x`. `None` is the identity.
#[derive(Clone, Copy, Default)]
pub struct PointMap<'a>(pub Option<&'a (dyn Fn(&mut [f64]) + Sync)>);

impl PointMap<'_> {
    /// Applies the map to each row of `x` (row-major, `d` columns).
    pub fn apply(&self, x: &mut [f64], d: usize) {
        if let Some(f) = self.0 {
            for row in x.chunks_mut(d) {
                f(row);
            }
        }
    }
}

impl std::fmt::Debug for PointMap<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() { "PointMap(mapped)" } else { "PointMap(identity)" })
    }
}

impl PartialEq for PointMap<'_> {
    fn eq(&self, other: &Self) -> bool {
        match (self.0, other.0) {
            (None, None) => true,
            (Some(a), Some(b)) => std::ptr::addr_eq(a, b),
            _ => false,
        }
    }
}

/// How the replicates become an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IntervalRule {
    /// The percentile interval of the replicates (Le Gratiet et al.'s credible interval),
    /// stretched to hold the point value where it falls outside.
    #[default]
    Percentile,
    /// The percentile interval of the replicates, widened to be symmetric about the point value
    /// by its longer side: `value -/+ max(value - lo, hi - value)`.
    Symmetric,
}

/// How to compute the indices and their intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolOptions<'a> {
    /// Base samples `N` of the design on the mean function (point values). Default 16384.
    pub base_samples: usize,
    /// Base samples of each refit's design for its realisations. Default 256.
    pub realisation_samples: usize,
    /// Realisations per refit. Default 40.
    pub realisations: usize,
    /// Parametric-bootstrap refits; 0 draws every realisation from the fitted hyperparameters.
    /// Default 30.
    pub refits: usize,
    /// BFGS iterations per refit. Default 4.
    pub refit_iter: usize,
    /// Random Fourier frequencies per prior draw. Default 300.
    pub features: usize,
    /// Coverage of the intervals. Default 0.95.
    pub level: f64,
    /// How replicates become the indices' and the variance's intervals (the noise share's is
    /// always symmetric, module doc). Default percentile.
    pub rule: IntervalRule,
    /// Seed of every draw.
    pub seed: u64,
    /// What the model does to a drawn point before it runs it. Default the identity.
    pub point_map: PointMap<'a>,
}

impl Default for SobolOptions<'_> {
    fn default() -> Self {
        SobolOptions {
            base_samples: 16384,
            realisation_samples: 256,
            realisations: 40,
            refits: 30,
            refit_iter: 4,
            features: 300,
            level: 0.95,
            rule: IntervalRule::Percentile,
            seed: 0,
            point_map: PointMap::default(),
        }
    }
}

/// Sobol indices of the latent function, with intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolGp {
    /// First-order indices `S1_i`.
    pub s1: Vec<Estimate>,
    /// Total indices `ST_i`.
    pub st: Vec<Estimate>,
    /// Variance of the latent function over the inputs, units of `y` squared.
    pub variance: Estimate,
    /// `noise variance / (noise variance + variance)`.
    pub noise_share: Estimate,
    /// Replicates behind each interval (`max(refits, 1) * realisations`).
    pub replicates: usize,
}

/// Indices of one pick-freeze design's outputs.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PickFreeze {
    pub s1: Vec<f64>,
    pub st: Vec<f64>,
    pub variance: f64,
}

/// The pick-freeze design of `n` base samples: rows `A` (n), `B` (n), then `AB_i` (n each),
/// row-major in the unit-cube coordinates given by `marginals`, each row then moved by `map`.
pub(crate) fn pick_freeze_design(n: usize, marginals: &[Marginal], map: PointMap, seed: u64) -> Vec<f64> {
    let d = marginals.len();
    let mut r = rng(seed);
    let mut u = vec![0.0; 2 * n * d];
    for v in &mut u {
        *v = uniform_open(&mut r);
    }
    let (a, b) = u.split_at(n * d);
    let mut x = Vec::with_capacity(n * d * (d + 2));
    let point_map = map;
    let map = |row: &[f64], out: &mut Vec<f64>| out.extend(row.iter().zip(marginals).map(|(v, m)| m(*v)));
    for row in a.chunks(d) {
        map(row, &mut x);
    }
    for row in b.chunks(d) {
        map(row, &mut x);
    }
    for i in 0..d {
        for (ra, rb) in a.chunks(d).zip(b.chunks(d)) {
            let mut row = ra.to_vec();
            row[i] = rb[i];
            map(&row, &mut x);
        }
    }
    point_map.apply(&mut x, d);
    x
}

/// The indices of outputs `f` on a pick-freeze design of `n` base samples (layout of
/// [`pick_freeze_design`]), with multiplicities `w` of the base samples (`None`: all 1).
pub(crate) fn pick_freeze(f: &[f64], n: usize, d: usize, w: Option<&[f64]>) -> PickFreeze {
    let fa = &f[..n];
    let fb = &f[n..2 * n];
    let weight = |j: usize| w.map_or(1.0, |w| w[j]);
    let total: f64 = (0..n).map(weight).sum();
    let mean = (0..n).map(|j| weight(j) * (fa[j] + fb[j])).sum::<f64>() / (2.0 * total);
    let ss: f64 = (0..n).map(|j| weight(j) * ((fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))).sum();
    let variance = ss / (2.0 * total - 1.0);
    let mut s1 = vec![0.0; d];
    let mut st = vec![0.0; d];
    for i in 0..d {
        let fab = &f[(2 + i) * n..(3 + i) * n];
        let (mut first, mut total_effect) = (0.0, 0.0);
        for j in 0..n {
            let wj = weight(j);
            let diff = fab[j] - fa[j];
            first += wj * (fb[j] - mean) * diff;
            total_effect += wj * diff * diff;
        }
        s1[i] = first / (total * variance);
        st[i] = total_effect / (2.0 * total * variance);
    }
    PickFreeze { s1, st, variance }
}

/// Multinomial multiplicities of `n` draws from `0..n`.
fn resample(r: &mut impl rand::Rng, n: usize, w: &mut [f64]) {
    w.fill(0.0);
    for _ in 0..n {
        w[below(r, n as u64) as usize] += 1.0;
    }
}

/// The Sobol indices of the surrogate's latent function over the input laws `marginals` (one
/// per input), with intervals (see the module doc).
pub fn sobol(gp: &Gp, marginals: &[Marginal], opts: &SobolOptions) -> SobolGp {
    let d = gp.dim();
    assert_eq!(marginals.len(), d, "one marginal per input");
    let (kernel, mean) = (gp.data.kernel, gp.data.mean);
    let y_var = gp.data.y_sd * gp.data.y_sd;
    let nb = opts.base_samples;
    let big_x = pick_freeze_design(nb, marginals, opts.point_map, derive(opts.seed, stream::DESIGN, 0));
    let big_f = gp.f.mean_std(kernel, mean, &big_x, d);
    drop(big_x);
    let point = pick_freeze(&big_f, nb, d, None);

    let thetas = gp.refit_thetas(opts.refits, opts.refit_iter, opts.seed);
    let refits: Vec<Factor> = thetas.iter().filter_map(|t| gp.factor_at(t)).collect();
    // no refits asked for, or none factorised: the fitted hyperparameters alone
    let sets: Vec<&Factor> = if refits.is_empty() { vec![&gp.f] } else { refits.iter().collect() };

    let mut rep_s1 = vec![Vec::new(); d];
    let mut rep_st = vec![Vec::new(); d];
    let (mut rep_v, mut rep_share) = (vec![], vec![]);
    let mut w = vec![0.0; nb];
    let ns = opts.realisation_samples;
    for (b, set) in sets.iter().enumerate() {
        let b = b as u64;
        let x = pick_freeze_design(ns, marginals, opts.point_map, derive(opts.seed, stream::DESIGN, b + 1));
        let base = pick_freeze(&gp.f.mean_std(kernel, mean, &x, d), ns, d, None);
        // One set alone would carry a single error of the finite-feature covariance into every
        // replicate; it then draws each realisation's own frequencies instead.
        let seed = derive(opts.seed, stream::REALISATION, b);
        let real = if sets.len() == 1 {
            Realisations::draw(set, kernel, &gp.data.x, d, opts.realisations, opts.features, seed)
        } else {
            Realisations::draw_shared(set, kernel, &gp.data.x, d, opts.realisations, opts.features, &mut rng(seed))
        };
        let values = real.at(set, kernel, mean, &x);
        let mut boot = rng(derive(opts.seed, stream::RESAMPLE, b));
        for col in values.column_iter() {
            let s = pick_freeze(col.as_slice(), ns, d, None);
            resample(&mut boot, nb, &mut w);
            let big = pick_freeze(&big_f, nb, d, Some(&w));
            for i in 0..d {
                rep_s1[i].push(big.s1[i] + s.s1[i] - base.s1[i]);
                rep_st[i].push(big.st[i] + s.st[i] - base.st[i]);
            }
            let v = big.variance + s.variance - base.variance;
            rep_v.push(v * y_var);
            rep_share.push(set.sn2 / (set.sn2 + v));
        }
    }
    let replicates = rep_v.len();
    let estimate_by = |rule: IntervalRule, value: f64, reps: &mut Vec<f64>| {
        let ci = percentile_interval(reps, opts.level);
        let (lo, hi) = (ci.lo, ci.hi);
        match rule {
            // the point is the mean function's, the interval the realisations': where they
            // part (an inert input's total index, which every realisation's roughness raises)
            // the interval is stretched to hold the point rather than report one outside it
            IntervalRule::Percentile => Estimate { value, lo: lo.min(value), hi: hi.max(value) },
            IntervalRule::Symmetric => {
                let half = (value - lo).max(hi - value);
                Estimate { value, lo: value - half, hi: value + half }
            }
        }
    };
    let estimate = |value: f64, reps: &mut Vec<f64>| estimate_by(opts.rule, value, reps);
    // Indices and shares are fractions: an interval end outside [0, 1] is cut there, which
    // keeps every true value it held (their coverage) and drops only what cannot be; a point
    // the Monte Carlo error put outside (S1 = 1.016 for a single input) is cut too, so it stays
    // inside its interval. A variance is cut at 0 alike.
    let fraction = |e: Estimate| Estimate { value: e.value.clamp(0.0, 1.0), lo: e.lo.max(0.0), hi: e.hi.min(1.0) };
    let s1 = (0..d).map(|i| fraction(estimate(point.s1[i], &mut rep_s1[i]))).collect();
    let st = (0..d).map(|i| fraction(estimate(point.st[i], &mut rep_st[i]))).collect();
    let variance = estimate(point.variance * y_var, &mut rep_v);
    let variance = Estimate { value: variance.value.max(0.0), lo: variance.lo.max(0.0), hi: variance.hi.max(0.0) };
    let noise_share = fraction(estimate_by(IntervalRule::Symmetric, gp.f.sn2 / (gp.f.sn2 + point.variance), &mut rep_share));
    SobolGp { s1, st, variance, noise_share, replicates }
}
