//! Fitting: the log marginal likelihood, its gradient, and its maximisation from several starts.
//!
//! Parameters are `theta = (ln l_1, .., ln l_d, ln sf2, ln sn2)` on standardised outputs. With
//! `W = K^-1 - alpha alpha^T` the gradient of `-ln p(y)` is `1/2 tr(W dK/dtheta_j)`
//! (Rasmussen & Williams 2006, eq. 5.9; the GLS mean needs no term of its own because `beta`
//! minimises the quadratic form at every `theta`), which here is
//! - `d/d ln l_k   = sf2 sum_{i<j} W_ij g(r_ij) ((x_ik - x_jk) / l_k)^2`,
//! - `d/d ln sf2   = 1/2 (n - r^T alpha - sn2 (tr K^-1 - |alpha|^2))`, `r = y - H beta`,
//! - `d/d ln sn2   = 1/2 sn2 (tr K^-1 - |alpha|^2)`,
//!
//! so one evaluation costs a Cholesky factorisation, one inverse and `O(n^2 d)` more.
//!
//! With [`Likelihood::Restricted`] the objective is
//! `-ln p_R(y) = -ln p(y) + 1/2 ln|H^T K^-1 H| - p/2 ln(2 pi)` (`select` says why) and its
//! gradient is the same with `K^-1` replaced by `P = K^-1 - K^-1 H (H^T K^-1 H)^-1 H^T K^-1` and
//! `n` by `n - p`: `d ln|H^T K^-1 H| = -tr((H^T K^-1 H)^-1 H^T K^-1 dK K^-1 H)` is what turns
//! `K^-1` into `P`, and `tr(P K) = n - p`.
//!
//! Bounds on the unit cube and standardised `y`: `l in [0.1, 100]`, `sf2 in [1e-6, 1e6]`,
//! `sn2 in [1e-8, 2]` (the noise at least `1e-8` of the output variance). The lower length
//! scale is what keeps the noise identifiable: with a few hundred runs in three or more inputs,
//! a process with length scales of a few hundredths is uncorrelated from run to run, i.e. white
//! noise itself, and the likelihood then splits the noise between it and `sn2` almost freely
//! (measured on a plane plus noise sd 0.2 at 300 runs: noise sd 0.155 with `l >= 0.01`, 0.166
//! with `l >= 0.05`, 0.183 with `l >= 0.1`). Structure on a tenth of a planned range is beyond
//! what such designs resolve anyway.
//!
//! Starts: the first `l_k = 0.5 range(x_k)`, `sf2 = 0.9`, `sn2 = 0.1`; the others draw `ln l_k`
//! uniform on `[ln 0.05, ln 2]` (projected onto the bounds), `ln sf2` on `[ln 0.3, ln 3]` and
//! `ln sn2` on `[ln 1e-3, ln 0.5]`. With more than [`FitOptions::start_subset`] runs the starts
//! are run on a seeded subset of that many runs and only the best [`POLISH`] of their optima are
//! refined on all runs: the optimum moves little with more runs, while each evaluation on all
//! of them costs `(n / subset)^3` as much.
//!
//! The noise interval (`Gp::noise_sd_interval`) is a Wald interval on `ln sn2`: its variance is
//! the `ln sn2` entry of the inverse of the observed information (the Hessian of `-ln p(y)` at
//! the optimum, by central differences of the analytic gradient, over the parameters not on a
//! bound), so the other hyperparameters' uncertainty is accounted for to second order: the
//! marginal variance, not the conditional `1 / H_pp`, which ignores that the other parameters
//! move with `sn2` and is too narrow by the factor `H_pp (H^-1)_pp >= 1`, most where a direction
//! that involves the noise is flat. Where the observed information is not positive definite its
//! inverse is no variance at all (and where it is nearly singular, its smallest eigenvalue below
//! [`FLAT`] of its largest, the quadratic approximation fails over the interval's width), and
//! the interval is the profile-likelihood interval
//! (`Gp::noise_sd_profile_interval`) instead, which needs no curvature: it asks how far `sn2` can
//! move before the likelihood, maximised over the others, drops by `chi2_1(level) / 2`.

use super::kernel::{Kernel, Scaled, gram};
use super::model::{Factor, Gp, GpData, GpError, Likelihood, Mean, standardise};
use crate::normal::quantile as normal_quantile;
use super::optim::minimise;
use super::random::{derive, rng, stream, uniform_open};
use nalgebra::{DMatrix, DVector};

/// Length scales on the unit cube (see the module doc for the lower end).
pub const LENGTH_SCALE_BOUNDS: (f64, f64) = (1e-1, 1e2);
/// Signal variance on standardised outputs.
pub const SIGNAL_VARIANCE_BOUNDS: (f64, f64) = (1e-6, 1e6);
/// Noise variance on standardised outputs; the lower end is also the jitter of a noise-free fit.
pub const NOISE_VARIANCE_BOUNDS: (f64, f64) = (1e-8, 2.0);
/// How many optima of the subset starts are refined on all runs.
pub const POLISH: usize = 2;
/// The observed information's smallest eigenvalue over its largest below which the noise
/// interval is the profile-likelihood one rather than the Wald one.
pub const FLAT: f64 = 1e-6;

/// How the noise variance is treated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Noise {
    /// Estimated with the other hyperparameters.
    #[default]
    Estimate,
    /// Held at this standard deviation in units of `y` (floored at the jitter
    /// `sqrt(1e-8) sd(y)`; `0` interpolates).
    Fixed(f64),
}

/// How to fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Kernel family. Default Matérn 5/2.
    pub kernel: Kernel,
    /// Mean function. Default constant.
    pub mean: Mean,
    /// Noise treatment. Default estimated.
    pub noise: Noise,
    /// Optimiser starts, the first the data-based guess. Default 8.
    pub starts: usize,
    /// BFGS iterations per start. Default 200.
    pub max_iter: usize,
    /// Above this many runs the starts run on a subset of this size. Default 250.
    pub start_subset: usize,
    /// Seed of the random starts and of the subset.
    pub seed: u64,
    /// The likelihood maximised. Default [`Likelihood::Profile`].
    pub likelihood: Likelihood,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            kernel: Kernel::Matern52,
            mean: Mean::Constant,
            noise: Noise::Estimate,
            starts: 8,
            max_iter: 200,
            start_subset: 250,
            seed: 0,
            likelihood: Likelihood::Profile,
        }
    }
}

/// The likelihood of one data set (standardised outputs) as a function of `theta`.
pub(crate) struct Problem<'a> {
    pub kernel: Kernel,
    pub x: &'a [f64],
    pub d: usize,
    pub y: DVector<f64>,
    pub h: DMatrix<f64>,
    pub likelihood: Likelihood,
}

/// One evaluation: the factorisation and the gradient of `-ln p(y)`.
pub(crate) struct Evaluation {
    pub factor: Factor,
    pub gradient: Vec<f64>,
}

impl Problem<'_> {
    pub fn new(kernel: Kernel, mean: Mean, likelihood: Likelihood, x: &[f64], d: usize, y: DVector<f64>) -> Problem<'_> {
        let h = mean.basis(x, d);
        Problem { kernel, x, d, y, h, likelihood }
    }

    /// Factorises at `theta` and, when `with_gradient`, differentiates; `None` where `K` is not
    /// numerically positive definite.
    pub fn evaluate(&self, theta: &[f64], with_gradient: bool) -> Option<Evaluation> {
        let d = self.d;
        let inv_ls: Vec<f64> = theta[..d].iter().map(|t| libm::exp(-t)).collect();
        let (sf2, sn2) = (libm::exp(theta[d]), libm::exp(theta[d + 1]));
        let scaled = Scaled::new(self.x, &inv_ls);
        let (corr, factor_g) = gram(self.kernel, &scaled, with_gradient);
        let f = Factor::new(scaled, &corr, self.h.clone(), &self.y, inv_ls, sf2, sn2)?;
        let gradient = match factor_g {
            Some(g) => self.gradient(&f, &g),
            None => vec![],
        };
        Some(Evaluation { factor: f, gradient })
    }

    fn gradient(&self, f: &Factor, g: &DMatrix<f64>) -> Vec<f64> {
        let (d, n) = (self.d, self.y.len());
        let a = &f.alpha;
        let mut out = vec![0.0; d + 2];
        let mut w = vec![0.0; n];
        // the restricted likelihood's gradient is the profile one's with K^-1 replaced by
        // P = K^-1 - K^-1 H (H^T K^-1 H)^-1 H^T K^-1 (alpha = P y in both; tr(P K) = n - p)
        let projected;
        let (base, dof) = match self.likelihood {
            Likelihood::Profile => (&f.kinv, n as f64),
            Likelihood::Restricted => {
                projected = &f.kinv - &f.kinv_h * &f.cov_beta * f.kinv_h.transpose();
                (&projected, (n - f.h.ncols()) as f64)
            }
        };
        for j in 0..n {
            let kinv_col = base.column(j);
            let g_col = g.column(j);
            for i in j + 1..n {
                w[i] = (kinv_col[i] - a[i] * a[j]) * g_col[i];
            }
            for (k, o) in out.iter_mut().enumerate().take(d) {
                let c = f.scaled.coord(k);
                let b = c[j];
                let mut acc = 0.0;
                for i in j + 1..n {
                    let t = c[i] - b;
                    acc += w[i] * t * t;
                }
                *o += acc;
            }
        }
        for o in &mut out[..d] {
            *o *= f.sf2;
        }
        let trace = base.trace();
        let aa = a.dot(a);
        let ra = (&self.y - &self.h * &f.beta).dot(a);
        out[d] = 0.5 * (dof - ra - f.sn2 * (trace - aa));
        out[d + 1] = 0.5 * f.sn2 * (trace - aa);
        out
    }

    /// `-ln p(y)` and its gradient, for the optimiser.
    pub fn objective(&self, theta: &[f64]) -> Option<(f64, Vec<f64>)> {
        self.evaluate(theta, true).map(|e| (e.factor.nll_of(self.likelihood), e.gradient))
    }
}

/// Lower and upper bounds of `theta`; a fixed noise gets equal bounds.
pub(crate) fn bounds(d: usize, fixed_sn2: Option<f64>) -> (Vec<f64>, Vec<f64>) {
    let ln = libm::log;
    let mut lower = vec![ln(LENGTH_SCALE_BOUNDS.0); d];
    let mut upper = vec![ln(LENGTH_SCALE_BOUNDS.1); d];
    lower.push(ln(SIGNAL_VARIANCE_BOUNDS.0));
    upper.push(ln(SIGNAL_VARIANCE_BOUNDS.1));
    match fixed_sn2 {
        Some(v) => {
            lower.push(ln(v));
            upper.push(ln(v));
        }
        None => {
            lower.push(ln(NOISE_VARIANCE_BOUNDS.0));
            upper.push(ln(NOISE_VARIANCE_BOUNDS.1));
        }
    }
    (lower, upper)
}

impl Gp {
    /// Fits a surrogate to the runs `x` (row-major `n x d`, scaled to the unit cube) and `y`.
    pub fn fit(x: &[f64], y: &[f64], d: usize, opts: &FitOptions) -> Result<Gp, GpError> {
        let n = y.len();
        if d == 0 || x.len() != n * d {
            return Err(GpError::new(format!("x has {} values, not {n} runs x d = {d}", x.len())));
        }
        let p = opts.mean.coefficients(d);
        if n < p + 2 {
            return Err(GpError::new(format!("{n} runs are too few for {p} mean coefficients")));
        }
        if !x.iter().chain(y).all(|v| v.is_finite()) {
            return Err(GpError::new("x and y must be finite"));
        }
        let y_mean = y.iter().sum::<f64>() / n as f64;
        let y_sd = (y.iter().map(|v| (v - y_mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        if y_sd.is_nan() || y_sd <= 0.0 {
            return Err(GpError::new("y is constant: nothing to fit"));
        }
        let fixed_sn2 = match opts.noise {
            Noise::Estimate => None,
            Noise::Fixed(sd) => Some((sd / y_sd).powi(2).max(NOISE_VARIANCE_BOUNDS.0)),
        };
        let ystd = standardise(y, y_mean, y_sd);
        let starts = start_points(x, d, fixed_sn2, opts);
        let theta = optimise(x, d, &ystd, &starts, fixed_sn2, opts)
            .ok_or_else(|| GpError::new("the likelihood is undefined at every start"))?;
        let mut data = data_from_theta(x, y, d, opts.kernel, opts.mean, &theta, fixed_sn2.is_none(), y_mean, y_sd);
        data.likelihood = opts.likelihood;
        Gp::from_data(data)
    }

    /// The hyperparameters as `theta` (standardised, log scale).
    pub(crate) fn theta(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self.data.length_scales.iter().map(|l| libm::log(*l)).collect();
        t.push(libm::log(self.f.sf2));
        t.push(libm::log(self.f.sn2));
        t
    }

    /// The likelihood of this model's runs, as a function of `theta`.
    pub(crate) fn problem(&self) -> Problem<'_> {
        Problem::new(self.data.kernel, self.data.mean, self.data.likelihood, &self.data.x, self.data.dim, self.ystd.clone())
    }

    /// The observed information: the Hessian of `-ln p(y)` in `theta` over the parameters not
    /// within `1e-3` of a bound (their indices in `free`), by central differences (step `1e-4`)
    /// of the analytic gradient. Costs `2 |free|` likelihood gradients. `None` where the
    /// likelihood is undefined at a step.
    pub(crate) fn observed_information(&self) -> Option<(Vec<usize>, DMatrix<f64>)> {
        let problem = self.problem();
        let theta = self.theta();
        let (lower, upper) = bounds(self.dim(), (!self.data.noise_estimated).then_some(self.f.sn2));
        let free: Vec<usize> = (0..theta.len())
            .filter(|&i| theta[i] > lower[i] + 1e-3 && theta[i] < upper[i] - 1e-3)
            .collect();
        let step = 1e-4;
        let mut hess = DMatrix::zeros(free.len(), free.len());
        for (c, &j) in free.iter().enumerate() {
            let grad_at = |delta: f64| {
                let mut t = theta.clone();
                t[j] += delta;
                problem.objective(&t).map(|(_, g)| g)
            };
            let (gp, gm) = (grad_at(step)?, grad_at(-step)?);
            for (r, &i) in free.iter().enumerate() {
                hess[(r, c)] = (gp[i] - gm[i]) / (2.0 * step);
            }
        }
        Some((free, (&hess + hess.transpose()) * 0.5))
    }

    /// A Wald interval at `level` (e.g. 0.95) for the noise standard deviation, in units of `y`:
    /// `exp((ln sn2 -/+ z se) / 2)` with `se^2` the `ln sn2` entry of the inverse observed
    /// information (see the module doc). Costs `2 (d + 2)` likelihood gradients. Where the
    /// observed information is not positive definite (a direction along which the likelihood is
    /// flat or curves the wrong way, so the inverse has no meaningful `ln sn2` entry) it is the
    /// profile-likelihood interval [`Gp::noise_sd_profile_interval`] instead. A fixed noise gives
    /// a zero-width interval; a noise on its lower bound gives `(0, noise_sd)`.
    pub fn noise_sd_interval(&self, level: f64) -> (f64, f64) {
        let sd = self.data.noise_sd;
        if !self.data.noise_estimated {
            return (sd, sd);
        }
        let noise = self.dim() + 1;
        let Some((free, hess)) = self.observed_information() else {
            return (f64::NAN, f64::NAN);
        };
        let Some(pos) = free.iter().position(|&i| i == noise) else {
            return (0.0, sd);
        };
        // a direction whose curvature is below FLAT of the largest is flat for a Wald interval:
        // the quadratic approximation it rests on does not hold over the interval's width
        let eig = hess.clone().symmetric_eigen().eigenvalues;
        let (small, large) = (eig.min(), eig.max());
        let var = (small > FLAT * large).then(|| hess.clone().cholesky().map(|c| c.inverse()[(pos, pos)])).flatten();
        let Some(var) = var.filter(|v| v.is_finite() && *v > 0.0) else {
            return self.noise_sd_profile_interval(level);
        };
        let z = normal_quantile(0.5 + 0.5 * level);
        let (t, se) = (self.theta()[noise], var.sqrt());
        let scale = self.data.y_sd;
        (scale * libm::exp(0.5 * (t - z * se)), scale * libm::exp(0.5 * (t + z * se)))
    }

    /// The profile-likelihood interval at `level` for the noise standard deviation, in units of
    /// `y`: the noise variances `sn2` whose profile `max_{other} ln p(y | sn2, other)` is within
    /// `chi2_1(level) / 2` of the maximum (the likelihood-ratio test inverted; Pawitan 2001,
    /// ch. 3.4). Each end is found by bracketing and bisection on `ln sn2` to `1e-3`, each step
    /// a BFGS over the other hyperparameters from the last profile point; an end the bound
    /// `NOISE_VARIANCE_BOUNDS` stops is that bound (`0` below). Costs some 30 optimisations:
    /// the Wald interval is the cheap one, this is the one that holds along flat directions.
    pub fn noise_sd_profile_interval(&self, level: f64) -> (f64, f64) {
        let sd = self.data.noise_sd;
        if !self.data.noise_estimated {
            return (sd, sd);
        }
        let d = self.dim();
        let noise = d + 1;
        let problem = self.problem();
        let theta = self.theta();
        let best = self.f.nll_of(self.data.likelihood);
        let z = normal_quantile(0.5 + 0.5 * level);
        let crit = 0.5 * z * z;
        let (lo_bound, hi_bound) = (libm::log(NOISE_VARIANCE_BOUNDS.0), libm::log(NOISE_VARIANCE_BOUNDS.1));
        // the profile's excess over the maximum less the critical value, and its optimum
        let excess = |t: f64, start: &[f64]| -> Option<(f64, Vec<f64>)> {
            let (lower, upper) = bounds(d, Some(libm::exp(t)));
            let mut t0 = start.to_vec();
            t0[noise] = t;
            let m = minimise(|th| problem.objective(th), &t0, &lower, &upper, 200, None)?;
            Some(((m.f - best).max(0.0) - crit, m.x))
        };
        let t_hat = theta[noise];
        let end = |dir: f64, bound: f64| -> f64 {
            let mut inside = (t_hat, theta.clone());
            let mut step = 0.25;
            // bracket: walk out, doubling, until the profile drops by more than crit
            let outside = loop {
                let t = t_hat + dir * step;
                if dir * (t - bound) >= 0.0 {
                    match excess(bound, &inside.1) {
                        Some((e, _)) if e > 0.0 => break bound,
                        Some(_) => return bound,
                        None => return f64::NAN,
                    }
                }
                match excess(t, &inside.1) {
                    Some((e, x)) if e <= 0.0 => inside = (t, x),
                    Some(_) => break t,
                    None => return f64::NAN,
                }
                step *= 2.0;
            };
            let (mut a, mut b) = (inside.0, outside);
            while (b - a).abs() > 1e-3 {
                let mid = 0.5 * (a + b);
                match excess(mid, &inside.1) {
                    Some((e, x)) if e <= 0.0 => {
                        a = mid;
                        inside.1 = x;
                    }
                    Some(_) => b = mid,
                    None => return f64::NAN,
                }
            }
            0.5 * (a + b)
        };
        let (lo, hi) = (end(-1.0, lo_bound), end(1.0, hi_bound));
        let scale = self.data.y_sd;
        let lo = if lo <= lo_bound { 0.0 } else { scale * libm::exp(0.5 * lo) };
        (lo, scale * libm::exp(0.5 * hi))
    }
}

/// The stored form for `theta` fitted to `(x, y)`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn data_from_theta(
    x: &[f64],
    y: &[f64],
    d: usize,
    kernel: Kernel,
    mean: Mean,
    theta: &[f64],
    noise_estimated: bool,
    y_mean: f64,
    y_sd: f64,
) -> GpData {
    GpData {
        dim: d,
        x: x.to_vec(),
        y: y.to_vec(),
        kernel,
        mean,
        length_scales: theta[..d].iter().map(|t| libm::exp(*t)).collect(),
        signal_sd: y_sd * libm::exp(0.5 * theta[d]),
        noise_sd: y_sd * libm::exp(0.5 * theta[d + 1]),
        noise_estimated,
        likelihood: Likelihood::Profile,
        y_mean,
        y_sd,
    }
}

fn start_points(x: &[f64], d: usize, fixed_sn2: Option<f64>, opts: &FitOptions) -> Vec<Vec<f64>> {
    let ln = libm::log;
    let n = x.len() / d;
    let sn2 = |guess: f64| ln(fixed_sn2.unwrap_or(guess));
    let mut first: Vec<f64> = (0..d)
        .map(|k| {
            let col = (0..n).map(|i| x[i * d + k]);
            let range = col.clone().fold(f64::NEG_INFINITY, f64::max) - col.fold(f64::INFINITY, f64::min);
            ln(if range > 0.0 { 0.5 * range } else { 0.5 })
        })
        .collect();
    first.extend([ln(0.9), sn2(0.1)]);
    let mut out = vec![first];
    let mut r = rng(derive(opts.seed, stream::STARTS, 0));
    let mut between = |a: f64, b: f64| ln(a) + (ln(b) - ln(a)) * uniform_open(&mut r);
    for _ in 1..opts.starts.max(1) {
        let mut t: Vec<f64> = (0..d).map(|_| between(0.05, 2.0)).collect();
        t.push(between(0.3, 3.0));
        let noise = between(1e-3, 0.5);
        t.push(fixed_sn2.map_or(noise, ln));
        out.push(t);
    }
    out
}

/// The best optimum over `starts` (subset starts then polishing when there are many runs).
fn optimise(
    x: &[f64],
    d: usize,
    y: &DVector<f64>,
    starts: &[Vec<f64>],
    fixed_sn2: Option<f64>,
    opts: &FitOptions,
) -> Option<Vec<f64>> {
    let n = y.len();
    let (kernel, mean, likelihood) = (opts.kernel, opts.mean, opts.likelihood);
    let (lower, upper) = bounds(d, fixed_sn2);
    let full = Problem::new(kernel, mean, likelihood, x, d, y.clone());
    let run = |problem: &Problem, t0: &[f64]| minimise(|t| problem.objective(t), t0, &lower, &upper, opts.max_iter, None);
    let best_of = |mut found: Vec<(f64, Vec<f64>)>| {
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        found
    };
    if n <= opts.start_subset.max(2 * d + 2) {
        let found: Vec<_> = starts.iter().filter_map(|t0| run(&full, t0)).map(|m| (m.f, m.x)).collect();
        return best_of(found).into_iter().next().map(|(_, t)| t);
    }
    let subset = seeded_subset(n, opts.start_subset, derive(opts.seed, stream::SUBSET, 0));
    let xs: Vec<f64> = subset.iter().flat_map(|&i| x[i * d..(i + 1) * d].iter().copied()).collect();
    let ys = DVector::from_iterator(subset.len(), subset.iter().map(|&i| y[i]));
    let small = Problem::new(kernel, mean, likelihood, &xs, d, ys);
    let found: Vec<_> = starts.iter().filter_map(|t0| run(&small, t0)).map(|m| (m.f, m.x)).collect();
    let polished: Vec<_> = best_of(found)
        .into_iter()
        .take(POLISH)
        .filter_map(|(_, t0)| run(&full, &t0))
        .map(|m| (m.f, m.x))
        .collect();
    best_of(polished).into_iter().next().map(|(_, t)| t)
}

/// `k` of `0..n` without replacement (partial Fisher-Yates), in increasing order.
fn seeded_subset(n: usize, k: usize, seed: u64) -> Vec<usize> {
    let mut r = rng(seed);
    let mut idx: Vec<usize> = (0..n).collect();
    for i in 0..k {
        let j = i + super::random::below(&mut r, (n - i) as u64) as usize;
        idx.swap(i, j);
    }
    let mut out = idx[..k].to_vec();
    out.sort_unstable();
    out
}

impl Gp {
    /// The gradient of [`Gp::log_marginal_likelihood`] in
    /// `(ln l_1, .., ln l_d, ln signal_sd^2, ln noise_sd^2)`, analytic (module doc).
    pub fn log_marginal_likelihood_gradient(&self) -> Vec<f64> {
        self.gradient_of(Likelihood::Profile)
    }

    /// The gradient of [`Gp::log_restricted_likelihood`] in the same parameters, analytic.
    pub fn log_restricted_likelihood_gradient(&self) -> Vec<f64> {
        self.gradient_of(Likelihood::Restricted)
    }

    fn gradient_of(&self, likelihood: Likelihood) -> Vec<f64> {
        let mut problem = self.problem();
        problem.likelihood = likelihood;
        let e = problem.evaluate(&self.theta(), true).expect("a built model factorises");
        e.gradient.iter().map(|g| -g).collect()
    }
}
