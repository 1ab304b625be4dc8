//! The refits behind the intervals: parametric bootstrap, warm-started, against the resampling
//! of runs it replaces.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::Gp;
use uq_stats::gp::random::{below, rng};

fn runs() -> (Vec<f64>, Vec<f64>, usize) {
    let (n, d) = (150, 2);
    let x = common::latin_hypercube(n, d, 51);
    let z = common::normals(n, 52);
    let y = x.chunks(d).zip(&z).map(|(r, e)| (4.0 * r[0]).sin() + r[1] * r[1] + 0.3 * e).collect();
    (x, y, d)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn resampling_runs_with_replacement_collapses_the_noise() {
    let (x, y, d) = runs();
    let n = y.len();
    let fitted = Gp::fit(&x, &y, d, &Default::default()).unwrap().noise_sd();
    let resampled: Vec<f64> = (0..10u64)
        .map(|b| {
            let mut r = rng(1000 + b);
            let idx: Vec<usize> = (0..n).map(|_| below(&mut r, n as u64) as usize).collect();
            let xb: Vec<f64> = idx.iter().flat_map(|&i| x[i * d..(i + 1) * d].to_vec()).collect();
            let yb: Vec<f64> = idx.iter().map(|&i| y[i]).collect();
            Gp::fit(&xb, &yb, d, &Default::default()).unwrap().noise_sd()
        })
        .collect();
    eprintln!("fitted noise sd {fitted:.4}; with-replacement refits {resampled:.4?}");
    // the duplicated runs read as exact replicates: measured, every refit goes to the noise
    // floor (~1e-4 of y's sd); half the fitted value is a bound no honest estimate breaks
    assert!(median(resampled) < 0.5 * fitted);
}

#[test]
fn parametric_refits_keep_the_noise_and_converge_in_four_iterations() {
    let (x, y, d) = runs();
    let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
    let fitted = gp.noise_sd();
    let short: Vec<f64> = gp.bootstrap_hyperparameters(20, 4, 1).iter().map(|h| h.noise_sd).collect();
    let full: Vec<f64> = gp.bootstrap_hyperparameters(20, 200, 1).iter().map(|h| h.noise_sd).collect();
    eprintln!("fitted {fitted:.4}; 4 iterations {short:.3?}; converged {full:.3?}");
    assert_eq!(short.len(), 20);
    // refits on data drawn from the fitted model scatter around the fitted noise: sd of the
    // estimate ~ 0.3 / sqrt(2 * 150) = 6 %, so the median of 20 is within ~3 % of it; 10 % is
    // 3 sd of that median
    assert!((median(short.clone()) / fitted - 1.0).abs() < 0.10);
    // the refits' scatter is the estimate's sampling spread (6 %), neither collapsed nor wild
    let spread = (short.iter().map(|v| (v / fitted - 1.0).powi(2)).sum::<f64>() / 20.0).sqrt();
    assert!((0.02..0.2).contains(&spread), "spread {spread}");
    // starting from the fit with the inverse observed information as BFGS's matrix, four
    // iterations land within 3 % of the converged refit (measured: 1.2 % at worst of 20)
    for (a, b) in short.iter().zip(&full) {
        assert!((a / b - 1.0).abs() < 0.03, "{a} vs {b}");
    }
}
