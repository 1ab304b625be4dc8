//! Several results folders side by side (`uq summarize DIR --compare OTHER ...`): the same study
//! through two engines (uq's repose box against the LAMMPS deck), or the table-2 studies
//! (placement only, parameters only) beside the source study's own columns.
//!
//! Each folder is summarized as `uq summarize` would (its own selection, seeds and validation);
//! the comparison then adds, for every output the first folder analyses and all folders have:
//! - the **table-2 layout**: the experiment's and the source study's figures named by the
//!   folders' `[validation]` tables (each once), then uq's columns, one per folder;
//! - each folder's **validation** against the experiment;
//! - for every pair of folders the **two-sample KS test** (`D` and its p-value, exact for
//!   `m n <= 10^4`), the difference of means (second minus first) with a bootstrap interval
//!   resampling the two folders independently, and, when the two plans are a **paired design**
//!   (the same `run_id`s with the same placement seed and the same values of every input both
//!   have), the run-by-run differences;
//! - the **variance split** between placement and parameters from a placement-only folder and a
//!   parameters-at-one-placement folder ([`crate::stats::two_study`]: both estimators, their
//!   assumptions), beside the nested or crossed split of any folder whose design has one;
//! - one figure per output: every folder's empirical CDF, with the experiment's assumed CDF.

mod analysis;
mod render;

pub use analysis::paired_runs;
use analysis::*;

use super::distribution::values;
use super::figures::{Figure, curve, slug};
use super::output::Section;
use crate::results::Results;
use super::report::{Block, num, with_interval};
use super::selection::Design;
use super::tables::Table;
use super::{Estimate, Options, Summary};
use crate::error::InputError;
use crate::plot::cdf::CdfPlot;
use crate::plot::chart::Series;
use crate::stats::describe::{bootstrap_describe, describe};
use crate::stats::two_sample::{KsTest, ks_two_sample};
use crate::stats::two_study::{TwoStudySplit, mean_difference, two_study_split};
use anyhow::Result;
use polars::prelude::DataFrame;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The comparison's bootstrap stream (beside the summary's, `super::DISTRIBUTION_STREAM` ...).
const COMPARE_STREAM: u64 = 16;

/// One folder of the comparison, summarized.
pub struct Member {
    /// The study's name (with the folder when two folders hold one study).
    pub label: String,
    pub results: Results,
    pub summary: Summary,
}

/// A column of the table-2 layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// `experiment`, `study` (the source study's simulation) or `uq`.
    pub source: &'static str,
    /// The figures' reference (`table2.experiment`), or the folder's label for uq's columns.
    pub reference: String,
    pub output: String,
    pub n: Option<u64>,
    pub min: f64,
    pub max: f64,
    pub mean: Estimate,
    pub sd: Estimate,
}

/// Run-by-run differences (second folder minus first) of a paired design.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// Pairs with an `ok`, finite value in both folders.
    pub n: usize,
    pub mean: Estimate,
    pub sd: Estimate,
    pub min: f64,
    pub max: f64,
}

/// Two folders' distributions of one output compared.
#[derive(Debug, Clone, PartialEq)]
pub struct PairTest {
    /// Indices into [`Comparison::members`], `a < b`.
    pub a: usize,
    pub b: usize,
    pub output: String,
    pub n_a: usize,
    pub n_b: usize,
    pub ks: Option<KsTest>,
    /// `mean(b) - mean(a)`.
    pub mean_diff: Estimate,
    /// When the plans are a paired design.
    pub paired: Option<Paired>,
}

/// The variance split of a placement-only folder and a parameters-at-one-placement folder.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    pub placement: usize,
    pub parameters: usize,
    pub output: String,
    pub split: TwoStudySplit,
}

pub struct Comparison {
    pub members: Vec<Member>,
    pub outputs: Vec<String>,
    pub columns: Vec<Column>,
    pub tests: Vec<PairTest>,
    pub splits: Vec<Split>,
    pub options: Options,
    pub notes: Vec<String>,
}

impl Comparison {
    /// Summarizes each folder of `dirs` (the first is the reference) and compares them.
    pub fn of(dirs: &[PathBuf], options: &Options) -> Result<Comparison> {
        if dirs.len() < 2 {
            return Err(InputError::new("--compare", "needs at least one other results folder").into());
        }
        // The comparison reports no surrogate, so its members fit none.
        let member_options = Options { surrogate: super::surrogate::Mode::Never, ..*options };
        let mut members = Vec::new();
        for dir in dirs {
            let (results, summary) = super::summarize(dir, &member_options)?;
            members.push(Member { label: summary.study.clone(), results, summary });
        }
        let shared: Vec<bool> = members.iter().map(|m| members.iter().filter(|o| o.label == m.label).count() > 1).collect();
        for (m, shared) in members.iter_mut().zip(shared) {
            if shared {
                m.label = format!("{} ({})", m.summary.study, m.results.dir.display());
            }
        }
        let outputs: Vec<String> = members[0]
            .summary
            .outputs
            .iter()
            .filter(|o| members.iter().all(|m| m.results.outputs.contains(o)))
            .cloned()
            .collect();
        if outputs.is_empty() {
            return Err(InputError::new(
                "--compare",
                format!("the folders share none of the outputs of {} ({})", dirs[0].display(), members[0].summary.outputs.join(", ")),
            )
            .into());
        }
        let mut notes = Vec::new();
        let seed = crate::stats::derive_seed(members[0].summary.seed, COMPARE_STREAM, 0);
        let columns = outputs.iter().flat_map(|o| columns(&members, o)).collect();
        let mut tests = Vec::new();
        let mut index = 0u64;
        for a in 0..members.len() {
            for b in a + 1..members.len() {
                let pairs = paired_runs(&members[a].results, &members[b].results);
                if pairs.is_none() {
                    notes.push(format!("`{}` and `{}` are not a paired design (no shared run_ids with the same inputs and placement seeds): compared as distributions only", members[a].label, members[b].label));
                }
                for o in &outputs {
                    index += 1;
                    let cfg = options.bootstrap(crate::stats::derive_seed(seed, 1, index));
                    tests.push(pair_test(&members, a, b, o, pairs.as_deref(), &cfg));
                }
            }
        }
        let splits = splits(&members, &outputs, options, seed, &mut notes);
        Ok(Comparison { members, outputs, columns, tests, splits, options: *options, notes })
    }

    /// The comparison as a report section (headings from `level`), tables, figures and JSON;
    /// `out` is the folder it is written to alone, if it is (for the report's command line).
    pub fn section(&self, level: usize, out: Option<&Path>) -> Result<Section> {
        let figures = self.figures();
        Ok(Section { key: "comparison".into(), blocks: self.blocks(level, &figures, out), figures, tables: self.tables()?, json: self.json() })
    }

}

/// Refuses `out` when it holds anything but a previous summary (it is replaced whole).
pub fn check_out(out: &Path) -> Result<(), InputError> {
    let Ok(mut entries) = std::fs::read_dir(out) else { return Ok(()) };
    let empty = entries.next().is_none();
    if empty || (out.join("summary.json").is_file() && !out.join("study.toml").exists()) {
        Ok(())
    } else {
        Err(InputError::new("--out", "exists and is not a summary folder (it is replaced whole): choose a new folder").in_file(out))
    }
}
