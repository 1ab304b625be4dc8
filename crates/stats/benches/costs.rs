//! Costs of the statistics at the sizes of a large study, printed: a benchmark, not a test.
//! `cargo bench -p uq-stats --bench costs`; the figures are recorded in `docs/statistics.md`.

use std::f64::consts::PI;
use std::time::Instant;
use uq_stats::design::{latin_hypercube, saltelli, sobol};
use uq_stats::{
    Bootstrap, Distribution, Normal, SaltelliOutputs, area_metric, bootstrap_area_metric,
    correlation_sensitivity, describe::bootstrap_describe, sobol_bootstrap, variance_split_bootstrap,
};

fn time<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    println!("{what:<64} {:>8.3} s", start.elapsed().as_secs_f64());
    out
}

/// The Ishigami function with the usual `a = 7`, `b = 0.1`, on `[-pi, pi]^3`.
fn ishigami(x: [f64; 3]) -> f64 {
    x[0].sin() * (1.0 + 0.1 * x[2].powi(4)) + 7.0 * x[1].sin().powi(2)
}

fn main() {
    let n = 100_000;
    let d = 6;
    let cfg = Bootstrap { resamples: 1000, level: 0.95, seed: 1 };
    time("design: Latin hypercube 1e5 x 6", || latin_hypercube(n, d, 1));
    time("design: scrambled Sobol 1e5 x 12", || sobol(n, 2 * d, 1).unwrap());
    let design = time("design: Saltelli N = 2^14, d = 6 (131072 rows)", || saltelli(1 << 14, d, 1).unwrap());

    let x = latin_hypercube(n, d, 2);
    let cols: Vec<Vec<f64>> = (0..d).map(|j| x.column(j).collect()).collect();
    let y: Vec<f64> = (0..n).map(|i| (0..d).map(|j| (j + 1) as f64 * cols[j][i]).sum::<f64>()).collect();
    time("describe + bootstrap of mean, sd, 5 quantiles: 1e5 rows, B = 1000", || {
        bootstrap_describe(&y, &[0.05, 0.25, 0.5, 0.75, 0.95], &cfg)
    });
    let inputs: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
    let small = Bootstrap { resamples: 200, ..cfg };
    time("Spearman + PRCC + SRC/R^2 with bootstrap: 1e5 rows, 6 inputs, B = 200", || {
        correlation_sensitivity(&inputs, &y, &small)
    });

    let yf: Vec<f64> = design
        .points
        .rows()
        .map(|u| {
            ishigami([u[0], u[1], u[2]].map(|u| -PI + 2.0 * PI * u)) + u[3] + u[4] + u[5]
        })
        .collect();
    let out = time("Saltelli rows -> aligned samples (131072 rows)", || {
        SaltelliOutputs::from_rows(&design.labels, &yf, d)
    });
    time("Sobol S1 + ST with bootstrap: N = 2^14, d = 6, B = 1000", || sobol_bootstrap(&out, &cfg));

    let group: Vec<usize> = (0..n).map(|i| i / 10).collect();
    time("variance split with cluster bootstrap: 1e4 groups x 10, B = 1000", || {
        variance_split_bootstrap(&group, &y, &cfg)
    });
    let reference = Distribution::from(Normal::new("r", 10.0, 2.0).unwrap());
    time("area metric against a normal: 1e5 rows", || area_metric(&y, &reference));
    time("area metric with bootstrap: 1e5 rows, B = 1000", || bootstrap_area_metric(&y, &reference, &cfg));
}
