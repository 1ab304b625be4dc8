//! Shared by the `runner_*` and `study_*` tests: scratch folders, the `uq` binary, and reading a
//! results folder's part files back as one row per run.
#![allow(dead_code)]

use polars::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("uq-tests").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn uq(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_uq"));
    c.current_dir(dir).args(args);
    c
}

/// Runs `uq` to the end and returns its output.
pub fn uq_ok(dir: &Path, args: &[&str]) -> Output {
    let out = uq(dir, args).output().unwrap();
    assert!(
        out.status.success(),
        "uq {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    out
}

pub fn spawn(dir: &Path, args: &[&str]) -> Child {
    uq(dir, args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The part files of a results folder.
pub fn parts(results: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(results.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().into_owned();
            n.starts_with("part-") && n.ends_with(".parquet")
        })
        .collect();
    v.sort();
    v
}

/// Waits until `results` holds at least `n` recorded rows (or panics after `limit`).
pub fn wait_for_rows(results: &Path, n: usize, limit: Duration) {
    let t = Instant::now();
    while all_rows(results).len() < n {
        assert!(t.elapsed() < limit, "fewer than {n} rows after {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Every recorded row, as (run_id, attempt, the row's values without `wall_s`, `cpu_s` and `worker`),
/// in file order: a run recorded twice appears twice.
pub fn all_rows(results: &Path) -> Vec<(u64, u64, String)> {
    let mut out = Vec::new();
    for p in parts(results) {
        let df = ParquetReader::new(std::fs::File::open(&p).unwrap()).finish().unwrap();
        let ids: Vec<u64> = df.column("run_id").unwrap().u64().unwrap().into_no_null_iter().collect();
        let attempts: Vec<u64> = df.column("attempt").unwrap().u64().unwrap().into_no_null_iter().collect();
        for i in 0..df.height() {
            let row: Vec<String> = df
                .columns()
                .iter()
                .filter(|c| !matches!(c.name().as_str(), "wall_s" | "cpu_s" | "worker"))
                .map(|c| format!("{}={}", c.name(), canonical(c.get(i).unwrap())))
                .collect();
            out.push((ids[i], attempts[i], row.join(" ")));
        }
    }
    out
}

/// A value as text, exact (floats by their bits) and independent of how polars holds it.
fn canonical(v: AnyValue) -> String {
    match v {
        AnyValue::String(s) => format!("{s:?}"),
        AnyValue::StringOwned(s) => format!("{:?}", s.as_str()),
        AnyValue::Float64(x) => format!("{x:?}#{:x}", x.to_bits()),
        AnyValue::UInt64(x) => x.to_string(),
        other => format!("{other:?}"),
    }
}

/// Asserts two results folders hold the same runs with the same values (wall and CPU time and worker
/// aside), naming the first run that differs.
pub fn assert_same_results(a: &Path, b: &Path) {
    let (ra, rb) = (latest_rows(a), latest_rows(b));
    assert_eq!(ra.len(), rb.len(), "{} vs {} runs", ra.len(), rb.len());
    for (id, row) in &ra {
        assert_eq!(Some(row), rb.get(id), "run {id} differs");
    }
}

/// For each run, the row of its highest attempt (what a reader of the results uses).
pub fn latest_rows(results: &Path) -> BTreeMap<u64, String> {
    let mut best: BTreeMap<u64, (u64, String)> = BTreeMap::new();
    for (id, attempt, row) in all_rows(results) {
        if best.get(&id).is_none_or(|(a, _)| attempt > *a) {
            best.insert(id, (attempt, row));
        }
    }
    best.into_iter().map(|(k, (_, r))| (k, r)).collect()
}

/// Asserts that no run is recorded twice with the same attempt.
pub fn assert_each_run_once(results: &Path) {
    let mut seen = std::collections::HashSet::new();
    for (id, attempt, _) in all_rows(results) {
        assert!(seen.insert((id, attempt)), "run {id} attempt {attempt} recorded twice");
    }
}

/// Sends a signal by name (`INT`, `KILL`) to a child.
pub fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill").args([&format!("-{sig}"), &child.id().to_string()]).status().unwrap();
    assert!(ok.success());
}

pub fn wait_exit(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let t = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        assert!(t.elapsed() < limit, "process did not exit within {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The distinct `worker` values of a results folder.
pub fn workers(results: &Path) -> std::collections::BTreeSet<String> {
    let mut out = std::collections::BTreeSet::new();
    for p in parts(results) {
        let df = ParquetReader::new(std::fs::File::open(&p).unwrap()).finish().unwrap();
        for w in df.column("worker").unwrap().str().unwrap().iter() {
            out.insert(w.unwrap().to_string());
        }
    }
    out
}
