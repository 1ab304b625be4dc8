//! An analytic model's noise drawn per run (`noise_seed = "run"` in `[inputs]`), as the DEM
//! discharge's chaos behaves, against the default drawn per placement: the rows of one Saltelli
//! sample share their placement, so only the per-run noise differs between them, and the noisy
//! output's first-order index is `V_i / (V_f + sigma^2)`.

mod runner_support;
use runner_support::*;
use std::path::Path;

/// `y = 35 + x1 + x2 + x3 + noise`, `x_i ~ U(0, 1)`: far from zero against its sd (0.5 of the
/// inputs, 0.5 of the noise), the case where an uncentred estimator fails.
fn study(n: usize, noise_seed: &str) -> String {
    format!(
        r#"name = "offset"
model = "linear"
seed = 11
[design]
kind = "saltelli"
n = {n}
[inputs]
x1 = {{ dist = "uniform", low = 0.0, high = 1.0 }}
x2 = {{ dist = "uniform", low = 0.0, high = 1.0 }}
x3 = {{ dist = "uniform", low = 0.0, high = 1.0 }}
x4 = 35.0
noise_sd = 0.5
{noise_seed}
"#
    )
}

/// Plans and runs the study; returns its results.
fn run(root: &Path, text: &str) -> uq::results::Results {
    write(root, "s.toml", text);
    uq_ok(root, &["plan", "s.toml", "--out", "out"]);
    uq_ok(root, &["run", "out", "--jobs", "2"]);
    uq::results::Results::read(&root.join("out")).unwrap()
}

/// Each run's noise, `y - (35 + x1 + x2 + x3)`, grouped by Saltelli sample (A, B, AB_1..AB_3).
fn noise_by_sample(r: &uq::results::Results) -> Vec<Vec<f64>> {
    let col = |n: &str| r.inputs.iter().position(|x| x == n).unwrap();
    let (x1, x2, x3) = (col("x1"), col("x2"), col("x3"));
    let mut by: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
    for p in &r.plan {
        let y = r.finished[&p.run_id].outputs[0];
        by.entry(p.sample).or_default().push(y - (35.0 + p.values[x1] + p.values[x2] + p.values[x3]));
    }
    by.into_values().collect()
}

#[test]
fn per_run_noise_differs_between_the_rows_of_a_sample_and_placement_noise_does_not() {
    let n = 64;
    let root = scratch("noise-seed-rows");
    let per_run = noise_by_sample(&run(&root, &study(n, "noise_seed = \"run\"")));
    assert_eq!(per_run.len(), n);
    for rows in &per_run {
        assert_eq!(rows.len(), 5);
        for i in 0..5 {
            for j in 0..i {
                assert!((rows[i] - rows[j]).abs() > 1e-9, "rows of one sample share their noise: {rows:?}");
            }
        }
    }
    // Its scale is noise_sd: 320 draws give an sd within 3 / sqrt(2 x 319) = 12 % of 0.5.
    let all: Vec<f64> = per_run.concat();
    let m = all.iter().sum::<f64>() / all.len() as f64;
    let sd = (all.iter().map(|e| (e - m).powi(2)).sum::<f64>() / (all.len() - 1) as f64).sqrt();
    assert!((sd / 0.5 - 1.0).abs() < 0.12, "noise sd {sd}");
    // The default, and "placement" said outright: one noise per sample, up to the rounding of
    // y - (35 + ...) (35 carries about 1e-14 of it).
    for text in [study(n, ""), study(n, "noise_seed = \"placement\"")] {
        let root = scratch("noise-seed-placement");
        for rows in noise_by_sample(&run(&root, &text)) {
            assert!(rows.iter().all(|e| (e - rows[0]).abs() < 1e-9), "placement noise is shared: {rows:?}");
        }
    }
    // "placement" adds nothing to the plan: the same file without it plans the same inputs.
    let a = uq::results::Results::read(&scratch_plan("noise-seed-plan-a", &study(4, ""))).unwrap();
    let b = uq::results::Results::read(&scratch_plan("noise-seed-plan-b", &study(4, "noise_seed = \"placement\""))).unwrap();
    assert_eq!(a.inputs, b.inputs);
}

fn scratch_plan(name: &str, text: &str) -> std::path::PathBuf {
    let root = scratch(name);
    write(&root, "s.toml", text);
    uq_ok(&root, &["plan", "s.toml", "--out", "out"]);
    root.join("out")
}

#[test]
fn with_per_run_noise_s1_is_the_noisy_outputs_index() {
    // V_i = 1/12 per input, V_f = 3/12, sigma^2 = 0.25: S1_i = (1/12) / (0.25 + 0.25) = 1/6 for
    // the output as it is observed, noise and all. The per-run noise does not cancel between a
    // sample's rows; a centred estimator's sd at N = 1024 is about 0.02, so within
    // 0.05 is 2.5 of them. The uncentred estimator's error grows with the mean over the sd
    // (35 / 0.7 here): its sd is 0.36-0.43, and it fails this.
    let root = scratch("noise-seed-s1");
    run(&root, &study(1024, "noise_seed = \"run\""));
    uq_ok(&root, &["summarize", "out", "--no-surrogate"]);
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(root.join("out/summary/summary.json")).unwrap()).unwrap();
    let sobol = s["sobol"].as_array().unwrap();
    assert_eq!(sobol.len(), 3);
    for r in sobol {
        let s1 = r["S1"].as_f64().unwrap();
        assert!((s1 - 1.0 / 6.0).abs() < 0.05, "S1 of {}: {s1}", r["input"]);
    }
}
