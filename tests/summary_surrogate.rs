//! The surrogate section end to end: a noisy linear model planned, run and summarized by the
//! CLI, whose noise and indices are known exactly, and `uq predict` on the saved surrogate.

mod runner_support;
use runner_support::*;

/// y = 2 x1 + 1 x2 + 0.5 x3 + N(0, 0.3^2), inputs uniform on [0, 1]: exact indices
/// b_i^2 / sum b^2 = 4/5.25, 1/5.25, 0.25/5.25 (the variances are equal).
const STUDY: &str = r#"
name = "lin"
model = "linear"
seed = 21

[design]
kind = "lhs"
n = 300

[inputs]
x1 = { dist = "uniform", low = 0.0, high = 1.0 }
x2 = { dist = "uniform", low = 0.0, high = 1.0 }
x3 = { dist = "uniform", low = 0.0, high = 1.0 }
b1 = 2.0
b3 = 0.5
noise_sd = 0.3

# reference values for the surrogate to reach: 3.0 on 2 x1 + x2 + 0.5 x3 >= 3 (a corner of the
# cube: 1/48 of its volume, x1 >= 0.75, x2 >= 0.5, any x3), 4.0 nowhere (the maximum is 3.5)
[validation]
output = "y"
experiment = { mean = 3.0, sd = 0.1, n = 10 }
simulation = { mean = 4.0, sd = 0.1, n = 10 }
"#;

#[test]
fn a_noisy_linear_model_gives_its_noise_and_indices_and_predicts() {
    let root = scratch("summary-surrogate");
    write(&root, "lin.toml", STUDY);
    uq_ok(&root, &["plan", "lin.toml"]);
    uq_ok(&root, &["run", "results/lin", "--jobs", "2"]);
    let out = uq_ok(&root, &["summarize", "results/lin", "--json"]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &json["surrogate"][0];
    assert_eq!((s["output"].as_str(), s["n_train"].as_u64(), s["kernel"].as_str()), (Some("y"), Some(300), Some("matern52")), "{s}");
    // The noise sd from 300 runs has a relative standard error near 1/sqrt(2 * 300) = 4 %;
    // 20 % is five of them, and its interval must hold the truth.
    let noise = s["noise_sd"].as_f64().unwrap();
    assert!((noise - 0.3).abs() < 0.2 * 0.3, "noise sd {noise}");
    assert!(s["noise_sd_lo"].as_f64().unwrap() <= 0.3 && 0.3 <= s["noise_sd_hi"].as_f64().unwrap(), "{s}");
    // Indices of the noise-free part within 0.05, each interval holding its exact value. What
    // limits them is the runs' noise: b2 is estimated to 0.3 / sqrt(300 / 12) = 0.06, which
    // moves S1 of x1 by about 0.015, so 0.05 is three of its standard errors.
    let exact = [4.0 / 5.25, 1.0 / 5.25, 0.25 / 5.25];
    for (i, e) in exact.iter().enumerate() {
        let r = &s["sobol"][i];
        assert_eq!(r["input"], format!("x{}", i + 1));
        for k in ["S1", "ST"] {
            let v = r[k].as_f64().unwrap();
            assert!((v - e).abs() < 0.05, "{k} of x{}: {v} against {e}", i + 1);
            assert!(r[&format!("{k}_lo")].as_f64().unwrap() <= *e && *e <= r[&format!("{k}_hi")].as_f64().unwrap(), "{r}");
        }
    }
    // The plane's variance over the cube, 5.25 / 12 = 0.4375: the fit's coefficients are known
    // to ~3 % (b1 to 0.06 of 2), so 10 %, and the interval must hold it.
    let var = 5.25 / 12.0;
    let v = s["variance"].as_f64().unwrap();
    assert!((v - var).abs() < 0.1 * var && s["variance_lo"].as_f64().unwrap() <= var && var <= s["variance_hi"].as_f64().unwrap(), "{s}");
    // The noise is 0.09 of a total variance of 5.25 / 12 + 0.09: share 0.17.
    let share = 0.09 / (5.25 / 12.0 + 0.09);
    assert!(s["noise_share_lo"].as_f64().unwrap() <= share && share <= s["noise_share_hi"].as_f64().unwrap(), "{s}");
    assert!(s["q2_loo"].as_f64().unwrap() > 0.75, "{s}");
    // Reaching the references. The maximum 3.5 at (1, 1, 1) is a corner, where the fit leans on
    // the runs nearest it (about 0.1 of error at noise 0.3): 0.15 on the value, and its interval
    // must hold it.
    let (three, four) = (&s["reach"][0], &s["reach"][1]);
    assert_eq!((three["target"].as_f64(), four["target"].as_f64()), (Some(3.0), Some(4.0)), "{s}");
    let max = three["max"].as_f64().unwrap();
    assert!((max - 3.5).abs() < 0.15 && three["max_lo"].as_f64().unwrap() <= 3.5 && 3.5 <= three["max_hi"].as_f64().unwrap(), "{three}");
    for x in ["x1", "x2", "x3"] {
        assert!(three["max_at"][x].as_f64().unwrap() > 0.9, "the maximum's corner: {three}");
    }
    assert!(three["p_somewhere"].as_f64().unwrap() > 0.99, "{three}");
    // the share 1/48 of 4096 candidates (85 of them, binomial sd 0.0022) with the fit's error
    // of the plane near the corner (~0.05, a shift of ~0.1 in the sum): within 0.01
    let share = three["share"].as_f64().unwrap();
    assert!((share - 1.0 / 48.0).abs() < 0.01, "{three}");
    // the region lies inside the exact one, x1 >= 0.75, x2 >= 0.5 (less the fit's ~0.05 of
    // shift), and reaches the corner. Its lower edges sit well inside the exact ones: an edge
    // is reached only at the opposite corner of the others, where few candidates fall.
    for (x, edge) in [("x1", 0.75), ("x2", 0.5), ("x3", 0.0)] {
        let (lo, hi) = (three["region"][x][0].as_f64().unwrap(), three["region"][x][1].as_f64().unwrap());
        assert!(lo >= edge - 0.05 && lo < hi && hi > 0.95, "{x}: {three}");
    }
    assert!(four["p_somewhere"].as_f64().unwrap() < 0.01 && four["region"].is_null(), "{four}");
    for f in ["surrogate.parquet", "surrogate-y.json", "figures/surrogate_main_effects_y.svg", "figures/surrogate_loo_y.svg"] {
        assert!(root.join("results/lin/summary").join(f).is_file(), "{f}");
    }

    // The prediction at a point: the plane's value within three sds of the mean.
    let out = uq_ok(&root, &["predict", "results/lin", "--set", "x1=0.5", "--set", "x2=0.25", "--set", "x3=0.75", "--json"]);
    let p: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let truth = 2.0 * 0.5 + 0.25 + 0.5 * 0.75;
    let (mean, sd) = (p["mean"].as_f64().unwrap(), p["sd"].as_f64().unwrap());
    assert!((mean - truth).abs() < 3.0 * sd && sd < 0.15, "{p}");
    assert_eq!(p["noise_sd"].as_f64(), Some(noise));
    // Bad input: an unknown input, a value outside the planned range, an input left out.
    for (args, piece) in [
        (vec!["--set", "x1=0.5", "--set", "x2=0.5", "--set", "x9=0.5"], "x9"),
        (vec!["--set", "x1=1.5", "--set", "x2=0.5", "--set", "x3=0.5"], "outside the planned range"),
        (vec!["--set", "x1=0.5", "--set", "x2=0.5"], "missing: x3"),
    ] {
        let out = uq(&root, &[&["predict", "results/lin"][..], &args].concat()).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(piece), "{piece}: {err}");
    }
}
