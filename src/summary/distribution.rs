//! The distribution of each output over the runs used: the table-2 figures (n, min, max, mean,
//! sd), bootstrap intervals for the mean and the sd, and quantiles.

use crate::results::Results;
use super::selection::Selection;
use super::tables::QUANTILES;
use super::{Estimate, Options};
use crate::stats;

#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub output: String,
    pub n: usize,
    pub min: f64,
    pub max: f64,
    pub mean: Estimate,
    pub sd: Estimate,
    /// At the levels of [`QUANTILES`].
    pub quantiles: Vec<f64>,
}

/// The finite values of output `k` over the selection's rows, in `run_id` order.
pub fn values(results: &Results, selection: &Selection, k: usize) -> Vec<f64> {
    selection
        .rows
        .iter()
        .filter_map(|&i| results.finished.get(&results.plan[i].run_id))
        .map(|r| r.outputs[k])
        .filter(|v| v.is_finite())
        .collect()
}

/// One row per output of the results (every output, diagnostics too: they are cheap and tell
/// whether the runs behaved).
pub fn rows(results: &Results, selection: &Selection, options: &Options, seed: u64) -> Vec<Row> {
    results
        .outputs
        .iter()
        .enumerate()
        .map(|(k, name)| row(name, &values(results, selection, k), options, stats::derive_seed(seed, super::DISTRIBUTION_STREAM, k as u64)))
        .collect()
}

pub fn row(output: &str, x: &[f64], options: &Options, seed: u64) -> Row {
    let d = stats::describe(x);
    let probs: Vec<f64> = QUANTILES.iter().map(|(p, _)| *p).collect();
    let ci = stats::describe::bootstrap_describe(x, &probs, &options.bootstrap(seed));
    Row {
        output: output.to_string(),
        n: d.n,
        min: d.min,
        max: d.max,
        mean: ci.mean,
        sd: ci.sd,
        quantiles: ci.quantiles.iter().map(|(_, q)| q.value).collect(),
    }
}
