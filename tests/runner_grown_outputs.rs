//! A results folder planned by an older version of a model, whose outputs have since grown (the
//! repose box added its energy balance), still resumes and summarizes: the new rows carry the new
//! columns, the older rows read them as missing (NaN). A model that dropped a planned output is
//! refused. The old version is reproduced exactly: its manifest lists fewer outputs and its part
//! files lack the new output column and the run column added since (`cpu_s`).

mod runner_support;
use runner_support::*;
use std::path::Path;
use uq::results::columns::{read_parquet, write_parquet};
use uq::results::Results;

const STUDY: &str = r#"
name = "grown"
model = "noop"
seed = 11

[design]
kind = "lhs"
n = 6

[inputs]
x1 = { dist = "uniform", low = 0.0, high = 1.0 }
"#;

/// Rewrites the folder as the older version (outputs `y` only, no `cpu_s`) would have left it.
fn make_old(results: &Path, manifest_outputs: &[&str]) {
    let file = results.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    m["outputs"] = serde_json::json!(manifest_outputs);
    m["primary_outputs"] = serde_json::json!(["y"]);
    std::fs::write(&file, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
    for part in parts(results) {
        let mut df = read_parquet(&part).unwrap().drop_many(["u", "cpu_s"]);
        write_parquet(&mut df, &part).unwrap();
    }
}

#[test]
fn a_folder_of_an_older_model_version_resumes_and_reads_missing_columns_as_nan() {
    let root = scratch("grown-outputs");
    write(&root, "grown.toml", STUDY);
    uq_ok(&root, &["plan", "grown.toml", "--out", "r"]);
    let dir = root.join("r");
    uq_ok(&root, &["run", "r", "--jobs", "1", "--max-runs", "3"]);
    make_old(&dir, &["y"]);

    uq_ok(&root, &["run", "r", "--jobs", "1"]);
    let r = Results::read(&dir).unwrap();
    assert_eq!(r.outputs, ["y", "u"], "the manifest's outputs, then the columns newer rows added");
    assert_eq!(r.finished.len(), 6);
    let (old, new): (Vec<_>, Vec<_>) = r.finished.values().partition(|f| f.run_id < 3);
    assert_eq!(old.len(), 3);
    for f in &old {
        assert!(f.ok() && f.outputs[0].is_finite() && f.outputs[1].is_nan() && f.cpu_s.is_nan(), "old row {f:?}");
    }
    for f in &new {
        // u is the first uniform of the run's generator: in (0, 1).
        assert!(f.ok() && f.outputs[0].is_finite() && f.outputs[1] > 0.0 && f.outputs[1] < 1.0, "new row {f:?}");
        // One thread ran the model: its CPU time is at most the run's wall time.
        assert!(f.cpu_s >= 0.0 && f.cpu_s <= f.wall_s, "new row's cpu_s {} s, wall_s {} s", f.cpu_s, f.wall_s);
    }
    // y = x1 in every row, old or new: the old rows were read in full.
    for (p, f) in r.plan.iter().zip(r.finished.values()) {
        assert_eq!(p.values[r.inputs.iter().position(|n| n == "x1").unwrap()], f.outputs[0]);
    }
    uq_ok(&root, &["summarize", "r"]);
}

#[test]
fn a_model_that_dropped_a_planned_output_is_refused() {
    let root = scratch("dropped-output");
    write(&root, "grown.toml", STUDY);
    uq_ok(&root, &["plan", "grown.toml", "--out", "r"]);
    make_old(&root.join("r"), &["y", "u", "gone"]);
    let out = uq(&root, &["run", "r", "--jobs", "1"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no longer reports output gone"), "{err}");
}
