//! Restitution: the Schwager-Poeschel relation and binary collisions.

use uq_dem::restitution::{DampingRelation, damping_from_restitution, restitution_from_damping};
use uq_verify::collision::{self, LADDER, PP_RESTITUTIONS, PW_RESTITUTION, TOLERANCE};

const SP: DampingRelation = DampingRelation::SchwagerPoeschel;

#[test]
fn schwager_poeschel_check_values() {
    // docs/physics.md: exact closed forms at 1/sqrt2 and 1, five digits at 0.5.
    assert!((restitution_from_damping(std::f64::consts::FRAC_1_SQRT_2, SP) - (-std::f64::consts::FRAC_PI_2).exp()).abs() < 1e-15);
    assert_eq!(restitution_from_damping(1.0, SP), (-2.0f64).exp());
    assert!((restitution_from_damping(0.5, SP) - 0.29844).abs() < 5e-6);
    assert!((restitution_from_damping(0.5, DampingRelation::Classical) - 0.16303).abs() < 5e-6);
    assert_eq!(restitution_from_damping(0.0, SP), 1.0);
}

#[test]
fn relation_is_continuous_across_critical_damping() {
    // The three regimes meet at zeta = 1 (the closed forms both tend to exp(-2)).
    let e1 = (-2.0f64).exp();
    for d in [1e-6, 1e-8] {
        assert!((restitution_from_damping(1.0 - d, SP) - e1).abs() < 1e-5);
        assert!((restitution_from_damping(1.0 + d, SP) - e1).abs() < 1e-5);
    }
}

#[test]
fn relation_is_monotone() {
    let mut prev = 1.0;
    for k in 1..2000 {
        let e = restitution_from_damping(k as f64 * 0.005, SP);
        assert!(e < prev, "e(zeta) must fall: {e} >= {prev} at zeta = {}", k as f64 * 0.005);
        prev = e;
    }
}

#[test]
fn inversion_round_trip_to_machine_precision() {
    for rel in [SP, DampingRelation::Classical] {
        for k in 1..=999 {
            let e = k as f64 / 1000.0;
            let z = damping_from_restitution(e, rel);
            let back = restitution_from_damping(z, rel);
            // Bisection picks the closest representable zeta: a few ulps of e. The classical closed
            // form goes through ln and a square root near zeta = 1: a few ulps more.
            let ulps = if rel == SP { 4.0 } else { 32.0 };
            assert!(((back - e) / e).abs() < ulps * f64::EPSILON, "{rel:?}: e = {e}, e(zeta(e)) = {back}");
        }
    }
    assert_eq!(damping_from_restitution(1.0, SP), 0.0);
    // Overdamped, critically damped and underdamped targets all invert.
    assert!(damping_from_restitution(0.05, SP) > 1.0);
    assert!((damping_from_restitution((-2.0f64).exp(), SP) - 1.0).abs() < 1e-12);
    assert!(damping_from_restitution(0.5, SP) < 1.0);
}

#[test]
fn binary_collisions_reproduce_restitution() {
    // 0.2 % at t_c/200 on the worst of 8 onset phases.
    for &e in &PP_RESTITUTIONS {
        let m = collision::worst_phase(e, 200.0, collision::measure_pp);
        assert!(((m - e) / e).abs() < TOLERANCE, "sphere-sphere e = {e}: measured {m}");
    }
    let e = PW_RESTITUTION;
    let m = collision::worst_phase(e, 200.0, collision::measure_pw);
    assert!(((m - e) / e).abs() < TOLERANCE, "sphere-wall e = {e}: measured {m}");
}

#[test]
fn collision_error_converges_at_second_order() {
    for (e, measure) in [(0.809, collision::measure_pp as fn(f64, f64, f64) -> f64), (PW_RESTITUTION, collision::measure_pw)] {
        let errors: Vec<f64> = LADDER.iter().map(|&n| ((collision::worst_phase(e, n, measure) - e) / e).abs()).collect();
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "e = {e}: errors must fall as dt shrinks: {errors:?}");
        let order = collision::observed_order(&LADDER, &errors);
        assert!(order > 1.5, "e = {e}: observed order {order} (errors {errors:?})");
    }
}

#[test]
fn classical_relation_misses_the_clamped_collision() {
    // A second method that must disagree: with the clamp, the classical relation under-damps,
    // so the engine's e exceeds the requested one by far more than the discretisation error.
    use uq_dem::{ParticleSpec, TimeStep, Vec3, World, WorldConfig};
    let mut p = uq_verify::params(0.3, 0.0, 0.0);
    p.damping_relation = DampingRelation::Classical;
    let mut c = WorldConfig::new(p, p);
    c.gravity = Vec3::ZERO;
    c.time_step = TimeStep::CollisionFraction(200.0);
    let r = 0.005;
    let a = ParticleSpec::new(Vec3::ZERO, r, 1111.0).with_velocity(Vec3::new(0.25, 0.0, 0.0));
    let b = ParticleSpec::new(Vec3::new(2.0 * r, 0.0, 0.0), r, 1111.0).with_velocity(Vec3::new(-0.25, 0.0, 0.0));
    let mut w = World::new(c, &[a, b]).unwrap();
    w.run_until(1_000_000, |w| (w.positions()[0].x - w.positions()[1].x).abs() > 2.0 * r).unwrap();
    let (ia, ib) = (w.slot_of(0).unwrap(), w.slot_of(1).unwrap());
    let e = (w.velocities()[ib].x - w.velocities()[ia].x) / 0.5;
    // Expected: Schwager-Poeschel e at the classical zeta for 0.3.
    let z = damping_from_restitution(0.3, DampingRelation::Classical);
    let expected = restitution_from_damping(z, SP);
    assert!(((e - expected) / expected).abs() < 2e-3, "measured {e}, Schwager-Poeschel predicts {expected}");
    assert!(e > 0.35);
}
