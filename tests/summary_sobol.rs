//! Sobol indices through `uq summarize`: Ishigami rows computed here give S1 and ST within 0.02
//! of the exact values; failed and pending runs drop whole Saltelli samples.

mod summary_support;

use summary_support::*;
use uq::summary::{Options, summarize};

const STUDY: &str = "name = \"ishigami\"\nmodel = \"ishigami\"\nseed = 3\n[design]\nkind = \"saltelli\"\nn = 8192\n";

/// Exact indices of Ishigami (a = 7, b = 0.1), from its variance decomposition.
fn exact() -> ([f64; 3], [f64; 3]) {
    let (a, b) = (7.0f64, 0.1f64);
    let pi4 = std::f64::consts::PI.powi(4);
    let v1 = 0.5 * (1.0 + b * pi4 / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * pi4 * pi4 * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

#[test]
fn ishigami_indices_within_0_02_of_exact() {
    let rows = ishigami_saltelli(8192);
    let dir = fresh_dir("ishigami");
    write(&dir, STUDY, &["x1", "x2", "x3"], &["y"], &rows, 4096, &(0..rows.len()).collect::<Vec<_>>());
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    let (s1, st) = exact();
    assert!((s1[0] - 0.3139).abs() < 1e-4 && (st[2] - 0.2437).abs() < 1e-4, "exact values as published");
    assert_eq!(s.sobol.len(), 3);
    for (j, r) in s.sobol.iter().enumerate() {
        assert_eq!(r.input, ["x1", "x2", "x3"][j]);
        assert_eq!(r.n, 8192);
        assert!((r.s1.value - s1[j]).abs() < 0.02, "S1 {}: {} vs {}", r.input, r.s1.value, s1[j]);
        assert!((r.st.value - st[j]).abs() < 0.02, "ST {}: {} vs {}", r.input, r.st.value, st[j]);
        assert!(r.s1.lo <= r.s1.value && r.s1.value <= r.s1.hi && r.s1.hi - r.s1.lo < 0.1);
        assert!(r.st.lo <= r.st.value && r.st.value <= r.st.hi && r.st.hi - r.st.lo < 0.1);
    }
    // The distribution uses the A and B rows only: 2 N independent draws.
    assert_eq!(s.distribution[0].n, 2 * 8192);
    let json = uq::summary::headline::headline(&s);
    let first = &json["sobol"][0];
    for key in ["input", "output", "S1", "S1_lo", "S1_hi", "ST", "ST_lo", "ST_hi"] {
        assert!(!first[key].is_null(), "sobol entries carry {key}");
    }
    assert_eq!(first["S1"].as_f64().unwrap(), s.sobol[0].s1.value);
    assert_eq!(json["design"], "saltelli");
}

#[test]
fn failed_and_pending_runs_drop_whole_samples() {
    let n = 256;
    let mut rows = ishigami_saltelli(n);
    // Five failed runs in five samples (one an A row, one an AB row...), three pending runs in
    // three more: eight samples cannot be used.
    let failed = [5 * 3 + 2, 5 * 10, 5 * 11 + 1, 5 * 40 + 4, 5 * 41 + 3];
    let pending = [5 * 100 + 2, 5 * 200, 5 * 201 + 4];
    for &i in &failed {
        rows[i].result = Some(RunResult { status: "failed".into(), attempt: 1, outputs: vec![f64::NAN] });
    }
    for &i in &pending {
        rows[i].result = None;
    }
    let dir = fresh_dir("saltelli-drop");
    write(&dir, STUDY, &["x1", "x2", "x3"], &["y"], &rows, 100, &scrambled(rows.len()));
    let (_, s) = summarize(&dir, &Options::default()).unwrap();
    let sel = &s.selection;
    assert_eq!((sel.n_ok, sel.n_failed, sel.n_pending), (5 * n - 8, 5, 3));
    assert_eq!(sel.saltelli.len(), n - 8);
    assert_eq!(sel.n_used, 5 * (n - 8));
    assert_eq!(sel.n_dropped, 8 * 5 - 8, "the ok runs of the eight broken samples are left out");
    assert!(sel.rule.contains("8 dropped whole (5 with a failed run, 3 with runs not yet finished)"), "{}", sel.rule);
    assert!(s.sobol.iter().all(|r| r.n == n - 8));

    // A second method: the same study with the eight samples never planned gives the same
    // indices, bit for bit (same rows, same seeds).
    let broken: Vec<u64> = failed.iter().chain(&pending).map(|&i| rows[i].sample).collect();
    let kept: Vec<Row> = rows.iter().filter(|r| !broken.contains(&r.sample)).cloned().collect();
    let dir2 = fresh_dir("saltelli-kept");
    write(&dir2, STUDY, &["x1", "x2", "x3"], &["y"], &kept, 100, &(0..kept.len()).collect::<Vec<_>>());
    let (_, s2) = summarize(&dir2, &Options::default()).unwrap();
    assert_eq!(s.sobol, s2.sobol);
    assert_eq!(s.distribution, s2.distribution);
}
