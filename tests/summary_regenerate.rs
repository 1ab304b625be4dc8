//! The published summaries are remade from their result rows: each committed folder of
//! `results/` (read-only here) copied to a scratch folder and summarized by `uq summarize`
//! gives every number of the committed Parquet tables and `summary.json` bit for bit, and a
//! second copy whose part files are read in another order gives the same numbers again. The
//! committed calibration is remade from its rounds' rows by `uq calibrate` the same way.

use polars::prelude::{DataFrame, DataType, ParquetReader, SerReader};
use std::path::{Path, PathBuf};
use std::process::Command;

const RESULTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/results");
const FOLDER_FILES: [&str; 4] = ["study.toml", "manifest.json", "plan.parquet", "scene.toml"];

/// Copies the folder's plan and rows (not its summary) to `to`; `rename` gives each part file
/// its new name, so the copies are read in different orders.
fn copy_rows(committed: &Path, to: &Path, rename: impl Fn(usize, &str) -> String) -> usize {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to.join("runs")).unwrap();
    for f in FOLDER_FILES {
        std::fs::copy(committed.join(f), to.join(f)).unwrap();
    }
    let mut parts: Vec<PathBuf> = std::fs::read_dir(committed.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
        .collect();
    parts.sort();
    for (k, p) in parts.iter().enumerate() {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        std::fs::copy(p, to.join("runs").join(rename(k, &name))).unwrap();
    }
    parts.len()
}

fn summarize(dir: &Path, resamples: u64, surrogate: bool) {
    let mut args = vec!["summarize".to_string(), dir.display().to_string(), "--bootstrap".into(), resamples.to_string()];
    if surrogate {
        args.push("--surrogate".into());
    }
    let out = Command::new(env!("CARGO_BIN_EXE_uq")).args(&args).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn table(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

/// The summary's Parquet tables, by file name.
fn tables(summary: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(summary)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".parquet"))
        .collect();
    names.sort();
    names
}

/// Every number of two summaries equal to the bit (floats by their bits, nulls as nulls), and
/// every other cell equal.
fn assert_same_numbers(a: &Path, b: &Path) {
    assert!(tables(a).len() >= 5, "{:?}", tables(a));
    assert_eq!(tables(a), tables(b), "the same tables");
    for name in tables(a) {
        let (x, y) = (table(&a.join(&name)), table(&b.join(&name)));
        assert_eq!(x.schema(), y.schema(), "{name}: columns and types");
        assert_eq!(x.height(), y.height(), "{name}: rows");
        for (cx, cy) in x.columns().iter().zip(y.columns()) {
            if cx.dtype() == &DataType::Float64 {
                let bits = |c: &polars::prelude::Column| c.f64().unwrap().iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>();
                assert_eq!(bits(cx), bits(cy), "{name}: column {}", cx.name());
            } else {
                assert!(cx.as_materialized_series().equals_missing(cy.as_materialized_series()), "{name}: column {}", cx.name());
            }
        }
    }
    // serde_json reads floats exactly (float_roundtrip), so equal values are equal bits.
    assert_eq!(json(&a.join("summary.json")), json(&b.join("summary.json")), "summary.json");
}

/// The committed folders (results/README.md): table 2's placement and parameter studies (50 runs
/// each, the default scene), nested study (50 runs, the default scene) and reduced nested study
/// (100 runs), the chaos split, the rolling studies, the reduced-scene numerics sweeps, the
/// placement study with sleeping, and the apparatus width sweep, joint design and its best
/// corner, the default scene's time-step and stiffness sweeps, and the rolling damping sweep.
#[test]
fn the_committed_summaries_are_regenerated_from_their_rows() {
    for folder in ["table2/placement", "table2/parameters", "table2/nested-quick", "table2/nested", "discharge-chaos-quick", "rolling-lipfree", "rolling-calibration", "numerics-dt-reduced", "numerics-stiffness-reduced", "numerics-rest-reduced", "table2/placement-sleep", "numerics-sleep-reduced", "apparatus/width", "numerics-dt", "numerics-stiffness", "apparatus/lhs", "apparatus/corner", "rolling-damping", "rolling-damping-sds", "rolling-sds-reach"] {
        regenerates(folder);
    }
}

fn regenerates(folder: &str) {
    let committed_dir = Path::new(RESULTS).join(folder);
    let committed = committed_dir.join("summary");
    let published = json(&committed.join("summary.json"));
    let resamples = published["bootstrap"]["resamples"].as_u64().unwrap();
    let surrogate = published["surrogate_requested"].as_bool().unwrap_or(false);
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("summary-regenerate").join(folder);
    let (a, b) = (scratch.join("a"), scratch.join("b"));
    let parts = copy_rows(&committed_dir, &a, |_, name| name.to_string());
    // The second copy's part files are named so they are read last-first.
    copy_rows(&committed_dir, &b, |k, name| format!("part-{:06}-{name}", 999_999 - k));
    assert!(parts >= 2, "{folder}: the committed folder has its rows ({parts} part files)");
    summarize(&a, resamples, surrogate);
    summarize(&b, resamples, surrogate);
    assert_same_numbers(&a.join("summary"), &b.join("summary"));
    let regenerated = json(&a.join("summary/summary.json"));
    assert_eq!(published["n_done"], regenerated["n_done"], "{folder}: the committed summary was made from the rows committed beside it");
    assert_same_numbers(&committed, &a.join("summary"));
}

/// Copies a calibration folder without what `uq calibrate` writes from the rows (its report,
/// posterior and the predictive check's summary) and without claims and caches.
fn copy_calibration_rows(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        if ["calibration.json", "posterior.parquet", "report.md", "report.html", "figures", "summary", "claims", "cache"].contains(&name.as_str()) {
            continue;
        }
        if e.file_type().unwrap().is_dir() {
            copy_calibration_rows(&e.path(), &to.join(&name));
        } else {
            std::fs::copy(e.path(), to.join(&name)).unwrap();
        }
    }
}

/// `results/calibration/rolling-width` (studies/calibration-rolling-width.toml): `uq calibrate`
/// on its rows, starting no run, writes its calibration.json and posterior draws again, bit for
/// bit, whether or not its predictive check is in.
#[test]
fn the_committed_calibration_is_remade_from_its_rows() {
    let committed = Path::new(RESULTS).join("calibration/rolling-width");
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("calibration-regenerate");
    let _ = std::fs::remove_dir_all(&scratch);
    copy_calibration_rows(&committed, &scratch);
    let out = Command::new(env!("CARGO_BIN_EXE_uq"))
        .args(["calibrate", "studies/calibration-rolling-width.toml", "--out", &scratch.display().to_string(), "--max-runs", "0"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The predictive check names its folder, which is where each was written.
    let without_folder = |mut v: serde_json::Value| {
        if let Some(p) = v["predictive"].as_object_mut() {
            p.remove("folder");
        }
        v
    };
    let (published, remade) = (without_folder(json(&committed.join("calibration.json"))), without_folder(json(&scratch.join("calibration.json"))));
    assert!(published["rounds"].as_u64().unwrap() >= 1);
    assert_eq!(published, remade, "calibration.json");
    assert_eq!(std::fs::read(committed.join("posterior.parquet")).unwrap(), std::fs::read(scratch.join("posterior.parquet")).unwrap(), "posterior.parquet");
}
