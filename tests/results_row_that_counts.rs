//! One rule for the row that counts: when two rows record the same run and attempt (two workers
//! both finished it), `uq status`, `uq status --rows` and `uq summarize` all take the same one,
//! the `ok` row, whichever part file is read last.

mod runner_support;
use polars::prelude::*;
use runner_support::*;
use uq::results::columns::{read_parquet, write_parquet};

const STUDY: &str = r#"
name = "twice"
model = "noop"
seed = 5

[design]
kind = "lhs"
n = 6

[inputs]
x1 = { dist = "uniform", low = -1.0, high = 1.0 }
"#;

#[test]
fn status_and_summarize_agree_on_a_run_finished_twice() {
    let root = scratch("row-that-counts");
    write(&root, "twice.toml", STUDY);
    uq_ok(&root, &["plan", "twice.toml"]);
    uq_ok(&root, &["run", "results/twice", "--jobs", "1"]);
    let runs = root.join("results/twice/runs");
    // A second row for run 0, same attempt, recorded as failed, in a part file whose name sorts
    // after every other (a reader keeping the last row read would take it).
    let first = std::fs::read_dir(&runs).unwrap().map(|e| e.unwrap().path()).find(|p| p.to_string_lossy().contains("part-000000000")).unwrap();
    let df = read_parquet(&first).unwrap();
    let mut row = df.head(Some(1));
    assert_eq!(row.column("run_id").unwrap().u64().unwrap().get(0), Some(0));
    row.with_column(Column::new("status".into(), ["failed"])).unwrap();
    row.with_column(Column::new("message".into(), ["the other worker's copy"])).unwrap();
    write_parquet(&mut row, &runs.join("part-zzzzzzzzz-other-00000.parquet")).unwrap();

    let status: serde_json::Value = serde_json::from_slice(&uq_ok(&root, &["status", "results/twice", "--json"]).stdout).unwrap();
    assert_eq!((status["ok"].as_u64(), status["failed"].as_u64()), (Some(6), Some(0)), "{status}");
    let rows = String::from_utf8(uq_ok(&root, &["status", "results/twice", "--rows"]).stdout).unwrap();
    let run0: serde_json::Value = serde_json::from_str(rows.lines().next().unwrap()).unwrap();
    assert_eq!((run0["run_id"].as_u64(), run0["status"].as_str()), (Some(0), Some("ok")));
    let summary: serde_json::Value = serde_json::from_slice(&uq_ok(&root, &["summarize", "results/twice", "--json"]).stdout).unwrap();
    assert_eq!((summary["n_ok"].as_u64(), summary["n_failed"].as_u64()), (Some(6), Some(0)), "{summary}");
}
