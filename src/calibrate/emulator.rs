//! The emulator a calibration's posterior is computed on: the surrogate of the target output
//! over the calibrated and the nuisance inputs, fitted to every round's ok runs, and averaged
//! over a fixed sample of the nuisance inputs.
//!
//! A nuisance input named in `[surrogate] as_noise` is not one of the surrogate's inputs: its
//! draws scatter the runs like the placement does, so its effect is in the fitted noise, and
//! `m(theta)` below is already its mean over it. Few runs over many inputs can otherwise be
//! fitted by an input that does nothing, when its draws happen to follow the output.
//!
//! For calibrated values `theta`, with `phi_1..phi_K` a Latin-hypercube sample of the nuisance
//! inputs (drawn once, so every `theta` is judged on the same nuisance):
//! - `m(theta) = (1/K) sum_k f(theta, phi_k)`, the model's mean output over the nuisance (its
//!   mean over placements too: the surrogate's `f` carries no noise);
//! - `s_m(theta)^2 = (1/K^2) 1' Cov[f(theta, phi_.)] 1`, the surrogate's own uncertainty in that
//!   mean, from its joint posterior at the `K` points;
//! - `spread(theta)^2 = noise^2 + Var_k f(theta, phi_k)`: the spread of single runs, placement
//!   and nuisance together (what an experiment's sd compares with);
//! - `s_spread(theta) = (noise / spread) se(noise)`: the emulator's uncertainty in that spread
//!   from its uncertainty in the noise sd alone, by the delta method (`se(noise)` from the
//!   observed information of the fitted noise, [`noise_sd_se`]).

use super::spec::CalibrationSpec;
use crate::results::Results;
use crate::stats::design::latin_hypercube;
use crate::stats::gp::{FitOptions, Gp};
use crate::study::inputs::PhysicalRange;
use crate::study::sampling::Marginal;
use anyhow::{Context, Result};

/// Nuisance points the calibrated inputs are averaged over.
pub const NUISANCE_POINTS: usize = 24;

pub struct Emulator {
    pub gp: Gp,
    /// The surrogate's inputs: the calibrated ones, then the nuisance not read as noise.
    pub columns: Vec<String>,
    /// Each column's unit-cube ends.
    pub ranges: Vec<(f64, f64)>,
    /// `NUISANCE_POINTS` nuisance points in unit-cube coordinates (nuisance columns only).
    nuisance: Vec<Vec<f64>>,
    /// The training runs: (round folder, run_id).
    pub runs: Vec<(String, u64)>,
    /// The standard error of the fitted noise sd ([`noise_sd_se`]).
    pub noise_sd_se: f64,
    /// The `dynamic <= static` rule of the rounds' plans, applied to every point the emulator is
    /// asked about.
    clamps: Vec<Clamp>,
}

/// A contact's dynamic friction angle, a column of the surrogate, clamped to its static angle as
/// the rounds' plans clamp it (`dynamic_exceeds_static = "clamp"`, docs/studies.md): the
/// surrogate was fitted to clamped runs only, so a nuisance point or `theta` with dynamic >
/// static is one the model never runs, and is asked at the clamped point instead.
#[derive(Debug, Clone)]
struct Clamp {
    dynamic: usize,
    limit: Limit,
}

/// Where a clamp's static angle comes from.
#[derive(Debug, Clone)]
enum Limit {
    /// Another column of the surrogate.
    Column(usize),
    /// A drawn nuisance input read as noise: its own Latin-hypercube draw at each nuisance point.
    Drawn(Vec<f64>),
    Fixed(f64),
}

/// What the emulator says at `theta`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtTheta {
    pub mean: f64,
    pub mean_sd: f64,
    pub spread: f64,
    /// The emulator's sd of `spread`.
    pub spread_sd: f64,
}

impl Emulator {
    /// Fits the surrogate to the ok runs of `rounds` (round 0 first).
    pub fn fit(spec: &CalibrationSpec, rounds: &[(String, Results)], seed: u64) -> Result<Emulator> {
        let first = &rounds.first().context("no round has run")?.1;
        let calibrated: Vec<String> = spec.calibrated.iter().map(|c| c.name.clone()).collect();
        let nuisance: Vec<String> = first
            .manifest
            .varied
            .iter()
            .filter(|n| !calibrated.contains(n) && first.manifest.tied_to(n).is_none() && !spec.as_noise.contains(n))
            .cloned()
            .collect();
        let columns: Vec<String> = calibrated.iter().chain(&nuisance).cloned().collect();
        let mut x = Vec::new();
        let mut y = Vec::new();
        let mut runs = Vec::new();
        let mut values: Vec<Vec<f64>> = Vec::new();
        for (folder, r) in rounds {
            let o = r.outputs.iter().position(|n| *n == spec.target.output).with_context(|| format!("{folder} has no output {}", spec.target.output))?;
            let index: Vec<usize> = columns.iter().map(|c| r.inputs.iter().position(|n| n == c).with_context(|| format!("{folder} has no input {c}"))).collect::<Result<_>>()?;
            for p in &r.plan {
                let Some(f) = r.finished.get(&p.run_id).filter(|f| f.ok() && f.outputs[o].is_finite()) else { continue };
                values.push(index.iter().map(|&j| p.values[j]).collect());
                y.push(f.outputs[o]);
                runs.push((folder.clone(), p.run_id));
            }
        }
        if y.len() < min_runs(columns.len()) {
            anyhow::bail!("{} ok runs are too few for a surrogate of {} inputs", y.len(), columns.len());
        }
        let ranges: Vec<(f64, f64)> = columns
            .iter()
            .enumerate()
            .map(|(j, _)| match spec.calibrated.get(j) {
                Some(c) => c.prior.bounds(),
                None => values.iter().map(|v| v[j]).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v))),
            })
            .collect();
        for row in &values {
            x.extend(row.iter().zip(&ranges).map(|(v, (lo, hi))| scale(*v, *lo, *hi)));
        }
        // The kernel and mean by evidence, as a summary's surrogate (docs/statistics.md).
        let gp = crate::stats::gp::select_model(&x, &y, columns.len(), &FitOptions { seed, ..FitOptions::default() })
            .map_err(|e| anyhow::anyhow!("the surrogate could not be fitted: {}", e.message))?
            .chosen;
        let marginals: Vec<Marginal> = nuisance
            .iter()
            .map(|n| {
                let note = first.manifest.input(n).with_context(|| format!("no note of {n}"))?;
                Ok(Marginal::new(&format!("inputs.{n}"), &note.dist, &PhysicalRange::of(n))?)
            })
            .collect::<Result<_>>()?;
        let design = latin_hypercube(NUISANCE_POINTS, nuisance.len(), crate::stats::derive_seed(seed, 1, 0));
        let offset = calibrated.len();
        let nuisance_points = if nuisance.is_empty() {
            vec![Vec::new()]
        } else {
            design.rows().map(|u| u.iter().enumerate().map(|(k, &u)| { let (lo, hi) = ranges[offset + k]; scale(marginals[k].quantile(u), lo, hi) }).collect()).collect()
        };
        let clamps = clamps(spec, first, &columns, crate::stats::derive_seed(seed, 2, 0))?;
        let noise_sd_se = noise_sd_se(&gp);
        Ok(Emulator { gp, columns, ranges, nuisance: nuisance_points, runs, noise_sd_se, clamps })
    }

    pub fn n_calibrated(&self) -> usize {
        self.columns.len() - self.nuisance.first().map_or(0, Vec::len)
    }

    /// The mean over the nuisance, its uncertainty and the spread of single runs at `theta` (the
    /// calibrated inputs' own values).
    pub fn at(&self, theta: &[f64]) -> AtTheta {
        self.at_given(theta, &[])
    }

    /// As [`Emulator::at`] with the nuisance columns of `held` (column index, own value) held at
    /// their values in every nuisance point.
    pub fn at_given(&self, theta: &[f64], held: &[(usize, f64)]) -> AtTheta {
        let t: Vec<f64> = theta.iter().zip(&self.ranges).map(|(v, (lo, hi))| scale(*v, *lo, *hi)).collect();
        let offset = t.len();
        let held: Vec<(usize, f64)> = held.iter().map(|&(j, v)| (j - offset, scale(v, self.ranges[j].0, self.ranges[j].1))).collect();
        let points: Vec<f64> = self
            .nuisance
            .iter()
            .enumerate()
            .flat_map(|(k, phi)| {
                let phi = phi.iter().enumerate().map(|(j, &u)| held.iter().find(|h| h.0 == j).map_or(u, |h| h.1));
                let mut point: Vec<f64> = t.iter().copied().chain(phi).collect();
                self.clamp(&mut point, k);
                point
            })
            .collect();
        let post = self.gp.posterior(&points);
        let k = self.nuisance.len() as f64;
        let mean = post.mean.iter().sum::<f64>() / k;
        let cov_sum: f64 = post.cov.iter().sum();
        let spread_var = post.mean.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / k;
        let noise = self.gp.noise_sd();
        let spread = (noise.powi(2) + spread_var).sqrt();
        AtTheta { mean, mean_sd: (cov_sum.max(0.0)).sqrt() / k, spread, spread_sd: spread_sd(noise, self.noise_sd_se, spread) }
    }
}

/// `d spread / d noise x se(noise)` with `spread = sqrt(noise^2 + v)`: the noise's share of the
/// spread carries its standard error.
pub fn spread_sd(noise: f64, noise_se: f64, spread: f64) -> f64 {
    if spread > 0.0 { noise / spread * noise_se } else { 0.0 }
}

/// The standard error of the GP's noise sd by the delta method, `sd x se(ln sd)`, with
/// `se(ln sd)` read off the Wald interval at one standard error (`Gp::noise_sd_interval` at the
/// level of `z = 1`, whose ends are `sd exp(-/+ se(ln sd))`). A noise held fixed has none; a
/// noise on its lower bound (below what the runs resolve, interval `(0, sd)`) is taken as
/// uncertain by its whole size; an interval that could not be computed gives none (the sd
/// target then treats the noise as known, as before there was this term).
// Read off the interval because `Gp` does not expose the variance of ln(noise sd) itself.
pub fn noise_sd_se(gp: &Gp) -> f64 {
    const ONE_SE: f64 = 0.682_689_492_137_085_9; // 2 Phi(1) - 1
    let sd = gp.noise_sd();
    let (lo, hi) = gp.noise_sd_interval(ONE_SE);
    if !(lo.is_finite() && hi.is_finite()) {
        0.0
    } else if lo <= 0.0 {
        sd
    } else {
        sd * 0.5 * (hi / lo).ln()
    }
}

impl Emulator {
    /// Applies the rounds' `dynamic <= static` rule to `point` (unit-cube coordinates of every
    /// column), the `k`-th nuisance point's.
    fn clamp(&self, point: &mut [f64], k: usize) {
        let own = |j: usize, u: f64| self.ranges[j].0 + u * (self.ranges[j].1 - self.ranges[j].0);
        for c in &self.clamps {
            let limit = match &c.limit {
                Limit::Column(j) => own(*j, point[*j]),
                Limit::Drawn(v) => v[k],
                Limit::Fixed(v) => *v,
            };
            if own(c.dynamic, point[c.dynamic]) > limit {
                let (lo, hi) = self.ranges[c.dynamic];
                point[c.dynamic] = scale(limit, lo, hi);
            }
        }
    }
}

/// The clamps of the surrogate's dynamic friction columns (none under `"resample"`, whose plans
/// redraw rather than clamp). A dynamic angle read as noise needs none: its clamped draws are in
/// the runs' scatter already.
fn clamps(spec: &CalibrationSpec, first: &Results, columns: &[String], seed: u64) -> Result<Vec<Clamp>> {
    if spec.friction_policy.as_deref().is_some_and(|p| p != "clamp") {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    let mut drawn = Vec::new();
    for (dynamic, name) in columns.iter().enumerate() {
        let Some(prefix) = name.strip_suffix("dynamic_friction_deg") else { continue };
        let static_name = format!("{prefix}static_friction_deg");
        if let Some(j) = columns.iter().position(|c| *c == static_name) {
            out.push(Clamp { dynamic, limit: Limit::Column(j) });
            continue;
        }
        let Some(note) = first.manifest.input(&static_name) else { continue };
        if let crate::study::inputs::Dist::Fixed { value } = note.dist {
            out.push(Clamp { dynamic, limit: Limit::Fixed(value) });
        } else if note.dist.is_varied() {
            let marginal = Marginal::new(&format!("inputs.{static_name}"), &note.dist, &PhysicalRange::of(&static_name))?;
            drawn.push((out.len(), marginal));
            out.push(Clamp { dynamic, limit: Limit::Drawn(Vec::new()) });
        }
    }
    // their own Latin hypercube, so the nuisance inputs' points are the same with or without it
    if drawn.is_empty() {
        return Ok(out);
    }
    let design = latin_hypercube(NUISANCE_POINTS, drawn.len(), seed);
    for (k, (c, m)) in drawn.iter().enumerate() {
        out[*c].limit = Limit::Drawn(design.rows().map(|u| m.quantile(u[k])).collect());
    }
    Ok(out)
}

fn scale(v: f64, lo: f64, hi: f64) -> f64 {
    if hi > lo { (v - lo) / (hi - lo) } else { 0.5 }
}

/// The fewest ok runs the emulator is fitted to, for `d` inputs (calibrated and nuisance): a
/// length scale per input, the signal and the noise, with a few runs to spare.
pub fn min_runs(d: usize) -> usize {
    2 * d + 4
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::seed::{rng, standard_normal, uniform_open};

    #[test]
    fn the_noise_sd_standard_error_is_that_of_an_sd_from_n_residuals() {
        // y = 2 x + N(0, 0.5^2) at 200 uniform x: a noise sd estimated from n residuals has a
        // standard error of sd / sqrt(2 n) = 0.025 (the length scale, signal and mean take a few
        // degrees of freedom, under 2 %). The observed information's own error at n = 200 is a
        // few per cent; within 20 %.
        let n = 200;
        let mut r = rng(17);
        let x: Vec<f64> = (0..n).map(|_| uniform_open(&mut r)).collect();
        let y: Vec<f64> = x.iter().map(|x| 2.0 * x + 0.5 * standard_normal(&mut r)).collect();
        let gp = Gp::fit(&x, &y, 1, &FitOptions { seed: 3, ..FitOptions::default() }).unwrap();
        let se = noise_sd_se(&gp);
        let expected = gp.noise_sd() / (2.0 * n as f64).sqrt();
        assert!((se / expected - 1.0).abs() < 0.2, "se {se} against {expected}");
        // The spread's share of it: d sqrt(noise^2 + v) / d noise = noise / spread.
        assert!((spread_sd(0.3, 0.03, 0.5) - 0.018).abs() < 1e-15);
        assert_eq!(spread_sd(0.0, 0.03, 0.0), 0.0);
    }
}
