//! The world as a value (clone, serde round trip), moving and removed walls, particle removal,
//! and the energy ledger against a closed balance.

use uq_dem::{ParticleSpec, Vec3, Wall, World, WorldConfig, bench};

fn config() -> WorldConfig {
    WorldConfig::new(uq_verify::params(0.809, 35.5, 29.6), uq_verify::params(0.79, 27.2, 16.5))
}

fn same_state(what: &str, a: &World, b: &World) {
    assert_eq!(a.ids(), b.ids(), "{what}: ids");
    for i in 0..a.len() {
        assert!(a.positions()[i] == b.positions()[i], "{what}: position {i}: {:?} vs {:?}", a.positions()[i], b.positions()[i]);
        assert!(a.velocities()[i] == b.velocities()[i], "{what}: velocity {i}");
        assert!(a.angular_velocities()[i] == b.angular_velocities()[i], "{what}: angular velocity {i}");
    }
    assert_eq!(a.time(), b.time(), "{what}: time");
}

#[test]
fn clone_and_serde_round_trip_continue_bit_for_bit() {
    let mut w = bench::pile(300);
    w.step_n(3000).unwrap();
    assert!(w.contact_count().0 > 100, "the pile has loaded contacts");
    let mut copy = w.clone();
    let json = serde_json::to_string(&w).unwrap();
    let mut restored: World = serde_json::from_str(&json).unwrap();
    for x in [&mut w, &mut copy, &mut restored] {
        x.step_n(500).unwrap();
    }
    same_state("clone", &w, &copy);
    same_state("serde_json round trip", &w, &restored);
    assert_eq!(w.energy_ledger(), restored.energy_ledger());
}

/// `step_n` runs a step's closing kick and the next step's opening half as one pass; stepping one
/// at a time runs them apart. Exact equality: the pass performs the same operations, so any
/// difference is a bug, not rounding. 777 steps cross the energy check (every 200 steps, where
/// the pass is split) and neighbour rebuilds of a loaded pile.
#[test]
fn steps_in_one_call_give_the_bits_of_steps_one_at_a_time() {
    let mut w = bench::pile(300);
    w.step_n(3000).unwrap();
    // A few spheres thrown into the others, so that the list is rebuilt on the way.
    for slot in 0..10 {
        w.set_velocity(slot, Vec3::new(0.3, 0.2, 1.0));
    }
    let mut single = w.clone();
    let rebuilds = w.counters().neighbour_rebuilds;
    w.step_n(777).unwrap();
    for _ in 0..777 {
        single.step().unwrap();
    }
    assert!(w.counters().neighbour_rebuilds > rebuilds, "the steps include a neighbour rebuild");
    same_state("step_n(777) against step() x 777", &w, &single);
    assert_eq!(w.energy_ledger(), single.energy_ledger(), "the work of gravity and the dissipation");
    assert_eq!(w.kinetic_energy_translational(), single.kinetic_energy_translational());
    assert_eq!(w.kinetic_energy_rotational(), single.kinetic_energy_rotational());
    assert_eq!(w.steps(), single.steps());
}

#[test]
fn moving_wall_advances_by_v_dt_and_can_be_removed() {
    let mut w = World::new(config(), &[ParticleSpec::new(Vec3::new(0.05, 0.01, 0.005), 0.005, 1111.0)]).unwrap();
    let floor = w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    let gate = w.add_wall(Wall::rectangle(Vec3::new(0.2, 0.0, 0.0), Vec3::new(0.0, 0.025, 0.0), Vec3::new(0.0, 0.0, 0.3)).unwrap());
    let c0 = w.wall(gate).unwrap().centre();
    assert!(w.set_wall_velocity(gate, Vec3::new(0.0, 0.0, 0.5)));
    let n = 10_000;
    w.step_n(n).unwrap();
    let moved = w.wall(gate).unwrap().centre() - c0;
    assert!((moved.z - 0.5 * w.dt() * n as f64).abs() < 1e-12, "gate moved {moved:?}");
    assert_eq!(moved.x, 0.0);
    assert!(w.neighbour_rebuilds() > 5, "a moving wall triggers rebuilds");
    // The sphere rests on the floor; remove the floor and it falls freely.
    let z = w.positions()[0].z;
    assert!(w.remove_wall(floor).is_some());
    assert!(w.wall(floor).is_none());
    assert!(!w.set_wall_velocity(floor, Vec3::ZERO));
    w.step_n(1000).unwrap();
    let t = 1000.0 * w.dt();
    assert!((z - w.positions()[0].z - 0.5 * 9.81 * t * t).abs() < 1e-6);
    assert_eq!(w.walls().count(), 1);
}

#[test]
fn particles_removed_by_predicate_and_by_index() {
    let specs: Vec<_> = (0..10).map(|k| ParticleSpec::new(Vec3::new(0.02 * k as f64, 0.0, 0.1), 0.005, 1111.0)).collect();
    let mut w = World::new(config(), &specs).unwrap();
    assert_eq!(w.remove_particles_where(|p| p.position.x > 0.1), 4);
    assert_eq!(w.len(), 6);
    let slot = w.slot_of(3).unwrap();
    assert_eq!(w.remove_particles(&[slot, 999]), 1);
    let mut ids = w.ids().to_vec();
    ids.sort();
    assert_eq!(ids, vec![0, 1, 2, 4, 5]);
    let added = w.add_particles(&[ParticleSpec::new(Vec3::new(0.5, 0.0, 0.1), 0.005, 1111.0)]).unwrap();
    assert_eq!(added, vec![10], "ids are never reused");
    w.step_n(10).unwrap();
}

/// A pile of 200 spheres lifted 5 mm and dropped into its box, run to rest at `t_c / n_c`:
/// returns the imbalance of the ledger over the gravity work, and the ledger.
fn dropped_pile(n_c: f64) -> (f64, uq_dem::EnergyLedger, World) {
    let w = bench::pile(200);
    let lifted: Vec<_> = (0..w.len()).map(|i| ParticleSpec::new(w.positions()[i] + Vec3::new(0.0, 0.0, 0.005), w.radii()[i], 1111.0)).collect();
    let mut c = w.config().clone();
    c.time_step = uq_dem::TimeStep::CollisionFraction(n_c);
    let mut v = World::new(c, &lifted).unwrap();
    for (_, wall) in w.walls() {
        v.add_wall(wall.clone());
    }
    let start = v.clone();
    v.step_n((30_000.0 * n_c / 20.0) as u64).unwrap();
    let l = v.energy_ledger();
    let end = v.kinetic_energy_translational() + v.kinetic_energy_rotational() + v.elastic_energy();
    let imbalance = (l.gravity_work + l.wall_work - l.normal_dissipation - l.friction_dissipation - end) / l.gravity_work;
    // Gravity work equals the drop of potential energy, up to round-off.
    let drop = start.gravitational_energy() - v.gravitational_energy();
    assert!((drop - l.gravity_work).abs() < 1e-9 * drop, "gravity work {} vs potential drop {drop}", l.gravity_work);
    (imbalance, l, v)
}

#[test]
fn energy_ledger_closes_for_a_dropped_pile() {
    // The work of gravity goes into dissipation (dashpots, friction), what still moves and the
    // springs. The dashpot's work is booked by the midpoint rule, so the ledger closes to a
    // second-order error: 3 % of the gravity work at t_c/20 (measured), a quarter of that at
    // t_c/40. A missing or double-counted term would be of the order of the whole.
    let (coarse, l, _) = dropped_pile(20.0);
    assert!(l.gravity_work > 0.0 && l.normal_dissipation > 0.0 && l.friction_dissipation > 0.0, "{l:?}");
    assert!(coarse.abs() < 0.05, "imbalance {coarse:.3e} of the gravity work at t_c/20 ({l:?})");
    let (fine, _, _) = dropped_pile(40.0);
    assert!(fine.abs() < coarse.abs() / 3.0, "imbalance must fall at second order: {coarse:.3e} -> {fine:.3e}");
}

#[test]
fn new_contact_params_keep_history_and_match_a_fresh_world() {
    let mut w = bench::pile(300);
    w.step_n(3000).unwrap();
    let contacts = w.contact_count();
    let springs: Vec<_> = w.neighbour_list().pair_states().filter(|(_, _, h)| h.touching).map(|(i, j, h)| (w.ids()[i], w.ids()[j], h.spring)).collect();
    let mut pp = w.config().pp;
    pp.restitution = 0.5;
    pp.static_friction_deg = 20.0;
    pp.dynamic_friction_deg = 10.0;
    let pw = w.config().pw;
    let mut bad = pp;
    bad.restitution = 2.0;
    let before = w.dt();
    assert_eq!(w.set_contact_params(bad, pw).unwrap_err().field, "pp.restitution");
    assert_eq!(w.dt(), before, "nothing changes on error");
    w.set_contact_params(pp, pw).unwrap();
    // The same time step and material table as a world built with the new parameters.
    let mut c = w.config().clone();
    c.pp = pp;
    let specs: Vec<_> = (0..w.len()).map(|i| ParticleSpec::new(w.positions()[i], w.radii()[i], 1111.0)).collect();
    let fresh = World::new(c, &specs).unwrap();
    assert_eq!(w.dt(), fresh.dt());
    assert_ne!(w.dt(), before, "lower restitution: longer collision, larger dt");
    assert_eq!(w.materials(), fresh.materials());
    // Contacts and their springs are kept.
    assert_eq!(w.contact_count(), contacts);
    let after: Vec<_> = w.neighbour_list().pair_states().filter(|(_, _, h)| h.touching).map(|(i, j, h)| (w.ids()[i], w.ids()[j], h.spring)).collect();
    let key = |v: &[(u64, u64, Vec3)]| {
        let mut v: Vec<_> = v.iter().map(|&(a, b, s)| if a < b { (a, b, s) } else { (b, a, -s) }).collect();
        v.sort_by_key(|x| (x.0, x.1));
        v
    };
    let (a, b) = (key(&springs), key(&after));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!((x.0, x.1), (y.0, y.1), "the same contacts");
        // Equal to round-off: the evaluation at the change projects each spring into its
        // (unchanged) tangent plane once more.
        assert!((x.2 - y.2).norm() <= 1e-12 * x.2.norm().max(1e-300), "spring of ({}, {}) changed", x.0, x.1);
    }
    w.step_n(100).unwrap();
}

#[test]
fn a_world_emptied_by_removal_keeps_stepping() {
    let specs: Vec<_> = (0..5).map(|k| ParticleSpec::new(Vec3::new(0.02 * k as f64, 0.0, 0.1), 0.005, 1111.0)).collect();
    let mut w = World::new(config(), &specs).unwrap();
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    assert_eq!(w.remove_particles_where(|_| true), 5);
    assert!(w.is_empty());
    w.step_n(10).unwrap();
    assert_eq!(w.kinetic_energy_translational(), 0.0);
    assert_eq!(w.particle_steps(), 0);
}
