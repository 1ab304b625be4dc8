//! Distribution and validation numbers of `uq summarize` against direct computations on rows the
//! test wrote itself; counts of a partly finished folder with failed runs and retries.

mod summary_support;

use summary_support::*;
use uq::summary::{Options, summarize};

/// A Monte Carlo folder: inputs `u1`, `u2` uniform on [0, 1), output `y = 3 u1 + u2^2` and
/// `z = u1 u2`; runs `fail` are `unstable` (NaN outputs), runs `pending` have not run.
fn mc_rows(n: usize, fail: &[u64], pending: &[u64]) -> Vec<Row> {
    let mut rng = uq::stats::seed::rng(42);
    (0..n as u64)
        .map(|id| {
            let u = [uq::stats::seed::uniform_open(&mut rng), uq::stats::seed::uniform_open(&mut rng)];
            let result = if pending.contains(&id) {
                None
            } else if fail.contains(&id) {
                Some(RunResult { status: "unstable".into(), attempt: 1, outputs: vec![f64::NAN, f64::NAN] })
            } else {
                RunResult::ok(vec![3.0 * u[0] + u[1] * u[1], u[0] * u[1]])
            };
            Row { run_id: id, block: "mc".into(), sample: id, replicate: 0, seed_placement: 100 + id, inputs: u.to_vec(), result }
        })
        .collect()
}

const MC_STUDY: &str = "name = \"test-study\"\nmodel = \"test\"\nseed = 7\n[design]\nkind = \"mc\"\nn = 200\n";

fn type7(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    sorted[lo] + frac * (sorted[(lo + 1).min(sorted.len() - 1)] - sorted[lo])
}

#[test]
fn distribution_equals_a_direct_computation_and_counts_are_stated() {
    let fail: Vec<u64> = (0..10).map(|i| 7 + 13 * i).collect();
    let pending: Vec<u64> = (185..200).collect();
    let rows = mc_rows(200, &fail, &pending);
    let dir = fresh_dir("distribution");
    write(&dir, MC_STUDY, &["u1", "u2"], &["y", "z"], &rows, 3, &scrambled(rows.len()));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();

    let sel = &s.selection;
    assert_eq!((sel.n_planned, sel.n_done, sel.n_ok, sel.n_failed, sel.n_pending), (200, 185, 175, 10, 15));
    assert_eq!(sel.failed_by_status.get("unstable"), Some(&10));
    assert_eq!((sel.n_used, sel.n_dropped), (175, 0));

    // Direct computation over the ok rows.
    let y: Vec<f64> = rows.iter().filter(|r| r.result.as_ref().is_some_and(|r| r.status == "ok")).map(|r| r.result.as_ref().unwrap().outputs[0]).collect();
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let mut sorted = y.clone();
    sorted.sort_by(f64::total_cmp);

    let d = s.distribution.iter().find(|d| d.output == "y").unwrap();
    assert_eq!(d.n, 175);
    assert_eq!((d.min, d.max), (sorted[0], sorted[174]));
    assert!((d.mean.value - mean).abs() < 1e-12 * mean.abs());
    assert!((d.sd.value - sd).abs() < 1e-12 * sd);
    for ((p, _), q) in uq::summary::tables::QUANTILES.iter().zip(&d.quantiles) {
        assert!((q - type7(&sorted, *p)).abs() < 1e-12, "quantile {p}");
    }
    // The bootstrap interval of the mean: about mean +/- 1.96 sd / sqrt(n) (normal theory), to
    // within the 15 % a 1000-resample percentile interval of a sample of 175 varies by.
    let half = (d.mean.hi - d.mean.lo) / 2.0;
    let theory = 1.96 * sd / n.sqrt();
    assert!(d.mean.lo < mean && mean < d.mean.hi);
    assert!((half / theory - 1.0).abs() < 0.15, "half width {half} vs {theory}");
    assert!(d.sd.lo < sd && sd < d.sd.hi);

    let json = uq::summary::headline::headline(&s);
    assert_eq!(json["n_runs"], 200);
    assert_eq!(json["n_ok"], 175);
    assert_eq!(json["n_failed"], 10);
    assert_eq!(json["n_pending"], 15);
    assert_eq!(json["distribution"]["y"]["n"], 175);
    assert_eq!(json["distribution"]["y"]["mean"].as_f64().unwrap(), d.mean.value);
    assert_eq!(json["distribution"]["y"]["sd"].as_f64().unwrap(), d.sd.value);
    assert_eq!(json["distribution"]["z"]["min"].as_f64().unwrap(), s.distribution[1].min);
}

#[test]
fn a_retry_with_a_higher_attempt_replaces_the_failed_row() {
    let rows = mc_rows(40, &[5, 6], &[]);
    let dir = fresh_dir("retry");
    let folder = write(&dir, MC_STUDY, &["u1", "u2"], &["y", "z"], &rows, 8, &scrambled(rows.len()));
    let mut retry = rows[5].clone();
    retry.result = Some(RunResult { status: "ok".into(), attempt: 2, outputs: vec![100.0, 1.0] });
    // Named to sort before the part holding the failed attempt: file order must not matter.
    append_part(&folder, "part-0.parquet", &[retry]);
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    assert_eq!((s.selection.n_ok, s.selection.n_failed), (39, 1));
    let d = s.distribution.iter().find(|d| d.output == "y").unwrap();
    assert_eq!(d.max, 100.0, "the retried run's value is used");
}

#[test]
fn validation_against_an_inline_experiment() {
    let study = format!(
        "{MC_STUDY}[validation]\noutput = \"y\"\nexperiment = {{ n = 400, min = 0.0, max = 4.0, mean = 1.9, sd = 0.8 }}\nu_num = {{ value = 0.05, source = \"test grid\" }}\n"
    );
    let rows = mc_rows(300, &[3], &[]);
    let dir = fresh_dir("validation");
    write(&dir, &study, &["u1", "u2"], &["y", "z"], &rows, 50, &scrambled(rows.len()));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    let v = s.validation.as_ref().expect("a [validation] table gives a validation");
    let d = s.distribution.iter().find(|d| d.output == "y").unwrap();
    let (m, sd) = (d.mean.value, d.sd.value);
    assert_eq!(v.n, 299);
    assert!((v.e - (m - 1.9)).abs() < 1e-12);
    assert!((v.mean_diff_sd.value - (m - 1.9) / 0.8).abs() < 1e-12);
    assert!((v.variance_ratio.value - sd * sd / 0.64).abs() < 1e-12);
    // Inputs vary: u_input is the runs' sd; u_D is the experimental mean's standard uncertainty.
    assert!((v.u_input - sd).abs() < 1e-12);
    assert!((v.u_d - 0.8 / 400f64.sqrt()).abs() < 1e-15);
    let u_val = (0.05f64.powi(2) + sd * sd + 0.04f64.powi(2)).sqrt();
    assert!((v.u_val - u_val).abs() < 1e-12);

    // Area metric by a second method: midpoint quadrature of |F_n - Phi| on a fine grid.
    let mut y: Vec<f64> = rows.iter().filter(|r| r.run_id != 3).map(|r| r.result.as_ref().unwrap().outputs[0]).collect();
    y.sort_by(f64::total_cmp);
    let (lo, hi, steps) = (1.9 - 8.0 * 0.8, 4.0 + 8.0 * 0.8, 400_000);
    let h = (hi - lo) / steps as f64;
    let area: f64 = (0..steps)
        .map(|i| {
            let x = lo + (i as f64 + 0.5) * h;
            let fn_ = y.partition_point(|v| *v <= x) as f64 / y.len() as f64;
            (fn_ - uq::stats::normal::cdf((x - 1.9) / 0.8)).abs() * h
        })
        .sum();
    // Quadrature error: the cells holding one of F_n's jumps (height 1/n each) cost at most h/n
    // each, h in all; the smooth part O(h^2). Allow 5 h.
    assert!((v.area_metric.value - area).abs() < 5.0 * h, "{} vs {area}", v.area_metric.value);
    assert!(v.area_metric.lo <= v.area_metric.value && v.area_metric.value <= v.area_metric.hi);
}

#[test]
fn table2_references_give_the_papers_rows_beside_uqs() {
    let study = format!("{MC_STUDY}[validation]\noutput = \"y\"\nexperiment = \"table2.experiment\"\nsimulation = \"table2.simulation_parameters\"\n");
    let rows = mc_rows(30, &[], &[]);
    let dir = fresh_dir("table2");
    write(&dir, &study, &["u1", "u2"], &["y", "z"], &rows, 30, &scrambled(rows.len()));
    uq::summary::summarize_to_folder(&dir, &Options::default()).unwrap();
    let t = read_table(&dir.join("summary/distribution.parquet"));
    assert_eq!(str_col(&t, "source")[..3], ["experiment", "study", "uq"]);
    assert_eq!(f64_col(&t, "mean")[..2], [40.9, 39.2]);
    assert_eq!(f64_col(&t, "sd")[..2], [1.65, 1.39]);
    let v = read_table(&dir.join("summary/validation.parquet"));
    assert_eq!(str_col(&v, "u_num_source"), ["missing"]);
    assert!(f64_col(&v, "u_num")[0].is_nan(), "a missing u_num is null");
}
