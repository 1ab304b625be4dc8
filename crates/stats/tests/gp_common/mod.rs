//! Designs and test functions shared by the tests.
#![allow(dead_code)]

use uq_stats::gp::random::{fill_normal, rng};
use std::f64::consts::PI;

/// `n` Latin-hypercube points in `(0, 1)^d`, row-major (the crate's design).
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Vec<f64> {
    uq_stats::design::latin_hypercube(n, d, seed).rows().flatten().copied().collect()
}

/// `n` standard normals.
pub fn normals(n: usize, seed: u64) -> Vec<f64> {
    let mut z = vec![0.0; n];
    fill_normal(&mut rng(seed), &mut z);
    z
}

/// Ishigami (a = 7, b = 0.1) of a point of the unit cube mapped to [-pi, pi]^3.
pub fn ishigami(u: &[f64]) -> f64 {
    let x: Vec<f64> = u.iter().map(|v| -PI + 2.0 * PI * v).collect();
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
}

/// Exact Ishigami indices for a = 7, b = 0.1.
pub const ISHIGAMI_S1: [f64; 3] = [0.3139, 0.4424, 0.0];
pub const ISHIGAMI_ST: [f64; 3] = [0.5576, 0.4424, 0.2437];

/// The project's sobol-g coefficients.
pub const SOBOL_G_A: [f64; 6] = [78.0, 12.0, 0.5, 2.0, 97.0, 33.0];

pub fn sobol_g(x: &[f64]) -> f64 {
    SOBOL_G_A.iter().zip(x).map(|(a, x)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a)).product()
}

/// Exact (S1, ST) of the G function from `V_i = 1 / (3 (1 + a_i)^2)`.
pub fn sobol_g_exact() -> (Vec<f64>, Vec<f64>) {
    let v: Vec<f64> = SOBOL_G_A.iter().map(|a| 1.0 / (3.0 * (1.0 + a).powi(2))).collect();
    let all: f64 = v.iter().map(|vi| 1.0 + vi).product();
    let total = all - 1.0;
    (v.iter().map(|vi| vi / total).collect(), v.iter().map(|vi| vi * all / (1.0 + vi) / total).collect())
}

/// `f` at each row of `x`.
pub fn eval(x: &[f64], d: usize, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    x.chunks(d).map(f).collect()
}
