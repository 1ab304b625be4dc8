//! Rolling resistance: the EPSD torque against rigid-body mechanics (through the same
//! functions as `uq verify --only rolling`), its energy in the ledger, and a model without it
//! (both coefficients 0, or the friction 0 with a damping ratio) bit for bit the study's model.

use uq_dem::{ContactParams, ParticleSpec, Stiffness, Vec3, Wall, World, WorldConfig};
use uq_verify::rolling;

fn assert_passed(records: &[uq_verify::Record], prefix: &str) {
    let mut n = 0;
    for r in records.iter().filter(|r| r.name.starts_with(prefix)) {
        assert!(r.passed, "{}: expected {:e}, measured {:e} (rel {:.2e} > {:.1e}); {}", r.name, r.expected, r.measured, r.rel_error, r.tolerance, r.detail);
        n += 1;
    }
    assert!(n > 0, "no record named {prefix}*");
}

#[test]
fn a_rolling_sphere_decelerates_and_stops_where_theory_says() {
    let records = rolling::all();
    for name in ["rolling deceleration", "rolling stop distance", "rolling stop time", "rolling dissipation", "rolling stability"] {
        assert_passed(&records, name);
    }
}

#[test]
fn on_a_slope_it_holds_below_the_limit_and_rolls_above() {
    let records = rolling::slope();
    assert_passed(&records, "rolling slope hold");
    assert_passed(&records, "rolling slope roll");
    // The hold is the rolling resistance's doing: the same slope without it rolls at 5/7 g sin.
    let hold = rolling::slope_run(rolling::HOLD_RATIO);
    let free = 0.5 * 5.0 / 7.0 * 9.81 * hold.theta.sin() * 0.02 * 0.02;
    assert!(hold.distance.abs() < 1e-3 * free, "moved {:e} m", hold.distance);
}

/// A small pile: 60 spheres thrown into a box of five walls.
fn pile_world(pp: ContactParams, pw: ContactParams) -> World {
    let mut specs = Vec::new();
    for k in 0..60 {
        let (i, j, l) = (k % 4, (k / 4) % 3, k / 12);
        let jitter = 1e-4 * ((k * 37 % 11) as f64 - 5.0);
        // Sideways launch speeds so that spheres roll on the floor and on each other.
        let v = Vec3::new(0.05 * ((k * 7 % 5) as f64 - 2.0), 0.03 * ((k * 3 % 4) as f64 - 1.5), 0.0);
        specs.push(ParticleSpec::new(Vec3::new(0.006 + 0.011 * i as f64 + jitter, 0.006 + 0.011 * j as f64, 0.006 + 0.011 * l as f64), 0.005, 1111.0).with_velocity(v));
    }
    let mut w = World::new(WorldConfig::new(pp, pw), &specs).unwrap();
    let (lx, ly) = (0.046, 0.035);
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)).unwrap());
    w.add_wall(Wall::plane(Vec3::new(lx, 0.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)).unwrap());
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0)).unwrap());
    w.add_wall(Wall::plane(Vec3::new(0.0, ly, 0.0), Vec3::new(0.0, -1.0, 0.0)).unwrap());
    w
}

/// The pile after 30 000 steps, 64 ms (falling, colliding, contacts of both types rolling and
/// sticking).
fn pile(pp: ContactParams, pw: ContactParams) -> World {
    let mut w = pile_world(pp, pw);
    w.step_n(30_000).unwrap();
    w
}

fn params(e: f64, s: f64, d: f64) -> ContactParams {
    ContactParams::new(e, s, d, Stiffness::YoungsModulus(2.0e8))
}

fn state(w: &World) -> String {
    serde_json::to_string(&(w.positions(), w.velocities(), w.angular_velocities(), w.energy_ledger(), w.dt(), w.dt_critical())).unwrap()
}

#[test]
fn without_rolling_friction_the_model_is_the_studys_bit_for_bit() {
    let base = pile(params(0.809, 35.5, 29.6), params(0.79, 27.2, 16.5));
    // A damping ratio alone does nothing: with mu_r = 0 nothing resists rolling.
    let damped_only = pile(params(0.809, 35.5, 29.6).with_rolling(0.0, 0.7), params(0.79, 27.2, 16.5).with_rolling(0.0, 0.7));
    assert_eq!(state(&base), state(&damped_only));
    assert_eq!(base.energy_ledger().rolling_dissipation, 0.0);
    // ... and the comparison can fail: rolling resistance on changes the pile.
    let rolling = pile(params(0.809, 35.5, 29.6).with_rolling(0.1, 0.3), params(0.79, 27.2, 16.5).with_rolling(0.1, 0.3));
    assert_ne!(state(&base), state(&rolling));
    assert!(rolling.energy_ledger().rolling_dissipation > 0.0);
}

#[test]
fn a_scene_with_rolling_friction_written_as_zero_is_the_scene_without_the_field() {
    use uq_scene::SceneConfig;
    let text = uq_scene::config::DEFAULT_SCENE_TOML
        .replace("dynamic_friction_deg = 29.6\n", "dynamic_friction_deg = 29.6\nrolling_friction = 0.0\nrolling_damping = 0.0\n")
        .replace("dynamic_friction_deg = 16.5\n", "dynamic_friction_deg = 16.5\nrolling_friction = 0\n");
    assert_ne!(text, uq_scene::config::DEFAULT_SCENE_TOML);
    assert_eq!(SceneConfig::from_toml_str(&text).unwrap(), SceneConfig::default_scene());
    let mut set = SceneConfig::default_scene();
    set.apply_assignments(["pp.rolling_friction=0", "pw.rolling_friction=0"]).unwrap();
    assert_eq!(set, SceneConfig::default_scene());
}

/// `(KE + elastic - W_gravity + dissipated) - its start value` after 20 000 steps, the gravity
/// work, and the ledger.
fn ledger_residual(pp: ContactParams, pw: ContactParams) -> (f64, f64, uq_dem::EnergyLedger) {
    let mut w = pile_world(pp, pw);
    let e0 = w.kinetic_energy_translational() + w.kinetic_energy_rotational() + w.elastic_energy();
    w.step_n(20_000).unwrap();
    let l = w.energy_ledger();
    let e1 = w.kinetic_energy_translational() + w.kinetic_energy_rotational() + w.elastic_energy();
    ((e1 - l.gravity_work + l.total_dissipation()) - e0, l.gravity_work, l)
}

#[test]
fn the_ledger_closes_with_rolling_resistance() {
    // The balance closes to the integrator's error: 3 % of the gravity work at t_c/20 for a
    // dropped pile (docs/engine.md). With rolling resistance it must close as well as without
    // (its dissipation and stored energy booked: an unbooked torque would show as a residual of
    // the order of the rolling dissipation, here ~9 % of the gravity work), and the rolling torque
    // must have dissipated a real share.
    let (base, _, _) = ledger_residual(params(0.809, 35.5, 29.6), params(0.79, 27.2, 16.5));
    let (residual, gravity, l) = ledger_residual(params(0.809, 35.5, 29.6).with_rolling(0.1, 0.3), params(0.79, 27.2, 16.5).with_rolling(0.1, 0.3));
    eprintln!(
        "ledger: residual {residual:.3e} J (without rolling {base:.3e} J), gravity work {gravity:.3e} J, rolling {:.3e} of {:.3e} J dissipated",
        l.rolling_dissipation,
        l.total_dissipation()
    );
    assert!(residual.abs() < 0.03 * gravity, "residual {residual:e} J of gravity work {gravity:e} J");
    assert!(residual.abs() < base.abs() + 0.005 * gravity, "with rolling {residual:e} J, without {base:e} J");
    assert!(l.rolling_dissipation > 0.02 * l.total_dissipation(), "rolling {:e} of {:e} J", l.rolling_dissipation, l.total_dissipation());
    assert_eq!(l.total_dissipation(), l.normal_dissipation + l.friction_dissipation + l.rolling_dissipation);
}
