//! The per-level analysis of grid studies through the real chain (`uq plan`, `uq run`,
//! `uq summarize --json`) on the `refinement` model, `y = y0 + c h^p + sigma z` with `z` from the
//! placement seed, whose bias, observed order, extrapolation, GCI and inverse are known exactly.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn uq_raw(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_uq")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap()
}

fn uq(args: &[&str]) -> Output {
    let out = uq_raw(args);
    assert!(out.status.success(), "uq {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("summary-levels-{name}"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `study` into a fresh folder, plans, runs and summarizes it; returns the folder and JSON.
fn study(name: &str, study: &str) -> (PathBuf, Value) {
    let dir = tmp(name);
    let file = dir.join("study.toml");
    std::fs::write(&file, study).unwrap();
    let results = dir.join("results");
    uq(&["plan", file.to_str().unwrap(), "--out", results.to_str().unwrap()]);
    uq(&["run", results.to_str().unwrap(), "--jobs", "1"]);
    let out = uq(&["summarize", results.to_str().unwrap(), "--json"]);
    (results, serde_json::from_slice(&out.stdout).unwrap())
}

fn grid(name: &str, h: &str, replicates: u32, placement: &str, inputs: &str, rest: &str) -> String {
    format!(
        "name = \"{name}\"\nmodel = \"refinement\"\nseed = 11\n[design]\nkind = \"grid\"\nreplicates = {replicates}\nplacement = \"{placement}\"\n[inputs]\nh = {{ dist = \"values\", values = {h} }}\n{inputs}\n{rest}"
    )
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn noiseless_refinement_gives_the_exact_bias_order_extrapolation_and_gci() {
    // y = 10 + 2 h^2: bias against h = 1/8 is 2 (h^2 - 1/64); p = 2; f_ext = 10;
    // GCI = 1.25 |f(1/4) - f(1/8)| / (2^2 - 1).
    let s = grid(
        "exact",
        "[1.0, 0.5, 0.25, 0.125]",
        3,
        "nested",
        "y0 = 10.0\nc = 2.0\np = 2.0",
        "[levels]\ncost = \"steps\"\n[levels.convergence]\nreference = 0.125\ntolerance = 0.2\n",
    );
    let (_, v) = study("exact", &s);
    let lv = &v["levels"];
    assert_eq!(lv["inputs"], serde_json::json!(["h"]));
    assert_eq!(lv["paired"], false);
    let levels = lv["levels"].as_array().unwrap();
    let hs: Vec<f64> = levels.iter().map(|l| f(&l["values"]["h"])).collect();
    assert_eq!(hs, [0.125, 0.25, 0.5, 1.0], "levels in ascending order");
    let y = |h: f64| 10.0 + 2.0 * h * h;
    for l in levels {
        let h = f(&l["values"]["h"]);
        assert_eq!((l["n_runs"].as_u64(), l["n_ok"].as_u64()), (Some(3), Some(3)));
        assert!((f(&l["mean"]["value"]) - y(h)).abs() < 1e-12);
        let bias = y(h) - y(0.125);
        // Without noise every resample has the level's mean: the interval is the point.
        for end in ["value", "lo", "hi"] {
            assert!((f(&l["bias"][end]) - bias).abs() < 1e-12, "{h}: {end} {}", l["bias"]);
        }
        assert!((f(&l["bias_bound"]) - bias.abs()).abs() < 1e-12);
        assert!((f(&l["cost"]) - 1.0 / h).abs() < 1e-12, "steps = 1/h");
    }
    let c = &lv["convergence"];
    assert_eq!(c["reference"], "h = 0.125");
    assert_eq!(c["below_tolerance"], serde_json::json!(["h = 0.125", "h = 0.25"]), "bias 0.094 < 0.2 < 0.469");
    assert_eq!(c["recommended"], "h = 0.25", "the cheaper of the two");
    let sr = &c["series"];
    assert_eq!((sr["behaviour"].as_str(), sr["spacing"].as_str(), sr["constant_ratio"].as_bool()), (Some("monotone"), Some("value"), Some(true)));
    assert!((f(&sr["p"]["value"]) - 2.0).abs() < 1e-9, "{}", sr["p"]);
    assert!((f(&sr["extrapolated"]["value"]) - 10.0).abs() < 1e-9);
    assert!((f(&sr["gci"]) - 1.25 * (y(0.25) - y(0.125)) / 3.0).abs() < 1e-12);
}

#[test]
fn shared_placements_pair_the_levels_and_nested_ones_carry_the_noise() {
    // sigma = 1, 12 placements. Shared: every level sees the same z, so each bias is exact and
    // its interval the point. Nested: the difference of two means of 12 carries sd sqrt(2/12);
    // the interval must hold the true bias and be about 2 * 1.96 * 0.408 = 1.6 wide.
    let inputs = "y0 = 0.0\nc = 1.0\np = 1.0\nsigma = 1.0";
    let conv = "[levels]\n[levels.convergence]\nreference = 1.0\ntolerance = 0.5\n";
    let (_, shared) = study("shared", &grid("shared", "[1.0, 2.0, 4.0]", 12, "shared", inputs, conv));
    let (_, nested) = study("nested", &grid("nested", "[1.0, 2.0, 4.0]", 12, "nested", inputs, conv));
    assert_eq!((shared["levels"]["paired"].as_bool(), nested["levels"]["paired"].as_bool()), (Some(true), Some(false)));
    for (l, truth) in shared["levels"]["levels"].as_array().unwrap().iter().zip([0.0, 1.0, 3.0]) {
        for end in ["value", "lo", "hi"] {
            assert!((f(&l["bias"][end]) - truth).abs() < 1e-12, "{}", l["bias"]);
        }
    }
    for (l, truth) in nested["levels"]["levels"].as_array().unwrap().iter().zip([0.0, 1.0, 3.0]).skip(1) {
        let (lo, hi) = (f(&l["bias"]["lo"]), f(&l["bias"]["hi"]));
        assert!(lo < truth && truth < hi, "{truth} outside [{lo}, {hi}]");
        // The bootstrap's sd is sqrt((n-1)/n) of normal theory's and the sample sd scatters by
        // ~20 % at n = 12: allow 0.6 to 1.3 times the theoretical width.
        let theory = 2.0 * 1.96 * (2.0f64 / 12.0).sqrt();
        assert!((0.6 * theory..1.3 * theory).contains(&(hi - lo)), "width {} vs {theory}", hi - lo);
    }
    // No cost measure (the model reports no wall_s and none is named): no recommendation, said so.
    assert!(nested["levels"]["convergence"]["recommended"].is_null());
}

#[test]
fn a_sweep_too_noisy_for_its_tolerance_says_how_many_runs_would_do() {
    // No bias at all (c = 0), sd 1, 12 nested placements a level, tolerance 0.1: the difference of
    // two means has sd sqrt(2/12), its 95 % interval a half width of 1.96 sqrt(2/12) = 0.80, so no
    // level but the reference qualifies, and normal theory's runs for a half width of 0.1 are
    // 2 (1.96 / 0.1)^2 = 768 a level. The bootstrap half width scatters by ~20 % at n = 12, its
    // square by ~40 %: allow 0.5 to 2 times.
    let inputs = "y0 = 0.0\nc = 0.0\np = 1.0\nsigma = 1.0";
    let conv = "[levels]\ncost = \"cpu_s\"\n[levels.convergence]\nreference = 1.0\ntolerance = 0.1\n";
    let (dir, v) = study("unresolved", &grid("unresolved", "[1.0, 2.0, 4.0]", 12, "nested", inputs, conv));
    let c = &v["levels"]["convergence"];
    assert_eq!(c["recommended"].as_str(), Some("h = 1"), "{c}");
    let needed = f(&c["resolution"]["runs_needed"]);
    assert!((384.0..1536.0).contains(&needed), "{needed} runs a level, theory 768");
    let half = f(&c["resolution"]["half_width"]);
    assert!((needed - 12.0 * (half / 0.1).powi(2)).abs() <= 1.0, "{needed} vs half width {half}");
    let report = std::fs::read_to_string(dir.join("summary/report.md")).unwrap();
    assert!(report.contains("The sweep cannot resolve a bias that small"), "{report}");
    // With a tolerance the intervals can meet (10 here), a level qualifies and nothing is said.
    let loose = conv.replace("tolerance = 0.1", "tolerance = 10.0");
    let (_, v) = study("resolved", &grid("resolved", "[1.0, 2.0, 4.0]", 12, "nested", inputs, &loose));
    assert!(v["levels"]["convergence"]["resolution"].is_null(), "{}", v["levels"]["convergence"]);
}

#[test]
fn calibration_finds_the_known_inverse_and_says_when_the_target_is_outside() {
    // y = 40 + 2 h: the mean reaches 40.9 at h = 0.45 (PCHIP reproduces a line). Means of 20 runs
    // with sigma 0.2 carry se 0.045; near h = 0.45 the crossing's se is about
    // 0.045 sqrt(0.75^2 + 0.25^2) / 2 = 0.018, so the 95 % interval is about 0.07 wide.
    let inputs = "y0 = 40.0\nc = 2.0\np = 1.0\nsigma = 0.2";
    let cal = "[validation]\noutput = \"y\"\nexperiment = \"table2.experiment\"\n[levels]\n[levels.calibration]\n";
    let (dir, v) = study("calibration", &grid("calibration", "[0.1, 0.3, 0.5, 0.7, 0.9]", 20, "nested", inputs, cal));
    let c = &v["levels"]["calibration"][0];
    assert_eq!((c["status"].as_str(), f(&c["target"])), (Some("inside"), 40.9), "the experiment's mean by default");
    let (x, lo, hi) = (f(&c["value"]), f(&c["lo"]), f(&c["hi"]));
    assert!(lo < 0.45 && 0.45 < hi, "0.45 outside [{lo}, {hi}]");
    assert!((x - 0.45).abs() < 4.0 * 0.018, "{x}");
    assert!((0.5 * 0.07..1.5 * 0.07).contains(&(hi - lo)), "width {}", hi - lo);
    let report = std::fs::read_to_string(dir.join("summary/report.md")).unwrap();
    assert!(report.contains("Calibration of `h`") && report.contains("levels_y.svg"), "{report}");
    for table in ["levels.parquet", "gci.parquet", "calibration.parquet"] {
        assert!(dir.join("summary").join(table).is_file(), "{table}");
    }

    let far = "[levels]\n[levels.calibration]\ntarget = 50.0\n";
    let (_, v) = study("outside", &grid("outside", "[0.1, 0.3, 0.5, 0.7, 0.9]", 4, "nested", inputs, far));
    let c = &v["levels"]["calibration"][0];
    assert_eq!(c["status"], "above_range");
    assert!(c["value"].is_null() && c["hi_above_range"].as_bool().unwrap());
    assert_eq!(f(&c["outside_fraction"]), 1.0);
}

#[test]
fn u_num_is_taken_from_a_levels_folder() {
    let (numerics, _) = study(
        "unum-source",
        &grid("unum-source", "[0.125, 0.25, 0.5]", 2, "nested", "y0 = 40.0\nc = 2.0\np = 2.0", "[levels]\n[levels.convergence]\nreference = 0.125\ntolerance = 0.2\n"),
    );
    let validation = |level: &str| {
        format!(
            "name = \"vv\"\nmodel = \"refinement\"\nseed = 3\n[design]\nkind = \"mc\"\nn = 1\nreplicates = 5\n[inputs]\nh = 0.25\nsigma = 0.3\n[validation]\noutput = \"y\"\nexperiment = \"table2.experiment\"\nu_num = {{ from = {:?}, level = {level} }}\n",
            numerics.to_str().unwrap()
        )
    };
    let (_, v) = study("unum", &validation("0.25"));
    // The source's bias at h = 1/4 against 1/8 is 2 (1/16 - 1/64) = 0.09375, exactly (no noise).
    assert!((f(&v["validation"]["u_num"]) - 0.09375).abs() < 1e-12, "{}", v["validation"]);
    assert_eq!(v["validation"]["u_num_missing"], false);

    // A level the source does not have: exit 2, naming the field.
    let dir = tmp("unum-bad");
    std::fs::write(dir.join("study.toml"), validation("0.3")).unwrap();
    let results = dir.join("results");
    uq(&["plan", dir.join("study.toml").to_str().unwrap(), "--out", results.to_str().unwrap()]);
    uq(&["run", results.to_str().unwrap(), "--jobs", "1"]);
    let out = uq_raw(&["summarize", results.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("validation.u_num.level") && err.contains("not a level"), "{err}");
    assert!(!results.join("summary").exists(), "nothing half-written");
}

#[test]
fn u_num_combines_several_levels_folders_at_the_studys_own_setting() {
    let sweep = |name: &str, c: &str| {
        study(name, &grid(name, "[0.125, 0.25, 0.5]", 2, "nested", &format!("y0 = 40.0\nc = {c}\np = 2.0"), "[levels]\n[levels.convergence]\nreference = 0.125\n")).0
    };
    let (a, b) = (sweep("unum-a", "2.0"), sweep("unum-b", "1.0"));
    // No `level`: this study's own h (0.25, fixed in its plan) is the level read in each folder.
    let text = format!(
        "name = \"vv2\"\nmodel = \"refinement\"\nseed = 3\n[design]\nkind = \"mc\"\nn = 1\nreplicates = 5\n[inputs]\nh = 0.25\nsigma = 0.3\n[validation]\noutput = \"y\"\nexperiment = \"table2.experiment\"\nu_num = {{ from = [{:?}, {:?}] }}\n",
        a.to_str().unwrap(),
        b.to_str().unwrap()
    );
    let (dir, v) = study("unum-two", &text);
    // Noise-free sweeps: each part is |bias| = c (1/16 - 1/64), 0.09375 and 0.046875 exactly, and
    // u_num their quadrature sum.
    let expected = (0.09375f64.powi(2) + 0.046875f64.powi(2)).sqrt();
    assert!((f(&v["validation"]["u_num"]) - expected).abs() < 1e-12, "{}", v["validation"]);
    let source = v["validation"]["u_num_source"].as_str().unwrap();
    assert!(source.contains("unum-a") && source.contains("unum-b") && source.contains("h = 0.25 against h = 0.125"), "{source}");
    let report = std::fs::read_to_string(dir.join("summary/report.md")).unwrap();
    assert!(report.contains("unum-b"), "the validation table says where u_num came from");
}

#[test]
fn bad_levels_tables_are_refused_at_plan_time() {
    let cases = [
        (grid("bad", "[1.0, 2.0]", 1, "nested", "", "[levels]\noutptu = \"y\"\n"), "levels.outptu", "did you mean `output`"),
        (grid("bad", "[1.0, 2.0]", 1, "nested", "", "[levels.convergence]\nreference = 1.0\nspacing = \"log\"\n"), "levels.convergence.spacing", "\"inverse\""),
        (grid("bad", "[1.0, 2.0]", 1, "nested", "", "[levels]\ncost = \"stepz\"\n"), "levels.cost", "did you mean \"steps\""),
        (
            "name = \"bad\"\nmodel = \"refinement\"\nseed = 1\n[design]\nkind = \"mc\"\nn = 2\n[inputs]\nh = { dist = \"uniform\", low = 0.1, high = 1.0 }\n[levels]\n".to_string(),
            "levels",
            "grid design",
        ),
    ];
    for (i, (text, field, hint)) in cases.iter().enumerate() {
        let dir = tmp(&format!("bad-{i}"));
        std::fs::write(dir.join("study.toml"), text).unwrap();
        let out = uq_raw(&["plan", dir.join("study.toml").to_str().unwrap(), "--out", dir.join("results").to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(field) && err.contains(hint) && err.contains("study.toml"), "{field}: {err}");
        assert!(!dir.join("results").exists(), "nothing planned");
    }
}

#[test]
fn shipped_example_recommends_and_calibrates_as_its_comments_say() {
    let dir = tmp("example");
    let results = dir.join("results");
    uq(&["plan", "studies/levels-example.toml", "--out", results.to_str().unwrap()]);
    uq(&["run", results.to_str().unwrap(), "--jobs", "2"]);
    let v: Value = serde_json::from_slice(&uq(&["summarize", results.to_str().unwrap(), "--json"]).stdout).unwrap();
    let lv = &v["levels"];
    // Bias 4 (h^2 - 1/256): 0.047 and 0.23 are below 0.33, 0.98 is not; the noise (sigma 0.05,
    // 20 runs) moves the bounds by about 0.03, far from deciding.
    assert_eq!(lv["convergence"]["recommended"], "h = 0.25");
    let sr = &lv["convergence"]["series"];
    assert!(f(&sr["p"]["lo"]) < 2.0 && 2.0 < f(&sr["p"]["hi"]), "{}", sr["p"]);
    let c = &lv["calibration"][0];
    let truth = (0.9f64 / 4.0).sqrt();
    assert!(f(&c["lo"]) < truth && truth < f(&c["hi"]), "{truth} outside {c}");
    let figures = results.join("summary/figures");
    assert!(figures.join("levels_y.svg").is_file() && figures.join("levels_bias_y.svg").is_file());
    // Summarizing again gives the same bytes.
    let first = std::fs::read(results.join("summary/levels.parquet")).unwrap();
    uq(&["summarize", results.to_str().unwrap()]);
    assert_eq!(first, std::fs::read(results.join("summary/levels.parquet")).unwrap());
}

#[test]
fn cpu_time_is_reported_per_level_and_can_be_the_cost() {
    // The rows' cpu_s (a run column, not an output) as the cost: each level's figure is the mean
    // of its ok rows' cpu_s, as read back from the part files by a second path.
    let s = grid("cpu", "[1.0, 0.5]", 3, "nested", "y0 = 10.0\nc = 2.0\np = 2.0", "[levels]\ncost = \"cpu_s\"\n");
    let (results, v) = study("cpu", &s);
    assert_eq!(v["levels"]["cost"].as_str(), Some("cpu_s"));
    let r = uq::results::Results::read(&results).unwrap();
    let k = r.inputs.iter().position(|n| n == "h").unwrap();
    for l in v["levels"]["levels"].as_array().unwrap() {
        let h = f(&l["values"]["h"]);
        let rows: Vec<f64> = r.plan.iter().filter(|p| p.values[k] == h).map(|p| r.finished[&p.run_id].cpu_s).collect();
        assert_eq!(rows.len(), 3);
        let mean = rows.iter().sum::<f64>() / 3.0;
        assert!(mean.is_finite() && mean >= 0.0, "{rows:?}");
        assert!((f(&l["cpu_s"]) - mean).abs() <= 1e-12 * mean.max(1e-9) && f(&l["cost"]) == f(&l["cpu_s"]), "{l}");
    }
    let report = std::fs::read_to_string(results.join("summary/report.md")).unwrap();
    assert!(report.contains("CPU s/run"), "{report}");
}

/// A bootstrap over a handful of placements cannot reach its tails: the summary says so once the
/// levels rest on fewer than 10 (3 here), and not at 12.
#[test]
fn few_placements_are_flagged_as_rough_intervals() {
    let inputs = "y0 = 0.0\nc = 1.0\np = 1.0\nsigma = 1.0";
    let flagged = |v: &Value| v["notes"].as_array().unwrap().iter().any(|n| n.as_str().unwrap().contains("rough and too narrow"));
    let (_, few) = study("few", &grid("few", "[1.0, 2.0]", 3, "shared", inputs, ""));
    let (_, many) = study("many", &grid("many", "[1.0, 2.0]", 12, "shared", inputs, ""));
    assert!(flagged(&few), "{}", few["notes"]);
    assert!(!flagged(&many), "{}", many["notes"]);
}

/// A `same_as` input moves with its source: the levels are its source's (not the pairs of both),
/// and the summary analyses the source only and says so. `c` tied to `h`: y = 10 + h h^2 exactly.
#[test]
fn a_tied_input_is_analysed_as_its_source() {
    let s = grid("tied", "[0.25, 0.5, 1.0]", 2, "shared", "y0 = 10.0\np = 2.0\nc = { dist = \"same_as\", input = \"h\" }", "");
    let (_, v) = study("tied", &s);
    assert_eq!(v["levels"]["inputs"], serde_json::json!(["h"]), "{}", v["levels"]);
    let levels = v["levels"]["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 3);
    for l in levels {
        let h = f(&l["values"]["h"]);
        assert!((f(&l["mean"]["value"]) - (10.0 + h * h * h)).abs() < 1e-12, "{l}");
    }
    assert_eq!(v["varied_inputs"], serde_json::json!(["h"]), "{}", v["varied_inputs"]);
    let said = v["notes"].as_array().unwrap().iter().any(|n| n.as_str().unwrap().contains("c is the same as h in every run"));
    assert!(said, "{}", v["notes"]);
}
