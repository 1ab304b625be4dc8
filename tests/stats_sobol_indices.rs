//! Sobol indices from a Saltelli design against the exact indices of the Ishigami and Sobol G
//! functions.
//!
//! Tolerance 0.02: at N = 8192 with a scrambled Sobol base the estimators'
//! errors are below 1e-3 here (measured), so 0.02 fails only for a wrong estimator or a broken design.

use std::f64::consts::PI;
use uq::model::analytic::{Ishigami, SobolG};
use uq::stats::design::saltelli;
use uq::stats::{Bootstrap, SaltelliOutputs, sobol_bootstrap, sobol_indices};

fn outputs(n: usize, d: usize, seed: u64, f: impl Fn(&[f64]) -> f64) -> SaltelliOutputs {
    let design = saltelli(n, d, seed).unwrap();
    let y: Vec<f64> = design.points.rows().map(f).collect();
    SaltelliOutputs::from_rows(&design.labels, &y, d)
}

#[test]
fn ishigami_indices_within_002_of_exact() {
    let model = Ishigami::default();
    let out = outputs(8192, 3, 11, |u| {
        let x = [u[0], u[1], u[2]].map(|u| -PI + 2.0 * PI * u);
        Ishigami::value(model.a, model.b, x)
    });
    let s = sobol_indices(&out);
    let (s1, st) = (model.first_order(), model.total_order());
    // the published rounded exact values, to be sure the formulas are the ones meant
    for (a, b) in s1.iter().zip([0.3139, 0.4424, 0.0]).chain(st.iter().zip([0.5576, 0.4424, 0.2437])) {
        assert!((a - b).abs() < 1e-4, "{a} vs {b}");
    }
    for i in 0..3 {
        assert!((s.s1[i] - s1[i]).abs() < 0.02, "S1[{i}] = {} vs {}", s.s1[i], s1[i]);
        assert!((s.st[i] - st[i]).abs() < 0.02, "ST[{i}] = {} vs {}", s.st[i], st[i]);
    }
    assert!((s.variance - model.variance()).abs() < 0.02 * model.variance());
}

#[test]
fn sobol_g_first_order_within_002_of_exact() {
    let g = SobolG::new(vec![78.0, 12.0, 0.5, 2.0, 97.0, 33.0]).unwrap();
    let out = outputs(8192, 6, 3, |u| g.value(u));
    let s = sobol_indices(&out);
    for (i, (est, exact)) in s.s1.iter().zip(g.first_order()).enumerate() {
        assert!((est - exact).abs() < 0.02, "S1[{i}] = {est} vs {exact}");
    }
    for (i, (est, exact)) in s.st.iter().zip(g.total_order()).enumerate() {
        assert!((est - exact).abs() < 0.02, "ST[{i}] = {est} vs {exact}");
    }
}

/// Bootstrap intervals hold their point estimate, are honest (the exact index lies within twice
/// the half-width of the estimate, a ~4 sigma check), and narrow by about sqrt(8) from N = 1024
/// to N = 8192 (the estimators' standard error goes as 1/sqrt(N)).
#[test]
fn bootstrap_intervals_are_honest_and_shrink_with_n() {
    let model = Ishigami::default();
    let f = |u: &[f64]| Ishigami::value(7.0, 0.1, [u[0], u[1], u[2]].map(|u| -PI + 2.0 * PI * u));
    let cfg = Bootstrap { resamples: 500, level: 0.95, seed: 5 };
    let small = sobol_bootstrap(&outputs(1024, 3, 1, f), &cfg);
    let large = sobol_bootstrap(&outputs(8192, 3, 1, f), &cfg);
    let exact = [model.first_order(), model.total_order()];
    for i in 0..3 {
        for (k, (e_small, e_large)) in
            [(small[i].s1, large[i].s1), (small[i].st, large[i].st)].into_iter().enumerate()
        {
            for e in [e_small, e_large] {
                assert!(e.lo <= e.value && e.value <= e.hi, "{e:?}");
                assert!((e.value - exact[k][i]).abs() <= (e.hi - e.lo), "{e:?} vs {}", exact[k][i]);
            }
            let ratio = (e_small.hi - e_small.lo) / (e_large.hi - e_large.lo);
            assert!(ratio > 1.8 && ratio < 4.5, "index {k} input {i}: width ratio {ratio}");
        }
    }
}

#[test]
fn failed_rows_drop_their_whole_sample() {
    let design = saltelli(64, 3, 2).unwrap();
    let mut y: Vec<f64> = design.points.rows().map(|u| u[0] + 2.0 * u[1]).collect();
    // fail one AB row of sample 5 and the A row of sample 9; leave sample 12 out entirely
    let ab = design.labels.iter().position(|l| l.sample == 5 && l.block == uq::stats::Block::AB(2)).unwrap();
    let a = design.labels.iter().position(|l| l.sample == 9 && l.block == uq::stats::Block::A).unwrap();
    y[ab] = f64::NAN;
    y[a] = f64::NAN;
    let (labels, y): (Vec<_>, Vec<_>) =
        design.labels.iter().zip(&y).filter(|(l, _)| l.sample != 12).map(|(l, y)| (*l, *y)).unzip();
    let out = SaltelliOutputs::from_rows(&labels, &y, 3);
    assert_eq!(out.n(), 61);
    assert_eq!(out.dropped, 2);
    assert!(!out.samples.contains(&5) && !out.samples.contains(&9) && !out.samples.contains(&12));
    // a linear model: S1 = ST = b_i^2 var / V = 1/5, 4/5, 0, exactly additive
    let s = sobol_indices(&out);
    assert!((s.s1[0] - 0.2).abs() < 0.05 && (s.s1[1] - 0.8).abs() < 0.05 && s.s1[2].abs() < 1e-12);
}
