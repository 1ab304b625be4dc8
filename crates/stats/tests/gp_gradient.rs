//! The analytic gradient of the log marginal likelihood against central finite differences.

#[path = "gp_common/mod.rs"]
mod common;

use nalgebra::{DMatrix, DVector};
use uq_stats::gp::{Gp, GpData, Kernel, Likelihood, Mean};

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
        likelihood: Likelihood::Profile,
        y_mean: 1.0,
        y_sd: 0.8,
    };
    Gp::from_data(data).unwrap()
}

/// Checks the analytic gradient `grad` of the log likelihood `value` against central
/// differences, for every kernel and mean. Truncation ~ h^2 |f'''| ~ 1e-10 and rounding
/// ~ eps |f| / h ~ 1e-9 for |f| ~ 50, so 1e-6 relative leaves a wide margin while a wrong term
/// (a factor 2, a missing sf2, a dropped H term) is off by O(1).
fn check_gradient(value: fn(&Gp) -> f64, grad: fn(&Gp) -> Vec<f64>) {
    // ln l = ln(0.3, 0.7, 1.5), ln signal_sd^2 = ln(1.3^2), ln noise_sd^2 = ln(0.2^2)
    let theta = [0.3f64.ln(), 0.7f64.ln(), 1.5f64.ln(), 2.0 * 1.3f64.ln(), 2.0 * 0.2f64.ln()];
    for kernel in [Kernel::Matern52, Kernel::SquaredExponential] {
        for mean in [Mean::Constant, Mean::Linear] {
            let g = grad(&model(kernel, mean, &theta));
            for j in 0..theta.len() {
                let h = 1e-5;
                let (mut tp, mut tm) = (theta, theta);
                tp[j] += h;
                tm[j] -= h;
                let fd = (value(&model(kernel, mean, &tp)) - value(&model(kernel, mean, &tm))) / (2.0 * h);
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
fn gradient_matches_finite_differences() {
    check_gradient(Gp::log_marginal_likelihood, Gp::log_marginal_likelihood_gradient);
}

/// ln p_R's gradient replaces K^-1 by the projection P and n by n - p.
#[test]
fn restricted_gradient_matches_finite_differences() {
    check_gradient(Gp::log_restricted_likelihood, Gp::log_restricted_likelihood_gradient);
}

#[test]
fn restricted_likelihood_is_the_flat_prior_limit_of_the_marginal_likelihood() {
    // a second route to ln p_R: with beta ~ N(0, tau^2 I), y ~ N(0, K + tau^2 H H^T), and
    // ln p(y) + p/2 ln(2 pi tau^2) -> ln p_R as tau grows, with an error of order
    // |beta|^2 / tau^2 + 1/tau^2 (1e-6 at tau = 1e3): 1e-4 absolute separates it from a missing
    // or doubled ln|H^T K^-1 H| term, several log units here
    let theta = [0.3f64.ln(), 0.7f64.ln(), 1.5f64.ln(), 2.0 * 1.3f64.ln(), 2.0 * 0.2f64.ln()];
    for kernel in [Kernel::Matern52, Kernel::SquaredExponential] {
        for mean in [Mean::Constant, Mean::Linear] {
            let gp = model(kernel, mean, &theta);
            let data = gp.data();
            let (n, d) = (data.y.len(), data.dim);
            let sf2 = (data.signal_sd / data.y_sd).powi(2);
            let sn2 = (data.noise_sd / data.y_sd).powi(2);
            let ystd = DVector::from_iterator(n, data.y.iter().map(|v| (v - data.y_mean) / data.y_sd));
            let h = mean.basis(&data.x, d);
            let tau2 = 1e6;
            let mut k = DMatrix::from_fn(n, n, |i, j| {
                let r2: f64 = (0..d).map(|c| ((data.x[i * d + c] - data.x[j * d + c]) / data.length_scales[c]).powi(2)).sum();
                sf2 * kernel.correlation(r2) + if i == j { sn2 } else { 0.0 }
            });
            k += &h * h.transpose() * tau2;
            let chol = k.cholesky().unwrap();
            let log_det: f64 = 2.0 * chol.l().diagonal().iter().map(|v| v.ln()).sum::<f64>();
            let quad = ystd.dot(&chol.solve(&ystd));
            let ln_2pi = (2.0 * std::f64::consts::PI).ln();
            let p = h.ncols() as f64;
            let limit = -0.5 * quad - 0.5 * log_det - 0.5 * n as f64 * ln_2pi + 0.5 * p * (ln_2pi + tau2.ln());
            let reml = gp.log_restricted_likelihood();
            assert!((reml - limit).abs() < 1e-4, "{kernel:?} {mean:?}: ln p_R {reml} vs flat-prior limit {limit}");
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
