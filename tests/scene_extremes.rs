//! Stability on stiff and extreme cases: repose-box runs at the edges of the inputs'
//! ranges, each on a tiny box (40 spheres, E = 2e6 Pa unless the case is about stiffness, short
//! time limits) so the whole file stays under ~90 s of CPU. Each case asserts its expected
//! outcome: a finite, physically sane result whose energy balance closes, or a clear status and
//! message (`unstable` naming the step and the limit; bad input naming the field and the range).
//! Never a NaN angle from an `ok` run, never a hang (every stage has a simulated-time limit).

use uq::dem::{ContactParams, ParticleSpec, Stiffness, Vec3, Wall, World, WorldConfig};
use uq::model::Status;
use uq::scene::energy::DEFAULT_SCENE_TOLERANCE;
use uq::scene::stages::{Control, Outcome, Quiet, run};

mod scene_support;
use scene_support::tiny_scene as scene;

fn simulate(extra: &[(&str, f64)]) -> Outcome {
    let s = scene(extra).expect("a valid scene");
    run(&s, 3, &Control::default(), &mut Quiet).expect("valid input")
}

fn out(o: &Outcome, name: &str) -> f64 {
    o.outputs().into_iter().find(|(n, _)| n == name).map(|(_, x)| x).unwrap()
}

/// A measured outcome (ok, or a stage at its time limit): finite state, an angle if ok, the
/// energy balance within `tolerance` of the gravity work.
fn assert_sane(o: &Outcome, what: &str, tolerance: f64) {
    assert!(matches!(o.status, Status::Ok | Status::NotSettled | Status::NoHeap), "{what}: {:?} {}", o.status, o.message);
    if o.status == Status::Ok {
        let a = out(o, "angle_deg");
        assert!(a.is_finite() && a > 0.0 && a < 90.0, "{what}: angle {a}");
    }
    assert!(out(o, "final_ke_j").is_finite(), "{what}");
    assert!(o.max_overlap_ratio < 0.25, "{what}: overlap {}", o.max_overlap_ratio);
    let r = out(o, "energy_residual_ratio");
    assert!(r.abs() < tolerance, "{what}: energy residual {r} of the gravity work (tolerance {tolerance})");
}

fn restitution(e: f64, n_c: f64) -> Outcome {
    simulate(&[("pp.restitution", e), ("pw.restitution", e), ("fill.pp.restitution", e), ("fill.pw.restitution", e), ("time.steps_per_collision", n_c)])
}

#[test]
fn restitution_near_one_and_moderately_low_stay_sane() {
    for e in [0.999, 0.2] {
        assert_sane(&restitution(e, 20.0), &format!("e = {e}"), DEFAULT_SCENE_TOLERANCE);
    }
}

#[test]
fn overdamped_restitution_takes_the_dense_pile_step_and_stays_sane() {
    // e = 0.05 is overdamped (zeta = 1.95 > 1; e(1) = exp(-2) = 0.135). A single contact is stable
    // at t_c/20 (w0 dt = 0.157 < 2 (sqrt(1 + zeta^2) - zeta) = 0.48), but a particle pressed by k
    // contacts has k times the stiffness and damping: the bound becomes about 1 / (k zeta), below
    // w0 dt = 0.157 for k >= 4 (docs/physics.md, Time step and stability). The automatic step
    // takes the bound of twelve contacts, about t_c/71 here, and the run is sane at n_c = 20.
    let damped = restitution(0.05, 20.0);
    assert_sane(&damped, "e = 0.05 at n_c = 20", DEFAULT_SCENE_TOLERANCE);
    let light = restitution(0.809, 20.0);
    assert!(out(&damped, "dt_s") < 0.5 * out(&light, "dt_s"), "the bound took over: {} against {}", out(&damped, "dt_s"), out(&light, "dt_s"));
}

/// The quick study's reduced box (200 spheres in a box half as long, E = 2e7 Pa), seed 1.
fn reduced(extra: &[(&str, f64)]) -> Outcome {
    let mut s = uq::scene::SceneConfig::default_scene();
    s.set_many([("particles.count", 200.0), ("box.length", 0.10), ("fill.top", 0.20), ("stiffness.youngs_modulus", 2.0e7)]).unwrap();
    s.set_many(extra.iter().copied()).unwrap();
    run(&s, 1, &Control::default(), &mut Quiet).expect("valid input")
}

#[test]
fn strongly_damped_materials_end_ok_at_the_defaults_on_the_reduced_box() {
    // Restitution 0.02, 0.05 and 0.1 on both contact types, everything else as the quick study
    // runs it (n_c = 20): each run rests with its energy balance closed. At 0.02 the step of one
    // contact's limit ends `unstable` as the discharge starts; the dense-pile bound (t_c/125 at
    // 0.02, t_c/71 at 0.05, t_c/47 at 0.1) is what the automatic step takes.
    let light = reduced(&[]);
    for e in [0.02, 0.05, 0.1] {
        let o = reduced(&[("pp.restitution", e), ("pw.restitution", e)]);
        assert_eq!(o.status, Status::Ok, "e = {e}: {}", o.message);
        let r = out(&o, "energy_residual_ratio");
        eprintln!("e = {e}: angle {:.2} deg, dt {:.3e} s, energy residual {:.4} of the gravity work", out(&o, "angle_deg"), out(&o, "dt_s"), r);
        assert!(r.abs() < DEFAULT_SCENE_TOLERANCE, "e = {e}: energy residual {r}");
        assert!(out(&o, "dt_s") < 0.5 * out(&light, "dt_s"), "e = {e}: the dense-pile bound sets the step");
    }
}

#[test]
fn frictionless_spheres_leave_a_flat_remnant_and_high_friction_a_steep_heap() {
    // The fill settles with the run's materials too, so no contact of the run has friction.
    let f = |deg: f64| {
        [
            ("fill.use_run_materials", 1.0),
            ("pp.static_friction_deg", deg),
            ("pp.dynamic_friction_deg", deg),
            ("pw.static_friction_deg", deg),
            ("pw.dynamic_friction_deg", deg),
        ]
    };
    let flat = simulate(&f(0.0));
    assert_sane(&flat, "friction 0", DEFAULT_SCENE_TOLERANCE);
    // Without friction nothing holds a slope: at most two layers behind the lip (centres of a
    // second layer at most 1.9 d above the floor; the lip is 0.2 d high).
    let top = flat.heap.iter().map(|d| d.z).fold(0.0, f64::max);
    assert!(top < 0.019, "friction 0: a particle's centre at {top} m, above two layers");
    assert_eq!(out(&flat, "energy_friction_dissipation_j"), 0.0, "no friction, no friction work");

    // mu = 1.5 (56.3 deg) on every contact.
    let steep = simulate(&f(1.5f64.atan().to_degrees()));
    assert_sane(&steep, "friction 1.5", DEFAULT_SCENE_TOLERANCE);
    assert!(steep.n_in_box > flat.n_in_box, "friction holds more in the box: {} vs {}", steep.n_in_box, flat.n_in_box);
}

#[test]
fn tangential_ratio_one_makes_the_rotational_frequency_the_limit() {
    // Equal spheres: w_t^2 = 3.5 K_s / m* = 3.5 r_K w0^2 against a twin and a wall alike, so the
    // tangential bound 2 / w_t falls below the normal one 2 (sqrt(1 + eta^2) - eta) / w0 once
    // 3.5 r_K > 1 / (sqrt(1 + eta^2) - eta)^2 (r_K = 0.33 at e = 0.79); at r_K = 0.1 it does not.
    let s = scene(&[]).unwrap();
    let m = 1111.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.005f64.powi(3);
    let w0 = (std::f64::consts::PI * 0.005 * s.stiffness.youngs_modulus / m).sqrt();
    let eta = uq::dem::restitution::damping_from_restitution(0.79, uq::dem::DampingRelation::SchwagerPoeschel);
    let normal = 2.0 * ((1.0 + eta * eta).sqrt() - eta) / w0;
    for (r_k, expected) in [(0.1, normal), (1.0, 2.0 / (3.5f64.sqrt() * w0))] {
        let o = simulate(&[("stiffness.tangential_ratio", r_k)]);
        assert_sane(&o, &format!("r_K = {r_k}"), DEFAULT_SCENE_TOLERANCE);
        let dt_crit = out(&o, "dt_critical_s");
        assert!((dt_crit / expected - 1.0).abs() < 1e-9, "r_K = {r_k}: critical step {dt_crit}, expected {expected}");
    }
}

#[test]
fn full_and_ten_times_the_modulus_with_automatic_dt_stay_stable() {
    // dt = t_c / 20 follows the stiffness; only the settle's first 0.12 s (the fill falling and
    // packing: the violent part) is run, a `not_settled` outcome that must still be sane.
    for e in [2.0e9, 2.0e10] {
        let o = simulate(&[("stiffness.youngs_modulus", e), ("particles.count", 20.0), ("fill.time_limit", 0.12)]);
        assert_sane(&o, &format!("E = {e}"), DEFAULT_SCENE_TOLERANCE);
        assert!(o.max_overlap_ratio < 0.01, "E = {e}: overlap {} of a radius", o.max_overlap_ratio);
    }
}

#[test]
fn a_requested_dt_above_the_dense_pile_bound_is_refused_and_below_it_runs_sane() {
    let s = scene(&[]).unwrap();
    let probe = run(&s, 3, &Control { cancel: Some(&std::sync::atomic::AtomicBool::new(true)), deadline: None }, &mut Quiet).unwrap();
    let (dt_stable, dt_crit) = (probe.dt_stable_s, probe.dt_critical_s);
    assert!(dt_stable.is_finite() && dt_stable > 0.0);
    // Twelve contacts' springs on one sphere: sqrt(12) times one contact's frequency, so the dense
    // bound lies well under the single-contact one.
    assert!(dt_stable < dt_crit / 3.0, "dense bound {dt_stable} against one contact's {dt_crit}");

    let err = scene(&[("time.dt", 1.1 * dt_stable)]).and_then(|s| run(&s, 3, &Control::default(), &mut Quiet).map(|_| ())).unwrap_err();
    assert_eq!(err.field, "time.dt");
    assert!(err.message.contains("above the largest step stable in a dense pile"), "{err}");

    // 0.9 x the bound holds in any packing: the run must end sane, at a looser energy tolerance
    // than the default step's (the integrator's error grows with dt^2: at t_c/8 against t_c/20
    // about six times, 0.2 of the gravity work covers it).
    let o = simulate(&[("time.dt", 0.9 * dt_stable)]);
    assert_sane(&o, "dt = 0.9 dt_stable", 0.2);
}

#[test]
fn initial_overlaps_push_apart_or_trip_the_overlap_guard() {
    // Engine level: the scene's placement never overlaps. Two spheres on a floor, pressed into
    // each other by a fraction of a radius.
    let p = ContactParams::new(0.809, 35.5, 29.6, Stiffness::YoungsModulus(2.0e6));
    let world = |overlap: f64| {
        let r = 0.005;
        let a = ParticleSpec::new(Vec3::new(0.0, 0.0, r), r, 1111.0);
        let b = ParticleSpec::new(Vec3::new(2.0 * r - overlap * r, 0.0, r), r, 1111.0);
        let mut w = World::new(WorldConfig::new(p, p), &[a, b]).unwrap();
        w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
        w
    };
    // 10 %: the spring pushes them apart; the stored energy goes into motion and dissipation.
    let mut w = world(0.10);
    let stored = w.elastic_energy();
    w.step_n(20_000).expect("a mild overlap is resolved");
    let x = w.positions();
    assert!((x[1] - x[0]).norm() >= 0.01 * (1.0 - 1e-3), "pushed apart: {:?}", x);
    let l = w.energy_ledger();
    let balance = w.kinetic_energy_translational() + w.kinetic_energy_rotational() + w.elastic_energy() - l.gravity_work + l.total_dissipation();
    assert!((balance - stored).abs() < 0.05 * stored, "energy {balance} against the stored {stored}");

    // 40 %: beyond the guard's 0.25 of a radius at the first step: unstable, with the limit.
    let err = world(0.40).step().unwrap_err();
    assert!(err.message.contains("exceeds the limit 0.25"), "{err}");
}
