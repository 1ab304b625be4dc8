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
//!   and nuisance together (what an experiment's sd compares with).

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
}

/// What the emulator says at `theta`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtTheta {
    pub mean: f64,
    pub mean_sd: f64,
    pub spread: f64,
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
        let gp = Gp::fit(&x, &y, columns.len(), &FitOptions { seed, ..FitOptions::default() }).map_err(|e| anyhow::anyhow!("the surrogate could not be fitted: {}", e.message))?;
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
        Ok(Emulator { gp, columns, ranges, nuisance: nuisance_points, runs })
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
            .flat_map(|phi| {
                let phi = phi.iter().enumerate().map(|(k, &u)| held.iter().find(|h| h.0 == k).map_or(u, |h| h.1));
                t.iter().copied().chain(phi)
            })
            .collect();
        let post = self.gp.posterior(&points);
        let k = self.nuisance.len() as f64;
        let mean = post.mean.iter().sum::<f64>() / k;
        let cov_sum: f64 = post.cov.iter().sum();
        let spread_var = post.mean.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / k;
        AtTheta { mean, mean_sd: (cov_sum.max(0.0)).sqrt() / k, spread: (self.gp.noise_sd().powi(2) + spread_var).sqrt() }
    }
}

fn scale(v: f64, lo: f64, hi: f64) -> f64 {
    if hi > lo { (v - lo) / (hi - lo) } else { 0.5 }
}

/// The fewest ok runs the emulator is fitted to, for `d` inputs (calibrated and nuisance): a
/// length scale per input, the signal and the noise, with a few runs to spare.
pub fn min_runs(d: usize) -> usize {
    2 * d + 4
}
