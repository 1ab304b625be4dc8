//! Main effects `E[f | x_i]` of the surrogate's latent function on a grid of each input, with
//! pointwise bands from posterior realisations, for figures.
//!
//! Grid point `g` of input `i` is the `(g + 1/2) / G` quantile of its law. The curve is the
//! average of `f` over `M` base samples of the other inputs with input `i` set to the grid
//! value (one set of base samples shared by all inputs and grid points, so the curves' Monte
//! Carlo error is common to their points and does not make them jagged). The band is the
//! pointwise percentile band of replicate curves built as the Sobol replicates are (`sobol`):
//! `curve(m; M samples, resampled) + curve(f_r; M_r samples) - curve(m; M_r samples)`, with
//! `f_r` a posterior realisation, the last two on a smaller set of base samples (their Monte
//! Carlo errors cancel) and the first on a bootstrap resample of the `M` base samples (its Monte
//! Carlo error is in the band). Realisations use the fitted hyperparameters only (no refits),
//! so the band is the surrogate's uncertainty given them.

use crate::bootstrap::percentile_interval;
use super::model::Gp;
use super::pathwise::Realisations;
use super::random::{below, derive, rng, stream, uniform_open};
use super::sobol::{Marginal, PointMap};

/// How to compute main effects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MainEffectOptions<'a> {
    /// Grid points per input. Default 30.
    pub grid: usize,
    /// Base samples of the other inputs for the curve of the mean. Default 500.
    pub samples: usize,
    /// Base samples for the realisations' curves. Default 64.
    pub realisation_samples: usize,
    /// Realisations behind the band. Default 200.
    pub realisations: usize,
    /// Random Fourier frequencies of the prior draws. Default 300.
    pub features: usize,
    /// Coverage of the pointwise band. Default 0.95.
    pub level: f64,
    /// Seed of every draw.
    pub seed: u64,
    /// What the model does to a drawn point before it runs it (`E[f(map(x)) | x_i]`). Default
    /// the identity.
    pub point_map: PointMap<'a>,
}

impl Default for MainEffectOptions<'_> {
    fn default() -> Self {
        MainEffectOptions {
            grid: 30,
            samples: 500,
            realisation_samples: 64,
            realisations: 200,
            features: 300,
            level: 0.95,
            seed: 0,
            point_map: PointMap::default(),
        }
    }
}

/// The main effect of one input.
#[derive(Debug, Clone, PartialEq)]
pub struct MainEffect {
    /// Grid as quantile levels `u` of the input's law.
    pub u: Vec<f64>,
    /// Grid in unit-cube coordinates (the marginal at `u`).
    pub x: Vec<f64>,
    /// `E[m | x_i]` on the posterior mean `m`, in units of `y`.
    pub mean: Vec<f64>,
    /// Lower end of the band.
    pub lo: Vec<f64>,
    /// Upper end of the band.
    pub hi: Vec<f64>,
}

/// Points for the curves: for input `i`, grid point `g`, base sample `j` (in that order), the
/// base sample with input `i` at its grid value, then moved by `map`.
fn curve_points(base: &[f64], grid: &[Vec<f64>], d: usize, map: PointMap) -> Vec<f64> {
    let mut x = Vec::with_capacity(d * grid[0].len() * base.len());
    for (i, values) in grid.iter().enumerate() {
        for &v in values {
            for row in base.chunks(d) {
                let start = x.len();
                x.extend_from_slice(row);
                x[start + i] = v;
            }
        }
    }
    map.apply(&mut x, d);
    x
}

fn base_samples(m: usize, marginals: &[Marginal], seed: u64) -> Vec<f64> {
    let mut r = rng(seed);
    (0..m).flat_map(|_| marginals.iter().map(|f| f(uniform_open(&mut r))).collect::<Vec<_>>()).collect()
}

/// Averages blocks of `m` consecutive values.
fn block_means(values: impl Iterator<Item = f64>, m: usize) -> Vec<f64> {
    let v: Vec<f64> = values.collect();
    v.chunks(m).map(|c| c.iter().sum::<f64>() / m as f64).collect()
}

/// Main effects of every input (see the module doc), in units of `y`.
pub fn main_effects(gp: &Gp, marginals: &[Marginal], opts: &MainEffectOptions) -> Vec<MainEffect> {
    let d = gp.dim();
    assert_eq!(marginals.len(), d, "one marginal per input");
    let (kernel, mean) = (gp.data.kernel, gp.data.mean);
    let (ym, ys) = (gp.data.y_mean, gp.data.y_sd);
    let g = opts.grid;
    let u: Vec<f64> = (0..g).map(|k| (k as f64 + 0.5) / g as f64).collect();
    let grid: Vec<Vec<f64>> = marginals.iter().map(|f| u.iter().map(|&v| f(v)).collect()).collect();

    let ms = opts.samples;
    let base = base_samples(ms, marginals, derive(opts.seed, stream::DESIGN, 0));
    let big_values = gp.f.mean_std(kernel, mean, &curve_points(&base, &grid, d, opts.point_map), d);
    let big = block_means(big_values.iter().copied(), ms);

    let mr = opts.realisation_samples;
    let small_base = base_samples(mr, marginals, derive(opts.seed, stream::DESIGN, 1));
    let small_x = curve_points(&small_base, &grid, d, opts.point_map);
    let small = block_means(gp.f.mean_std(kernel, mean, &small_x, d).into_iter(), mr);
    let real = Realisations::draw(&gp.f, kernel, &gp.data.x, d, opts.realisations, opts.features, derive(opts.seed, stream::REALISATION, 0));
    let values = real.at(&gp.f, kernel, mean, &small_x);
    // replicate curves, one per realisation, `d g` points each; the large sample's curve is
    // resampled in each (multiplicities `w` of its base samples) so its Monte Carlo error is in
    // the band too
    let mut boot = rng(derive(opts.seed, stream::RESAMPLE, 0));
    let mut w = vec![0.0; ms];
    let curves: Vec<Vec<f64>> = values
        .column_iter()
        .map(|col| {
            w.fill(0.0);
            for _ in 0..ms {
                w[below(&mut boot, ms as u64) as usize] += 1.0;
            }
            let resampled = big_values.chunks(ms).map(|c| c.iter().zip(&w).map(|(v, w)| v * w).sum::<f64>() / ms as f64);
            let c = block_means(col.iter().copied(), mr);
            c.iter().zip(resampled).zip(&small).map(|((f, b), s)| b + f - s).collect()
        })
        .collect();
    (0..d)
        .map(|i| {
            let (mut lo, mut hi, mut mean_curve) = (vec![], vec![], vec![]);
            for k in 0..g {
                let p = i * g + k;
                let mut reps: Vec<f64> = curves.iter().map(|c| c[p]).collect();
                let ci = percentile_interval(&mut reps, opts.level);
                let (a, b) = (ci.lo, ci.hi);
                lo.push(ym + ys * a);
                hi.push(ym + ys * b);
                mean_curve.push(ym + ys * big[p]);
            }
            MainEffect { u: u.clone(), x: grid[i].clone(), mean: mean_curve, lo, hi }
        })
        .collect()
}
