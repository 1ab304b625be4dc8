//! Nested designs (placement replicates inside parameter samples): the variance split and the
//! p-box against their closed forms on rows built so the ANOVA mean squares and the p-box's
//! bounds are known exactly; a placement-only study's validation uses the sampling error of the
//! mean as u_input.

mod summary_support;

use summary_support::*;
use uq::summary::selection::Design;
use uq::summary::{Options, summarize};

/// Offsets of the four placements of every sample: they sum to zero, so each group's mean is
/// its parameter effect and the within mean square is `c^2 sum(e^2) / (r - 1)` exactly.
const OFFSETS: [f64; 4] = [-1.5, -0.5, 0.5, 1.5];

fn nested_rows(groups: u64, c: f64) -> Vec<Row> {
    let mut rows = Vec::new();
    for s in 0..groups {
        let p = s as f64 / (groups - 1) as f64;
        for (r, e) in OFFSETS.iter().enumerate() {
            let id = s * 4 + r as u64;
            rows.push(Row {
                run_id: id,
                block: "lhs".into(),
                sample: s,
                replicate: r as u64,
                seed_placement: 1000 + id,
                inputs: vec![p, 0.5],
                result: RunResult::ok(vec![10.0 + 3.0 * p * p + c * e]),
            });
        }
    }
    rows
}

#[test]
fn variance_split_matches_the_anova_closed_form() {
    let (groups, c) = (12u64, 0.4);
    let mut rows = nested_rows(groups + 1, c);
    // The last sample keeps one ok placement: it says nothing about placement and is left out.
    for r in rows.iter_mut().filter(|r| r.sample == groups && r.replicate > 0) {
        r.result = Some(RunResult { status: "no_heap".into(), attempt: 1, outputs: vec![f64::NAN] });
    }
    let dir = fresh_dir("nested");
    let study = "name = \"nested\"\nmodel = \"test\"\nseed = 5\n[design]\nkind = \"lhs\"\nn = 13\nreplicates = 4\n";
    write(&dir, study, &["p", "q"], &["angle"], &rows, 9, &scrambled(rows.len()));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    assert_eq!(s.selection.design, Design::Nested);
    assert_eq!(s.varied_inputs, ["p"]);
    let v = &s.variance_split[0];
    assert_eq!((v.n_samples, v.n_runs), (12, 48));

    let msw = c * c * OFFSETS.iter().map(|e| e * e).sum::<f64>() / 3.0;
    let means: Vec<f64> = (0..groups).map(|g| 10.0 + 3.0 * (g as f64 / groups as f64).powi(2)).collect();
    let m = means.iter().sum::<f64>() / groups as f64;
    let var_means = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (groups - 1) as f64;
    let parameters = var_means - msw / 4.0;
    assert!((v.placement.value - msw).abs() < 1e-12, "{} vs {msw}", v.placement.value);
    assert!((v.parameters.value - parameters).abs() < 1e-12, "{} vs {parameters}", v.parameters.value);
    assert!((v.parameter_fraction.value - parameters / (parameters + msw)).abs() < 1e-12);
    assert!(v.parameters.lo <= v.parameters.value && v.parameters.value <= v.parameters.hi);
    assert!(!v.truncated);
}

const NESTED_VALIDATED: &str = "name = \"nested\"\nmodel = \"test\"\nseed = 5\n[design]\nkind = \"lhs\"\nn = 12\nreplicates = 4\n\n[validation]\noutput = \"angle\"\nexperiment = { mean = 20.0, sd = 1.5, n = 101 }\n";

#[test]
fn the_pbox_of_a_nested_design_meets_its_closed_forms() {
    let (groups, c) = (12u64, 0.4);
    let rows = nested_rows(groups, c);
    let dir = fresh_dir("nested-pbox");
    write(&dir, NESTED_VALIDATED, &["p", "q"], &["angle"], &rows, 9, &scrambled(rows.len()));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    let p = &s.pbox[0];
    assert_eq!((p.output.as_str(), p.samples.len(), p.n_runs), ("angle", 12, 48));
    // every sample is its mean plus c times the same four offsets: each sample's sd and the
    // pooled one are c sqrt(5/3), on 3 and 36 degrees of freedom
    let sd = c * (5.0f64 / 3.0).sqrt();
    assert!((p.sd_within.value - sd).abs() < 1e-12 && p.df_within == 36.0);
    assert!(p.samples.iter().all(|g| (g.sd.value - sd).abs() < 1e-12));
    // chi-square and F ends from scipy.stats: chi2.ppf(0.975 | 0.025, 36), f.ppf(.., 36, 100)
    assert!((p.sd_within.lo - sd * (36.0 / 54.437293631813226f64).sqrt()).abs() < 1e-9, "{:?}", p.sd_within);
    assert!((p.sd_within.hi - sd * (36.0 / 21.335881560799056f64).sqrt()).abs() < 1e-9, "{:?}", p.sd_within);
    let e = p.experiment.as_ref().unwrap();
    let r = sd * sd / 2.25;
    assert!((e.variance_ratio.value - r).abs() < 1e-12 && e.df == 100.0);
    assert!((e.variance_ratio.lo - r / 1.665761376375479).abs() < 1e-7 && (e.variance_ratio.hi - r / 0.5594562260280235).abs() < 1e-7, "{:?}", e.variance_ratio);
    // The experiment, N(20, 1.5), lies right of every sample (means 10 to 13), so its CDF is
    // below the p-box's lower bound, the type-7 5 % quantile of 12 CDFs: h = 11 * 0.05 = 0.55,
    // 0.45 of the CDF of the largest mean and 0.55 of the next. The area between two CDFs one
    // below the other is the difference of their means. 1e-6: the experiment's lower tail left
    // of the samples (5 sd below its mean) adds about 1e-7.
    let mean = |g: u64| 10.0 + 3.0 * (g as f64 / (groups - 1) as f64).powi(2);
    let expected = 20.0 - (0.45 * mean(11) + 0.55 * mean(10));
    assert!((e.area_metric - expected).abs() < 1e-6, "{} against {expected}", e.area_metric);
    // the unknowns' variance of the mean is the variance split's component
    assert_eq!(p.var_epistemic, Some(s.variance_split[0].parameters));
    let h = uq::summary::headline::headline(&s);
    assert_eq!(h["pbox"][0]["area_metric"], serde_json::json!(e.area_metric));
    assert_eq!(h["pbox"][0]["samples"].as_array().unwrap().len(), 12);
    // 48 distinct values, one knot each; at the last knot both bounds are 1
    assert_eq!(p.pbox.x.len(), 48);
    assert_eq!((p.pbox.cdf_lo[47], p.pbox.cdf_hi[47]), (1.0, 1.0));
}

#[test]
fn an_input_that_varies_from_trial_to_trial_leaves_no_pbox() {
    let rows = nested_rows(12, 0.4);
    let dir = fresh_dir("nested-varies");
    write(&dir, NESTED_VALIDATED, &["p", "q"], &["angle"], &rows, 9, &scrambled(rows.len()));
    let file = dir.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    m["inputs"][0]["kind"] = "varies".into();
    std::fs::write(&file, serde_json::to_string(&m).unwrap()).unwrap();
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    assert!(s.pbox.is_empty());
    assert!(s.notes.iter().any(|n| n.contains("no p-box") && n.contains("inputs.p")), "{:?}", s.notes);
    // the variance split does not read kinds: it is the same
    assert_eq!(s.variance_split.len(), 1);
}

#[test]
fn placement_study_u_input_is_the_sampling_error_of_the_mean() {
    // 50 placements at one parameter set (the table-2 placement study's shape).
    let rows: Vec<Row> = (0..50u64)
        .map(|id| Row {
            run_id: id,
            block: "mc".into(),
            sample: 0,
            replicate: id,
            seed_placement: 77 + id,
            inputs: vec![0.809, 35.5],
            result: RunResult::ok(vec![39.0 + ((id * 7919) % 50) as f64 / 20.0]),
        })
        .collect();
    let dir = fresh_dir("placement");
    let study = "name = \"placement\"\nmodel = \"test\"\nseed = 5\n[design]\nkind = \"mc\"\nn = 1\nreplicates = 50\n\n[validation]\noutput = \"angle\"\nexperiment = \"table2.experiment\"\nsimulation = \"table2.simulation_initial_placement\"\n";
    write(&dir, study, &["pp.restitution", "pp.static_friction_deg"], &["angle"], &rows, 10, &scrambled(50));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    assert_eq!(s.selection.design, Design::Placement);
    assert!(s.varied_inputs.is_empty() && s.sensitivity.is_empty() && s.variance_split.is_empty());
    let v = s.validation.unwrap();
    assert!((v.u_input - v.sd_s / 50f64.sqrt()).abs() < 1e-15);
    assert!((v.u_d - 1.65 / 500f64.sqrt()).abs() < 1e-15);
    assert_eq!(v.study_simulation.unwrap().mean, 39.3);
}

fn p_eff(s: u64) -> f64 {
    (s as f64 * 0.37).sin()
}

fn q_eff(r: u64) -> f64 {
    0.2 * r as f64 * r as f64
}

/// Every one of `a` parameter samples runs the same `b` placements, `y = P(sample) + Q(placement)`.
fn crossed_rows(a: u64, b: u64) -> Vec<Row> {
    let mut rows = Vec::new();
    for s in 0..a {
        for r in 0..b {
            let id = s * b + r;
            rows.push(Row {
                run_id: id,
                block: "sobol".into(),
                sample: s,
                replicate: r,
                seed_placement: 500 + r,
                inputs: vec![s as f64],
                result: RunResult::ok(vec![40.0 + p_eff(s) + q_eff(r)]),
            });
        }
    }
    rows
}

fn variance(x: Vec<f64>) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64
}

#[test]
fn crossed_design_splits_additive_effects_exactly() {
    // No interaction, so the two-way ANOVA gives the variances of the two effects exactly.
    let (a, b) = (8u64, 5u64);
    let rows = crossed_rows(a, b);
    let dir = fresh_dir("crossed");
    let study = "name = \"crossed\"\nmodel = \"test\"\nseed = 5\n[design]\nkind = \"sobol\"\nn = 8\nreplicates = 5\nplacement = \"shared\"\n";
    write(&dir, study, &["p"], &["angle"], &rows, 6, &scrambled(rows.len()));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    assert_eq!(s.selection.design, Design::Crossed);
    let v = &s.variance_split[0];
    let (vp, vq) = (variance((0..a).map(p_eff).collect()), variance((0..b).map(q_eff).collect()));
    assert_eq!(v.method, "crossed");
    assert!(v.interaction.value.abs() < 1e-12);
    assert!((v.parameters.value - vp).abs() < 1e-12, "{} vs {vp}", v.parameters.value);
    assert!((v.placement.value - vq).abs() < 1e-12, "{} vs {vq}", v.placement.value);
}

/// A crossed study in progress: the last placement has reached only three of the eight samples.
/// Its three ok runs are held back whole, so the analysis is the four-placement design's (the
/// split exact again); used row by row they would shift those samples' means by Q(4).
#[test]
fn crossed_study_in_progress_uses_whole_placements() {
    let (a, b) = (8u64, 5u64);
    let mut rows = crossed_rows(a, b);
    for r in rows.iter_mut().filter(|r| r.replicate == b - 1 && r.sample >= 3) {
        r.result = None;
    }
    let dir = fresh_dir("crossed-in-progress");
    let study = "name = \"crossed\"\nmodel = \"test\"\nseed = 5\n[design]\nkind = \"sobol\"\nn = 8\nreplicates = 5\nplacement = \"shared\"\n";
    write(&dir, study, &["p"], &["angle"], &rows, 6, &scrambled(rows.len()));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    assert_eq!((s.selection.n_ok, s.selection.n_pending, s.selection.n_used, s.selection.n_dropped), (35, 5, 32, 3));
    assert!(s.selection.rows.iter().all(|&i| i as u64 % b != b - 1), "no row of the open placement");
    let v = &s.variance_split[0];
    let (vp, vq) = (variance((0..a).map(p_eff).collect()), variance((0..b - 1).map(q_eff).collect()));
    assert!(v.interaction.value.abs() < 1e-12);
    assert!((v.parameters.value - vp).abs() < 1e-12, "{} vs {vp}", v.parameters.value);
    assert!((v.placement.value - vq).abs() < 1e-12, "{} vs {vq}", v.placement.value);
}
