//! What `uq summarize` writes: the report files, self-contained HTML with inline SVG, the same
//! bytes every time and whatever the order of rows and part files, the CLI's JSON and its exit
//! code on bad input.

mod summary_support;

use std::path::Path;
use std::process::Command;
use summary_support::*;

const STUDY: &str = "name = \"lhs-test\"\nmodel = \"test\"\nseed = 19\n[design]\nkind = \"lhs\"\nn = 120\n\n[validation]\noutput = \"y\"\nexperiment = { n = 50, min = -1.0, max = 9.0, mean = 4.0, sd = 1.5 }\n";

/// Rows of a simple model `y = 4 + 2 a - b + 0.5 a b` with `a`, `b` on a grid-like spread, and one
/// failed run.
fn rows() -> Vec<Row> {
    (0..120u64)
        .map(|id| {
            let a = ((id * 37) % 120) as f64 / 120.0 * 2.0 - 1.0;
            let b = ((id * 53 + 11) % 120) as f64 / 120.0 * 2.0 - 1.0;
            let y = 4.0 + 2.0 * a - b + 0.5 * a * b;
            let result = if id == 17 {
                Some(RunResult { status: "not_settled".into(), attempt: 1, outputs: vec![f64::NAN, 3.0] })
            } else {
                RunResult::ok(vec![y, 3.0])
            };
            Row { run_id: id, block: "lhs".into(), sample: id, replicate: 0, seed_placement: id, inputs: vec![a, b, 0.25], result }
        })
        .collect()
}

fn folder(name: &str, per_part: usize, order: &[usize]) -> std::path::PathBuf {
    let dir = fresh_dir(name);
    write(&dir, STUDY, &["a", "b", "fixed"], &["y", "particles"], &rows(), per_part, order);
    dir
}

fn read_all(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for sub in ["", "figures"] {
        let d = dir.join(sub);
        let mut names: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_file()).collect();
        names.sort();
        for p in names {
            out.push((p.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(&p).unwrap()));
        }
    }
    out
}

#[test]
fn report_files_exist_and_html_is_self_contained() {
    let dir = folder("files", 7, &scrambled(120));
    let s = uq::summary::summarize_to_folder(&dir, &uq::summary::Options::default()).unwrap();
    let sum = dir.join("summary");
    for f in ["report.md", "report.html", "summary.json", "distribution.parquet", "validation.parquet", "sensitivity.parquet", "sobol.parquet", "variance_split.parquet"] {
        assert!(sum.join(f).is_file(), "{f} written");
    }
    let html = std::fs::read_to_string(sum.join("report.html")).unwrap();
    assert!(html.matches("<svg").count() >= 4, "histogram, CDF, scatter and tornado are inlined");
    assert!(!html.contains("src=") && !html.contains("<link"), "nothing is fetched from elsewhere");
    let md = std::fs::read_to_string(sum.join("report.md")).unwrap();
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let file = line.rsplit_once("](").unwrap().1.trim_end_matches(')');
        assert!(sum.join(file).is_file(), "{file} linked from report.md exists");
    }
    assert!(md.contains("119 ok, 1 failed: 1 not_settled"), "counts are stated");
    // Only the varied inputs get sensitivities; `fixed` has none.
    assert_eq!(s.varied_inputs, ["a", "b"]);
    assert!(s.sensitivity.iter().all(|c| c.input != "fixed"));
    // No temporary folders are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).filter(|n| n.to_string_lossy().starts_with(".summary")).collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn same_rows_give_the_same_bytes_in_any_order() {
    let a = folder("bytes-a", 7, &scrambled(120));
    let b = folder("bytes-b", 120, &(0..120).rev().collect::<Vec<_>>());
    let opts = uq::summary::Options::default();
    uq::summary::summarize_to_folder(&a, &opts).unwrap();
    let first = read_all(&a.join("summary"));
    uq::summary::summarize_to_folder(&a, &opts).unwrap();
    assert_eq!(first, read_all(&a.join("summary")), "summarizing twice gives identical files");

    uq::summary::summarize_to_folder(&b, &opts).unwrap();
    let other = read_all(&b.join("summary"));
    // The report names its folder; every table, the JSON and the figures must match exactly.
    let comparable = |files: &[(String, Vec<u8>)]| -> Vec<(String, Vec<u8>)> {
        files.iter().filter(|(n, _)| !n.starts_with("report.")).cloned().collect()
    };
    assert_eq!(comparable(&first), comparable(&other), "row and part-file order do not matter");
}

#[test]
fn cli_prints_the_headline_json() {
    let dir = folder("cli", 30, &scrambled(120));
    let out = Command::new(env!("CARGO_BIN_EXE_uq")).args(["summarize", dir.to_str().unwrap(), "--json", "--bootstrap", "200"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((v["n_runs"].as_u64(), v["n_ok"].as_u64(), v["n_failed"].as_u64()), (Some(120), Some(119), Some(1)));
    let y = &v["distribution"]["y"];
    for key in ["n", "min", "max", "mean", "sd"] {
        assert!(y[key].is_number(), "distribution.y.{key}");
    }
    assert_eq!(y["n"], 119);
    assert_eq!(v["bootstrap"]["resamples"], 200);
    assert_eq!(v["sobol"].as_array().unwrap().len(), 0, "no Saltelli design, no Sobol indices");
    assert!(v["validation"]["E"].is_number());
}

#[test]
fn bad_validation_table_exits_2_and_writes_nothing() {
    let dir = fresh_dir("bad");
    let study = STUDY.replace("output = \"y\"", "output = \"angle\"");
    write(&dir, &study, &["a", "b", "fixed"], &["y", "particles"], &rows(), 60, &scrambled(120));
    let out = Command::new(env!("CARGO_BIN_EXE_uq")).args(["summarize", dir.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("study.toml") && err.contains("validation.output") && err.contains("`angle` is not an output"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(!dir.join("summary").exists());

    let dir = fresh_dir("bad-sd");
    let study = STUDY.replace("sd = 1.5", "sd = 0");
    write(&dir, &study, &["a", "b", "fixed"], &["y", "particles"], &rows(), 60, &scrambled(120));
    let out = Command::new(env!("CARGO_BIN_EXE_uq")).args(["summarize", dir.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("validation.experiment.sd: 0 is outside the allowed range (0, inf)"));
    assert!(!dir.join("summary").exists());
}

#[test]
fn a_folder_without_a_plan_exits_2() {
    let dir = fresh_dir("not-a-folder");
    let out = Command::new(env!("CARGO_BIN_EXE_uq")).args(["summarize", dir.to_str().unwrap()]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a results folder"));
    assert!(!dir.join("summary").exists());
}
