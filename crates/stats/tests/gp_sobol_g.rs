//! The project's sobol-g model (d = 6, a = 78, 12, 0.5, 2, 97, 33) at 200 runs.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{Estimate, Gp, IntervalRule, Marginal, SobolOptions, sobol};

#[test]
fn sobol_g_indices_at_200_runs() {
    let (n, d) = (200, 6);
    let x = common::latin_hypercube(n, d, 81);
    let y = common::eval(&x, d, common::sobol_g);
    let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; d];
    let s = sobol(&gp, &marginals, &SobolOptions::default());
    let (s1, st) = common::sobol_g_exact();
    eprintln!("length scales {:?}, noise sd {:.2e}", gp.hyperparameters().length_scales, gp.noise_sd());
    for i in 0..d {
        eprintln!("x{}: S1 {:?} (exact {:.4})  ST {:?} (exact {:.4})", i + 1, s.s1[i], s1[i], s.st[i], st[i]);
        // the kink of |4 x - 2| at 0.5 is what 200 runs in six dimensions resolve least; the
        // indices are still within 0.03 (measured: 0.01); 0.05 is the tolerance of the brief
        assert!((s.s1[i].value - s1[i]).abs() < 0.05, "S1_{i}");
        assert!((s.st[i].value - st[i]).abs() < 0.05, "ST_{i}");
    }
    // the two inputs that matter (x3: S1 0.72, x4: 0.18): one data set cannot test a 95 %
    // interval's rate (gp_sobol_coverage.rs does, over repeats), but a credible interval that
    // misses must miss by little: within 0.005 of each exact value (measured: x4's S1 misses
    // by 0.0007, its point 0.019 low at the kink); the symmetric rule covers all four
    let sym = sobol(&gp, &marginals, &SobolOptions { rule: IntervalRule::Symmetric, ..SobolOptions::default() });
    let miss = |e: &Estimate, v: f64| (e.lo - v).max(v - e.hi).max(0.0);
    for i in [2, 3] {
        assert!(miss(&s.s1[i], s1[i]) < 0.005 && miss(&s.st[i], st[i]) < 0.005, "x{}: {:?} {:?}", i + 1, s.s1[i], s.st[i]);
        assert!(sym.s1[i].contains(s1[i]) && sym.st[i].contains(st[i]), "x{}: {:?} {:?}", i + 1, sym.s1[i], sym.st[i]);
    }
}
