//! The analytic gradient of the log marginal likelihood against central finite differences.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{Gp, GpData, Kernel, Mean};

/// A model with given (not fitted) hyperparameters on 30 noisy runs of a smooth function.
fn model(kernel: Kernel, mean: Mean, theta: &[f64]) -> Gp {
    let (n, d) = (30, 3);
    let x = common::latin_hypercube(n, d, 5);
    let z = common::normals(n, 6);
    let y: Vec<f64> =
        x.chunks(d).zip(&z).map(|(r, e)| (3.0 * r[0]).sin() + r[1] * r[2] + 2.0 * r[1] + 0.1 * e).collect();
    let data = GpData {
        dim: d,
        x,
        y,
        kernel,
        mean,
        length_scales: theta[..d].iter().map(|t| t.exp()).collect(),
        signal_sd: (0.5 * theta[d]).exp(),
        noise_sd: (0.5 * theta[d + 1]).exp(),
        noise_estimated: true,
        y_mean: 1.0,
        y_sd: 0.8,
    };
    Gp::from_data(data).unwrap()
}

#[test]
fn gradient_matches_finite_differences() {
    // ln l = ln(0.3, 0.7, 1.5), ln signal_sd^2 = ln(1.3^2), ln noise_sd^2 = ln(0.2^2)
    let theta = [0.3f64.ln(), 0.7f64.ln(), 1.5f64.ln(), 2.0 * 1.3f64.ln(), 2.0 * 0.2f64.ln()];
    for kernel in [Kernel::Matern52, Kernel::SquaredExponential] {
        for mean in [Mean::Constant, Mean::Linear] {
            let g = model(kernel, mean, &theta).log_marginal_likelihood_gradient();
            for j in 0..theta.len() {
                // central differences: truncation ~ h^2 |f'''| ~ 1e-10 and rounding
                // ~ eps |f| / h ~ 1e-9 for |f| ~ 50, so 1e-6 relative leaves a wide margin
                // while a wrong term (a factor 2, a missing sf2) is off by O(1)
                let h = 1e-5;
                let mut tp = theta;
                let mut tm = theta;
                tp[j] += h;
                tm[j] -= h;
                let fd = (model(kernel, mean, &tp).log_marginal_likelihood()
                    - model(kernel, mean, &tm).log_marginal_likelihood())
                    / (2.0 * h);
                assert!(
                    (g[j] - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                    "{kernel:?} {mean:?} parameter {j}: analytic {} vs finite difference {fd}",
                    g[j]
                );
            }
        }
    }
}

#[test]
fn fitted_optimum_is_stationary() {
    // at an interior optimum every gradient component vanishes; the optimiser stops at a
    // projected gradient of 1e-5 on the standardised likelihood, so 1e-3 is loose but a
    // non-converged fit (gradients of order 1-100 at the starts) fails it
    let (n, d) = (60, 2);
    let x = common::latin_hypercube(n, d, 8);
    let z = common::normals(n, 9);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (4.0 * r[0]).sin() + r[1] + 0.2 * e).collect();
    let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
    let g = gp.log_marginal_likelihood_gradient();
    for (j, v) in g.iter().enumerate() {
        assert!(v.abs() < 1e-3, "component {j} of the gradient at the optimum is {v}: {g:?}");
    }
}
