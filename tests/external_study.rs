//! A tiny external study end to end through `uq plan` and `uq run`: the stand-in script as the
//! simulator, results rows with its parsed outputs, a failing command with its stderr tail, a
//! timeout, the frozen templates, and bad input refused (exit 2, nothing written).

mod runner_support;

use polars::prelude::*;
use runner_support::{parts, scratch, uq, uq_ok};
use std::path::{Path, PathBuf};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/external");

/// The stand-in study copied into a scratch folder, with `edit` applied to its text.
fn setup(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let dir = scratch(name);
    for f in ["stand_in.py", "params.txt"] {
        std::fs::copy(Path::new(DATA).join(f), dir.join(f)).unwrap();
    }
    let text = edit(std::fs::read_to_string(Path::new(DATA).join("stand-in.toml")).unwrap());
    std::fs::write(dir.join("study.toml"), text).unwrap();
    dir
}

/// Every row of a results folder's part files: (column name -> column) frames stacked.
fn rows(results: &Path) -> DataFrame {
    let mut all: Option<DataFrame> = None;
    for p in parts(results) {
        let df = ParquetReader::new(std::fs::File::open(&p).unwrap()).finish().unwrap();
        all = Some(match all {
            None => df,
            Some(a) => a.vstack(&df).unwrap(),
        });
    }
    all.expect("some part files")
}

fn f64s(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name).unwrap().f64().unwrap().iter().map(|v| v.unwrap_or(f64::NAN)).collect()
}

fn strings(df: &DataFrame, name: &str) -> Vec<String> {
    df.column(name).unwrap().str().unwrap().iter().map(|v| v.unwrap_or("").to_string()).collect()
}

#[test]
fn plan_and_run_record_the_parsed_outputs() {
    let dir = setup("external-e2e", |s| s);
    uq_ok(&dir, &["plan", "study.toml"]);
    let results = dir.join("results/external-stand-in");
    assert!(results.join("command/params.txt").is_file() && results.join("command/stand_in.py").is_file(), "files frozen");
    // What runs is what was planned: breaking the original template now changes nothing.
    std::fs::write(dir.join("params.txt"), "x9 = {x9}\n").unwrap();
    uq_ok(&dir, &["run", "results/external-stand-in", "--jobs", "2"]);
    let df = rows(&results);
    assert_eq!(df.height(), 6);
    assert!(strings(&df, "status").iter().all(|s| s == "ok"), "{:?}", strings(&df, "message"));
    let (x1, x2) = (f64s(&df, "x1"), f64s(&df, "x2"));
    let (y, z, y2, w) = (f64s(&df, "y"), f64s(&df, "z"), f64s(&df, "y2"), f64s(&df, "w"));
    for i in 0..6 {
        // Inputs went out as text and outputs came back as text: exact to the bit.
        let yi = x1[i] + 10.0 * x2[i];
        assert_eq!(y[i].to_bits(), yi.to_bits(), "row {i}");
        assert_eq!(z[i].to_bits(), (x1[i] * x2[i]).to_bits());
        assert_eq!(y2[i].to_bits(), (2.0 * yi).to_bits());
        assert_eq!(w[i].to_bits(), (x1[i] - x2[i]).to_bits());
    }
    // The row's CPU time is the simulator's: the worker thread only polls it (well under a
    // millisecond), while a Python start-up alone takes more than 5 ms of CPU. It cannot exceed
    // the run's wall time (one single-threaded process at a time).
    for (c, t) in f64s(&df, "cpu_s").into_iter().zip(f64s(&df, "wall_s")) {
        assert!(c > 0.005 && c <= t, "cpu_s {c} s, wall_s {t} s");
    }
    // Successful runs leave no folders behind.
    let left = std::fs::read_dir(results.join("command-runs")).map(|d| d.count()).unwrap_or(0);
    assert_eq!(left, 0);
}

#[test]
fn a_failing_command_is_recorded_with_its_stderr_tail() {
    let dir = setup("external-fail", |s| s.replace("mode = 0.0", "mode = 1.0").replace("n = 6", "n = 2"));
    uq_ok(&dir, &["plan", "study.toml"]);
    let out = uq(&dir, &["run", "results/external-stand-in"]).output().unwrap();
    let results = dir.join("results/external-stand-in");
    let df = rows(&results);
    assert_eq!(df.height(), 2, "uq run: {}", String::from_utf8_lossy(&out.stderr));
    for (id, (status, message)) in
        df.column("run_id").unwrap().u64().unwrap().into_no_null_iter().zip(strings(&df, "status").into_iter().zip(strings(&df, "message")))
    {
        assert_eq!(status, "failed");
        assert!(message.starts_with(&format!("run {id}: `python3 stand_in.py` exited with status 3; stderr tail:")), "{message}");
        assert!(message.contains("solver: giving up"), "{message}");
        let kept = results.join(format!("command-runs/run-{id:06}"));
        assert!(kept.join("stderr.txt").is_file(), "failed run folder kept: {}", kept.display());
    }
    assert!(f64s(&df, "y").iter().all(|v| v.is_nan()));
}

#[test]
fn run_timeout_kills_a_hanging_command() {
    let dir = setup("external-timeout", |s| s.replace("mode = 0.0", "mode = 2.0").replace("n = 6", "n = 1"));
    uq_ok(&dir, &["plan", "study.toml"]);
    let t = std::time::Instant::now();
    let _ = uq(&dir, &["run", "results/external-stand-in", "--run-timeout", "0.5"]).output().unwrap();
    assert!(t.elapsed().as_secs_f64() < 20.0, "the stand-in's 60 s sleep was cut short");
    let df = rows(&dir.join("results/external-stand-in"));
    assert_eq!(strings(&df, "status"), ["timeout"]);
    assert!(strings(&df, "message")[0].contains("killed at the run's time limit"), "{:?}", strings(&df, "message"));
}

#[test]
fn bad_input_is_refused_by_plan_with_nothing_written() {
    type Edit = Box<dyn Fn(String) -> String>;
    let cases: [(&str, Edit, &str); 3] = [
        ("external-bad-placeholder", Box::new(|s: String| s.replace("templates = [\"params.txt\"]", "templates = [\"bad.txt\"]")), "command.templates: bad.txt line 1: {x3} names no input of the study"),
        ("external-bad-program", Box::new(|s: String| s.replace("run = [\"python3\"", "run = [\"no-such-simulator-xyz\"")), "command.run: program \"no-such-simulator-xyz\" is not found on PATH"),
        ("external-no-table", Box::new(|s: String| s[..s.find("[command]").unwrap()].to_string()), "command: model command needs a [command] table"),
    ];
    for (name, edit, expected) in cases {
        let dir = setup(name, edit);
        std::fs::write(dir.join("bad.txt"), "x3 = {x3}\n").unwrap();
        let out = uq(&dir, &["plan", "study.toml"]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains("study.toml: ") && err.contains(expected), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(!dir.join("results").exists(), "{name}: nothing written");
    }
}

#[test]
#[ignore = "needs LAMMPS (lmp on PATH): cargo test --test external_study -- --ignored"]
fn the_lammps_study_plans_the_same_samples_as_uqs_own() {
    // Paired comparison needs sample k to have the same inputs and placement seed in both engines.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = scratch("external-paired");
    let (a, b) = (dir.join("uq"), dir.join("lammps"));
    let (pa, pb) = (root.join("studies/table2-parameters.toml"), root.join("studies/lammps/table2-parameters-lammps.toml"));
    // Planning checks that `lmp` is on PATH; without it the paired plan cannot be made.
    assert!(on_path("lmp"), "lmp is not on PATH (apt-get install -y lammps)");
    uq_ok(&dir, &["plan", pa.to_str().unwrap(), "--out", a.to_str().unwrap()]);
    uq_ok(&dir, &["plan", pb.to_str().unwrap(), "--out", b.to_str().unwrap()]);
    let read = |d: &Path| ParquetReader::new(std::fs::File::open(d.join("plan.parquet")).unwrap()).finish().unwrap();
    let (da, db) = (read(&a), read(&b));
    assert_eq!(da.height(), 50);
    assert_eq!(da.get_column_names(), db.get_column_names());
    for c in da.columns() {
        assert!(c.equals(db.column(c.name()).unwrap()), "column {} differs between the two plans", c.name());
    }
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(program).is_file()))
}

#[test]
fn a_template_edited_after_planning_is_detected() {
    let dir = setup("external-edited", |s| s.replace("n = 6", "n = 2"));
    uq_ok(&dir, &["plan", "study.toml"]);
    let results = dir.join("results/external-stand-in");
    let manifest: serde_json::Value = serde_json::from_slice(&std::fs::read(results.join("manifest.json")).unwrap()).unwrap();
    let hashes = manifest["command_sha256"].as_object().expect("the plan hashes the command files");
    assert_eq!(hashes.keys().collect::<Vec<_>>(), ["params.txt", "stand_in.py"]);
    // The hash is the frozen file's sha256 (a second method: the sha2 crate directly).
    let frozen = std::fs::read(results.join("command/params.txt")).unwrap();
    use sha2::Digest;
    let want: String = sha2::Sha256::digest(&frozen).iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(hashes["params.txt"].as_str(), Some(want.as_str()));

    // Planning again after editing the original template is a different plan, named.
    let original = std::fs::read_to_string(dir.join("params.txt")).unwrap();
    std::fs::write(dir.join("params.txt"), format!("{original}# edited\n")).unwrap();
    let out = uq(&dir, &["plan", "study.toml"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("different command file (params.txt)"), "{err}");
    std::fs::write(dir.join("params.txt"), &original).unwrap();
    uq_ok(&dir, &["plan", "study.toml"]); // the same files again: already planned

    // The frozen copy edited after planning: `uq run` refuses before any run, naming the file.
    std::fs::write(results.join("command/params.txt"), [frozen.as_slice(), b"# edited\n"].concat()).unwrap();
    let out = uq(&dir, &["run", "results/external-stand-in"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("command/params.txt: this frozen file was edited after planning"), "{err}");
    assert!(parts(&results).is_empty(), "no run started");
    // Restored, the folder runs.
    std::fs::write(results.join("command/params.txt"), &frozen).unwrap();
    uq_ok(&dir, &["run", "results/external-stand-in"]);
    assert_eq!(rows(&results).height(), 2);
}
