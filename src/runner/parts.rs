//! Part files: finished runs as Parquet (`runs/part-*.parquet`), each written to a temporary
//! name in the same folder and renamed into place, never rewritten; and the index of what they
//! hold (for each run, its latest attempt and status).

use crate::model::RunOutput;
use crate::study::folder::{plan_frame, read_parquet, write_parquet};
use crate::study::PlannedRun;
use polars::prelude::*;
use std::collections::{HashMap, HashSet};
use std::ffi::OsString;
use std::fs;
use std::path::{Path, PathBuf};

/// One finished run, ready for its row.
#[derive(Debug, Clone)]
pub struct Finished {
    pub run: PlannedRun,
    pub output: RunOutput,
    pub wall_s: f64,
    /// CPU time of the run: the worker thread's and its model's child processes' ([`crate::cpu_time`]).
    pub cpu_s: f64,
    pub attempt: u64,
    /// When it started (a buffer is flushed once its oldest run started `batch_age` ago).
    pub started: std::time::Instant,
}

/// Writes `rows` as one part file and returns its path.
pub fn write_part(
    runs_dir: &Path,
    input_names: &[String],
    output_names: &[String],
    worker: &str,
    file_tag: &str,
    seq: u64,
    rows: &[Finished],
) -> anyhow::Result<PathBuf> {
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
    let name = format!("part-{first:09}-{file_tag}-{seq:05}.parquet");
    let tmp = runs_dir.join(format!(".{name}.tmp"));
    write_parquet(&mut df, &tmp)?;
    let path = runs_dir.join(name);
    fs::rename(&tmp, &path)?;
    Ok(path)
}

/// What the part files say about one run: its latest attempt.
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
}

/// The part files read so far and, for each run, its latest attempt.
#[derive(Default)]
pub struct PartIndex {
    seen: HashSet<OsString>,
    pub latest: HashMap<u64, Recorded>,
}

impl PartIndex {
    /// Reads the part files that appeared since the last refresh.
    pub fn refresh(&mut self, runs_dir: &Path) -> anyhow::Result<()> {
        let mut new = Vec::new();
        for entry in fs::read_dir(runs_dir)? {
            let name = entry?.file_name();
            let s = name.to_string_lossy();
            if s.starts_with("part-") && s.ends_with(".parquet") && !self.seen.contains(&name) {
                new.push(name);
            }
        }
        new.sort();
        for name in new {
            let df = read_parquet(&runs_dir.join(&name))?;
            let ids = df.column("run_id")?.u64()?.clone();
            let attempts = df.column("attempt")?.u64()?.clone();
            let statuses = df.column("status")?.str()?.clone();
            let wall = crate::study::folder::f64_column(&df, "wall_s")?;
            let cpu = if df.column("cpu_s").is_ok() { crate::study::folder::f64_column(&df, "cpu_s")? } else { vec![f64::NAN; df.height()] };
            for (i, ((id, attempt), status)) in ids.iter().zip(attempts.iter()).zip(statuses.iter()).enumerate() {
                let (Some(id), Some(attempt)) = (id, attempt) else { continue };
                self.record(id, attempt, status.unwrap_or("failed"), wall[i], cpu[i]);
            }
            self.seen.insert(name);
        }
        Ok(())
    }

    pub fn record(&mut self, run_id: u64, attempt: u64, status: &str, wall_s: f64, cpu_s: f64) {
        let newer = self.latest.get(&run_id).is_none_or(|r| attempt >= r.attempt);
        if newer {
            self.latest.insert(run_id, Recorded { attempt, status: status.to_string(), wall_s, cpu_s });
        }
    }

    pub fn n_ok(&self) -> u64 {
        self.latest.values().filter(|r| r.is_ok()).count() as u64
    }

    pub fn n_failed(&self) -> u64 {
        self.latest.values().filter(|r| !r.is_ok()).count() as u64
    }
}
