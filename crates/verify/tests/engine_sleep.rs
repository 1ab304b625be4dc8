//! Sleeping (src/dem/sleep.rs): a still particle is frozen where it rests, wakes before a moving
//! one reaches it, never sleeps beside a moving wall, and a world that sleeps is still a value
//! that can be stored and continued bit for bit. Off, the engine is the one without sleeping.

use uq_dem::{ParticleSpec, SleepSettings, Vec3, Wall, World, WorldConfig, bench};

const R: f64 = 0.005;
const RHO: f64 = 1111.0;

fn config(sleep: Option<SleepSettings>) -> WorldConfig {
    let mut c = WorldConfig::new(uq_verify::params(0.809, 35.5, 29.6), uq_verify::params(0.79, 27.2, 16.5));
    c.sleep = sleep;
    c
}

fn settings(speed: f64, distance: f64) -> Option<SleepSettings> {
    Some(SleepSettings { speed, distance, time: 0.02, check_steps: 4 })
}

fn floor() -> Wall {
    Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap()
}

/// One sphere set down on the floor (touching, not yet pressed in).
fn resting(sleep: Option<SleepSettings>) -> World {
    let mut w = World::new(config(sleep), &[ParticleSpec::new(Vec3::new(0.05, 0.05, R), R, RHO)]).unwrap();
    w.add_wall(floor());
    w
}

#[test]
fn a_sphere_at_rest_falls_asleep_where_its_weight_is_carried_and_stays_there_exactly() {
    let (speed, time) = (1e-3, 0.02);
    let mut w = resting(settings(speed, 0.0));
    let steps = |t: f64, w: &World| (t / w.dt()).ceil() as u64;
    let n = steps(0.1, &w);
    w.step_n(n).unwrap();
    assert_eq!(w.asleep_count(), 1, "still for longer than {time} s: asleep");
    let frozen = w.positions()[0];
    w.step_n(5000).unwrap();
    assert!(w.positions()[0] == frozen, "a sleeping sphere does not move: {:?} vs {frozen:?}", w.positions()[0]);
    assert_eq!(w.velocities()[0], Vec3::ZERO);
    assert!(w.counters().asleep_particle_steps > 0);

    // Known answer: the linear spring carries the weight at the overlap m g / K_n. The sphere fell
    // asleep slower than `speed`, so within `speed / w0` (its oscillation's amplitude bound) of it.
    let m = w.particles().mass[0];
    let kn = w.materials().pw_physics(R, m).kn;
    let static_overlap = m * 9.81 / kn;
    let w0 = (kn / m).sqrt();
    let overlap = R - frozen.z;
    assert!(
        (overlap - static_overlap).abs() <= speed / w0,
        "overlap {overlap:.6e} m, static {static_overlap:.6e} m, bound {:.3e} m",
        speed / w0
    );

    // What it lost by sleeping is its kinetic energy then, below that of a sphere moving and
    // turning at `speed`: m v^2 / 2 + (2/5 m r^2)(v / r)^2 / 2 = 0.7 m v^2.
    let lost = w.energy_ledger().sleep_dissipation;
    assert!(lost >= 0.0 && lost <= 0.7 * m * speed * speed, "booked {lost:e} J");
}

/// A pile with sleeping configured but a `speed` no particle is ever slower than: the checks
/// run, nobody sleeps, and the run is bit for bit the one with sleeping off (the checks change
/// nothing until someone sleeps).
#[test]
fn sleeping_that_never_sleeps_anyone_gives_the_bits_of_sleeping_off() {
    let mut plain = bench::pile(200);
    assert!(plain.config().sleep.is_none(), "off by default");
    let mut checked = with_sleep(&plain, SleepSettings { speed: 1e-300, distance: 0.0, time: 0.0, check_steps: 1 });
    plain.step_n(30_000).unwrap();
    checked.step_n(30_000).unwrap();
    assert_eq!(checked.asleep_count(), 0);
    same_bits("checked but never asleep", &plain, &checked);
}

fn same_bits(what: &str, a: &World, b: &World) {
    assert_eq!(a.positions(), b.positions(), "{what}: positions");
    assert_eq!(a.velocities(), b.velocities(), "{what}: velocities");
    assert_eq!(a.angular_velocities(), b.angular_velocities(), "{what}: angular velocities");
    assert_eq!(a.asleep_count(), b.asleep_count(), "{what}: asleep");
    assert_eq!(a.energy_ledger(), b.energy_ledger(), "{what}: energy ledger");
}

/// A settled pile with sleeping: nearly every particle asleep, and the pile where the one
/// without sleeping rests. Tolerance: a particle sleeps after moving less than `speed * time`
/// (1e-3 m/s for 0.02 s: 20 um) in its last `time`, so the frozen pile's centre of mass lies
/// within that of the resting one's.
#[test]
fn a_settled_pile_sleeps_where_the_pile_without_sleeping_rests() {
    let mut plain = bench::pile(200);
    let s = SleepSettings { speed: 1e-3, distance: 0.0, time: 0.02, check_steps: 4 };
    let mut sleepy = with_sleep(&plain, s);
    plain.step_n(300_000).unwrap();
    sleepy.step_n(300_000).unwrap();
    assert!(sleepy.asleep_count() >= 190, "{} of 200 asleep", sleepy.asleep_count());
    let com = |w: &World| w.positions().iter().map(|x| x.z).sum::<f64>() / w.len() as f64;
    let (a, b) = (com(&plain), com(&sleepy));
    assert!((a - b).abs() < s.speed * s.time, "centre of mass z {a:.6e} and {b:.6e} m");
    assert!(sleepy.counters().asleep_particle_steps > 0);
    assert_eq!(plain.counters().asleep_particle_steps, 0);
}

/// `w`'s particles and walls in a new world whose config has `sleep` on.
fn with_sleep(w: &World, sleep: SleepSettings) -> World {
    let mut c = w.config().clone();
    c.sleep = Some(sleep);
    let specs: Vec<ParticleSpec> = (0..w.len()).map(|i| ParticleSpec::new(w.positions()[i], w.radii()[i], RHO)).collect();
    let mut out = World::new(c, &specs).unwrap();
    for (_, wall) in w.walls() {
        out.add_wall(wall.clone());
    }
    out
}

/// A sphere dropped on one that sleeps on the floor: the sleeper wakes before the contact
/// begins (the falling one is faster than `speed`, and listed with it once within the skin),
/// so the collision is the one without sleeping. Second method: the same drop with sleeping
/// off. Tolerance: the sleeper froze slower than `speed` (1e-3 m/s), so the velocities after
/// the bounce differ by about that, against a 0.6 m/s impact.
#[test]
fn a_sleeper_wakes_before_a_falling_sphere_reaches_it_and_the_collision_is_the_same() {
    let drop = |sleep: Option<SleepSettings>| {
        let lower = Vec3::new(0.05, 0.05, R);
        let upper = lower + Vec3::new(0.0, 0.0, 2.0 * R + 0.02);
        let mut w = World::new(config(sleep), &[ParticleSpec::new(lower, R, RHO), ParticleSpec::new(upper, R, RHO)]).unwrap();
        w.add_wall(floor());
        w
    };
    let mut plain = drop(None);
    let mut sleepy = drop(settings(1e-3, 0.0));
    let (mut slept, mut touched) = (false, false);
    while sleepy.time() < 0.1 {
        sleepy.step().unwrap();
        plain.step().unwrap();
        let x = |id: u64| sleepy.positions()[sleepy.slot_of(id).unwrap()];
        slept |= sleepy.asleep_count() == 1;
        if !touched && (x(1) - x(0)).norm() <= 2.0 * R {
            touched = true;
            assert!(slept, "the lower sphere slept before the other arrived");
            assert_eq!(sleepy.asleep_count(), 0, "and is awake at contact");
        }
    }
    assert!(touched, "the falling sphere reached the lower one");
    let v = |w: &World, id: u64| w.velocities()[w.slot_of(id).unwrap()];
    assert!(v(&plain, 1).z > 0.1, "the upper sphere bounced: {:?}", v(&plain, 1));
    for id in [0, 1] {
        let d = (v(&sleepy, id) - v(&plain, id)).norm();
        assert!(d < 2e-3, "sphere {id}: {:?} vs {:?}", v(&sleepy, id), v(&plain, id));
    }
}

#[test]
fn nothing_sleeps_beside_a_moving_wall() {
    let mut w = resting(settings(1e-3, 0.0));
    // A wall beside the sphere, sliding along its own plane (the repose box's gate as it lifts).
    let gate = w.add_wall(Wall::rectangle(Vec3::new(0.05 + R + 1e-4, 0.0, 0.0), Vec3::new(0.0, 0.1, 0.0), Vec3::new(0.0, 0.0, 0.1)).unwrap());
    w.set_wall_velocity(gate, Vec3::new(0.0, 0.0, 1e-6));
    w.step_n((0.1 / w.dt()) as u64).unwrap();
    assert_eq!(w.asleep_count(), 0, "listed against a moving wall");
    w.set_wall_velocity(gate, Vec3::ZERO);
    w.step_n((0.1 / w.dt()) as u64).unwrap();
    assert_eq!(w.asleep_count(), 1, "the wall stopped: asleep");
}

#[test]
fn a_sleeping_world_stored_and_restored_continues_bit_for_bit() {
    let mut w = with_sleep(&bench::pile(150), SleepSettings { speed: 1e-2, distance: 5e-6, time: 0.02, check_steps: 4 });
    // Stored while the pile settles: some asleep, some not.
    while w.asleep_count() == 0 && w.time() < 1.0 {
        w.step_n(1000).unwrap();
    }
    let asleep = w.asleep_count();
    assert!(asleep > 0 && asleep < w.len(), "some asleep, some not: {asleep}");
    let json = serde_json::to_string(&w).unwrap();
    let mut restored: World = serde_json::from_str(&json).unwrap();
    let mut copy = w.clone();
    for x in [&mut w, &mut copy, &mut restored] {
        x.step_n(20_000).unwrap();
    }
    same_bits("clone", &w, &copy);
    same_bits("serde_json round trip", &w, &restored);
}

#[test]
fn bad_settings_name_the_field_and_its_range() {
    for (s, field) in [
        (SleepSettings { speed: 0.0, distance: 0.0, time: 0.05, check_steps: 4 }, "sleep.speed"),
        (SleepSettings { speed: 1e-3, distance: -1.0, time: 0.05, check_steps: 4 }, "sleep.distance"),
        (SleepSettings { speed: 1e-3, distance: 0.0, time: f64::NAN, check_steps: 4 }, "sleep.time"),
        (SleepSettings { speed: 1e-3, distance: 0.0, time: 0.05, check_steps: 0 }, "sleep.check_steps"),
    ] {
        let e = World::new(config(Some(s)), &[ParticleSpec::new(Vec3::ZERO, R, RHO)]).unwrap_err();
        assert_eq!(e.field, field);
        assert!(e.message.contains("allowed range"), "{e}");
    }
}
