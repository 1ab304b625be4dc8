//! Coefficient of restitution <-> damping ratio of the linear spring-dashpot.
//!
//! With the force clamped at zero, a collision ends when the *force* returns to zero, not the
//! overlap (Schwager & Poeschel 2007, Phys. Rev. E 78, 051304 / Granular Matter 9, 465). For a
//! damping ratio `zeta = eta` (`C_n = 2 eta sqrt(m* K_n)`):
//! - `zeta < 1`: `e = exp(-zeta/W * atan2(2 zeta W, 2 zeta^2 - 1))`, `W = sqrt(1 - zeta^2)`
//!   (the same as `pi - atan2(2 zeta W, 1 - 2 zeta^2)`, written without the cancellation near 1);
//! - `zeta = 1`: `e = exp(-2)`;
//! - `zeta > 1`: `e = exp(-zeta/W * ln((zeta+W)/(zeta-W))) = exp(-2 zeta acosh(zeta) / W)`,
//!   `W = sqrt(zeta^2 - 1)`.
//!
//! `e(zeta)` falls monotonically from 1 to 0, so [`damping_from_restitution`] inverts it by
//! bisection to the last representable bit. The classical relation
//! `e = exp(-pi zeta / sqrt(1 - zeta^2))` (overlap returns to zero) is available as an option.

use serde::{Deserialize, Serialize};

/// Which restitution-damping relation maps the requested `e` to the damping ratio.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingRelation {
    /// Collision ends when the clamped force returns to zero (the study's choice; default).
    #[default]
    SchwagerPoeschel,
    /// Collision ends when the overlap returns to zero (an unclamped dashpot); never the default.
    Classical,
}

/// Restitution `e` of a collision with damping ratio `zeta >= 0`.
pub fn restitution_from_damping(zeta: f64, relation: DampingRelation) -> f64 {
    assert!(zeta >= 0.0, "damping ratio must be >= 0, got {zeta}");
    match relation {
        DampingRelation::SchwagerPoeschel => {
            if zeta < 1.0 {
                let w = (1.0 - zeta * zeta).sqrt();
                (-zeta / w * (2.0 * zeta * w).atan2(2.0 * zeta * zeta - 1.0)).exp()
            } else if zeta == 1.0 {
                (-2.0f64).exp()
            } else {
                let w = (zeta * zeta - 1.0).sqrt();
                (-2.0 * zeta * zeta.acosh() / w).exp()
            }
        }
        DampingRelation::Classical => {
            if zeta >= 1.0 {
                0.0
            } else {
                (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
            }
        }
    }
}

/// The damping ratio that gives restitution `e` in `(0, 1]`.
pub fn damping_from_restitution(e: f64, relation: DampingRelation) -> f64 {
    assert!(e > 0.0 && e <= 1.0, "restitution must be in (0, 1], got {e}");
    if e == 1.0 {
        return 0.0;
    }
    match relation {
        DampingRelation::Classical => {
            let l = e.ln();
            -l / (std::f64::consts::PI * std::f64::consts::PI + l * l).sqrt()
        }
        DampingRelation::SchwagerPoeschel => {
            let f = |z: f64| restitution_from_damping(z, relation);
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            while f(hi) > e {
                lo = hi;
                hi *= 2.0;
            }
            // Bisection until the bracket cannot shrink: the answer to the last bit.
            loop {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if f(mid) > e {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            if (f(lo) - e).abs() <= (f(hi) - e).abs() { lo } else { hi }
        }
    }
}
