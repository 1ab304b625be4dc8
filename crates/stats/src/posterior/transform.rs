//! The map between an input's range `(lo, hi)` and the real line, on which the sampler walks.
//!
//! `z = logit((x - lo) / w) = ln(x - lo) - ln(hi - x)`, `x = lo + w s(z)` with `w = hi - lo`
//! and `s(z) = 1 / (1 + e^-z)`. A density `p(x)` on the range becomes `p(x(z)) |dx/dz|` on the
//! line, with
//!
//! `ln |dx/dz| = ln w + ln s(z) + ln(1 - s(z)) = ln w - softplus(-z) - softplus(z)`,
//!
//! `softplus(t) = ln(1 + e^t)`. A random walk in `z` never proposes a point outside the range,
//! and a posterior piled against a bound stays a proper, unimodal density in `z` (its tail
//! decays like `e^z` towards `-inf`), so the walk does not stick there.

/// `ln(1 + e^t)` without overflow for large `t` or loss for very negative `t`.
fn softplus(t: f64) -> f64 {
    if t > 0.0 { t + (-t).exp().ln_1p() } else { t.exp().ln_1p() }
}

/// `z` of `x`, which must lie strictly inside `(lo, hi)`.
pub fn to_line(lo: f64, hi: f64, x: f64) -> f64 {
    (x - lo).ln() - (hi - x).ln()
}

/// `x` of `z`, inside `[lo, hi]`: measured from the nearer bound, so a point close to either
/// bound keeps its digits.
pub fn to_range(lo: f64, hi: f64, z: f64) -> f64 {
    let w = hi - lo;
    let x = if z <= 0.0 {
        let e = z.exp();
        lo + w * (e / (1.0 + e))
    } else {
        let e = (-z).exp();
        hi - w * (e / (1.0 + e))
    };
    x.clamp(lo, hi)
}

/// `ln |dx/dz|` at `z`.
pub fn log_jacobian(lo: f64, hi: f64, z: f64) -> f64 {
    (hi - lo).ln() - softplus(-z) - softplus(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_jacobian() {
        let (lo, hi) = (0.02, 0.5);
        for &x in &[0.020_000_001, 0.03, 0.26, 0.499_999] {
            let z = to_line(lo, hi, x);
            assert!((to_range(lo, hi, z) - x).abs() < 1e-15, "{x}");
            // dx/dz = (x - lo)(hi - x) / w, exact also next to a bound
            let want = ((x - lo) * (hi - x) / (hi - lo)).ln();
            assert!((log_jacobian(lo, hi, z) - want).abs() < 1e-6, "{x}");
        }
        // and a central difference of x(z) where it keeps its digits
        let z = to_line(lo, hi, 0.1);
        let h = 1e-5;
        let num = (to_range(lo, hi, z + h) - to_range(lo, hi, z - h)) / (2.0 * h);
        assert!((num.ln() - log_jacobian(lo, hi, z)).abs() < 1e-8);
        assert_eq!(to_range(lo, hi, -1e4), lo);
        assert_eq!(to_range(lo, hi, 1e4), hi);
        assert!(log_jacobian(lo, hi, -1e4).is_finite());
    }
}
