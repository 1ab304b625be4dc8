//! Reading a results folder as `docs/results-format.md` fixes it: the frozen study, the plan and
//! the finished runs — for each `run_id` the row with the highest `attempt` — in `run_id` order,
//! so the order of part files and of rows inside them cannot change a summary.

use crate::study::folder::{f64_column, plan_input_columns, read_parquet, str_column, u64_column};
use anyhow::{Context, Result};
use polars::prelude::DataFrame;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use crate::study::folder::PLAN_COLUMNS;
/// The columns a run adds besides its outputs.
pub const RUN_COLUMNS: [&str; 7] = ["status", "message", "wall_s", "cpu_s", "worker", "code_version", "attempt"];

/// One planned run, as a summary sees it (read by [`crate::study::folder::planned_runs`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    pub run_id: u64,
    pub block: String,
    pub sample: u64,
    pub replicate: u64,
    pub seed_placement: u64,
    /// In the order of [`Results::inputs`].
    pub inputs: Vec<f64>,
}

/// One finished run (its latest attempt).
#[derive(Debug, Clone, PartialEq)]
pub struct FinishedRun {
    pub run_id: u64,
    pub status: String,
    pub message: String,
    pub wall_s: f64,
    /// CPU seconds of the run (NaN in rows written before uq recorded it).
    pub cpu_s: f64,
    pub attempt: u64,
    /// In the order of [`Results::outputs`]; NaN where the run has no value.
    pub outputs: Vec<f64>,
}

impl FinishedRun {
    pub fn ok(&self) -> bool {
        self.status == "ok"
    }
}

/// A results folder, read.
#[derive(Debug, Clone)]
pub struct Results {
    pub dir: PathBuf,
    /// The study's name (from the manifest, else the folder's name).
    pub name: String,
    /// The outputs a summary should focus on (the manifest's `primary_outputs`, else all).
    pub primary_outputs: Vec<String>,
    /// `study.toml` as planned.
    pub study: toml::Table,
    pub study_file: PathBuf,
    pub manifest: serde_json::Value,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    /// Every planned run, by `run_id`.
    pub plan: Vec<PlannedRun>,
    /// The finished runs by `run_id` (a subset of the plan's ids).
    pub finished: BTreeMap<u64, FinishedRun>,
}

impl Results {
    /// The input that input `j` copies in every run (a `same_as` input of the study), if any: it
    /// moves with its source, so it is not analysed as an input of its own (a regression on both
    /// would be singular, and a level is its source's value).
    pub fn tied_to(&self, j: usize) -> Option<&str> {
        let inputs = self.manifest.get("inputs")?.as_array()?;
        let entry = inputs.iter().find(|i| i.get("name").and_then(|n| n.as_str()) == Some(self.inputs[j].as_str()))?;
        let dist = entry.get("dist")?;
        (dist.get("dist")?.as_str()? == "same_as").then(|| dist.get("input")?.as_str())?
    }

    /// Reads `dir`. A missing or unreadable folder or plan is an error; no part files is a study
    /// not run yet, which summarizes to counts only.
    pub fn read(dir: &Path) -> Result<Results> {
        let study_file = dir.join("study.toml");
        let text = std::fs::read_to_string(&study_file).map_err(|_| {
            crate::error::InputError::new("", "not a results folder: it has no study.toml (make one with `uq plan STUDY.toml`)").in_file(dir)
        })?;
        let study: toml::Table = toml::from_str(&text).with_context(|| format!("{}: not valid TOML", study_file.display()))?;
        let manifest_file = dir.join("manifest.json");
        let manifest: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(&manifest_file).with_context(|| format!("reading {}", manifest_file.display()))?,
        )
        .with_context(|| format!("{}: not valid JSON", manifest_file.display()))?;
        let name = manifest
            .get("study")
            .or_else(|| manifest.get("name"))
            .and_then(|v| v.as_str())
            .map(str::to_string)
            .or_else(|| study.get("name").and_then(|v| v.as_str()).map(str::to_string))
            .unwrap_or_else(|| dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());

        let plan_df = read_parquet(&dir.join("plan.parquet"))?;
        let inputs = plan_input_columns(&plan_df);
        let plan = crate::study::folder::planned_runs(&plan_df, &inputs)
            .with_context(|| format!("reading {}", dir.join("plan.parquet").display()))?
            .into_iter()
            .map(PlannedRun::from)
            .collect();

        let parts = part_files(&dir.join("runs"))?;
        let frames: Vec<(PathBuf, DataFrame)> =
            parts.into_iter().map(|p| read_parquet(&p).map(|df| (p, df))).collect::<Result<_>>()?;
        // The manifest's list keeps the model's column order even before any run has finished;
        // columns a newer model version added (rows written after the plan) follow it.
        let outputs = match manifest.get("outputs").and_then(|v| v.as_array()) {
            Some(list) => {
                let mut outputs: Vec<String> = list.iter().filter_map(|v| v.as_str().map(str::to_string)).collect();
                for extra in output_columns(&frames, &inputs) {
                    if !outputs.contains(&extra) {
                        outputs.push(extra);
                    }
                }
                outputs
            }
            None => output_columns(&frames, &inputs),
        };
        let mut finished: BTreeMap<u64, FinishedRun> = BTreeMap::new();
        for (path, df) in &frames {
            for run in finished_runs(df, &outputs).with_context(|| format!("reading {}", path.display()))? {
                match finished.get(&run.run_id) {
                    Some(old) if !supersedes(&run, old) => {}
                    _ => {
                        finished.insert(run.run_id, run);
                    }
                }
            }
        }
        let primary_outputs = match manifest.get("primary_outputs").and_then(|v| v.as_array()) {
            Some(list) => list.iter().filter_map(|v| v.as_str().map(str::to_string)).filter(|o| outputs.contains(o)).collect(),
            None => outputs.clone(),
        };
        Ok(Results { dir: dir.to_path_buf(), name, primary_outputs, study, study_file, manifest, inputs, outputs, plan, finished })
    }
}

/// Whether `new` replaces `old` as the row of their run: the higher attempt; on a tie (two
/// workers both finished a run), an `ok` row, then the smaller wall time, so the choice depends
/// on the rows only and never on which file was read first.
fn supersedes(new: &FinishedRun, old: &FinishedRun) -> bool {
    let key = |r: &FinishedRun| (r.attempt, r.ok(), std::cmp::Reverse(r.wall_s.to_bits()));
    key(new) > key(old)
}

/// `runs/part-*.parquet`, sorted by name; temporary files of a writer in flight are skipped.
fn part_files(runs: &Path) -> Result<Vec<PathBuf>> {
    if !runs.exists() {
        return Ok(Vec::new());
    }
    let mut parts = Vec::new();
    for entry in std::fs::read_dir(runs).with_context(|| format!("listing {}", runs.display()))? {
        let path = entry?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if name.starts_with("part-") && name.ends_with(".parquet") {
            parts.push(path);
        }
    }
    parts.sort();
    Ok(parts)
}

/// The numeric columns of the part files that are neither the plan's nor the run's bookkeeping:
/// the model outputs, in the order they first appear (files are read in name order).
fn output_columns(frames: &[(PathBuf, DataFrame)], inputs: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for (_, df) in frames {
        for c in df.columns() {
            let name = c.name().to_string();
            let bookkeeping = PLAN_COLUMNS.contains(&name.as_str()) || RUN_COLUMNS.contains(&name.as_str());
            if !bookkeeping && !inputs.contains(&name) && c.dtype().is_primitive_numeric() && !out.contains(&name) {
                out.push(name);
            }
        }
    }
    out
}

impl From<crate::study::plan::PlannedRun> for PlannedRun {
    fn from(r: crate::study::plan::PlannedRun) -> Self {
        PlannedRun { run_id: r.run_id, block: r.block, sample: r.sample, replicate: r.replicate, seed_placement: r.seeds.placement, inputs: r.values }
    }
}

fn finished_runs(df: &DataFrame, outputs: &[String]) -> Result<Vec<FinishedRun>> {
    let run_id = u64_column(df, "run_id")?;
    let status = str_column(df, "status")?;
    let message = str_column(df, "message")?;
    let wall_s = f64_column(df, "wall_s")?;
    let attempt = u64_column(df, "attempt")?;
    let names: Vec<String> = df.get_column_names().into_iter().map(|n| n.to_string()).collect();
    let cpu_s = if names.iter().any(|n| n == "cpu_s") { f64_column(df, "cpu_s")? } else { vec![f64::NAN; df.height()] };
    // A part file written before an output existed lacks its column: NaN, as for a failed run.
    let values: Vec<Vec<f64>> = outputs
        .iter()
        .map(|n| if names.contains(n) { f64_column(df, n) } else { Ok(vec![f64::NAN; df.height()]) })
        .collect::<Result<_>>()?;
    Ok((0..df.height())
        .map(|i| FinishedRun {
            run_id: run_id[i],
            status: status[i].clone(),
            message: message[i].clone(),
            wall_s: wall_s[i],
            cpu_s: cpu_s[i],
            attempt: attempt[i],
            outputs: values.iter().map(|v| v[i]).collect(),
        })
        .collect())
}
