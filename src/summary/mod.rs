//! Summaries (`uq summarize`): a results folder in, distribution, validation and sensitivity
//! tables, figures and a report out.
//!
//! The flow is one way: [`read`] the folder, choose the runs in [`selection`], estimate
//! ([`distribution`], [`validation`], [`sensitivity`]) with the pure estimators of
//! [`crate::stats`], then write [`tables`], [`figures`], the [`report`] and the [`headline`]
//! JSON into `summary/` at once ([`output`]). Rows are taken in `run_id` order and every bootstrap
//! is seeded from the study seed, so the same rows give bitwise the same summary.

pub mod compare;
pub mod distribution;
pub mod figures;
pub mod headline;
pub mod levels;
pub mod output;
pub mod pbox;
pub mod report;
pub mod selection;
pub mod sensitivity;
pub mod surrogate;
pub mod tables;
pub mod validation;

pub use crate::study::validation::{ValidationSpec, parse_validation};
// The study layer's schemas, under the names the summary's files use for them.
pub(crate) use crate::study::{levels_spec, validation as spec};

use crate::error::InputError;
use anyhow::Result;
use crate::results::Results;
use selection::Selection;
use std::path::Path;

/// How a summary estimates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Bootstrap resamples for every interval.
    pub bootstrap: usize,
    /// Confidence level of the intervals.
    pub confidence: f64,
    /// When to fit the surrogates.
    pub surrogate: surrogate::Mode,
}

impl Options {
    /// The bootstrap of one estimate, seeded with `seed`.
    pub fn bootstrap(&self, seed: u64) -> crate::stats::Bootstrap {
        crate::stats::Bootstrap { resamples: self.bootstrap, level: self.confidence, seed }
    }
}

impl Default for Options {
    fn default() -> Self {
        Options { bootstrap: 1000, confidence: 0.95, surrogate: surrogate::Mode::Auto }
    }
}

/// A point estimate and its bootstrap interval (NaN ends when there is none).
pub use crate::stats::Estimate;

/// Everything `uq summarize` computed from one results folder.
#[derive(Debug, Clone)]
pub struct Summary {
    pub study: String,
    pub selection: Selection,
    pub options: Options,
    /// The bootstrap's seed (derived from the study seed).
    pub seed: u64,
    /// The outputs analysed for sensitivity and figures (the distribution table has every output).
    pub outputs: Vec<String>,
    /// The inputs that vary among the rows used (fixed ones have no sensitivity).
    pub varied_inputs: Vec<String>,
    pub distribution: Vec<distribution::Row>,
    pub validation: Option<validation::Validation>,
    pub sensitivity: Vec<sensitivity::Correlations>,
    pub sobol: Vec<sensitivity::SobolRow>,
    pub variance_split: Vec<sensitivity::VarianceSplit>,
    /// The p-box of a nested design.
    pub pbox: Vec<pbox::PBoxOutput>,
    /// The per-level analysis of a grid study.
    pub levels: Option<levels::Levels>,
    /// A Gaussian-process surrogate of each analysed output, where the runs allow one.
    pub surrogate: Vec<surrogate::Surrogate>,
    /// The study's `[validation]` table, when it has one.
    pub spec: Option<ValidationSpec>,
    /// Things a reader should know (skipped analyses and why).
    pub notes: Vec<String>,
}

/// Sub-streams of the bootstrap seed, one per analysis, so adding one moves no other's interval.
pub(crate) const DISTRIBUTION_STREAM: u64 = 1;
pub(crate) const VALIDATION_STREAM: u64 = 2;
pub(crate) const CORRELATION_STREAM: u64 = 3;
pub(crate) const SOBOL_STREAM: u64 = 4;
pub(crate) const VARIANCE_STREAM: u64 = 5;
pub(crate) const LEVELS_STREAM: u64 = 6;
pub(crate) const SURROGATE_STREAM: u64 = 7;

/// Reads `dir` and computes its summary (nothing is written).
pub fn summarize(dir: &Path, options: &Options) -> Result<(Results, Summary)> {
    let results = Results::read(dir)?;
    let spec = match results.study.get("validation") {
        Some(v) => Some(levels::resolve_u_num(parse_validation(v, &results.study_file())?, &results, options)?),
        None => None,
    };
    let outputs = analysed_outputs(&results, spec.as_ref())?;
    let selection = Selection::of(&results);
    let seed = bootstrap_seed(&results);
    let mut notes = Vec::new();

    let varied_inputs = varied_inputs(&results, &selection);
    for (j, name) in results.inputs.iter().enumerate() {
        if let Some(source) = results.tied_to(j) {
            notes.push(format!("{name} is the same as {source} in every run (same_as): analysed as {source}"));
        }
    }
    let distribution = distribution::rows(&results, &selection, options, seed);
    let validation = match &spec {
        Some(spec) => {
            let k = results.outputs.iter().position(|o| *o == spec.output).expect("checked above");
            let x = distribution::values(&results, &selection, k);
            let seed = crate::stats::derive_seed(seed, VALIDATION_STREAM, k as u64);
            validation::validate(&x, &distribution[k], &selection, spec, options, seed, &mut notes)
        }
        None => {
            notes.push("no [validation] table in the study: nothing to compare against".into());
            None
        }
    };
    let est = sensitivity::Inputs { results: &results, selection: &selection, outputs: &outputs, inputs: &varied_inputs, options, seed };
    let sensitivity = sensitivity::correlations(&est, &mut notes);
    let sobol = sensitivity::sobol(&est, &mut notes);
    let variance_split = sensitivity::variance_split(&est, &mut notes);
    let mut pbox = pbox::analyse(&results, &selection, &outputs, spec.as_ref(), options, &mut notes);
    for p in &mut pbox {
        p.var_epistemic = variance_split.iter().find(|v| v.output == p.output && v.method == "nested").map(|v| v.parameters);
    }
    let levels = levels::analyse(&results, &selection, spec.as_ref(), options, seed, &mut notes)?;
    let surrogate = surrogate::fit(&results, &selection, &outputs, &varied_inputs, spec.as_ref(), options, seed, &mut notes);
    let summary = Summary {
        study: results.name().to_string(),
        selection,
        options: *options,
        seed,
        outputs,
        varied_inputs,
        distribution,
        validation,
        sensitivity,
        sobol,
        variance_split,
        pbox,
        levels,
        surrogate,
        spec,
        notes,
    };
    Ok((results, summary))
}

/// Summarizes `dir` and writes `dir/summary/` (atomically). Returns the summary.
pub fn summarize_to_folder(dir: &Path, options: &Options) -> Result<Summary> {
    let (results, summary) = summarize(dir, options)?;
    output::write(dir, &results, &summary)?;
    Ok(summary)
}

/// The outputs to analyse (sensitivity, figures): the spec's list (checked against the results),
/// else the model's primary outputs; the validated output is always among them.
fn analysed_outputs(results: &Results, spec: Option<&ValidationSpec>) -> Result<Vec<String>, InputError> {
    let check = |name: &str, field: &str| {
        if results.outputs.iter().any(|o| o == name) || results.finished.is_empty() {
            Ok(())
        } else {
            let hint = crate::error::nearest(name, results.outputs.iter().map(String::as_str))
                .map(|n| format!(" (did you mean `{n}`?)"))
                .unwrap_or_default();
            Err(InputError::new(field, format!("`{name}` is not an output of this study{hint}; outputs: {}", results.outputs.join(", ")))
                .in_file(&results.study_file()))
        }
    };
    let Some(spec) = spec else { return Ok(results.primary_outputs().clone()) };
    check(&spec.output, "validation.output")?;
    let mut list = match &spec.outputs {
        Some(list) => {
            for o in list {
                check(o, "validation.outputs")?;
            }
            list.clone()
        }
        None => results.primary_outputs().clone(),
    };
    if !list.contains(&spec.output) {
        list.insert(0, spec.output.clone());
    }
    Ok(list)
}

/// Inputs that take more than one value among the rows used, but for those tied to another.
fn varied_inputs(results: &Results, selection: &Selection) -> Vec<String> {
    results
        .inputs
        .iter()
        .enumerate()
        .filter(|(j, _)| results.tied_to(*j).is_none())
        .filter(|(j, _)| {
            let mut values = selection.rows.iter().map(|&i| results.plan[i].values[*j]);
            match values.next() {
                Some(first) => values.any(|v| v.to_bits() != first.to_bits()),
                None => false,
            }
        })
        .map(|(_, n)| n.clone())
        .collect()
}

/// The bootstrap seed: the study seed's bootstrap stream, so every summary of one study
/// resamples the same way.
pub(crate) fn bootstrap_seed(results: &Results) -> u64 {
    let study_seed = results
        .study
        .get("seed")
        .and_then(|v| v.as_integer())
        .map(|s| s as u64)
        .unwrap_or(results.manifest.seed);
    crate::stats::seed::derive_seed(study_seed, crate::stats::seed::stream::BOOTSTRAP, 0)
}
