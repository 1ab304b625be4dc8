//! `uq calibrate` against closed forms: a linear model with noise and a normal prior has a normal
//! posterior, the same when its nuisance is read as noise; a model that identifies only a sum
//! shows the ridge; a prior that excludes the truth says so; a stopped calibration resumes to
//! the same posterior bit for bit, and one stopped before its predictive check reports the
//! posterior it ends with and keeps that report while continued; bad files are refused before
//! any run.

mod runner_support;
mod summary_support;
use runner_support::*;
use std::path::Path;

/// y = 2 x1 + x2 + N(0, 0.1^2), x2 ~ N(0.5, 0.3^2) the nuisance: the model's mean is
/// 2 theta + 0.5. A normal nuisance, not a uniform, so its Latin-hypercube points reach into
/// tails the runs sample thinly, as table 1's truncated normals do.
fn linear(prior: &str, extra: &str) -> String {
    format!(
        r#"name = "lin"
model = "linear"
seed = 7
[calibrate]
x1 = {prior}
[inputs]
x2 = {{ dist = "normal", mean = 0.5, sd = 0.3 }}
b1 = 2.0
noise_sd = 0.1
{extra}
[target]
output = "y"
experiment = {{ mean = 3.5, sd = 2.0, n = 100 }}
[rounds]
max_rounds = 3
runs_per_round = 50
tolerance = 0.02
predictive_runs = 10
"#
    )
}

fn calibration(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("calibration.json")).unwrap()).unwrap()
}

/// The linear model's calibration with the prior N(1, 1) (in `root/out`), checked against its
/// closed-form posterior; `target` is added to its `[target]`.
fn normal_prior_calibration(root: &Path, extra: &str, target: &str) -> serde_json::Value {
    let text = linear(r#"{ prior = "truncated_normal", mean = 1.0, sd = 1.0, low = -7.0, high = 9.0 }"#, extra).replace("output = \"y\"", &format!("output = \"y\"\n{target}"));
    write(root, "lin.toml", &text);
    uq_ok(root, &["calibrate", "lin.toml", "--out", "out", "--jobs", "2"]);
    let c = calibration(&root.join("out"));
    // Prior N(1, 1) (its truncation 8 sd out is negligible); likelihood of the experiment's
    // mean 3.5 with standard error 2 / sqrt(100) = 0.2 through m = 2 theta + 0.5: N(1.5, 0.1^2)
    // in theta. Posterior precision 1 + 100, mean (1 + 100 x 1.5) / 101 = 1.4950, sd 0.0995.
    // The mean within 0.2 posterior sd: the sampler's Monte Carlo error is about 1 / sqrt(ESS),
    // 0.02 sd at its thousands of effective draws; the surrogate's error in m(theta) is about
    // its s_m, sqrt(0.1^2 + 0.3^2 / 24) / sqrt(150) = 0.011 in y at 150 runs, 0.06 sd in theta;
    // 0.2 sd is three of them together. The sd within 5 %: its Monte Carlo error is
    // 1 / sqrt(2 ESS), about 1.5 %, and s_m widens it by 0.5 %.
    let x = &c["inputs"][0];
    let (mean, sd) = (x["post_mean"].as_f64().unwrap(), x["post_sd"].as_f64().unwrap());
    assert!((mean - 1.4950).abs() < 0.2 * 0.0995, "posterior mean {mean}: {:.2} sd off", (mean - 1.4950) / 0.0995);
    assert!((sd / 0.0995 - 1.0).abs() < 0.05, "posterior sd {sd}");
    c
}

#[test]
fn a_linear_model_with_a_normal_prior_has_the_closed_form_posterior() {
    let root = scratch("calibrate-linear");
    let c = normal_prior_calibration(&root, "", "u_num = 0.3");
    let x = &c["inputs"][0];
    assert!(x["r_hat"].as_f64().unwrap() < 1.05);
    assert!((x["shrinkage"].as_f64().unwrap() - 0.0995).abs() < 0.01);
    assert_eq!(c["warnings"].as_array().unwrap().len(), 0);
    // The predictive check ran at posterior draws and was summarized like any study.
    assert_eq!(c["predictive"]["n_ok"], 10);
    for f in ["posterior.parquet", "report.md", "report.html", "predictive/summary/summary.json", "round-0/plan.parquet"] {
        assert!(root.join("out").join(f).is_file(), "{f}");
    }
    // The given u_num is in the check's V&V 20 statement: u_val = sqrt(u_num^2 + u_input^2 +
    // u_D^2), u_D = 2 / sqrt(100); the design rounds are not validated against it.
    let p = &c["predictive"];
    let f = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("{k}: {p}"));
    assert_eq!((f("u_num"), f("u_D")), (0.3, 0.2), "{p}");
    assert!((f("u_val") - (0.09 + f("u_input").powi(2) + 0.04).sqrt()).abs() < 1e-12, "{p}");
    assert!(std::fs::read_to_string(root.join("out/report.md")).unwrap().contains("u_num 0.3"));
    assert!(!std::fs::read_to_string(root.join("out/round-0.toml")).unwrap().contains("u_num"));
}

/// The sample sd of `x`.
fn sd(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

#[test]
fn the_predictive_check_runs_at_draws_of_the_posterior() {
    const K: usize = 200;
    let root = scratch("calibrate-predictive-draws");
    let text = linear(r#"{ prior = "truncated_normal", mean = 1.0, sd = 1.0, low = -7.0, high = 9.0 }"#, "").replace("predictive_runs = 10", &format!("predictive_runs = {K}"));
    write(&root, "lin.toml", &text);
    uq_ok(&root, &["calibrate", "lin.toml", "--out", "out", "--jobs", "2"]);
    let c = calibration(&root.join("out"));
    let (post_mean, post_sd) = (c["inputs"][0]["post_mean"].as_f64().unwrap(), c["inputs"][0]["post_sd"].as_f64().unwrap());
    let r = uq::results::Results::read(&root.join("out/predictive")).unwrap();
    let j = r.inputs.iter().position(|n| n == "x1").unwrap();
    let x: Vec<f64> = r.plan.iter().map(|p| p.values[j]).collect();
    assert_eq!(x.len(), K);
    // K draws of a normal posterior: their sd has a relative sampling sd of 1 / sqrt(2 (K - 1))
    // = 5.0 %, their mean an sd of post_sd / sqrt(K); three of each. The draws are a few of
    // 20 000 autocorrelated ones, so they are independent for this purpose.
    let tol = 3.0 / (2.0 * (K as f64 - 1.0)).sqrt();
    let ratio = sd(&x) / post_sd;
    assert!((ratio - 1.0).abs() < tol, "the check's spread is {ratio:.3} posterior sds");
    let m = x.iter().sum::<f64>() / K as f64;
    assert!((m - post_mean).abs() < 3.0 * post_sd / (K as f64).sqrt(), "the check's mean {m} against {post_mean}");
    let report = std::fs::read_to_string(root.join("out/report.md")).unwrap();
    assert!(report.contains(&format!("{K} runs at draws from the final posterior")), "{report}");
    // The tolerance tells the two picks apart: the design rounds' maximin pick from the same
    // number of standard-normal draws spreads to well over 1 + tol sds.
    let mut state = 12345u64;
    let mut z = || {
        use uq::stats::seed::{rng, standard_normal};
        state += 1;
        standard_normal(&mut rng(state))
    };
    let samples = uq::stats::posterior::Samples { dim: 1, chains: vec![(0..20_000).map(|_| z()).collect()] };
    let prior = uq::stats::posterior::Prior::Uniform { lo: -10.0, hi: 10.0 };
    let spread = |points: Vec<Vec<f64>>| sd(&points.iter().map(|p| p[0]).collect::<Vec<_>>());
    let maximin = spread(uq::stats::posterior::next_round_design(&[prior], &samples, K, 1).unwrap());
    let draws = spread(uq::calibrate::predictive_draws(&samples, K, 1));
    assert!(maximin > 1.0 + tol && (draws - 1.0).abs() < tol, "maximin {maximin:.3}, draws {draws:.3}");
}

#[test]
fn the_emulator_asks_the_surrogate_only_where_the_clamped_model_runs() {
    // A repose-box calibration's emulator on made-up rows: y = 100 mu_r + min(d, 20), d the
    // particle-wall dynamic friction drawn from U(0, 40) and clamped to the static angle, fixed
    // at 20 deg, as the rounds' plans clamp it (dynamic_exceeds_static = "clamp"). The runs hold
    // d <= 20 only; the mean over the nuisance is 100 mu_r + E[min(d, 20)] = 100 mu_r + 15.
    let root = scratch("calibrate-clamp");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/scenes/repose-box.toml");
    let text = format!(
        r#"name = "clamp"
model = "repose-box"
scene = {scene:?}
seed = 5
[calibrate.pp]
rolling_friction = {{ prior = "uniform", low = 0.0, high = 0.1 }}
[inputs.pw]
dynamic_friction_deg = {{ dist = "uniform", low = 0.0, high = 40.0 }}
static_friction_deg = 20.0
[target]
output = "angle_deg"
experiment = {{ mean = 20.0, sd = 1.0, n = 100 }}
[rounds]
runs_per_round = 60
"#
    );
    let path = write(&root, "clamp.toml", &text);
    let spec = uq::calibrate::spec::CalibrationSpec::load(&path).unwrap();
    let names = ["pp.rolling_friction", "pw.dynamic_friction_deg", "pw.static_friction_deg"];
    let rows: Vec<summary_support::Row> = (0..60u64)
        .map(|i| {
            // a 6 x 10 grid over mu_r and the drawn d, clamped as the plan clamps it
            let (mu, d) = (0.1 * ((i % 6) as f64 + 0.5) / 6.0, 40.0 * ((i / 6) as f64 + 0.5) / 10.0);
            let d = d.min(20.0);
            summary_support::Row { run_id: i, block: "A".into(), sample: i, replicate: 0, seed_placement: i, inputs: vec![mu, d, 20.0], result: summary_support::RunResult::ok(vec![100.0 * mu + d]) }
        })
        .collect();
    let dir = root.join("round-0");
    std::fs::create_dir_all(&dir).unwrap();
    summary_support::write(&dir, "name = \"clamp-round-0\"\n", &names, &["angle_deg"], &rows, 60, &(0..60).collect::<Vec<_>>());
    // The manifest as the rounds' plans write it: d drawn from U(0, 40), the static angle fixed.
    let file = dir.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    m["inputs"][1]["dist"] = serde_json::json!({"dist": "uniform", "low": 0.0, "high": 40.0});
    m["inputs"][2]["dist"] = serde_json::json!({"dist": "fixed", "value": 20.0});
    m["inputs"][2]["mean"] = serde_json::json!(20.0);
    m["varied"] = serde_json::json!(["pp.rolling_friction", "pw.dynamic_friction_deg"]);
    std::fs::write(&file, serde_json::to_string(&m).unwrap()).unwrap();
    let rounds = vec![("round-0".to_string(), uq::results::Results::read(&dir).unwrap())];
    let e = uq::calibrate::emulator::Emulator::fit(&spec, &rounds, 3).unwrap();
    assert_eq!(e.columns, ["pp.rolling_friction", "pw.dynamic_friction_deg"]);
    for mu in [0.02, 0.05, 0.08] {
        let at = e.at(&[mu]);
        // The 24 Latin-hypercube nuisance points put 12 below 20 deg, each uniform in its 5/3 deg
        // stratum: their mean of min(d, 20) has an sd of (5/3) / sqrt(12) x sqrt(12) / 24 =
        // 0.07, and the surrogate of noise-free rows adds little; 0.3 is four of them. Asked at
        // d > 20 unclamped, the surrogate extrapolates past its runs instead.
        assert!((at.mean - (100.0 * mu + 15.0)).abs() < 0.3, "m({mu}) = {} against {}", at.mean, 100.0 * mu + 15.0);
        // The spread over the nuisance: sd of min(d, 20) = sqrt(E[m^2] - 15^2), E[m^2] =
        // (1/2)(400/3) + (1/2) 400 = 266.7: 6.45 deg.
        assert!((at.spread - 6.455).abs() < 0.4, "spread {}", at.spread);
    }
}

#[test]
fn a_nuisance_read_as_noise_leaves_the_posterior_and_joins_the_noise() {
    // The model above with x2 left out of the surrogate: m(theta) = 2 theta + 0.5 is already
    // the mean over x2, so the posterior is the same closed form, N(1.4950, 0.0995^2); the
    // surrogate's own uncertainty in m, about 0.32 / sqrt(100) = 0.03 in y (0.015 in theta, 0.15
    // sd, at the 100 runs it converges with), widens it by about 1 %. The same tolerances.
    let root = scratch("calibrate-as-noise");
    let c = normal_prior_calibration(&root, "[surrogate]\nas_noise = [\"x2\"]", "");
    assert_eq!(c["surrogate"]["inputs"], serde_json::json!(["x1"]));
    // The noise is the placement's 0.1 and x2's spread, sqrt(0.1^2 + 0.3^2) = 0.316: a noise
    // sd from 100 runs has a relative standard error of 1 / sqrt(200) = 7 %; within 15 %.
    let noise = c["surrogate"]["noise_sd"].as_f64().unwrap();
    assert!((noise / 0.316 - 1.0).abs() < 0.15, "noise sd {noise}");
}

#[test]
fn a_nuisance_held_at_a_value_gives_the_conditional_closed_form() {
    let root = scratch("calibrate-held-nuisance");
    // A placement noise of 0.02, not 0.1: the held points are 1.3 sd out in x2 and 2 posterior
    // sd from where the later rounds put their runs, and there the surrogate's own error in
    // m(theta, x2), about noise / sqrt(runs near by), is what a tolerance of 0.2 posterior sd
    // would otherwise meet; the closed form does not depend on the noise.
    let text = linear(r#"{ prior = "uniform", low = 0.0, high = 3.0 }"#, "").replace("noise_sd = 0.1", "noise_sd = 0.02") + "[[condition]]\nx2 = 0.9\n[[condition]]\nx2 = 0.1\n";
    write(&root, "lin.toml", &text);
    uq_ok(&root, &["calibrate", "lin.toml", "--out", "out", "--jobs", "2"]);
    let c = calibration(&root.join("out"));
    // With the nuisance x2 known, m = 2 theta + x2 and the experiment's mean 3.5 (standard error
    // 0.2) gives theta ~ N((3.5 - x2) / 2, 0.1^2), 13 sd inside the prior [0, 3]: 1.3 at
    // x2 = 0.9, 1.7 at 0.1, against 1.5 with x2 averaged over N(0.5, 0.3^2). Each mean within
    // 0.2 posterior sd and each sd within 5 %, as the closed-form posterior above (x2 = 0.9 and
    // 0.1 are 1.3 sd out in x2, where the runs are fewer; the surrogate is linear there).
    for (k, (x2, mean)) in [(0.9, 1.3), (0.1, 1.7)].into_iter().enumerate() {
        let cond = &c["conditionals"][k];
        assert_eq!(cond["given"]["x2"].as_f64(), Some(x2), "{cond}");
        let x = &cond["inputs"][0];
        let (m, sd) = (x["post_mean"].as_f64().unwrap(), x["post_sd"].as_f64().unwrap());
        assert!((m - mean).abs() < 0.2 * 0.1 && (sd / 0.1 - 1.0).abs() < 0.05, "given x2 = {x2}: {m} (sd {sd})");
    }
    // averaged over x2: the likelihood's N((3.5 - 0.5) / 2, 0.1^2) under this flat prior
    let m = c["inputs"][0]["post_mean"].as_f64().unwrap();
    assert!((m - 1.5).abs() < 0.2 * 0.1, "x2 averaged: {m}");
    let report = std::fs::read_to_string(root.join("out/report.md")).unwrap();
    assert!(report.contains("## Given `x2` = 0.9") && report.contains("## Given `x2` = 0.1"), "{report}");
}

#[test]
fn two_inputs_identified_only_as_a_sum_show_the_ridge() {
    let root = scratch("calibrate-ridge");
    let text = linear(r#"{ prior = "uniform", low = 0.0, high = 2.0 }"#, "")
        .replace("[inputs]\nx2 = { dist = \"normal\", mean = 0.5, sd = 0.3 }\nb1 = 2.0", "x2 = { prior = \"uniform\", low = 0.0, high = 2.0 }\n[inputs]")
        .replace("mean = 3.5", "mean = 2.0")
        + "[condition]\nx2 = 0.5\n";
    write(&root, "ridge.toml", &text);
    uq_ok(&root, &["calibrate", "ridge.toml", "--out", "out", "--jobs", "2"]);
    let c = calibration(&root.join("out"));
    // y = x1 + x2: the data fix the sum to 2 +/- 0.2, not the parts. Uniform priors on [0, 2]
    // leave each marginal as wide as the ridge (sd near 2 / sqrt 12 = 0.58, against 0.2 for the
    // sum) and the two anti-correlated: about -(1/3 - 0.01) / (1/3 + 0.01) = -0.94 exactly.
    let r = c["correlation"][0][1].as_f64().unwrap();
    assert!(r < -0.8, "correlation {r}");
    for i in 0..2 {
        let sd = c["inputs"][i]["post_sd"].as_f64().unwrap();
        assert!(sd > 0.3, "input {i}: sd {sd}: a ridge, not a point");
    }
    // Held at x2 = 0.5, x1 is N(1.5, 0.2) cut to the prior's [0, 2], 2.5 sd above the mean:
    // mean 1.5 - 0.2 phi(2.5) / Phi(2.5) = 1.4965, sd 0.2 sqrt(1 - 2.5 x 0.0176 - 0.0176^2) =
    // 0.1955. Within 5 %, as the closed-form posterior above.
    let k = &c["conditionals"][0];
    assert_eq!(k["given"]["x2"].as_f64(), Some(0.5), "{k}");
    let x = &k["inputs"][0];
    assert_eq!(x["name"], "x1");
    let (mean, sd) = (x["post_mean"].as_f64().unwrap(), x["post_sd"].as_f64().unwrap());
    assert!((mean / 1.4965 - 1.0).abs() < 0.05 && (sd / 0.1955 - 1.0).abs() < 0.05, "given x2 = 0.5: {mean} (sd {sd})");
    let report = std::fs::read_to_string(root.join("out/report.md")).unwrap();
    assert!(report.contains("## Given `x2` = 0.5"), "{report}");
}

#[test]
fn replicated_placements_give_pairs_that_differ_only_by_placement_and_the_noise() {
    // x1 calibrated, x2..x8 nuisance, y = 4 x1 + x2 + ... + x8 + N(0, 0.5^2): 8 inputs and 20
    // runs a round, 10 points with 2 placements each.
    let root = scratch("calibrate-replicates");
    let nuisance: String = (3..=8).map(|i| format!("x{i} = {{ dist = \"uniform\", low = 0.0, high = 1.0 }}\n")).collect();
    let text = linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, &nuisance)
        .replace("b1 = 2.0", "b1 = 4.0")
        .replace("noise_sd = 0.1", "noise_sd = 0.5")
        .replace("mean = 3.5", "mean = 6.3")
        .replace("max_rounds = 3\nruns_per_round = 50", "max_rounds = 2\nruns_per_round = 20\nreplicates = 2");
    write(&root, "rep.toml", &text);
    uq_ok(&root, &["calibrate", "rep.toml", "--out", "out", "--jobs", "2"]);
    for round in ["round-0", "round-1"] {
        let r = uq::results::Results::read(&root.join("out").join(round)).unwrap();
        assert_eq!(r.plan.len(), 20, "{round}");
        for pair in r.plan.chunks(2) {
            assert_eq!(pair[0].sample, pair[1].sample, "{round}: a point's two runs are adjacent");
            assert_eq!(pair[0].values, pair[1].values, "{round}: the same inputs, nuisance included");
            assert_ne!(pair[0].seeds.placement, pair[1].seeds.placement, "{round}: their own placements");
        }
        let points: std::collections::BTreeSet<u64> = r.plan.iter().map(|p| p.sample).collect();
        assert_eq!(points.len(), 10, "{round}");
    }
    let predictive = uq::results::Results::read(&root.join("out/predictive")).unwrap();
    assert_eq!(predictive.plan.len(), 10, "the check is of single runs at fresh draws");
    let c = calibration(&root.join("out"));
    // The noise from 40 runs, 20 of them pairs: a noise sd from 20 pairs alone has a relative
    // standard error of 1 / sqrt(2 x 20) = 16 %: within 30 %, about two of them.
    let noise = c["surrogate"]["noise_sd"].as_f64().unwrap();
    assert!((noise / 0.5 - 1.0).abs() < 0.3, "noise sd {noise}");
    // 6.3 = 4 x1 + 3.5 at x1 = 0.7, the experiment's standard error 0.2 / 4 = 0.05 in x1: the
    // posterior within three of those, its sd within 30 % (the emulator's own uncertainty
    // widens it a little).
    let x = &c["inputs"][0];
    let (mean, sd) = (x["post_mean"].as_f64().unwrap(), x["post_sd"].as_f64().unwrap());
    assert!((mean - 0.7).abs() < 0.15 && (sd / 0.05 - 1.0).abs() < 0.3, "posterior {mean} (sd {sd})");
}

#[test]
fn a_prior_that_excludes_the_truth_piles_at_its_bound_and_says_so() {
    let root = scratch("calibrate-bound");
    write(&root, "bound.toml", &linear(r#"{ prior = "uniform", low = 0.0, high = 0.5 }"#, ""));
    uq_ok(&root, &["calibrate", "bound.toml", "--out", "out", "--jobs", "2"]);
    let c = calibration(&root.join("out"));
    // The likelihood's peak is at theta = 1.5, far above the prior's 0.5.
    assert_eq!(c["inputs"][0]["at_bound"], "upper", "{}", c["inputs"][0]);
    assert!(!c["warnings"].as_array().unwrap().is_empty());
    let report = std::fs::read_to_string(root.join("out/report.md")).unwrap();
    assert!(report.contains("**Warning**"), "{report}");
}

#[test]
fn a_stopped_calibration_resumes_to_the_same_posterior_bit_for_bit() {
    let root = scratch("calibrate-resume");
    let text = linear(r#"{ prior = "uniform", low = 0.0, high = 3.0 }"#, "delay_s = 0.02");
    write(&root, "lin.toml", &text);
    uq_ok(&root, &["calibrate", "lin.toml", "--out", "whole", "--jobs", "2"]);
    // Killed outright in its first rounds, twice, then left to finish.
    for wait in [700, 1900] {
        let mut child = spawn(&root, &["calibrate", "lin.toml", "--out", "stopped", "--jobs", "2"]);
        std::thread::sleep(std::time::Duration::from_millis(wait));
        child.kill().unwrap();
        child.wait().unwrap();
    }
    // The report of the rounds finished before the kills, if any finished.
    if root.join("stopped/calibration.json").exists() {
        let partial = calibration(&root.join("stopped"));
        assert!(partial["predictive"].is_null() && partial["complete"] == false, "it was stopped before the end");
    }
    uq_ok(&root, &["calibrate", "lin.toml", "--out", "stopped", "--jobs", "1"]);
    let bytes = |d: &str| std::fs::read(root.join(d).join("posterior.parquet")).unwrap();
    assert_eq!(bytes("whole"), bytes("stopped"), "the same posterior draws");
    let (a, b) = (calibration(&root.join("whole")), calibration(&root.join("stopped")));
    assert_eq!(a["inputs"], b["inputs"]);
    assert_eq!(a["path"], b["path"]);
}

#[test]
fn a_calibration_stopped_in_its_predictive_check_reports_its_final_posterior() {
    let root = scratch("calibrate-interim");
    write(&root, "lin.toml", &linear(r#"{ prior = "uniform", low = 0.0, high = 3.0 }"#, ""));
    uq_ok(&root, &["calibrate", "lin.toml", "--out", "whole", "--jobs", "2"]);
    let whole = calibration(&root.join("whole"));
    let design_runs = whole["n_runs"].as_u64().unwrap();
    // The design rounds and 3 of the predictive check's 10 runs, then a stop.
    let out = uq_ok(&root, &["calibrate", "lin.toml", "--out", "part", "--jobs", "2", "--max-runs", &(design_runs + 3).to_string()]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("part/report.md"), "the stop names the report so far");
    assert_eq!(all_rows(&root.join("part/predictive")).len(), 3);
    let part = calibration(&root.join("part"));
    assert!(part["predictive"].is_null() && part["complete"] == false);
    for key in ["inputs", "path", "correlation", "converged", "surrogate", "n_runs"] {
        assert_eq!(part[key], whole[key], "{key}: the posterior of the last design round is the final one");
    }
    let bytes = |d: &str| std::fs::read(root.join(d).join("posterior.parquet")).unwrap();
    assert_eq!(bytes("whole"), bytes("part"));
    let report = std::fs::read_to_string(root.join("part/report.md")).unwrap();
    assert!(report.contains("Not in yet: the design rounds are done") && report.contains("10 runs at draws"), "{report}");
    // Continued, it passes again through its design rounds, all in already: the report stays the
    // last round's all the way (were it rewritten after each, a reader, or a second stop, would
    // meet round 0's posterior).
    assert!(whole["rounds"].as_u64().unwrap() >= 2, "a calibration of more than one round");
    let spec = uq::calibrate::spec::CalibrationSpec::load(&root.join("lin.toml")).unwrap();
    let opts = uq::runner::RunOptions { jobs: 2, progress: uq::runner::progress::ProgressMode::Quiet, ..Default::default() };
    let mut rounds_passed = 0;
    let mut log = |line: &str| {
        if line.starts_with("round ") {
            rounds_passed += 1;
            assert_eq!(std::fs::read_to_string(root.join("part/report.md")).unwrap(), report, "the report when the log says {line:?}");
        }
    };
    let outcome = uq::calibrate::calibrate(&spec, &root.join("part"), &opts, &std::sync::atomic::AtomicBool::new(false), &mut log).unwrap();
    assert!(matches!(outcome, uq::calibrate::Outcome::Done(_)));
    assert_eq!(rounds_passed, whole["rounds"].as_u64().unwrap());
    let done = calibration(&root.join("part"));
    assert_eq!(done["complete"], true);
    assert_eq!(done["predictive"]["n_ok"], 10);
    assert_eq!(done["predictive"]["distribution"], whole["predictive"]["distribution"]);
    assert_eq!(done["inputs"], whole["inputs"]);
}

#[test]
fn bad_calibration_files_are_refused_before_any_run() {
    let root = scratch("calibrate-errors");
    let cases = [
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "").replace("x1 = { prior", "x9 = { prior"), "calibrate.x9", "has no input x9"),
        (linear(r#"{ prior = "uniform", low = -1.0, high = 1.0 }"#, "").replace("[calibrate]\nx1", "[calibrate]\nnoise_sd").replace("noise_sd = 0.1\n", ""), "calibrate.noise_sd.low", "physical range"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "").replace("output = \"y\"", "output = \"z\""), "target.output", "not an output"),
        (linear(r#"{ prior = "uniform", low = 1.0, high = 0.5 }"#, ""), "calibrate.x1.high", "must be above"),
        (linear(r#"{ prior = "normal", low = 0.0, high = 1.0 }"#, ""), "calibrate.x1.prior", "not a prior"),
        // x1 calibrated and x2 drawn: the first round's emulator needs 2 x 2 + 4 = 8 runs
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "").replace("runs_per_round = 50", "runs_per_round = 7"), "rounds.runs_per_round", "[8, inf) for 2 varied inputs"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "").replace("runs_per_round = 50", "runs_per_round = 50\nreplicates = 3"), "rounds.replicates", "does not divide"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "") + "[condition]\nx1 = 1.5\n", "condition.x1", "outside the allowed range [0, 1]"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "") + "[condition]\nx7 = 0.5\n", "condition.x7", "is not a calibrated input or an input of [inputs]"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "") + "[condition]\nb1 = 0.5\n", "condition.b1", "is not drawn"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "").replace(r#"dist = "normal", mean = 0.5, sd = 0.3"#, r#"dist = "uniform", low = 0.0, high = 1.0"#) + "[condition]\nx2 = 1.5\n", "condition.x2", "outside the allowed range [0, 1]: its distribution's support"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "[surrogate]\nas_noise = [\"x2\"]") + "[condition]\nx2 = 0.5\n", "condition.x2", "is read as noise"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "") + "[[condition]]\nx2 = 0.5\n[[condition]]\nx1 = 1.5\n", "condition[1].x1", "outside the allowed range [0, 1]"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "") + "[condition]\nx1 = 0.5\n", "condition", "leave at least one free"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "[surrogate]\nas_noise = [\"b1\"]"), "surrogate.as_noise", "\"b1\" is not a drawn nuisance input"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "[surrogate]\nas_noise = [\"x1\"]"), "surrogate.as_noise", "\"x1\" is not a drawn nuisance input"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "").replace("output = \"y\"", "output = \"y\"\nu_num = -0.1"), "target.u_num", "outside the allowed range [0, inf)"),
        (linear(r#"{ prior = "uniform", low = 0.0, high = 1.0 }"#, "").replace("output = \"y\"", "output = \"y\"\nu_num = { from = [\"results/none\"] }"), "target.u_num.from", "\"results/none\" is not a results folder"),
    ];
    for (k, (text, field, piece)) in cases.iter().enumerate() {
        let name = format!("bad{k}.toml");
        write(&root, &name, text);
        let out = uq(&root, &["calibrate", &name, "--out", &format!("out{k}")]).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{field}: {err}");
        assert!(err.contains(&name) && err.contains(field) && err.contains(piece), "{field} / {piece}: {err}");
        assert!(err.contains("(line "), "the line is named: {err}");
        assert!(!root.join(format!("out{k}")).exists(), "nothing is written");
    }
}
