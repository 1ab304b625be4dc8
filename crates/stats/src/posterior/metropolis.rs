//! Posterior sampling by adaptive random-walk Metropolis on the unbounded space of the inputs.
//!
//! The posterior of the physical inputs `theta` is `p(theta | data) ∝ L(theta) prod_i p_i(theta_i)`
//! on the box of the priors' ranges. Each input is mapped to the real line by
//! `z_i = logit((theta_i - lo_i) / (hi_i - lo_i))` ([`crate::posterior::transform`]), and the
//! chain walks on
//!
//! `ln pi(z) = ln L(theta(z)) + sum_i [ln p_i(theta_i(z_i)) + ln |d theta_i / d z_i|]`,
//!
//! so no proposal leaves the box and the Jacobian keeps the target the same distribution.
//!
//! Burn-in adapts the proposal in two phases, then freezes it, so the kept draws come from a
//! fixed Metropolis kernel whose stationary distribution is the posterior:
//!
//! 1. the first quarter of the burn-in moves one input at a time, in turn (adaptive
//!    Metropolis-within-Gibbs, Roberts & Rosenthal 2009): `z_i' = z_i + e^(l_i) xi`, with
//!    `l_i += n_i^-0.6 (min(1, pi(z') / pi(z)) - 0.44)` after the `n_i`-th update of input `i`
//!    (a Robbins-Monro recursion towards the one-dimensional optimum 0.44). Each input finds its
//!    own step, however different their scales, and the chain leaves its starting point;
//! 2. the rest moves all inputs at once, `z' = z + lambda L xi`, `xi ~ N(0, I_d)`, the adaptive
//!    Metropolis of Haario, Saksman & Tamminen (2001): the shape `L L^T` starts as
//!    `diag((e^(l_i) / 2.38)^2) 2.38^2 / d` from phase 1 and becomes `(2.38^2 / d) Cov + eps I`,
//!    `Cov` the covariance of the chain's own states of this phase, recomputed every 50 steps
//!    from step 100 on over the most recent half of the phase so far (the transient is
//!    forgotten), and only while that window holds at least `max(5, d + 1)` accepted moves (a
//!    stuck chain says nothing about the posterior's shape); `eps = 1e-10 tr(Cov) / d` keeps it
//!    positive definite; `2.38^2 / d` is the optimal scale for a Gaussian target (Gelman,
//!    Roberts & Gilks 1996). The scale follows
//!    `ln lambda += t^-0.6 (min(1, pi(z') / pi(z)) - a*)` towards `a* = 0.44` for one input and
//!    0.234 for more (Andrieu & Thoms 2008, algorithm 4), correcting `2.38^2 / d` where the
//!    target is not Gaussian; it restarts at 1 when the first covariance is taken.
//!
//! Phase 1 matters when the inputs' posterior scales differ by orders of magnitude (a sd of
//! 1e-3 of its range beside one of 0.1): a joint random walk started from a prior draw then
//! adapts to the sharpest input and barely moves the others, and a covariance taken from that
//! walk can trap a chain in a tail. Each step of either phase costs one likelihood call.
//!
//! Chains run one after the other, each from its own seeded generator
//! (`derive_seed(seed, stream::CHAIN, c)`), starting from prior draws (`stream::START`), so the
//! same inputs and seed give bit-identical draws.
//!
//! A log-likelihood that returns NaN or `+inf` is taken as `-inf` there: the point is rejected
//! (a `+inf` would trap the chain, a NaN would make every comparison false).

use crate::posterior::diagnostics::{Diagnostics, diagnose};
use crate::posterior::error::PosteriorError;
use crate::posterior::prior::Prior;
use crate::posterior::random::{derive_seed, rng, standard_normal, stream, uniform_open};
use crate::posterior::transform::{log_jacobian, to_line, to_range};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// Where the chains start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// Each chain at its own prior draw (redrawn, up to 1000 times, while the log posterior is
    /// not finite).
    Prior,
    /// Each chain at the best (highest log posterior) of its own `n` prior draws: past the worst
    /// of the burn-in, yet still spread over the prior, so R-hat can see a second mode.
    BestOfPrior(usize),
    /// Chain `c` at `points[c % points.len()]`, physical values strictly inside the priors (for
    /// example the previous round's posterior draws).
    At(Vec<Vec<f64>>),
}

/// How to sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SamplerOptions {
    /// Number of chains (at least 1; 2 or more for a meaningful R-hat).
    pub chains: usize,
    /// Adaptation steps per chain, discarded (the first quarter moves one input at a time).
    pub burn_in: usize,
    /// Steps per chain after burn-in, with the proposal frozen.
    pub steps: usize,
    /// Keep every `thin`-th of the `steps` (so `steps / thin` draws per chain, at least 4).
    pub thin: usize,
    /// Where the chains start.
    pub start: Start,
    /// Seed of every random number of the run.
    pub seed: u64,
}

impl Default for SamplerOptions {
    /// 4 chains, 2000 burn-in and 5000 kept steps each, no thinning, each chain from the best of
    /// 20 prior draws, seed 0: 28 084 log-likelihood calls (4 x (20 + 1 + 2000 + 5000)), and
    /// about 2300 effective draws per input on a correlated two-input normal (4000 on one input).
    fn default() -> Self {
        SamplerOptions {
            chains: 4,
            burn_in: 2000,
            steps: 5000,
            thin: 1,
            start: Start::BestOfPrior(20),
            seed: 0,
        }
    }
}

/// Posterior draws of the physical inputs: `chains[c][j * dim + i]` is input `i` of draw `j` of
/// chain `c`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Samples {
    /// Number of inputs.
    pub dim: usize,
    /// One row-major block per chain, all of the same length.
    pub chains: Vec<Vec<f64>>,
}

impl Samples {
    /// Draws per chain.
    pub fn draws_per_chain(&self) -> usize {
        self.chains.first().map_or(0, |c| c.len().checked_div(self.dim).unwrap_or(0))
    }

    /// Draws over all chains.
    pub fn len(&self) -> usize {
        self.chains.len() * self.draws_per_chain()
    }

    /// Whether there is no draw.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Draw `j` of chain `c`.
    pub fn draw(&self, c: usize, j: usize) -> &[f64] {
        &self.chains[c][j * self.dim..(j + 1) * self.dim]
    }

    /// Every draw, chain after chain.
    pub fn pooled(&self) -> impl Iterator<Item = &[f64]> {
        self.chains.iter().flat_map(|c| c.chunks_exact(self.dim))
    }

    /// Input `i` along chain `c`.
    pub fn trace(&self, c: usize, i: usize) -> Vec<f64> {
        self.chains[c].iter().skip(i).step_by(self.dim).copied().collect()
    }

    /// Input `i` over all chains, chain after chain.
    pub fn pooled_input(&self, i: usize) -> Vec<f64> {
        self.pooled().map(|d| d[i]).collect()
    }
}

/// The result of [`sample_posterior`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Posterior {
    /// The kept draws.
    pub samples: Samples,
    /// Accepted fraction of the steps after burn-in, over all chains.
    pub acceptance: f64,
    /// The same per chain.
    pub chain_acceptance: Vec<f64>,
    /// Split R-hat and effective sample size per input.
    pub diagnostics: Diagnostics,
    /// Calls of the log-likelihood (starts, burn-in and steps).
    pub evaluations: usize,
}

/// Steps of the joint phase before the first covariance is taken, and between two.
const ADAPT_START: usize = 100;
const ADAPT_EVERY: usize = 50;
/// Robbins-Monro step `t^-RM_DECAY` of the log scale.
const RM_DECAY: f64 = 0.6;
/// The first step scale, before any adaptation.
const INITIAL_SCALE: f64 = 0.5;
/// Prior draws tried for one start before giving up.
const MAX_START_TRIES: usize = 1000;

/// The log posterior on the line, counting the likelihood's calls.
struct Target<'a, F> {
    priors: &'a [Prior],
    log_likelihood: F,
    calls: Cell<usize>,
}

impl<F: Fn(&[f64]) -> f64> Target<'_, F> {
    /// `ln pi(z)`, writing `theta(z)` into `x`.
    fn at_line(&self, z: &[f64], x: &mut [f64]) -> f64 {
        let mut lp = 0.0;
        for ((p, &zi), xi) in self.priors.iter().zip(z).zip(x.iter_mut()) {
            let (lo, hi) = p.bounds();
            *xi = to_range(lo, hi, zi);
            lp += p.log_density(*xi) + log_jacobian(lo, hi, zi);
        }
        if !lp.is_finite() {
            return f64::NEG_INFINITY;
        }
        lp + self.likelihood(x)
    }

    /// `ln L(theta) + ln p(theta)` at a physical point (the score of a start).
    fn at_range(&self, x: &[f64]) -> f64 {
        let lp: f64 = self.priors.iter().zip(x).map(|(p, &xi)| p.log_density(xi)).sum();
        if !lp.is_finite() {
            return f64::NEG_INFINITY;
        }
        lp + self.likelihood(x)
    }

    fn likelihood(&self, x: &[f64]) -> f64 {
        self.calls.set(self.calls.get() + 1);
        let ll = (self.log_likelihood)(x);
        if ll.is_nan() || ll == f64::INFINITY { f64::NEG_INFINITY } else { ll }
    }
}

fn check(priors: &[Prior], o: &SamplerOptions) -> Result<(), PosteriorError> {
    if priors.is_empty() {
        return Err(PosteriorError::NoInputs);
    }
    for (input, p) in priors.iter().enumerate() {
        p.check().map_err(|reason| PosteriorError::Prior { input, reason })?;
    }
    let option = |name, reason: &str| Err(PosteriorError::Option { name, reason: reason.to_string() });
    if o.chains == 0 {
        return option("chains", "need at least one chain");
    }
    if o.thin == 0 {
        return option("thin", "must be at least 1");
    }
    if o.steps / o.thin < 4 {
        return option("steps", "steps / thin must be at least 4 (split R-hat needs two draws a half)");
    }
    match &o.start {
        Start::BestOfPrior(0) => return option("start", "best_of_prior needs at least one draw"),
        Start::At(points) if points.is_empty() => return option("start", "no starting point given"),
        _ => {}
    }
    Ok(())
}

/// A prior draw strictly inside every range (an inverse CDF may round onto a bound).
fn interior_draw(priors: &[Prior], r: &mut impl rand::Rng) -> Vec<f64> {
    loop {
        let x: Vec<f64> = priors.iter().map(|p| p.sample(r)).collect();
        if x.iter().zip(priors).all(|(&v, p)| {
            let (lo, hi) = p.bounds();
            lo < v && v < hi
        }) {
            return x;
        }
    }
}

/// The physical starting point of chain `c`.
fn start_point<F: Fn(&[f64]) -> f64>(
    target: &Target<'_, F>,
    o: &SamplerOptions,
    c: usize,
) -> Result<Vec<f64>, PosteriorError> {
    let priors = target.priors;
    if let Start::At(points) = &o.start {
        let x = points[c % points.len()].clone();
        if x.len() != priors.len() {
            return Err(PosteriorError::Start {
                chain: c,
                reason: format!("{} values for {} inputs", x.len(), priors.len()),
            });
        }
        for (i, (&v, p)) in x.iter().zip(priors).enumerate() {
            let (lo, hi) = p.bounds();
            if !(lo < v && v < hi) {
                return Err(PosteriorError::Start {
                    chain: c,
                    reason: format!("input {i} = {v} is not strictly inside its prior's range [{lo}, {hi}]"),
                });
            }
        }
        if target.at_range(&x) == f64::NEG_INFINITY {
            return Err(PosteriorError::Start {
                chain: c,
                reason: "the log posterior is not finite there".into(),
            });
        }
        return Ok(x);
    }
    let wanted = match o.start {
        Start::BestOfPrior(n) => n,
        _ => 1,
    };
    let mut r = rng(derive_seed(o.seed, stream::START, c as u64));
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut finite = 0;
    for _ in 0..MAX_START_TRIES.max(wanted) {
        let x = interior_draw(priors, &mut r);
        let lp = target.at_range(&x);
        if lp == f64::NEG_INFINITY {
            continue;
        }
        finite += 1;
        if best.as_ref().is_none_or(|(b, _)| lp > *b) {
            best = Some((lp, x));
        }
        if finite == wanted {
            break;
        }
    }
    best.map(|(_, x)| x).ok_or(PosteriorError::NoFiniteStart { chain: c, tries: MAX_START_TRIES.max(wanted) })
}

/// The covariance of the rows `from..to` of the row-major `history`, scaled by `2.38^2 / d`,
/// with its lower Cholesky factor (row-major); `None` if it is not positive definite.
fn proposal_shape(history: &[f64], d: usize, from: usize, to: usize) -> Option<Vec<f64>> {
    let n = (to - from) as f64;
    let rows = || history[from * d..to * d].chunks_exact(d);
    let mut mean = vec![0.0; d];
    for row in rows() {
        for (m, v) in mean.iter_mut().zip(row) {
            *m += v / n;
        }
    }
    let mut cov = DMatrix::<f64>::zeros(d, d);
    for row in rows() {
        for a in 0..d {
            for b in 0..=a {
                cov[(a, b)] += (row[a] - mean[a]) * (row[b] - mean[b]) / (n - 1.0);
            }
        }
    }
    let scale = 2.38 * 2.38 / d as f64;
    let trace: f64 = (0..d).map(|a| cov[(a, a)]).sum();
    let eps = 1e-10 * trace / d as f64;
    for a in 0..d {
        for b in 0..a {
            cov[(b, a)] = cov[(a, b)];
        }
    }
    let cov = cov * scale + DMatrix::identity(d, d) * (eps * scale);
    let l = cov.cholesky()?.l();
    Some((0..d * d).map(|k| l[(k / d, k % d)]).collect())
}

/// One chain: its kept physical draws and its accepted count after burn-in.
fn run_chain<F: Fn(&[f64]) -> f64>(
    target: &Target<'_, F>,
    start: &[f64],
    o: &SamplerOptions,
    c: usize,
) -> (Vec<f64>, usize) {
    let d = start.len();
    let priors = target.priors;
    let mut r = rng(derive_seed(o.seed, stream::CHAIN, c as u64));
    let mut z: Vec<f64> =
        start.iter().zip(priors).map(|(&x, p)| to_line(p.bounds().0, p.bounds().1, x)).collect();
    let mut x = vec![0.0; d];
    let mut lp = target.at_line(&z, &mut x);
    let mut x_new = vec![0.0; d];
    let mut z_new = z.clone();

    // Phase 1, coordinate by coordinate: each input its own step, adapted towards 0.44.
    let single = o.burn_in / 4;
    let mut log_steps = vec![INITIAL_SCALE.ln(); d];
    let mut updates = vec![0usize; d];
    for t in 0..single {
        let i = t % d;
        updates[i] += 1;
        z_new.copy_from_slice(&z);
        z_new[i] = z[i] + log_steps[i].exp() * standard_normal(&mut r);
        let lp_new = target.at_line(&z_new, &mut x_new);
        let log_ratio = lp_new - lp;
        // lp is finite (a start must be, and only finite proposals are taken), so a rejected
        // region gives log_ratio = -inf, which fails both comparisons.
        if log_ratio >= 0.0 || uniform_open(&mut r).ln() < log_ratio {
            std::mem::swap(&mut z, &mut z_new);
            std::mem::swap(&mut x, &mut x_new);
            lp = lp_new;
        }
        log_steps[i] += (updates[i] as f64).powf(-RM_DECAY) * (log_ratio.min(0.0).exp() - 0.44);
    }

    // Phase 2 and the kept steps, all inputs at once. The shape starts diagonal from phase 1:
    // a one-input step of 2.38 sd_i gives sd_i, and (2.38^2 / d) sd_i^2 is the joint shape.
    let mut chol: Vec<f64> = (0..d * d)
        .map(|k| if k / d == k % d { log_steps[k / d].exp() / (d as f64).sqrt() } else { 0.0 })
        .collect();
    let mut log_scale: f64 = 0.0;
    let mut shaped = false;
    let target_rate = if d == 1 { 0.44 } else { 0.234 };
    let joint = o.burn_in - single;
    let mut history = Vec::with_capacity(joint * d);
    let mut moved = Vec::with_capacity(joint);
    let mut xi = vec![0.0; d];
    let mut kept = Vec::with_capacity(o.steps / o.thin * d);
    let mut accepted = 0;
    for t in 1..=joint + o.steps {
        for v in xi.iter_mut() {
            *v = standard_normal(&mut r);
        }
        let step = log_scale.exp();
        for a in 0..d {
            let lxi: f64 = (0..=a).map(|b| chol[a * d + b] * xi[b]).sum();
            z_new[a] = z[a] + step * lxi;
        }
        let lp_new = target.at_line(&z_new, &mut x_new);
        let log_ratio = lp_new - lp;
        let accept = log_ratio >= 0.0 || uniform_open(&mut r).ln() < log_ratio;
        if accept {
            std::mem::swap(&mut z, &mut z_new);
            std::mem::swap(&mut x, &mut x_new);
            lp = lp_new;
        }
        if t <= joint {
            log_scale += ((single + t) as f64).powf(-RM_DECAY) * (log_ratio.min(0.0).exp() - target_rate);
            history.extend_from_slice(&z);
            moved.push(accept);
            if t >= ADAPT_START && t % ADAPT_EVERY == 0 {
                let from = t / 2;
                let moves = moved[from..t].iter().filter(|&&m| m).count();
                let shape = if moves >= (d + 1).max(5) { proposal_shape(&history, d, from, t) } else { None };
                if let Some(l) = shape {
                    chol = l;
                    if !shaped {
                        log_scale = 0.0;
                        shaped = true;
                    }
                }
            }
        } else {
            if accept {
                accepted += 1;
            }
            if (t - joint).is_multiple_of(o.thin) {
                kept.extend_from_slice(&x);
            }
        }
    }
    (kept, accepted)
}

/// Draws from the posterior `∝ exp(log_likelihood(theta)) prod_i priors[i](theta_i)`.
///
/// `log_likelihood` receives the physical values (one per prior, in order) and returns
/// `ln L(theta)` up to a constant; see [`crate::posterior::likelihood`] for the building blocks.
pub fn sample_posterior<F: Fn(&[f64]) -> f64>(
    priors: &[Prior],
    log_likelihood: F,
    options: &SamplerOptions,
) -> Result<Posterior, PosteriorError> {
    check(priors, options)?;
    let target = Target { priors, log_likelihood, calls: Cell::new(0) };
    let mut chains = Vec::with_capacity(options.chains);
    let mut chain_acceptance = Vec::with_capacity(options.chains);
    let mut accepted_total = 0;
    for c in 0..options.chains {
        let start = start_point(&target, options, c)?;
        let (kept, accepted) = run_chain(&target, &start, options, c);
        chains.push(kept);
        chain_acceptance.push(accepted as f64 / options.steps as f64);
        accepted_total += accepted;
    }
    let samples = Samples { dim: priors.len(), chains };
    let diagnostics = diagnose(&samples);
    Ok(Posterior {
        samples,
        acceptance: accepted_total as f64 / (options.steps * options.chains) as f64,
        chain_acceptance,
        diagnostics,
        evaluations: target.calls.get(),
    })
}
