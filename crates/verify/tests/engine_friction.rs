//! Tangential law: sliding into rolling, incline stick and slip.

use uq_verify::friction;

#[test]
fn sliding_to_rolling_speed_and_time() {
    for r in friction::all().iter().filter(|r| r.name.starts_with("sliding to rolling")) {
        assert!(r.passed, "{}: expected {}, measured {} (rel {:.2e} > {:.1e})", r.name, r.expected, r.measured, r.rel_error, r.tolerance);
    }
}

#[test]
fn incline_sticks_below_and_slips_above_the_threshold() {
    let g = 9.81;
    let stick = friction::incline_run(friction::STICK_RATIO);
    assert!(((stick.acceleration - 5.0 / 7.0 * g * stick.theta.sin()) / stick.acceleration).abs() < 5e-3);
    assert!(stick.slip_fraction.abs() < 1e-4, "rolls without slip: slip/speed {}", stick.slip_fraction);
    let slip = friction::incline_run(friction::SLIP_RATIO);
    let expected = g * (slip.theta.sin() - slip.mu_d * slip.theta.cos());
    assert!(((slip.acceleration - expected) / expected).abs() < 5e-3, "{} vs {expected}", slip.acceleration);
    assert!(slip.slip_fraction > 0.1, "slides: slip/speed {}", slip.slip_fraction);
}

#[test]
fn threshold_is_static_friction_not_dynamic() {
    // Between 3.5 mu_d and 3.5 mu_s a sphere loaded smoothly from rest must stick: static
    // friction holds it (a model with only mu_d would slip here).
    let mid = friction::incline_run(0.8);
    assert!(mid.theta.tan() > 3.5 * mid.mu_d, "test point must lie above the dynamic threshold");
    assert!(mid.slip_fraction.abs() < 1e-4, "slip/speed {}", mid.slip_fraction);
}
