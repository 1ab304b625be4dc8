//! Part files: finished runs as Parquet (`runs/part-*.parquet`), each written atomically and never
//! rewritten, and the one rule for which row of a run counts when several record it.
//!
//! A run has several rows when it was retried (`attempt` 1, 2, ...) or, rarely, when two workers
//! both finished it (a worker paused past `--stale-after` whose chunk was taken over). The row
//! that counts is the one with the highest `attempt`; on a tie, an `ok` row; then the smaller wall
//! time. The choice depends on the rows only, never on the order files or rows are read in, and
//! `uq run`, `uq status` and `uq summarize` all make it through [`counts_over`].

use super::columns::{f64_column, f64_column_or_nan, read_parquet, str_column, u64_column, write_parquet_failpoint};
use super::planned::{PLAN_COLUMNS, PlannedRun, plan_frame};
use crate::model::RunOutput;
use anyhow::{Context, Result};
use polars::prelude::*;
use std::collections::{BTreeMap, HashSet};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The columns a run adds to the plan's besides its outputs.
pub const RUN_COLUMNS: [&str; 7] = ["status", "message", "wall_s", "cpu_s", "worker", "code_version", "attempt"];

/// What decides which row of a run counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowKey {
    pub attempt: u64,
    pub ok: bool,
    pub wall_s: f64,
}

/// Whether a row with key `new` replaces one with key `old` as the row of their run.
pub fn counts_over(new: RowKey, old: RowKey) -> bool {
    let key = |k: RowKey| (k.attempt, k.ok, std::cmp::Reverse(k.wall_s.to_bits()));
    key(new) > key(old)
}

/// `runs/part-*.parquet`, sorted by name; a writer's temporary files are skipped.
pub fn part_files(runs_dir: &Path) -> Result<Vec<PathBuf>> {
    if !runs_dir.exists() {
        return Ok(Vec::new());
    }
    let mut parts = Vec::new();
    for entry in std::fs::read_dir(runs_dir).with_context(|| format!("listing {}", runs_dir.display()))? {
        let path = entry?.path();
        if is_part_name(&path.file_name().unwrap_or_default().to_string_lossy()) {
            parts.push(path);
        }
    }
    parts.sort();
    Ok(parts)
}

fn is_part_name(name: &str) -> bool {
    name.starts_with("part-") && name.ends_with(".parquet")
}

/// One run, finished: the row that counts.
#[derive(Debug, Clone, PartialEq)]
pub struct FinishedRun {
    pub run_id: u64,
    pub status: String,
    pub message: String,
    pub wall_s: f64,
    /// CPU seconds of the run (NaN in rows written before uq recorded it).
    pub cpu_s: f64,
    pub attempt: u64,
    /// In the order the reader asked for; NaN where the row has no value.
    pub outputs: Vec<f64>,
}

impl FinishedRun {
    pub fn ok(&self) -> bool {
        self.status == "ok"
    }

    pub fn key(&self) -> RowKey {
        RowKey { attempt: self.attempt, ok: self.ok(), wall_s: self.wall_s }
    }
}

/// The rows of one part file, with the outputs `outputs` (a part written before an output
/// existed lacks its column: NaN, as for a failed run).
pub fn read_rows(df: &DataFrame, outputs: &[String]) -> Result<Vec<FinishedRun>> {
    let run_id = u64_column(df, "run_id")?;
    let status = str_column(df, "status")?;
    let message = str_column(df, "message")?;
    let wall_s = f64_column(df, "wall_s")?;
    let cpu_s = f64_column_or_nan(df, "cpu_s")?;
    let attempt = u64_column(df, "attempt")?;
    let values: Vec<Vec<f64>> = outputs.iter().map(|n| f64_column_or_nan(df, n)).collect::<Result<_>>()?;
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

/// The numeric columns of `frames` that are neither the plan's, the run's bookkeeping nor an
/// input: the model outputs, in the order they first appear.
pub fn output_columns<'a>(frames: impl IntoIterator<Item = &'a DataFrame>, inputs: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for df in frames {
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

/// Every part file's rows reduced to the row that counts per run, by `run_id`.
pub fn finished_runs(runs_dir: &Path, outputs: &[String]) -> Result<BTreeMap<u64, FinishedRun>> {
    let mut finished: BTreeMap<u64, FinishedRun> = BTreeMap::new();
    for path in part_files(runs_dir)? {
        let df = read_parquet(&path)?;
        for run in read_rows(&df, outputs).with_context(|| format!("reading {}", path.display()))? {
            keep(&mut finished, run.run_id, run, FinishedRun::key);
        }
    }
    Ok(finished)
}

fn keep<T>(map: &mut BTreeMap<u64, T>, id: u64, row: T, key: fn(&T) -> RowKey) {
    match map.get(&id) {
        Some(old) if !counts_over(key(&row), key(old)) => {}
        _ => {
            map.insert(id, row);
        }
    }
}

/// One finished run, ready for its row.
#[derive(Debug, Clone)]
pub struct Finished {
    pub run: PlannedRun,
    pub output: RunOutput,
    pub wall_s: f64,
    /// CPU time of the run: the worker thread's and its model's child processes'.
    pub cpu_s: f64,
    pub attempt: u64,
    /// When it started (a buffer is flushed once its oldest run started `batch_age` ago).
    pub started: std::time::Instant,
}

/// Writes `rows` as one part file `part-<first run id>-<file_tag>-<seq>.parquet` and returns
/// its path.
pub fn write_part(
    runs_dir: &Path,
    input_names: &[String],
    output_names: &[String],
    worker: &str,
    file_tag: &str,
    seq: u64,
    rows: &[Finished],
) -> Result<PathBuf> {
    let mut df = plan_frame(input_names, rows.iter().map(|f| &f.run))?;
    let strs = |f: &dyn Fn(&Finished) -> &str| rows.iter().map(f).collect::<Vec<&str>>();
    let columns = [
        Column::new("status".into(), strs(&|f| f.output.status.as_str())),
        Column::new("message".into(), strs(&|f| f.output.message.as_str())),
        Column::new("wall_s".into(), rows.iter().map(|f| f.wall_s).collect::<Vec<f64>>()),
        Column::new("cpu_s".into(), rows.iter().map(|f| f.cpu_s).collect::<Vec<f64>>()),
        Column::new("worker".into(), vec![worker; rows.len()]),
        Column::new("code_version".into(), vec![crate::CODE_VERSION; rows.len()]),
        Column::new("attempt".into(), rows.iter().map(|f| f.attempt).collect::<Vec<u64>>()),
    ];
    for c in columns {
        df.with_column(c)?;
    }
    for name in output_names {
        let values: Vec<f64> = rows.iter().map(|f| f.output.get(name).unwrap_or(f64::NAN)).collect();
        df.with_column(Column::new(name.as_str().into(), values))?;
    }
    let first = rows.first().map(|f| f.run.run_id).unwrap_or(0);
    let path = runs_dir.join(format!("part-{first:09}-{file_tag}-{seq:05}.parquet"));
    write_parquet_failpoint(&mut df, &path, Some("part.tmp"))?;
    Ok(path)
}

/// What the part files say about one run: its row that counts, without the outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Recorded {
    pub attempt: u64,
    pub status: String,
    /// As the row records them (`cpu_s` NaN in rows written before uq recorded it).
    pub wall_s: f64,
    pub cpu_s: f64,
}

impl Recorded {
    pub fn is_ok(&self) -> bool {
        self.status == "ok"
    }

    fn key(&self) -> RowKey {
        RowKey { attempt: self.attempt, ok: self.is_ok(), wall_s: self.wall_s }
    }
}

/// The part files read so far and, for each run, its row that counts: what the runner and
/// `uq status` need, read incrementally as workers add parts.
#[derive(Default)]
pub struct PartIndex {
    seen: HashSet<OsString>,
    pub latest: BTreeMap<u64, Recorded>,
}

impl PartIndex {
    /// Reads the part files that appeared since the last refresh.
    pub fn refresh(&mut self, runs_dir: &Path) -> Result<()> {
        for path in part_files(runs_dir)? {
            let name = path.file_name().unwrap_or_default().to_os_string();
            if self.seen.contains(&name) {
                continue;
            }
            let df = read_parquet(&path)?;
            for run in read_rows(&df, &[]).with_context(|| format!("reading {}", path.display()))? {
                self.record(run.run_id, Recorded { attempt: run.attempt, status: run.status, wall_s: run.wall_s, cpu_s: run.cpu_s });
            }
            self.seen.insert(name);
        }
        Ok(())
    }

    /// Adds a row (one this process just wrote, or one read from a part file).
    pub fn record(&mut self, run_id: u64, row: Recorded) {
        keep(&mut self.latest, run_id, row, Recorded::key);
    }

    pub fn n_ok(&self) -> u64 {
        self.latest.values().filter(|r| r.is_ok()).count() as u64
    }

    pub fn n_failed(&self) -> u64 {
        self.latest.values().filter(|r| !r.is_ok()).count() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_row_that_counts_is_the_same_whatever_the_order() {
        let rows = [
            RowKey { attempt: 0, ok: false, wall_s: 1.0 },
            RowKey { attempt: 0, ok: true, wall_s: 3.0 },
            RowKey { attempt: 0, ok: true, wall_s: 2.0 },
            RowKey { attempt: 1, ok: false, wall_s: 9.0 },
        ];
        // Every order of the first three keeps the ok row with the smaller wall time; the retry
        // (a higher attempt) wins over all of them, failed or not.
        for order in [[0, 1, 2], [2, 1, 0], [1, 0, 2], [1, 2, 0], [0, 2, 1], [2, 0, 1]] {
            let mut best = rows[order[0]];
            for &i in &order[1..] {
                if counts_over(rows[i], best) {
                    best = rows[i];
                }
            }
            assert_eq!(best, rows[2], "{order:?}");
            assert!(counts_over(rows[3], best));
        }
    }
}
