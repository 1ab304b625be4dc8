//! Fit plus Sobol indices with their intervals for 200 and 1000 runs of six inputs, single
//! threaded, with the default options. A benchmark, not a test:
//! `cargo bench -p uq-stats --bench gp` (docs/statistics.md records its figures).
//!
//! The test function is the project's sobol-g model (d = 6, a = 78, 12, 0.5, 2, 97, 33) plus
//! Gaussian noise of sd 0.1 (about a fifth of its sd), on a Latin hypercube.

#[path = "../tests/gp_common/mod.rs"]
mod common;

use uq_stats::gp::{FitOptions, Gp, Marginal, SobolOptions, sobol};
use std::time::Instant;

fn main() {
    let d = 6;
    let uniform = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&uniform; d];
    let (s1_exact, st_exact) = common::sobol_g_exact();
    for n in [200, 1000] {
        let x = common::latin_hypercube(n, d, 1);
        let noise = common::normals(n, 2);
        let y: Vec<f64> = x.chunks(d).zip(&noise).map(|(r, z)| common::sobol_g(r) + 0.1 * z).collect();
        let start = Instant::now();
        let gp = Gp::fit(&x, &y, d, &FitOptions::default()).expect("fit");
        let fitted = start.elapsed();
        let s = sobol(&gp, &marginals, &SobolOptions::default());
        let total = start.elapsed();
        println!(
            "n = {n}, d = {d}: fit {:.2} s, indices {:.2} s, total {:.2} s (noise sd {:.3}, true 0.1)",
            fitted.as_secs_f64(),
            (total - fitted).as_secs_f64(),
            total.as_secs_f64(),
            gp.noise_sd()
        );
        for i in 0..d {
            println!(
                "  x{}: S1 {:.3} [{:.3}, {:.3}] (exact {:.3})  ST {:.3} [{:.3}, {:.3}] (exact {:.3})",
                i + 1,
                s.s1[i].value,
                s.s1[i].lo,
                s.s1[i].hi,
                s1_exact[i],
                s.st[i].value,
                s.st[i].lo,
                s.st[i].hi,
                st_exact[i]
            );
        }
        println!(
            "  noise share {:.3} [{:.3}, {:.3}]",
            s.noise_share.value, s.noise_share.lo, s.noise_share.hi
        );
    }
}
