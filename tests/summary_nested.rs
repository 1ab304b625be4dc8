//! Nested designs (placement replicates inside parameter samples): the variance split against its
//! closed form on rows built so the ANOVA mean squares are known exactly; a placement-only
//! study's validation uses the sampling error of the mean as u_input.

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
