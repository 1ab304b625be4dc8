//! The shipped analytic studies through the real chain: `uq plan`, `uq run`, `uq summarize
//! --json`, against exact Sobol indices; a partly run Saltelli study summarizes whole samples.

use std::path::{Path, PathBuf};
use std::process::Command;

fn uq(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_uq")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap();
    assert!(out.status.success(), "uq {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

fn planned(study: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("summary-e2e-{name}"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    uq(&["plan", study, "--out", dir.to_str().unwrap()]);
    dir
}

fn summary_json(dir: &Path) -> serde_json::Value {
    let out = uq(&["summarize", dir.to_str().unwrap(), "--json"]);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn indices(v: &serde_json::Value, key: &str) -> Vec<f64> {
    v["sobol"].as_array().unwrap().iter().map(|s| s[key].as_f64().unwrap()).collect()
}

#[test]
fn ishigami_study_gives_the_exact_indices() {
    let dir = planned("studies/ishigami.toml", "ishigami");
    uq(&["run", dir.to_str().unwrap(), "--jobs", "2"]);
    let v = summary_json(&dir);
    assert_eq!((v["n_runs"].as_u64(), v["n_ok"].as_u64(), v["n_failed"].as_u64()), (Some(40960), Some(40960), Some(0)));
    // Exact: S1 = V1/V, V2/V, 0; ST = (V1 + V13)/V, V2/V, V13/V for a = 7, b = 0.1.
    let pi4 = std::f64::consts::PI.powi(4);
    let (v1, v2, v13) = (0.5 * (1.0 + 0.1 * pi4 / 5.0f64).powi(2), 49.0 / 8.0, 0.01 * pi4 * pi4 * (1.0 / 18.0 - 1.0 / 50.0));
    let var = v1 + v2 + v13;
    let (s1, st) = ([v1 / var, v2 / var, 0.0], [(v1 + v13) / var, v2 / var, v13 / var]);
    let inputs: Vec<&str> = v["sobol"].as_array().unwrap().iter().map(|s| s["input"].as_str().unwrap()).collect();
    assert_eq!(inputs, ["x1", "x2", "x3"], "the fixed inputs a and b get no indices");
    for (j, (got, want)) in indices(&v, "S1").iter().zip(s1).enumerate() {
        assert!((got - want).abs() < 0.02, "S1 x{}: {got} vs {want}", j + 1);
    }
    for (j, (got, want)) in indices(&v, "ST").iter().zip(st).enumerate() {
        assert!((got - want).abs() < 0.02, "ST x{}: {got} vs {want}", j + 1);
    }
}

#[test]
fn sobol_g_study_gives_the_exact_first_order_indices() {
    let dir = planned("studies/sobol-g.toml", "sobol-g");
    uq(&["run", dir.to_str().unwrap(), "--jobs", "2"]);
    let v = summary_json(&dir);
    let a = [78.0, 12.0, 0.5, 2.0, 97.0, 33.0];
    let vi: Vec<f64> = a.iter().map(|a: &f64| 1.0 / (3.0 * (1.0 + a).powi(2))).collect();
    let var = vi.iter().map(|v| 1.0 + v).product::<f64>() - 1.0;
    for (j, got) in indices(&v, "S1").iter().enumerate() {
        let want = vi[j] / var;
        assert!((got - want).abs() < 0.02, "S1 x{}: {got} vs {want}", j + 1);
    }
}

#[test]
fn a_partly_run_saltelli_study_uses_whole_samples() {
    let dir = planned("studies/ishigami.toml", "ishigami-partial");
    uq(&["run", dir.to_str().unwrap(), "--jobs", "1", "--max-runs", "1003"]);
    let v = summary_json(&dir);
    let done = v["n_done"].as_u64().unwrap();
    assert!((1003..40960).contains(&done), "{done}");
    assert_eq!(v["n_pending"].as_u64().unwrap(), 40960 - done);
    // Five blocks per sample: the used runs are a multiple of 5, the rest of the done ones dropped.
    let used = v["n_used"].as_u64().unwrap();
    assert_eq!(used % 5, 0);
    assert_eq!(used + v["n_dropped"].as_u64().unwrap(), done);
    assert!(v["sobol"].as_array().unwrap().iter().all(|s| s["N"].as_u64().unwrap() == used / 5));
}
