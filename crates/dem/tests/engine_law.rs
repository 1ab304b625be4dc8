//! The contact law on its own: clamp, stick/slide state machine, spring rotation.

use uq_dem::Vec3;
use uq_dem::contact_history::TangentialState;
use uq_dem::contact_law::{LawCoefficients, evaluate};

const N: Vec3 = Vec3::new(0.0, 0.0, -1.0); // from the particle down to a floor
const C: LawCoefficients = LawCoefficients { kn: 1.0e6, cn: 10.0, ks: 2.0e5, mu_s: 0.5, mu_d: 0.3 };
const DT: f64 = 1e-6;

fn touching(spring: Vec3, sliding: bool) -> TangentialState {
    TangentialState { spring, sliding, touching: true }
}

#[test]
fn normal_force_never_pulls() {
    let mut st = touching(Vec3::ZERO, false);
    // Overlap 1e-6 m (elastic 1 N) separating at 1 m/s: the dashpot wants -10 N; clamped to 0.
    let out = evaluate(N, 1e-6, N * -1.0, -1.0, DT, &C, &mut st);
    assert_eq!(out.force, Vec3::ZERO);
    // Approaching at 0.05 m/s: K s + C v = 1 + 0.5 N, pushing the particle up (against n).
    let mut st = touching(Vec3::ZERO, false);
    let out = evaluate(N, 1e-6, N * 0.05, 0.05, DT, &C, &mut st);
    assert!((out.force.z - 1.5).abs() < 1e-12 && out.force.x == 0.0);
}

#[test]
fn stick_then_slide_at_mu_d_then_stick_again_below_mu_d() {
    let s = 1e-5; // F_n = 10 N: static cap 5 N, dynamic 3 N
    // Sticking with a 4.9 N spring, a small push (0.02 N) keeps it below mu_s F_n.
    let mut st = touching(Vec3::new(4.9, 0.0, 0.0), false);
    let slip = Vec3::new(-0.1, 0.0, 0.0); // 0.1 m/s * 1e-6 s * 2e5 N/m = 0.02 N more spring
    let out = evaluate(N, s, slip, 0.0, DT, &C, &mut st);
    assert!(!st.sliding);
    assert!((st.spring.x - 4.92).abs() < 1e-12);
    assert_eq!(out.friction_dissipation, 0.0);
    // Past mu_s F_n: slides, the spring reset to mu_d F_n = 3 N along the trial force.
    let mut st = touching(Vec3::new(4.99, 0.0, 0.0), false);
    let out = evaluate(N, s, slip, 0.0, DT, &C, &mut st);
    assert!(st.sliding);
    assert!((st.spring.norm() - 3.0).abs() < 1e-12 && st.spring.x > 0.0);
    assert!(out.friction_dissipation > 0.0);
    // Sliding, trial force 3.02 N > mu_d F_n: keeps sliding at 3 N (not the static 5 N).
    let out = evaluate(N, s, slip, 0.0, DT, &C, &mut st);
    assert!(st.sliding && (st.spring.norm() - 3.0).abs() < 1e-12);
    // Coulomb work while sliding: mu_d F_n |ds| = 3 N * 1e-7 m (the spring stores nothing more).
    assert!((out.friction_dissipation - 3.0e-7).abs() < 1e-12, "{}", out.friction_dissipation);
    // The motion reverses: the trial force drops below mu_d F_n and the contact sticks again.
    let out = evaluate(N, s, slip * -1.0, 0.0, DT, &C, &mut st);
    assert!(!st.sliding && (st.spring.x - 2.98).abs() < 1e-12);
    assert_eq!(out.friction_dissipation, 0.0);
}

#[test]
fn stored_spring_is_turned_into_the_tangent_plane_keeping_its_length() {
    // A spring stored under the old normal (tilted 0.01 rad) is projected and rescaled.
    let tilt = 0.01f64;
    let spring = Vec3::new(2.0 * tilt.cos(), 0.0, 2.0 * tilt.sin());
    let mut st = touching(spring, false);
    evaluate(N, 1e-5, Vec3::ZERO, 0.0, DT, &C, &mut st);
    assert!(st.spring.z.abs() < 1e-15, "normal part dropped: {:?}", st.spring);
    assert!((st.spring.norm() - 2.0).abs() < 1e-14, "length kept: {}", st.spring.norm());
}

#[test]
fn a_new_contact_starts_with_zero_spring_and_an_onset_impulse() {
    let mut st = TangentialState::default();
    // Born this step, overlap 3e-7 m at 1 m/s approach: touched for 0.3 of the step.
    let out = evaluate(N, 3e-7, N * 1.0, 1.0, DT, &C, &mut st);
    assert!(st.touching && !st.sliding);
    // Dashpot force 10 N: the step credits it for half a step, the bodies touched for 0.3 of it,
    // so the correction takes back (0.5 - 0.3) dt 10 N of push: 2e-6 N s along n.
    assert!((out.onset_impulse.z - N.z * (-(0.3 - 0.5) * DT * 10.0)).abs() < 1e-15, "{:?}", out.onset_impulse);
    // Already touching: no onset impulse.
    let out = evaluate(N, 1.3e-6, N * 1.0, 1.0, DT, &C, &mut st);
    assert_eq!(out.onset_impulse, Vec3::ZERO);
}
