//! The per-level analysis of a sweep: a `grid` design (possibly with placement replicates) read
//! level by level, where a level is one combination of the swept inputs' values.
//!
//! For each level: runs planned and ok, the output's mean with a bootstrap interval, its sd, and
//! the mean cost per run (`wall_s`, `particle_steps` when the model reports them). Then, as the
//! study's `[levels]` table asks ([`super::levels_spec`]):
//! - **convergence** against a reference level: each level's bias (difference of means) with its
//!   interval, the Richardson extrapolation and grid convergence index of the refinement series
//!   ([`crate::stats::convergence`]), and the recommended setting: the cheapest level whose
//!   |bias| bound (the larger end, in absolute value, of the bias interval) is below the
//!   tolerance (the experiment's sd / 5 unless stated);
//! - **calibration**: the input value where the mean reaches a target
//!   ([`crate::stats::sweep_calibration`]).
//!
//! Every interval comes from one bootstrap of the level means (its own seed sub-stream), which
//! redraws placements jointly when the levels share them (then bias intervals lose the common
//! placement noise) and each level on its own when placements are nested in levels.

pub mod report;
mod u_num;

pub use u_num::{resolve_u_num, u_num_from};

use super::levels_spec::{LevelRef, LevelsSpec, Spacing, Target, parse_levels};
use crate::results::Results;
use super::selection::Selection;
use super::spec::{Unum, UnumFrom, ValidationSpec};
use super::{Estimate, Options};
use crate::error::InputError;
use crate::stats::bootstrap::percentile_interval;
use crate::stats::sweep_calibration::{Calibration, calibrate};
use crate::stats::convergence::{Behaviour, Gci, constant_ratio, gci, gci_series};
use crate::stats::level_means::{LevelSamples, bootstrap_level_means};
use std::path::Path;

pub use crate::study::levels_spec::CPU_S;

/// One level of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    /// The swept inputs' values, in the order of [`Levels::inputs`].
    pub values: Vec<f64>,
    pub n_runs: usize,
    /// Ok runs with a finite output.
    pub n_ok: usize,
    pub mean: Estimate,
    pub sd: f64,
    /// Mean per ok run of the model's `wall_s`, `particle_steps` and cost outputs (NaN when absent).
    pub wall_s: f64,
    /// Mean per ok run of the rows' CPU time (`cpu_s`, a run column; NaN in rows without it).
    pub cpu_s: f64,
    pub particle_steps: f64,
    pub cost: f64,
    /// The difference of means against the reference level (NaN without a convergence analysis).
    pub bias: Estimate,
    /// `max(|bias_lo|, |bias_hi|)`: the bias this level may have, at the interval's confidence.
    pub bias_bound: f64,
}

/// The Richardson / GCI analysis of the refinement series through the reference level.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub refine: String,
    pub spacing: Spacing,
    /// Whether `spacing` was inferred (the reference is the finest level) rather than stated.
    pub spacing_inferred: bool,
    /// Level indices, fine to coarse, and their steps `h`.
    pub levels: Vec<usize>,
    pub h: Vec<f64>,
    pub constant_ratio: bool,
    /// Three consecutive levels at a time, finest first.
    pub gci: Vec<Gci>,
    /// The finest three's order and extrapolation, with bootstrap intervals over the resamples
    /// whose three means converge monotonically.
    pub p: Estimate,
    pub extrapolated: Estimate,
    pub monotone_fraction: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    pub reference: usize,
    pub tolerance: Option<f64>,
    pub tolerance_source: String,
    /// Levels whose |bias| bound is below the tolerance.
    pub qualifying: Vec<usize>,
    pub recommended: Option<usize>,
    /// When no level but the reference qualifies, and the intervals are wider than the tolerance:
    /// how far the sweep is from resolving a bias of that size.
    pub resolution: Option<Resolution>,
    pub series: Option<Series>,
    /// Why there is no GCI, or what limits it.
    pub series_note: Option<String>,
}

/// The sweep's resolving power against its tolerance, from its narrowest bias interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolution {
    /// The non-reference level with the narrowest bias interval.
    pub level: usize,
    /// Half the width of that interval.
    pub half_width: f64,
    /// Ok runs per level for that half width to shrink to the tolerance: interval widths fall as
    /// `1/sqrt(runs)`, so `n_ok (half_width / tolerance)^2`.
    pub runs_needed: f64,
}

/// The [`Resolution`] of a sweep whose levels other than the reference all miss `tolerance`
/// (`None` if one qualifies, or if the narrowest interval is already within the tolerance: then
/// a bias, not noise, keeps the levels out).
fn resolution(levels: &[Level], reference: usize, qualifying: &[usize], tolerance: f64) -> Option<Resolution> {
    if qualifying.iter().any(|&l| l != reference) {
        return None;
    }
    let (level, half_width) = (0..levels.len())
        .filter(|&l| l != reference && levels[l].bias.lo.is_finite() && levels[l].bias.hi.is_finite())
        .map(|l| (l, 0.5 * (levels[l].bias.hi - levels[l].bias.lo)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    (half_width > tolerance).then(|| Resolution { level, half_width, runs_needed: (levels[level].n_ok as f64 * (half_width / tolerance).powi(2)).ceil() })
}

/// The calibration along one input, at fixed values of the other swept inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub input: String,
    pub fixed: Vec<(String, f64)>,
    /// Level indices in ascending order of the input.
    pub levels: Vec<usize>,
    pub target: f64,
    pub target_source: String,
    pub result: Option<Calibration>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Levels {
    pub output: String,
    /// The swept inputs that make a level.
    pub inputs: Vec<String>,
    /// Whether the levels share their placements (then resampled jointly).
    pub paired: bool,
    /// The output measuring cost, when there is one.
    pub cost: Option<String>,
    pub has_wall_s: bool,
    /// Every ok run has a `cpu_s` (rows written before uq recorded it have none).
    pub has_cpu_s: bool,
    pub has_particle_steps: bool,
    pub levels: Vec<Level>,
    pub convergence: Option<Convergence>,
    pub calibration: Vec<Curve>,
}

impl Levels {
    /// `h = 0.125` / `a = 1, b = 2`.
    pub fn label(&self, l: usize) -> String {
        self.inputs.iter().zip(&self.levels[l].values).map(|(n, v)| format!("{n} = {}", level_value(*v))).collect::<Vec<_>>().join(", ")
    }
}

/// A level's value as the study file wrote it: the shortest text that reads back to the same
/// number, plain or with an exponent, whichever is shorter. Rounded to significant digits (as
/// the report's measured numbers are), levels 0.5 and 0.5000005 would print alike.
pub fn level_value(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let (plain, sci) = (format!("{v}"), format!("{v:e}"));
    if sci.len() < plain.len() { sci } else { plain }
}

fn err(results: &Results, field: &str, message: String) -> InputError {
    InputError::new(field, message).in_file(&results.study_file())
}

/// The analysis of a grid study (`None` for other designs, or a grid that varies nothing).
pub fn analyse(
    results: &Results,
    selection: &Selection,
    validation: Option<&ValidationSpec>,
    options: &Options,
    seed: u64,
    notes: &mut Vec<String>,
) -> Result<Option<Levels>, InputError> {
    let grid = results.study.get("design").and_then(|d| d.get("kind")).and_then(|k| k.as_str()) == Some("grid");
    let spec = match results.study.get("levels") {
        Some(v) => parse_levels(v, &results.study_file())?,
        None if grid => LevelsSpec { output: None, inputs: None, cost: None, convergence: None, calibration: None },
        None => return Ok(None),
    };
    if !grid {
        return Err(err(results, "levels", "a per-level analysis needs a grid design (design.kind = \"grid\")".into()));
    }
    let output = spec.output.clone().or_else(|| validation.map(|v| v.output.clone())).or_else(|| results.primary_outputs().first().cloned());
    let Some(output) = output else { return Ok(None) };
    let column = |name: &str| results.outputs.iter().position(|o| o == name);
    let k = column(&output).ok_or_else(|| err(results, "levels.output", format!("{output:?} is not an output of this study; outputs: {}", results.outputs.join(", "))))?;
    let inputs: Vec<String> = match &spec.inputs {
        Some(list) => list.clone(),
        None => results
            .inputs
            .iter()
            .enumerate()
            .filter(|(j, _)| varies(results, *j) && results.tied_to(*j).is_none())
            .map(|(_, n)| n.clone())
            .collect(),
    };
    let cols: Vec<usize> = inputs
        .iter()
        .map(|n| results.inputs.iter().position(|i| i == n).ok_or_else(|| err(results, "levels.inputs", format!("{n:?} is not an input of this study"))))
        .collect::<Result<_, _>>()?;
    if inputs.is_empty() {
        notes.push("the grid varies no input: no per-level analysis".into());
        return Ok(None);
    }

    // Levels in ascending order of their values (first swept input first).
    let mut groups: Vec<(Vec<f64>, Vec<usize>)> = Vec::new();
    for (i, run) in results.plan.iter().enumerate() {
        let key: Vec<f64> = cols.iter().map(|&j| run.values[j]).collect();
        match groups.iter_mut().find(|(v, _)| same(v, &key)) {
            Some((_, rows)) => rows.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    groups.sort_by(|a, b| a.0.iter().zip(&b.0).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal));

    let used: std::collections::HashSet<usize> = selection.rows.iter().copied().collect();
    let value_of = |i: usize, k: usize| results.finished.get(&results.plan[i].run_id).map_or(f64::NAN, |r| r.outputs[k]);
    let ok_rows: Vec<Vec<usize>> = groups.iter().map(|(_, rows)| rows.iter().copied().filter(|i| used.contains(i) && value_of(*i, k).is_finite()).collect()).collect();

    // Paired when every level plans the same placements (more than one).
    let placements = |rows: &[usize]| {
        let mut p: Vec<u64> = rows.iter().map(|&i| results.plan[i].seeds.placement).collect();
        p.sort_unstable();
        p.dedup();
        p
    };
    let first = placements(&groups[0].1);
    let paired = first.len() > 1 && groups.iter().all(|(_, rows)| placements(rows) == first);
    // A percentile bootstrap over a handful of units cannot reach the tails it is asked for: its
    // intervals come out too narrow (with 2 placements there are only 3 distinct resamples).
    let units = if paired {
        placements(&ok_rows.concat()).len()
    } else {
        ok_rows.iter().map(Vec::len).filter(|&n| n > 0).min().unwrap_or(0)
    };
    if (1..10).contains(&units) {
        let what = if paired { format!("{units} placements shared by the levels") } else { format!("as few as {units} runs at a level") };
        notes.push(format!("`{output}`: the level means rest on {what}: their bootstrap intervals (and the calibration's) are rough and too narrow (a rule of thumb asks for 10)"));
    }
    let samples = LevelSamples {
        values: ok_rows.iter().map(|rows| rows.iter().map(|&i| value_of(i, k)).collect()).collect(),
        units: paired.then(|| {
            let units = ok_rows.iter().map(|rows| rows.iter().map(|&i| first.binary_search(&results.plan[i].seeds.placement).expect("a planned placement")).collect()).collect();
            (first.len(), units)
        }),
    };
    let reps = bootstrap_level_means(&samples, &options.bootstrap(crate::stats::derive_seed(seed, super::LEVELS_STREAM, 0)));
    let interval = |f: &dyn Fn(&[f64]) -> f64| {
        let mut v: Vec<f64> = reps.iter().map(|m| f(m)).collect();
        percentile_interval(&mut v, options.confidence)
    };

    let has = |name: &str| column(name).is_some() && name != output;
    let cost = spec.cost.clone().or_else(|| has("wall_s").then(|| "wall_s".to_string()));
    // `cpu_s` is the runner's column, not an output: the cost named so unless the model has its own.
    let cpu_of = |i: usize| results.finished.get(&results.plan[i].run_id).map_or(f64::NAN, |r| r.cpu_s);
    let mean_output = |rows: &[usize], name: Option<&str>| match (name, name.and_then(column)) {
        (_, Some(c)) => rows.iter().map(|&i| value_of(i, c)).sum::<f64>() / rows.len() as f64,
        (Some(CPU_S), None) => rows.iter().map(|&i| cpu_of(i)).sum::<f64>() / rows.len() as f64,
        _ => f64::NAN,
    };
    let has_cpu_s = ok_rows.iter().flatten().next().is_some() && ok_rows.iter().flatten().all(|&i| cpu_of(i).is_finite());
    let means = samples.means();
    let mut levels: Vec<Level> = groups
        .iter()
        .enumerate()
        .map(|(l, (values, rows))| {
            let x = &samples.values[l];
            // One run says nothing about its own scatter: no interval (its resamples all agree).
            let ci = if x.len() >= 2 { interval(&|m| m[l]) } else { nan_interval() };
            Level {
                values: values.clone(),
                n_runs: rows.len(),
                n_ok: x.len(),
                mean: Estimate { value: means[l], lo: ci.lo, hi: ci.hi },
                sd: crate::stats::describe::mean_sd(x).1,
                wall_s: mean_output(&ok_rows[l], Some("wall_s")),
                cpu_s: mean_output(&ok_rows[l], Some(CPU_S)),
                particle_steps: mean_output(&ok_rows[l], Some("particle_steps")),
                cost: mean_output(&ok_rows[l], cost.as_deref()),
                bias: Estimate { value: f64::NAN, lo: f64::NAN, hi: f64::NAN },
                bias_bound: f64::NAN,
            }
        })
        .collect();

    let mut out = Levels {
        output: output.clone(),
        inputs,
        paired,
        cost,
        has_wall_s: has("wall_s"),
        has_cpu_s,
        has_particle_steps: has("particle_steps"),
        levels: Vec::new(),
        convergence: None,
        calibration: Vec::new(),
    };
    if let Some(c) = &spec.convergence {
        let reference = find_level(&out.inputs, &levels, &c.reference, "levels.convergence.reference").map_err(|e| e.in_file(&results.study_file()))?;
        let n_ref = levels[reference].n_ok;
        for (l, level) in levels.iter_mut().enumerate() {
            let ci = if level.n_ok >= 2 && n_ref >= 2 { interval(&|m| m[l] - m[reference]) } else { nan_interval() };
            level.bias = Estimate { value: means[l] - means[reference], lo: ci.lo, hi: ci.hi };
            level.bias_bound = if l == reference { 0.0 } else { ci.lo.abs().max(ci.hi.abs()) };
        }
        let (tolerance, tolerance_source) = match (c.tolerance, validation) {
            (Some(t), _) => (Some(t), "levels.convergence.tolerance".to_string()),
            (None, Some(v)) => (Some(v.experiment.sd / 5.0), format!("a fifth of the experiment's sd ({} / 5, {})", v.experiment.sd, v.experiment.source)),
            (None, None) => (None, "none: no levels.convergence.tolerance and no [validation] experiment".into()),
        };
        let qualifying: Vec<usize> = match tolerance {
            Some(t) => (0..levels.len()).filter(|&l| levels[l].n_ok > 0 && levels[l].bias_bound < t).collect(),
            None => Vec::new(),
        };
        let recommended = if out.cost.is_some() {
            qualifying.iter().copied().filter(|&l| levels[l].cost.is_finite()).min_by(|&a, &b| levels[a].cost.total_cmp(&levels[b].cost))
        } else {
            None
        };
        let resolution = tolerance.and_then(|t| resolution(&levels, reference, &qualifying, t));
        let (series, series_note) = series(&out.inputs, &levels, reference, c.refine.as_deref(), c.spacing, &reps, options);
        out.convergence = Some(Convergence { reference, tolerance, tolerance_source, qualifying, recommended, resolution, series, series_note });
    }
    if let Some(c) = &spec.calibration {
        let input = match (&c.input, out.inputs.len()) {
            (Some(i), _) => i.clone(),
            (None, 1) => out.inputs[0].clone(),
            (None, _) => return Err(err(results, "levels.calibration.input", format!("is missing: name the input to calibrate, one of {}", out.inputs.join(", ")))),
        };
        let j = out.inputs.iter().position(|n| *n == input).ok_or_else(|| err(results, "levels.calibration.input", format!("{input:?} is not a swept input; swept: {}", out.inputs.join(", "))))?;
        let (target, target_source) = match (c.target, validation) {
            (Target::Value(t), _) => (t, "levels.calibration.target".to_string()),
            (Target::Experiment, Some(v)) => (v.experiment.mean, format!("the experiment's mean ({})", v.experiment.source)),
            (Target::Experiment, None) => {
                return Err(err(results, "levels.calibration.target", "is the experiment's mean by default, but the study has no [validation] experiment: give a number".into()))
            }
        };
        // One curve per combination of the other swept inputs.
        let mut curves: Vec<Curve> = Vec::new();
        for (l, level) in levels.iter().enumerate() {
            let fixed: Vec<(String, f64)> = out.inputs.iter().zip(&level.values).enumerate().filter(|(i, _)| *i != j).map(|(_, (n, v))| (n.clone(), *v)).collect();
            match curves.iter_mut().find(|c| c.fixed == fixed) {
                Some(c) => c.levels.push(l),
                None => curves.push(Curve { input: input.clone(), fixed, levels: vec![l], target, target_source: target_source.clone(), result: None }),
            }
        }
        for (g, curve) in curves.iter_mut().enumerate() {
            curve.levels.sort_by(|&a, &b| levels[a].values[j].total_cmp(&levels[b].values[j]));
            let x: Vec<f64> = curve.levels.iter().map(|&l| levels[l].values[j]).collect();
            let sub = LevelSamples {
                values: curve.levels.iter().map(|&l| samples.values[l].clone()).collect(),
                units: samples.units.as_ref().map(|(n, u)| (*n, curve.levels.iter().map(|&l| u[l].clone()).collect())),
            };
            curve.result = calibrate(&x, &sub, target, &options.bootstrap(crate::stats::derive_seed(seed, super::LEVELS_STREAM, 1 + g as u64)));
            if curve.result.is_none() {
                notes.push(format!("calibration of `{input}` needs at least two levels with ok runs"));
            }
        }
        out.calibration = curves;
    }
    out.levels = levels;
    Ok(Some(out))
}

fn nan_interval() -> crate::stats::Interval {
    crate::stats::Interval { lo: f64::NAN, hi: f64::NAN }
}

/// Whether plan column `j` takes more than one value.
fn varies(results: &Results, j: usize) -> bool {
    let mut v = results.plan.iter().map(|r| r.values[j]);
    v.next().is_some_and(|first| v.any(|x| x.to_bits() != first.to_bits()))
}

/// Level values compared as the plan wrote them, or as a study file states them (to 1e-9).
fn same(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x == y || (x - y).abs() <= 1e-9 * x.abs().max(y.abs()))
}

/// The level a study file names.
fn find_level(inputs: &[String], levels: &[Level], r: &LevelRef, field: &str) -> Result<usize, InputError> {
    let wanted: Vec<f64> = match r {
        LevelRef::Value(v) if inputs.len() == 1 => vec![*v],
        LevelRef::Value(_) => return Err(InputError::new(field, format!("the levels sweep {}: give {{ input = value, ... }} for each", inputs.join(", ")))),
        LevelRef::Values(pairs) => {
            if let Some((n, _)) = pairs.iter().find(|(n, _)| !inputs.contains(n)) {
                return Err(InputError::new(format!("{field}.{n}"), format!("{n:?} is not a swept input; swept: {}", inputs.join(", "))));
            }
            inputs
                .iter()
                .map(|i| pairs.iter().find(|(n, _)| n == i).map(|p| p.1).ok_or_else(|| InputError::new(field, format!("gives no value for the swept input {i:?}"))))
                .collect::<Result<_, _>>()?
        }
    };
    levels.iter().position(|l| same(&l.values, &wanted)).ok_or_else(|| {
        let known: Vec<String> = levels.iter().map(|l| format!("{:?}", l.values)).collect();
        InputError::new(field, format!("{wanted:?} is not a level of the sweep; levels: {}", known.join(", ")))
    })
}

/// The refinement series through the reference: the levels that differ from it in `refine` only.
fn series(
    inputs: &[String],
    levels: &[Level],
    reference: usize,
    refine: Option<&str>,
    spacing: Option<Spacing>,
    reps: &[Vec<f64>],
    options: &Options,
) -> (Option<Series>, Option<String>) {
    let refine = match (refine, inputs.len()) {
        (Some(r), _) => r.to_string(),
        (None, 1) => inputs[0].clone(),
        (None, _) => return (None, Some("no GCI: name the refined input (levels.convergence.refine) among the swept ones".into())),
    };
    let Some(j) = inputs.iter().position(|n| *n == refine) else {
        return (None, Some(format!("no GCI: {refine:?} is not a swept input")));
    };
    let others_match = |l: &Level| l.values.iter().zip(&levels[reference].values).enumerate().all(|(i, (a, b))| i == j || a == b);
    let mut members: Vec<usize> = (0..levels.len()).filter(|&l| others_match(&levels[l]) && levels[l].n_ok > 0).collect();
    let xs: Vec<f64> = members.iter().map(|&l| levels[l].values[j]).collect();
    let x_ref = levels[reference].values[j];
    let (spacing, inferred) = match spacing {
        Some(s) => (s, false),
        None if xs.iter().all(|&x| x >= x_ref) => (Spacing::Value, true),
        None if xs.iter().all(|&x| x <= x_ref) => (Spacing::Inverse, true),
        None => return (None, Some("no GCI: the reference is not the finest level of the series; say which way is finer with levels.convergence.spacing".into())),
    };
    if members.len() < 3 {
        return (None, Some(format!("no GCI: the series along `{refine}` has {} levels with ok runs; Richardson extrapolation needs three", members.len())));
    }
    if members.iter().map(|&l| spacing.h(levels[l].values[j])).any(|h| !h.is_finite() || h <= 0.0) {
        return (None, Some(format!("no GCI: the step h = {}(x) is not positive at every level", spacing.as_str())));
    }
    members.sort_by(|&a, &b| spacing.h(levels[a].values[j]).total_cmp(&spacing.h(levels[b].values[j])));
    let h: Vec<f64> = members.iter().map(|&l| spacing.h(levels[l].values[j])).collect();
    let points: Vec<(f64, f64)> = members.iter().zip(&h).map(|(&l, &h)| (h, levels[l].mean.value)).collect();
    let triples = gci_series(&points);
    let finest = [members[0], members[1], members[2]];
    let (mut ps, mut exts) = (Vec::new(), Vec::new());
    for m in reps {
        let g = gci([(h[0], m[finest[0]]), (h[1], m[finest[1]]), (h[2], m[finest[2]])]);
        if g.behaviour == Behaviour::Monotone {
            ps.push(g.p);
            exts.push(g.extrapolated);
        }
    }
    let monotone_fraction = ps.len() as f64 / reps.len().max(1) as f64;
    let (p_ci, ext_ci) = if finest.iter().all(|&l| levels[l].n_ok >= 2) {
        (percentile_interval(&mut ps, options.confidence), percentile_interval(&mut exts, options.confidence))
    } else {
        (nan_interval(), nan_interval())
    };
    let first = &triples[0];
    let note = match first.behaviour {
        Behaviour::Monotone => None,
        b => Some(format!("the three finest levels are {}: Richardson extrapolation and the GCI do not apply", b.as_str())),
    };
    let s = Series {
        refine,
        spacing,
        spacing_inferred: inferred,
        constant_ratio: constant_ratio(&h, 1e-6),
        levels: members,
        h,
        p: Estimate { value: first.p, lo: p_ci.lo, hi: p_ci.hi },
        extrapolated: Estimate { value: first.extrapolated, lo: ext_ci.lo, hi: ext_ci.hi },
        gci: triples,
        monotone_fraction,
    };
    (Some(s), note)
}

#[cfg(test)]
mod tests {
    use super::level_value;

    /// Levels print as the study file wrote them, so nearby levels stay apart and each label
    /// reads back to its exact value.
    #[test]
    fn level_values_print_as_written() {
        for (v, text) in [(0.5, "0.5"), (0.5000005, "0.5000005"), (80.0, "80"), (0.025, "0.025"), (2.0e9, "2e9"), (1e-10, "1e-10"), (-0.1, "-0.1")] {
            assert_eq!(level_value(v), text);
            assert_eq!(text.parse::<f64>().unwrap(), v);
        }
    }
}
