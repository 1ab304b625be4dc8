//! `uq calibrate`: Bayesian calibration of a few inputs against an experiment, in rounds of real
//! runs, on a surrogate (docs/calibration.md).
//!
//! Each round is an ordinary study folder under the calibration folder ([`rounds`]). After a
//! round, the surrogate of the target output is fitted to every round's runs ([`emulator`]),
//! the posterior of the calibrated inputs is sampled on it ([`crate::stats::posterior`]), and the
//! next round's runs are placed at draws from that posterior. The rounds stop when no posterior
//! mean or sd moves more than the tolerance (a fraction of its prior's width) from one round to
//! the next, or at `max_rounds`; a last round of runs at posterior draws, the predictive check,
//! compares the calibrated model with the experiment as any study is compared ([`report`]).
//!
//! Everything is a function of the calibration file and the runs: running `uq calibrate` again
//! continues where it stopped, and a calibration stopped at any moment ends with the posterior
//! it would have had without the stop, bit for bit.

pub mod emulator;
pub mod report;
pub mod rounds;
pub mod spec;

use crate::error::InputError;
use crate::results::{Results, atomic};
use crate::runner::RunOptions;
use crate::stats::derive_seed;
use crate::stats::posterior::{
    MeanTarget, Posterior, Prior, SamplerOptions, SdTarget, Summary, mean_log_likelihood, next_round_design, round_convergence, sample_posterior, sd_log_likelihood, summarize,
};
use crate::study::{Plan, Study};
use anyhow::{Context, Result};
use emulator::Emulator;
use rounds::Round;
use spec::CalibrationSpec;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The frozen copy of the calibration file in its folder.
pub const CALIBRATION_FILE: &str = "calibration.toml";

/// Seed streams of a calibration (beside the rounds' study seeds).
mod stream {
    pub const SURROGATE: u64 = 41;
    pub const SAMPLER: u64 = 42;
    pub const DESIGN: u64 = 43;
    pub const PREDICTIVE: u64 = 44;
}

/// One round's posterior, as the report shows its path.
#[derive(Debug, Clone)]
pub struct RoundPosterior {
    pub round: usize,
    pub n_runs: usize,
    pub summary: Summary,
    /// Mean and sd shifts against the previous round, as fractions of the prior widths.
    pub shifts: Option<Vec<(f64, f64)>>,
}

/// The posterior of the free calibrated inputs with some inputs held (a `[condition]`).
pub struct Conditional {
    /// The held inputs (calibrated, then nuisance) and their values.
    pub given: Vec<(String, f64)>,
    /// The free inputs, in the calibrated inputs' order.
    pub free: Vec<String>,
    pub summary: Summary,
}

/// A calibration as far as it has gone: the rounds so far and the posterior after the last of
/// them; `predictive` is set once the predictive check's runs are all recorded.
pub struct Calibration {
    pub spec: CalibrationSpec,
    pub dir: PathBuf,
    pub rounds: Vec<RoundPosterior>,
    pub converged: bool,
    pub emulator: Emulator,
    pub posterior: Posterior,
    pub conditionals: Vec<Conditional>,
    pub predictive: Option<PathBuf>,
}

impl Calibration {
    /// Whether the design rounds are over: converged, or `max_rounds` of them run. The predictive
    /// check comes next.
    pub fn design_done(&self) -> bool {
        self.converged || self.predictive.is_some() || self.rounds.len() == self.spec.rounds.max_rounds
    }
}

/// How `uq calibrate` ended.
pub enum Outcome {
    Done(Box<Calibration>),
    /// Stopped (Ctrl-C, `max_runs`) inside `folder`; run again to continue. The report of the
    /// rounds finished so far, if any, is written.
    Stopped { folder: PathBuf },
}

pub fn priors(spec: &CalibrationSpec) -> Vec<Prior> {
    spec.calibrated.iter().map(|c| c.prior).collect()
}

/// Runs (or continues) the calibration of `spec` in `dir`. The report is rewritten after every
/// round, so a calibration stopped on its way shows the posterior it has reached; `run.max_runs`
/// counts the runs started over all its rounds.
pub fn calibrate(spec: &CalibrationSpec, dir: &Path, run: &RunOptions, cancel: &AtomicBool, log: &mut dyn FnMut(&str)) -> Result<Outcome> {
    freeze(spec, dir)?;
    let priors = priors(spec);
    let mut budget = Budget { opts: run.clone(), left: run.max_runs };
    let mut history: Vec<RoundPosterior> = Vec::new();
    let mut folders: Vec<(String, Results)> = Vec::new();
    let mut last: Option<Calibration> = None;
    let mut converged = false;
    for k in 0..spec.rounds.max_rounds {
        let round = Round::Design(k);
        let points = match &last {
            None => None,
            Some(c) => Some(next_round_design(&priors, &c.posterior.samples, spec.rounds.runs_per_round / spec.rounds.replicates, derive_seed(spec.seed, stream::DESIGN, k as u64))?),
        };
        let folder = round.folder();
        if !run_round(spec, dir, round, points.as_deref(), &mut budget, cancel, log)? {
            return Ok(Outcome::Stopped { folder: dir.join(&folder) });
        }
        folders.push((folder.clone(), Results::read(&dir.join(&folder))?));
        let emulator = Emulator::fit(spec, &folders, derive_seed(spec.seed, stream::SURROGATE, k as u64))?;
        let post = posterior(spec, &emulator, derive_seed(spec.seed, stream::SAMPLER, k as u64))?;
        let summary = summarize(&priors, &post)?;
        let shifts = match history.last() {
            Some(prev) => {
                let c = round_convergence(&priors, &prev.summary.marginals, &summary.marginals, spec.rounds.tolerance)?;
                converged = c.converged;
                Some(c.shifts.iter().map(|s| (s.mean_shift, s.sd_shift)).collect())
            }
            None => None,
        };
        let line: Vec<String> = spec.calibrated.iter().zip(&summary.marginals).map(|(c, m)| format!("{} {:.4} (sd {:.4})", c.name, m.post_mean, m.post_sd)).collect();
        log(&format!("round {k}: {} runs in all; posterior {}{}", emulator.runs.len(), line.join(", "), if converged { "; converged" } else { "" }));
        history.push(RoundPosterior { round: k, n_runs: emulator.runs.len(), summary, shifts });
        let conditionals = conditionals(spec, &emulator)?;
        let c = Calibration { spec: spec.clone(), dir: dir.to_path_buf(), rounds: history.clone(), converged, emulator, posterior: post, conditionals, predictive: None };
        // A continued calibration passes again through rounds whose successors are in: writing
        // their reports would show an older posterior in place of the one reached until the
        // last round is passed again, or for good if the process is stopped on the way.
        let superseded = !converged && k + 1 < spec.rounds.max_rounds && recorded_whole(&dir.join(Round::Design(k + 1).folder()));
        if !superseded {
            report::write(&c)?;
        }
        last = Some(c);
        if converged {
            break;
        }
    }
    let mut c = last.expect("max_rounds >= 1");
    let points = predictive_points(spec, &c.posterior);
    if !run_round(spec, dir, Round::Predictive, Some(&points), &mut budget, cancel, log)? {
        return Ok(Outcome::Stopped { folder: dir.join(Round::Predictive.folder()) });
    }
    let predictive = dir.join(Round::Predictive.folder());
    crate::summary::summarize_to_folder(&predictive, &crate::summary::Options::default())?;
    c.predictive = Some(predictive);
    report::write(&c)?;
    Ok(Outcome::Done(Box::new(c)))
}

/// The points this calibration plans its predictive check at, from its final posterior.
pub fn predictive_points(spec: &CalibrationSpec, posterior: &Posterior) -> Vec<Vec<f64>> {
    predictive_draws(&posterior.samples, spec.rounds.predictive_runs, derive_seed(spec.seed, stream::PREDICTIVE, 0))
}

/// Whether the folder's predictive check was planned at this posterior's draws, not frozen from
/// an earlier version's plan.
pub fn predictive_planned_here(c: &Calibration) -> bool {
    let text = rounds::study_text(&c.spec, Round::Predictive, Some(&predictive_points(&c.spec, &c.posterior)));
    std::fs::read_to_string(c.dir.join(format!("{}.toml", Round::Predictive.folder()))).is_ok_and(|old| old == text)
}

/// The predictive check's points: `k` of the pooled posterior draws, chosen uniformly without
/// replacement (a seeded partial Fisher-Yates), so the check's runs follow the posterior itself.
/// The design rounds' maximin pick would not do here: it spreads its points toward the
/// posterior's tails (about 1.5 times its sd at 30 points), and the check's spread, area metric
/// and `u_input` would be the method's, not the model's. A chain repeats its state on a
/// rejection, so two points may coincide; each is still a draw, and each run has its own
/// placement.
pub fn predictive_draws(samples: &crate::stats::posterior::Samples, k: usize, seed: u64) -> Vec<Vec<f64>> {
    use crate::stats::seed::{below, rng};
    let draws: Vec<&[f64]> = samples.pooled().collect();
    let k = k.min(draws.len());
    let mut order: Vec<usize> = (0..draws.len()).collect();
    let mut r = rng(seed);
    for i in 0..k {
        let j = i + below(&mut r, (draws.len() - i) as u64) as usize;
        order.swap(i, j);
    }
    order[..k].iter().map(|&i| draws[i].to_vec()).collect()
}

/// Whether every planned run of the round folder `folder` is recorded (ok or not); false for a
/// folder not planned yet.
fn recorded_whole(folder: &Path) -> bool {
    folder.exists() && Results::read(folder).is_ok_and(|r| r.plan.iter().all(|p| r.finished.contains_key(&p.run_id)))
}

/// The run options of the rounds, with what is left of `max_runs` over all of them.
struct Budget {
    opts: RunOptions,
    left: Option<u64>,
}

/// The log-likelihood of the calibrated inputs `theta` (in the calibrated inputs' order) on the
/// emulator, with the nuisance columns of `held` at their values.
fn log_likelihood<'a>(spec: &CalibrationSpec, emulator: &'a Emulator, held: Vec<(usize, f64)>) -> impl Fn(&[f64]) -> f64 + 'a {
    let e = &spec.target.experiment;
    let n = e.n.expect("checked when parsed") as usize;
    let mean_target = MeanTarget { mean: e.mean, se: e.sd / (n as f64).sqrt() };
    let sd_target = spec.target.sd.then_some(SdTarget { sd: e.sd, trials: n });
    move |theta: &[f64]| {
        let at = emulator.at_given(theta, &held);
        let mut ll = mean_log_likelihood(&mean_target, at.mean, at.mean_sd);
        if let Some(t) = &sd_target {
            ll += sd_log_likelihood(t, at.spread, at.spread_sd);
        }
        ll
    }
}

/// The posterior of the calibrated inputs on the emulator.
fn posterior(spec: &CalibrationSpec, emulator: &Emulator, seed: u64) -> Result<Posterior> {
    Ok(sample_posterior(&priors(spec), log_likelihood(spec, emulator, Vec::new()), &SamplerOptions { seed, ..SamplerOptions::default() })?)
}

/// The posterior of the free calibrated inputs under each `[condition]`, on the same emulator.
/// The k-th takes the same seed after every round, so the last round's is the one a calibration
/// computes at its end however often it was stopped.
fn conditionals(spec: &CalibrationSpec, emulator: &Emulator) -> Result<Vec<Conditional>> {
    spec.conditions.iter().enumerate().map(|(k, given)| conditional(spec, emulator, given, derive_seed(spec.seed, stream::SAMPLER, u64::MAX - k as u64))).collect()
}

fn conditional(spec: &CalibrationSpec, emulator: &Emulator, given: &[(String, f64)], seed: u64) -> Result<Conditional> {
    let held: Vec<Option<f64>> = spec.calibrated.iter().map(|c| given.iter().find(|(n, _)| *n == c.name).map(|g| g.1)).collect();
    let free: Vec<usize> = (0..held.len()).filter(|&i| held[i].is_none()).collect();
    let priors: Vec<Prior> = free.iter().map(|&i| spec.calibrated[i].prior).collect();
    let nuisance: Vec<(usize, f64)> = given
        .iter()
        .filter(|(n, _)| !spec.calibrated.iter().any(|c| c.name == *n))
        .map(|(n, v)| Ok((emulator.columns.iter().position(|c| c == n).with_context(|| format!("{n} is held by a [condition] but is not an input of the surrogate"))?, *v)))
        .collect::<Result<_>>()?;
    let full = log_likelihood(spec, emulator, nuisance);
    let ll = |part: &[f64]| {
        let mut theta: Vec<f64> = held.iter().map(|h| h.unwrap_or(f64::NAN)).collect();
        for (k, &i) in free.iter().enumerate() {
            theta[i] = part[k];
        }
        full(&theta)
    };
    let post = sample_posterior(&priors, ll, &SamplerOptions { seed, ..SamplerOptions::default() })?;
    Ok(Conditional { given: given.to_vec(), free: free.iter().map(|&i| spec.calibrated[i].name.clone()).collect(), summary: summarize(&priors, &post)? })
}

/// The frozen calibration file and scene: a folder holds one calibration, and a changed file is
/// refused rather than mixed with the runs of the old one.
fn freeze(spec: &CalibrationSpec, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let frozen = dir.join(CALIBRATION_FILE);
    match std::fs::read_to_string(&frozen) {
        Ok(old) if crate::results::study_identity(&old, &spec.source) == crate::results::StudyIdentity::Same => {}
        Ok(_) => {
            return Err(InputError::new("", format!("{} holds a different calibration (its {CALIBRATION_FILE} differs from this file); calibrate into another folder with --out", dir.display()))
                .in_file(&spec.path)
                .into());
        }
        Err(_) => atomic::write(&frozen, spec.source.as_bytes(), atomic::Durability::Synced)?,
    }
    if let Some(scene) = &spec.scene {
        let bytes = std::fs::read(scene).with_context(|| format!("reading {}", scene.display()))?;
        let copy = dir.join(crate::results::SCENE_FILE);
        match std::fs::read(&copy) {
            Ok(old) if old == bytes => {}
            Ok(_) => {
                return Err(InputError::new("scene", format!("{} was calibrated with another scene file; calibrate into another folder with --out", dir.display())).in_file(&spec.path).into());
            }
            Err(_) => atomic::write(&copy, &bytes, atomic::Durability::Synced)?,
        }
    }
    Ok(())
}

/// Writes, plans and runs one round; `false` when it was stopped before all its runs finished.
fn run_round(spec: &CalibrationSpec, dir: &Path, round: Round, points: Option<&[Vec<f64>]>, budget: &mut Budget, cancel: &AtomicBool, log: &mut dyn FnMut(&str)) -> Result<bool> {
    let text = rounds::study_text(spec, round, points);
    let file = dir.join(format!("{}.toml", round.folder()));
    match std::fs::read_to_string(&file) {
        Ok(old) if old == text => {}
        // A round is planned once, and its runs are read against that frozen plan. The frozen
        // calibration file and scene (`freeze`) guard that it belongs to this calibration, so a
        // round that differs was planned by an earlier version of uq from another posterior (or,
        // for the predictive check, by the design rounds' maximin pick): the posterior is a
        // function of the runs, wherever they were placed, and replanning under them would
        // orphan every run recorded.
        Ok(_) => log(&format!("{}: planned by an earlier version of uq; its frozen plan is kept", file.display())),
        Err(_) => atomic::write(&file, text.as_bytes(), atomic::Durability::Synced)?,
    }
    let study = Study::load(&file)?;
    let plan = Plan::new(&study).map_err(|e| study.locate(e))?;
    let folder = dir.join(round.folder());
    crate::results::write_plan(&study, &plan, &folder)?;
    let report = crate::runner::run(&folder, &RunOptions { max_runs: budget.left, ..budget.opts.clone() }, cancel)?;
    if let Some(left) = &mut budget.left {
        *left = left.saturating_sub(report.counts.finished_here);
    }
    if !report.complete() {
        log(&format!("{}: stopped with {} of {} runs recorded; run `uq calibrate` again to continue", round.folder(), report.counts.ok + report.counts.failed, report.counts.total));
        return Ok(false);
    }
    if report.counts.ok == 0 {
        anyhow::bail!("{}: no run ended ok ({} failed): see `uq status {}`", round.folder(), report.counts.failed, folder.display());
    }
    Ok(true)
}
