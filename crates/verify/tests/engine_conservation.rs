//! Conservation without damping, friction or gravity over 10^5 steps.

use uq_verify::conservation;

#[test]
fn energy_is_conserved_in_a_walled_box() {
    let r = conservation::energy_conservation();
    assert!(r.passed, "{}: max |dE|/E = {:.3e} > {:.1e} ({})", r.name, r.measured, r.tolerance, r.detail);
}

#[test]
fn momentum_is_conserved_without_walls() {
    let r = conservation::momentum_conservation();
    assert!(r.passed, "{}: {:.3e} > {:.1e}", r.name, r.measured, r.tolerance);
}
