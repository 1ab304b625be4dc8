//! The surrogate section of a summary: for each analysed output, a Gaussian-process emulator with
//! a noise term ([`crate::stats::gp`]) fitted to the output's ok runs, its leave-one-out check,
//! the Sobol indices of its mean function with intervals that carry the emulator's own
//! uncertainty, the noise share (the part of the output's variance no input explains), the
//! main effects `E[y | x_i]`, and, for the validated output, whether and where it reaches the
//! experiment's and the study's mean (`gp::reach`).
//!
//! Inputs are scaled to the unit cube by their planned ranges (the manifest's `planned_min` and
//! `planned_max`); the indices are taken over each input's planned distribution (its inverse CDF,
//! then the same scaling), so a truncated normal input is weighted as it was sampled.

pub mod report;

use super::Options;
use super::selection::Selection;
use crate::results::Results;
use crate::stats::gp::{self, FitOptions, Gp, GpData, Kernel, Loo, MainEffect, MainEffectOptions, Reach, ReachOptions, SobolGp, SobolOptions};
use crate::study::validation::ValidationSpec;
use crate::stats::{Estimate, derive_seed};
use crate::study::inputs::PhysicalRange;
use crate::study::file::FrictionPolicy;
use crate::study::inputs::Dist;
use crate::study::sampling::Marginal;
use serde::{Deserialize, Serialize};

/// Runs per varied input from which a summary fits the surrogate unasked (a rule of thumb for a
/// GP's length scales; `--surrogate` fits one from fewer).
pub const RUNS_PER_INPUT: usize = 10;

/// The fewest runs a surrogate is fitted to even on request: below this its noise and length
/// scales cannot be told apart.
const MIN_RUNS: usize = 8;

/// The most runs a summary fits a surrogate to unasked: a fit costs `O(n^3)` per likelihood
/// evaluation (1000 runs of six inputs take about half a minute, docs/statistics.md), and a
/// design that large has its own estimators (Saltelli's, the regression table).
pub const MAX_AUTO_RUNS: usize = 1000;

/// The most runs a surrogate is fitted to on request (`--surrogate`): eight times the cost of
/// [`MAX_AUTO_RUNS`] and a 32 MB covariance matrix.
pub const MAX_RUNS: usize = 2000;

/// When the summary fits surrogates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// When the runs used number at least [`RUNS_PER_INPUT`] per varied input.
    #[default]
    Auto,
    /// Whenever there are at least a handful of runs (`--surrogate`).
    Always,
    /// Never (`--no-surrogate`).
    Never,
}

/// One output's fitted surrogate and what the summary reports of it.
#[derive(Debug, Clone)]
pub struct Surrogate {
    pub output: String,
    pub model: Saved,
    pub gp: Gp,
    /// The training runs' observed values, in `model.run_ids` order.
    pub y: Vec<f64>,
    pub noise_sd: Estimate,
    pub loo: Loo,
    pub sobol: SobolGp,
    pub main_effects: Vec<MainEffect>,
    /// For the validated output: each reference value (what it is, e.g. `experiment
    /// (table2.experiment)`) and whether and where the emulator reaches it.
    pub reach: Vec<(String, Reach)>,
    /// Every kernel and mean candidate with its evidence, and the winner's margins.
    pub choice: Choice,
}

/// How the surrogate's kernel and mean were chosen ([`gp::select`]): the kernel by restricted
/// likelihood within each mean, the mean by leave-one-out log predictive density.
#[derive(Debug, Clone)]
pub struct Choice {
    pub candidates: Vec<gp::select::Candidate>,
    pub kernel_margin: f64,
    pub mean_margin: f64,
}

impl Surrogate {
    pub fn kernel_name(&self) -> &'static str {
        kernel_name(self.gp.data().kernel)
    }

    pub fn mean_name(&self) -> &'static str {
        mean_name(self.gp.data().mean)
    }

    /// Unit-cube coordinate `u` of input `i` in the input's own units.
    pub fn unscale(&self, i: usize, u: f64) -> f64 {
        let (lo, hi) = self.model.ranges[i];
        lo + u * (hi - lo)
    }

    /// A main effect's grid in the input's own units.
    pub fn grid(&self, i: usize) -> Vec<f64> {
        self.main_effects[i].x.iter().map(|&u| self.unscale(i, u)).collect()
    }
}

pub fn mean_name(m: gp::Mean) -> &'static str {
    match m {
        gp::Mean::Constant => "constant",
        gp::Mean::Linear => "linear",
    }
}

pub fn kernel_name(k: Kernel) -> &'static str {
    match k {
        Kernel::Matern52 => "matern52",
        Kernel::SquaredExponential => "squared_exponential",
    }
}

/// What `summary/surrogate-<output>.json` holds: the emulator and everything needed to use it
/// on values in the inputs' own units (`uq predict`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Saved {
    pub output: String,
    /// The study it was fitted on.
    pub study: String,
    /// The varied inputs, in the emulator's column order.
    pub inputs: Vec<String>,
    /// Each input's planned `(min, max)`: the unit cube's ends.
    pub ranges: Vec<(f64, f64)>,
    /// The training runs' `run_id`s, in the emulator's row order.
    pub run_ids: Vec<u64>,
    pub gp: GpData,
}

impl Saved {
    /// The unit-cube coordinates of `values` (the inputs' own units, in `inputs` order).
    pub fn scale(&self, values: &[f64]) -> Vec<f64> {
        values.iter().zip(&self.ranges).map(|(v, (lo, hi))| (v - lo) / (hi - lo)).collect()
    }
}

/// Fits the surrogate of every analysed output the runs allow; what it skips, and why, goes to
/// `notes`.
/// The reference values the validated output's emulator is asked to reach: the experiment's mean
/// and the study's own simulation mean.
fn targets(spec: &ValidationSpec) -> Vec<(String, f64)> {
    let mut out = vec![(format!("experiment ({})", spec.experiment.source), spec.experiment.mean)];
    if let Some(sim) = &spec.simulation {
        out.push((format!("study simulation ({})", sim.source), sim.mean));
    }
    out
}

#[allow(clippy::too_many_arguments)]
pub fn fit(
    results: &Results,
    selection: &Selection,
    outputs: &[String],
    inputs: &[String],
    spec: Option<&ValidationSpec>,
    options: &Options,
    seed: u64,
    notes: &mut Vec<String>,
) -> Vec<Surrogate> {
    if options.surrogate == Mode::Never || inputs.is_empty() {
        return Vec::new();
    }
    let marginals = match input_marginals(results, inputs) {
        Ok(m) => m,
        Err(why) => {
            notes.push(format!("no surrogate: {why}"));
            return Vec::new();
        }
    };
    let mut out = Vec::new();
    for (k, name) in outputs.iter().enumerate() {
        let Some(o) = results.outputs.iter().position(|x| x == name) else { continue };
        let rows: Vec<usize> = selection
            .rows
            .iter()
            .copied()
            .filter(|&i| results.finished.get(&results.plan[i].run_id).is_some_and(|r| r.ok() && r.outputs[o].is_finite()))
            .collect();
        let d = inputs.len();
        let needed = if options.surrogate == Mode::Always { MIN_RUNS } else { (RUNS_PER_INPUT * d).max(MIN_RUNS) };
        let most = if options.surrogate == Mode::Always { MAX_RUNS } else { MAX_AUTO_RUNS };
        if rows.len() > most {
            let hint = if options.surrogate == Mode::Always { "" } else { "; `--surrogate` fits one from up to 2000" };
            notes.push(format!("`{name}`: no surrogate from {} runs (above {most}: a Gaussian process costs n^3{hint})", rows.len()));
            continue;
        }
        if rows.len() < needed {
            if options.surrogate == Mode::Always || rows.len() >= MIN_RUNS {
                notes.push(format!("`{name}`: no surrogate from {} runs for {d} inputs (it needs {needed}; `--surrogate` fits one from {MIN_RUNS})", rows.len()));
            }
            continue;
        }
        let columns: Vec<usize> = inputs.iter().map(|n| results.inputs.iter().position(|x| x == n).expect("varied inputs are inputs")).collect();
        let ranges: Vec<(f64, f64)> = marginals.iter().map(|m| m.range).collect();
        let x: Vec<f64> = rows
            .iter()
            .flat_map(|&i| columns.iter().zip(&ranges).map(move |(&j, &(lo, hi))| (results.plan[i].values[j] - lo) / (hi - lo)))
            .collect();
        let y: Vec<f64> = rows.iter().map(|&i| results.finished[&results.plan[i].run_id].outputs[o]).collect();
        let seed = derive_seed(seed, super::SURROGATE_STREAM, k as u64);
        let fit_options = FitOptions { seed, ..FitOptions::default() };
        let (gp, choice) = match gp::select::select_model(&x, &y, d, &fit_options) {
            Ok(s) => (s.chosen, Choice { candidates: s.candidates, kernel_margin: s.kernel_margin, mean_margin: s.mean_margin }),
            Err(e) => {
                notes.push(format!("`{name}`: the surrogate could not be fitted: {}", e.message));
                continue;
            }
        };
        let scaled: Vec<Box<dyn Fn(f64) -> f64>> = marginals.iter().map(|m| m.scaled()).collect();
        let laws: Vec<gp::Marginal> = scaled.iter().map(|f| f.as_ref() as gp::Marginal).collect();
        let clamp = Clamp::of_plan(results, inputs, &ranges);
        let clamp_fn = |x: &mut [f64]| clamp.apply(x);
        let point_map = gp::PointMap((!clamp.pairs.is_empty()).then_some(&clamp_fn as &(dyn Fn(&mut [f64]) + Sync)));
        let sobol = gp::sobol(&gp, &laws, &SobolOptions { level: options.confidence, seed: derive_seed(seed, 1, 0), point_map, ..SobolOptions::default() });
        let main_effects = gp::main_effects(&gp, &laws, &MainEffectOptions { level: options.confidence, seed: derive_seed(seed, 2, 0), point_map, ..MainEffectOptions::default() });
        let reach = match spec.filter(|v| &v.output == name) {
            Some(v) => {
                let targets = targets(v);
                let values: Vec<f64> = targets.iter().map(|t| t.1).collect();
                // Within the planned support, not the runs' min/max the unit cube spans.
                let found = gp::reach_in(&gp, &laws, &reach_box(&marginals), &values, &ReachOptions { level: options.confidence, seed: derive_seed(seed, 3, 0), point_map, ..ReachOptions::default() });
                targets.into_iter().map(|t| t.0).zip(found).collect()
            }
            None => Vec::new(),
        };
        let (lo, hi) = gp.noise_sd_interval(options.confidence);
        let noise_sd = Estimate { value: gp.noise_sd(), lo, hi };
        let loo = gp.loo();
        let model = Saved {
            output: name.clone(),
            study: results.name().to_string(),
            inputs: inputs.to_vec(),
            ranges,
            run_ids: rows.iter().map(|&i| results.plan[i].run_id).collect(),
            gp: gp.data().clone(),
        };
        out.push(Surrogate { output: name.clone(), model, gp, y, noise_sd, loo, sobol, main_effects, reach, choice });
    }
    out
}

/// The plan's `dynamic <= static` clamp (`dynamic_exceeds_static = "clamp"`) in the surrogate's
/// unit-cube coordinates. The surrogate was fitted to clamped runs, so its indices, main effects
/// and reach are taken over clamped points too: a point with dynamic > static is one the plan
/// never runs.
struct Clamp {
    /// `(dynamic column, where its static angle comes from, the dynamic column's range)`.
    pairs: Vec<(usize, Limit, (f64, f64))>,
}

/// A clamp's static angle: another column of the surrogate (with its range), or a fixed input.
enum Limit {
    Column(usize, (f64, f64)),
    Fixed(f64),
}

impl Clamp {
    fn of_plan(results: &Results, inputs: &[String], ranges: &[(f64, f64)]) -> Clamp {
        let column = |name: &str| inputs.iter().position(|n| n == name);
        let pairs = results
            .manifest
            .friction
            .iter()
            .filter(|f| f.policy == FrictionPolicy::Clamp)
            .filter_map(|f| {
                let dynamic = column(&format!("{}.dynamic_friction_deg", f.contact))?;
                let static_name = format!("{}.static_friction_deg", f.contact);
                let limit = match column(&static_name) {
                    Some(j) => Limit::Column(j, ranges[j]),
                    None => match results.manifest.input(&static_name)?.dist {
                        Dist::Fixed { value } => Limit::Fixed(value),
                        _ => return None,
                    },
                };
                Some((dynamic, limit, ranges[dynamic]))
            })
            .collect();
        Clamp { pairs }
    }

    fn apply(&self, x: &mut [f64]) {
        for (dynamic, limit, (lo, hi)) in &self.pairs {
            let limit_deg = match *limit {
                Limit::Column(j, (a, b)) => a + x[j] * (b - a),
                Limit::Fixed(v) => v,
            };
            if hi > lo {
                x[*dynamic] = x[*dynamic].min((limit_deg - lo) / (hi - lo));
            }
        }
    }
}

/// The box, in the surrogate's unit-cube coordinates, where `gp::reach` may look for the
/// targets: each input's planned support (its distribution's bounds), not the runs' min/max the
/// cube spans. An unbounded end is taken at the law's 0.1 % (99.9 %) quantile, or the runs' own
/// end if that is further: a normal input has no bound, and the surrogate nothing to say far
/// beyond its runs.
pub fn reach_box(laws: &[InputLaw]) -> Vec<(f64, f64)> {
    laws.iter()
        .map(|l| {
            let (lo, hi) = l.range;
            let (a, b) = l.marginal.support();
            let a = if a.is_finite() { a } else { l.marginal.quantile(1e-3).min(lo) };
            let b = if b.is_finite() { b } else { l.marginal.quantile(1.0 - 1e-3).max(hi) };
            ((a - lo) / (hi - lo), (b - lo) / (hi - lo))
        })
        .collect()
}

/// An input's planned law and range.
pub struct InputLaw {
    pub marginal: Marginal,
    /// The planned `(min, max)`: the unit cube's ends.
    pub range: (f64, f64),
}

impl InputLaw {
    /// `u` in (0, 1) to the unit-cube coordinate: the inverse CDF, then the planned range.
    fn scaled(&self) -> Box<dyn Fn(f64) -> f64> {
        let (m, (lo, hi)) = (self.marginal.clone(), self.range);
        Box::new(move |u| (m.quantile(u) - lo) / (hi - lo))
    }
}

fn input_marginals(results: &Results, inputs: &[String]) -> Result<Vec<InputLaw>, String> {
    inputs
        .iter()
        .map(|name| {
            let note = results.manifest.input(name).ok_or_else(|| format!("the manifest has no note of input {name}"))?;
            let range = (note.planned_min, note.planned_max);
            if range.1.partial_cmp(&range.0) != Some(std::cmp::Ordering::Greater) {
                return Err(format!("input {name} has an empty planned range"));
            }
            let marginal = Marginal::new(&format!("inputs.{name}"), &note.dist, &PhysicalRange::of(name)).map_err(|e| e.to_string())?;
            Ok(InputLaw { marginal, range })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clamp_moves_a_dynamic_angle_above_its_static_one_in_cube_coordinates() {
        // dynamic in column 0 spanning [10, 30] deg, static in column 1 spanning [20, 40]; a
        // second dynamic in column 2 spanning [0, 20] under a fixed static of 15 deg
        let c = Clamp { pairs: vec![(0, Limit::Column(1, (20.0, 40.0)), (10.0, 30.0)), (2, Limit::Fixed(15.0), (0.0, 20.0))] };
        // static 24 deg (0.2), dynamic 28 deg (0.9) -> 24 deg (0.7); dynamic 18 deg (0.9) -> 15 (0.75)
        let mut x = [0.9, 0.2, 0.9];
        c.apply(&mut x);
        assert!((x[0] - 0.7).abs() < 1e-12 && x[1] == 0.2 && (x[2] - 0.75).abs() < 1e-12, "{x:?}");
        // below their static angles they stay
        let mut y = [0.3, 0.2, 0.5];
        c.apply(&mut y);
        assert_eq!(y, [0.3, 0.2, 0.5]);
    }

    fn law(name: &str, dist: Dist, range: (f64, f64)) -> InputLaw {
        InputLaw { marginal: Marginal::new(&format!("inputs.{name}"), &dist, &PhysicalRange::of(name)).unwrap(), range }
    }

    #[test]
    fn the_reach_box_is_the_planned_support_in_unit_cube_coordinates() {
        // U(0, 1) whose runs spanned [0.1, 0.8]: the support reaches 1/7 of the span below the
        // cube and 2/7 above it.
        let u = law("x1", Dist::Uniform { low: 0.0, high: 1.0 }, (0.1, 0.8));
        // A normal is unbounded: its 0.1 % and 99.9 % quantiles, 3.090 sd out.
        let n = law("x2", Dist::Normal { mean: 0.0, sd: 1.0 }, (-2.0, 2.0));
        // table 1's pw.dynamic_friction_deg, cut at 0 deg by the physical range and 3 sd above.
        let t = law("pw.dynamic_friction_deg", Dist::TruncatedNormal { mean: 16.5, sd: 7.35, k: Some(3.0), low: None, high: None }, (2.0, 30.0));
        let b = reach_box(&[u, n, t]);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-3;
        assert!(close(b[0].0, -1.0 / 7.0) && close(b[0].1, 9.0 / 7.0), "{:?}", b[0]);
        assert!(close(b[1].0, (-3.0902 + 2.0) / 4.0) && close(b[1].1, (3.0902 + 2.0) / 4.0), "{:?}", b[1]);
        assert!(close(b[2].0, -2.0 / 28.0) && close(b[2].1, (38.55 - 2.0) / 28.0), "{:?}", b[2]);
    }
}
