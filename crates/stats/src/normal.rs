//! The standard normal distribution, accurate in both tails.
//!
//! Tails are computed with `erfc` directly: `1 - cdf(x)` loses every digit once `cdf(x)` rounds
//! to 1 (from `x` about 8.3), while [`sf`] keeps full relative precision out to `x` about 38.
//! `erfc` is libm's (fdlibm's, under 1 ulp); statrs's `erfc` is off by about 1e-10 relative, so
//! only its `erfc_inv` is used, as the starting point of one Newton step.

use libm::erfc;
use statrs::function::erf::erfc_inv;
use std::f64::consts::{FRAC_1_SQRT_2, SQRT_2};

/// `1 / sqrt(2 pi)`.
const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// `ln sqrt(2 pi)`.
pub const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8;

/// The standard normal density `phi(z)`.
pub fn pdf(z: f64) -> f64 {
    if z.is_infinite() { 0.0 } else { FRAC_1_SQRT_2PI * (-0.5 * z * z).exp() }
}

/// The standard normal CDF `Phi(z) = erfc(-z / sqrt 2) / 2`.
pub fn cdf(z: f64) -> f64 {
    0.5 * erfc(-z * FRAC_1_SQRT_2)
}

/// The upper tail `1 - Phi(z) = erfc(z / sqrt 2) / 2`, without the cancellation of `1 - cdf`.
pub fn sf(z: f64) -> f64 {
    0.5 * erfc(z * FRAC_1_SQRT_2)
}

/// `ln Phi(z)`, finite far into the lower tail: below `z = -30`, where `Phi` nears underflow,
/// the asymptotic series `ln phi(z) - ln(-z) + ln(1 - 1/z^2 + 3/z^4 - 15/z^6)` (Abramowitz &
/// Stegun 26.2.12; the series' relative error is below 1e-10 there).
pub fn log_cdf(z: f64) -> f64 {
    if z > -30.0 {
        return cdf(z).ln();
    }
    let r = 1.0 / (z * z);
    -0.5 * z * z - LN_SQRT_2PI - (-z).ln() + (1.0 - r + 3.0 * r * r - 15.0 * r * r * r).ln()
}

/// The quantile `Phi^-1(p)` for `p` in [0, 1] (`-inf` at 0, `+inf` at 1, NaN outside).
///
/// The upper half works on the exact complement `1 - p` (exact in floating point for
/// `p >= 1/2`), so both tails are the same lower-tail problem.
pub fn quantile(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p <= 0.5 { lower_tail_quantile(p) } else { -lower_tail_quantile(1.0 - p) }
}

/// The upper-tail quantile: the `z` with `sf(z) = q`, accurate for tiny `q`.
pub fn isf(q: f64) -> f64 {
    -quantile(q)
}

/// `z <= 0` with `cdf(z) = p` for `p` in [0, 1/2]: statrs's `erfc_inv`, then one Newton step on
/// `cdf(z) - p` with the accurate `cdf` (the error is relative to `p`, so it holds in the tail).
fn lower_tail_quantile(p: f64) -> f64 {
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    let z = -SQRT_2 * erfc_inv(2.0 * p);
    let density = pdf(z);
    if density > 0.0 { z - (cdf(z) - p) / density } else { z }
}

/// `int_{-inf}^{z} Phi(t) dt = z Phi(z) + phi(z)`, the antiderivative used by the area metric.
pub fn cdf_integral(z: f64) -> f64 {
    if z == f64::NEG_INFINITY { 0.0 } else { z * cdf(z) + pdf(z) }
}
