//! Results folders written by the tests themselves, exactly as `docs/results-format.md` says,
//! so the summaries are checked against rows whose answers the test knows.
#![allow(dead_code)]

use polars::prelude::{Column, DataFrame, ParquetWriter};
use std::path::{Path, PathBuf};

/// One planned run and, if it finished, its result.
#[derive(Debug, Clone)]
pub struct Row {
    pub run_id: u64,
    pub block: String,
    pub sample: u64,
    pub replicate: u64,
    pub seed_placement: u64,
    pub inputs: Vec<f64>,
    /// `None`: not run yet.
    pub result: Option<RunResult>,
}

#[derive(Debug, Clone)]
pub struct RunResult {
    pub status: String,
    pub attempt: u64,
    pub outputs: Vec<f64>,
}

impl RunResult {
    pub fn ok(outputs: Vec<f64>) -> Option<RunResult> {
        Some(RunResult { status: "ok".into(), attempt: 1, outputs })
    }
}

pub struct Folder {
    pub dir: PathBuf,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

/// A fresh, empty folder under the test target's temporary directory.
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("summary-{name}"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_parquet(path: &Path, columns: Vec<Column>) {
    let height = columns.first().map_or(0, |c| c.len());
    let mut df = DataFrame::new(height, columns).unwrap();
    let file = std::fs::File::create(path).unwrap();
    ParquetWriter::new(file).finish(&mut df).unwrap();
}

fn plan_columns(rows: &[&Row], inputs: &[String]) -> Vec<Column> {
    let mut c = vec![
        Column::new("run_id".into(), rows.iter().map(|r| r.run_id).collect::<Vec<u64>>()),
        Column::new("block".into(), rows.iter().map(|r| r.block.clone()).collect::<Vec<String>>()),
        Column::new("sample".into(), rows.iter().map(|r| r.sample).collect::<Vec<u64>>()),
        Column::new("replicate".into(), rows.iter().map(|r| r.replicate).collect::<Vec<u64>>()),
        Column::new("seed_run".into(), rows.iter().map(|r| r.run_id.wrapping_mul(0x9E37_79B9)).collect::<Vec<u64>>()),
        Column::new("seed_placement".into(), rows.iter().map(|r| r.seed_placement).collect::<Vec<u64>>()),
    ];
    for (j, name) in inputs.iter().enumerate() {
        c.push(Column::new(name.as_str().into(), rows.iter().map(|r| r.inputs[j]).collect::<Vec<f64>>()));
    }
    c
}

/// Writes `study.toml`, `manifest.json`, `plan.parquet` and the finished rows as part files of
/// `per_part` rows each, the parts holding the rows in `order` (a permutation, so tests can
/// check that file and row order do not matter).
pub fn write(dir: &Path, study_toml: &str, inputs: &[&str], outputs: &[&str], rows: &[Row], per_part: usize, order: &[usize]) -> Folder {
    let inputs: Vec<String> = inputs.iter().map(|s| s.to_string()).collect();
    let outputs: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
    std::fs::write(dir.join("study.toml"), study_toml).unwrap();
    // The manifest as `uq plan` writes it: every input a uniform over its planned range (the
    // summaries read only names, ranges and ties from it), the design from the study file.
    let study: toml::Table = toml::from_str(study_toml).unwrap_or_default();
    let design = study.get("design").map(|d| serde_json::to_value(d).unwrap()).unwrap_or(serde_json::json!({"kind": "mc", "n": rows.len()}));
    let notes: Vec<serde_json::Value> = inputs
        .iter()
        .enumerate()
        .map(|(j, n)| {
            let (lo, hi) = rows.iter().map(|r| r.inputs[j]).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            serde_json::json!({"name": n, "dist": {"dist": "uniform", "low": lo, "high": hi}, "mean": 0.5 * (lo + hi), "sd": (hi - lo) / 12f64.sqrt(), "planned_min": lo, "planned_max": hi})
        })
        .collect();
    let manifest = serde_json::json!({
        "study": "test-study",
        "study_sha256": "",
        "scene_sha256": null,
        "model": "test",
        "seed": study.get("seed").and_then(|s| s.as_integer()).unwrap_or(7),
        "design": design,
        "inputs": notes,
        "varied": inputs,
        "outputs": outputs,
        "primary_outputs": outputs,
        "n_samples": rows.len(),
        "n_runs": rows.len(),
        "claim_chunk": 1,
        "code_version": uq::CODE_VERSION,
        "friction": [],
    });
    std::fs::write(dir.join("manifest.json"), serde_json::to_string_pretty(&manifest).unwrap()).unwrap();
    write_parquet(&dir.join("plan.parquet"), plan_columns(&rows.iter().collect::<Vec<_>>(), &inputs));

    std::fs::create_dir_all(dir.join("runs")).unwrap();
    let done: Vec<&Row> = order.iter().map(|&i| &rows[i]).filter(|r| r.result.is_some()).collect();
    for (p, chunk) in done.chunks(per_part.max(1)).enumerate() {
        let mut c = plan_columns(chunk, &inputs);
        let res = |r: &&Row| r.result.clone().unwrap();
        c.push(Column::new("status".into(), chunk.iter().map(|r| res(r).status).collect::<Vec<String>>()));
        c.push(Column::new(
            "message".into(),
            chunk.iter().map(|r| if res(r).status == "ok" { String::new() } else { "test failure".into() }).collect::<Vec<String>>(),
        ));
        c.push(Column::new("wall_s".into(), chunk.iter().map(|r| 0.001 * (r.run_id % 7) as f64).collect::<Vec<f64>>()));
        c.push(Column::new("worker".into(), chunk.iter().map(|_| "test:1".to_string()).collect::<Vec<String>>()));
        c.push(Column::new("code_version".into(), chunk.iter().map(|_| uq::CODE_VERSION.to_string()).collect::<Vec<String>>()));
        c.push(Column::new("attempt".into(), chunk.iter().map(|r| res(r).attempt).collect::<Vec<u64>>()));
        for (k, name) in outputs.iter().enumerate() {
            c.push(Column::new(name.as_str().into(), chunk.iter().map(|r| res(r).outputs[k]).collect::<Vec<f64>>()));
        }
        write_parquet(&dir.join("runs").join(format!("part-{p:05}.parquet")), c);
    }
    Folder { dir: dir.to_path_buf(), inputs, outputs }
}

/// Appends one more part file (e.g. a retry with a higher attempt).
pub fn append_part(folder: &Folder, name: &str, rows: &[Row]) {
    let refs: Vec<&Row> = rows.iter().collect();
    let mut c = plan_columns(&refs, &folder.inputs);
    let res = |r: &&Row| r.result.clone().unwrap();
    c.push(Column::new("status".into(), refs.iter().map(|r| res(r).status).collect::<Vec<String>>()));
    c.push(Column::new("message".into(), refs.iter().map(|_| String::new()).collect::<Vec<String>>()));
    c.push(Column::new("wall_s".into(), refs.iter().map(|_| 0.5).collect::<Vec<f64>>()));
    c.push(Column::new("worker".into(), refs.iter().map(|_| "test:2".to_string()).collect::<Vec<String>>()));
    c.push(Column::new("code_version".into(), refs.iter().map(|_| uq::CODE_VERSION.to_string()).collect::<Vec<String>>()));
    c.push(Column::new("attempt".into(), refs.iter().map(|r| res(r).attempt).collect::<Vec<u64>>()));
    for (k, name) in folder.outputs.iter().enumerate() {
        c.push(Column::new(name.as_str().into(), refs.iter().map(|r| res(r).outputs[k]).collect::<Vec<f64>>()));
    }
    write_parquet(&folder.dir.join("runs").join(name), c);
}

/// A deterministic permutation of `0..n` (a multiplicative stride coprime to n), so part files
/// hold rows out of run order.
pub fn scrambled(n: usize) -> Vec<usize> {
    let mut stride = 7919 % n.max(1);
    while n > 1 && gcd(stride, n) != 1 {
        stride += 1;
    }
    (0..n).map(|i| (i * stride.max(1) + 3) % n.max(1)).collect()
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The Ishigami function (a = 7, b = 0.1) on [-pi, pi]^3.
pub fn ishigami(x: &[f64]) -> f64 {
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
}

/// Rows of a Saltelli design of base size `n` over [-pi, pi]^3 with Ishigami outputs, labelled
/// as a plan labels them (`A`, `B`, `AB:<input>`).
pub fn ishigami_saltelli(n: usize) -> Vec<Row> {
    let names = ["x1", "x2", "x3"];
    let design = uq::stats::design::saltelli(n, 3, 11).unwrap();
    design
        .points
        .rows()
        .zip(&design.labels)
        .enumerate()
        .map(|(id, (u, label))| {
            let x: Vec<f64> = u.iter().map(|u| std::f64::consts::PI * (2.0 * u - 1.0)).collect();
            let block = match label.block {
                uq::stats::design::Block::A => "A".to_string(),
                uq::stats::design::Block::B => "B".to_string(),
                uq::stats::design::Block::AB(i) => format!("AB:{}", names[i]),
            };
            Row {
                run_id: id as u64,
                block,
                sample: label.sample as u64,
                replicate: 0,
                seed_placement: 1,
                result: RunResult::ok(vec![ishigami(&x)]),
                inputs: x,
            }
        })
        .collect()
}

/// Reads a Parquet table of a summary.
pub fn read_table(path: &Path) -> DataFrame {
    use polars::prelude::{ParquetReader, SerReader};
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

pub fn f64_col(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name).unwrap().f64().unwrap().iter().map(|v| v.unwrap_or(f64::NAN)).collect()
}

pub fn str_col(df: &DataFrame, name: &str) -> Vec<String> {
    df.column(name).unwrap().str().unwrap().iter().map(|v| v.unwrap_or("").to_string()).collect()
}
