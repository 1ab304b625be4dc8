//! The Schwager-Poeschel restitution relation against its published check values
//! (docs/physics.md, Restitution and the damping ratio), and the inversion round trip.

use super::Record;
use uq_dem::restitution::{DampingRelation, damping_from_restitution, restitution_from_damping};
use std::time::Instant;

/// `e(zeta)` at the three check values, and the classical relation at `zeta = 0.5`. The closed
/// forms are exact, so the tolerance is a few ulps (1e-12) for the exact values and the 5
/// printed digits (5e-5 relative) where the check value is given rounded.
pub fn check_values() -> Vec<Record> {
    let sp = DampingRelation::SchwagerPoeschel;
    let t = Instant::now();
    let mut out = vec![
        Record::compare(
            "schwager-poeschel e(zeta=1/sqrt2) = exp(-pi/2)",
            (-std::f64::consts::FRAC_PI_2).exp(),
            restitution_from_damping(std::f64::consts::FRAC_1_SQRT_2, sp),
            1e-12,
            t,
            "",
        ),
        Record::compare("schwager-poeschel e(zeta=1) = exp(-2)", (-2.0f64).exp(), restitution_from_damping(1.0, sp), 1e-12, t, ""),
        Record::compare("schwager-poeschel e(zeta=0.5) = 0.29844", 0.29844, restitution_from_damping(0.5, sp), 5e-5, t, "the check value's 5 digits"),
        Record::compare(
            "classical e(zeta=0.5) = 0.16303",
            0.16303,
            restitution_from_damping(0.5, DampingRelation::Classical),
            5e-5,
            t,
            "the non-default relation",
        ),
    ];
    // Round trip over the three regimes: the inversion is exact to a few ulps of e.
    let mut worst: f64 = 0.0;
    for &e in &[0.01, 0.1, 0.1353352832366127, 0.2, 0.3, 0.5, 0.79, 0.809, 0.95, 0.99, 0.999999] {
        let z = damping_from_restitution(e, DampingRelation::SchwagerPoeschel);
        worst = worst.max(((restitution_from_damping(z, DampingRelation::SchwagerPoeschel) - e) / e).abs());
    }
    out.push(Record::compare(
        "schwager-poeschel inversion round trip",
        0.0,
        worst,
        1e-14,
        t,
        "largest |e(zeta(e)) - e| / e over e in [0.01, 0.999999]",
    ));
    out
}
