//! Neighbour list against brute force, and contact history across rebuilds and removal.

use std::collections::BTreeSet;
use uq_dem::{ParticleSpec, Vec3, Wall, World, WorldConfig};

fn config() -> WorldConfig {
    WorldConfig::new(uq_verify::params(0.809, 35.5, 29.6), uq_verify::params(0.79, 27.2, 16.5))
}

/// Sets of pairs by particle id (slots change at rebuilds).
fn listed(w: &World) -> BTreeSet<(u64, u64)> {
    let ids = w.ids();
    w.neighbour_list().pairs().map(|(i, j)| (ids[i].min(ids[j]), ids[i].max(ids[j]))).collect()
}

fn brute(w: &World, extra: f64) -> BTreeSet<(u64, u64)> {
    let (x, r, ids) = (w.positions(), w.radii(), w.ids());
    let mut s = BTreeSet::new();
    for i in 0..w.len() {
        for j in i + 1..w.len() {
            let cut = r[i] + r[j] + extra;
            if (x[j] - x[i]).norm2() < cut * cut {
                s.insert((ids[i].min(ids[j]), ids[i].max(ids[j])));
            }
        }
    }
    s
}

/// A falling, colliding heap of polydisperse spheres in a box.
fn heap() -> World {
    let mut specs = Vec::new();
    let mut k = 0u64;
    for i in 0..8 {
        for j in 0..5 {
            for l in 0..8 {
                k += 1;
                let r = 0.004 + 0.001 * ((k * 7919 % 11) as f64 / 10.0);
                let x = Vec3::new(0.0111 * i as f64 + 0.006, 0.0111 * j as f64 + 0.006, 0.0111 * l as f64 + 0.006);
                let v = Vec3::new(((k * 31 % 7) as f64 - 3.0) * 0.1, ((k * 17 % 5) as f64 - 2.0) * 0.1, 0.0);
                specs.push(ParticleSpec::new(x, r, 1111.0).with_velocity(v));
            }
        }
    }
    let mut w = World::new(config(), &specs).unwrap();
    let (lx, ly, lz) = (0.09, 0.056, 0.2);
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0)).unwrap());
    w.add_wall(Wall::plane(Vec3::new(lx, 0.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)).unwrap());
    w.add_wall(Wall::rectangle(Vec3::ZERO, Vec3::new(lx, 0.0, 0.0), Vec3::new(0.0, 0.0, lz)).unwrap());
    w.add_wall(Wall::rectangle(Vec3::new(0.0, ly, 0.0), Vec3::new(lx, 0.0, 0.0), Vec3::new(0.0, 0.0, lz)).unwrap());
    w
}

#[test]
fn list_equals_brute_force_at_every_rebuild_and_holds_every_contact() {
    let mut w = heap();
    let skin = w.neighbour_list().skin();
    assert_eq!(listed(&w), brute(&w, skin));
    let mut rebuilds = w.neighbour_rebuilds();
    let mut checked = 0;
    for step in 0..6000 {
        w.step().unwrap();
        let listed = listed(&w);
        // Every touching pair must be in the list, always.
        assert!(brute(&w, 0.0).is_subset(&listed), "a contact is missing at step {step}");
        if w.neighbour_rebuilds() != rebuilds {
            rebuilds = w.neighbour_rebuilds();
            assert_eq!(listed, brute(&w, skin), "list differs from brute force after rebuild at step {step}");
            checked += 1;
        }
    }
    assert!(checked >= 5, "only {checked} rebuilds exercised");
    // Wall list: every particle touching a wall is listed with it.
    let walls: Vec<_> = w.walls().map(|(id, wall)| (id, wall.clone())).collect();
    let listed_walls: BTreeSet<(usize, usize)> = w.neighbour_list().wall_pairs().collect();
    for (id, wall) in &walls {
        for i in 0..w.len() {
            if wall.distance(w.positions()[i]) <= w.radii()[i] {
                assert!(listed_walls.contains(&(id.0 as usize, i)), "particle {i} touches wall {id:?} but is not listed");
            }
        }
    }
}

/// Sphere A resting on a floor under tilted gravity (its tangential spring loaded and
/// oscillating), optionally with a far-away sphere B in fast free flight (many rebuilds and
/// re-sorts) that is removed half way.
fn incline(with_b: bool, remove_b_at: Option<u64>) -> World {
    let mut c = config();
    c.gravity = Vec3::new(9.81 * 0.2f64.sin(), 0.0, -9.81 * 0.2f64.cos());
    let a = ParticleSpec::new(Vec3::new(0.0, 0.0, 0.005), 0.005, 1111.0);
    let b = ParticleSpec::new(Vec3::new(0.0, 0.5, 0.3), 0.005, 1111.0).with_velocity(Vec3::new(3.0, 2.0, 0.0));
    let specs = if with_b { vec![a, b] } else { vec![a] };
    let mut w = World::new(c, &specs).unwrap();
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    for k in 0..4000 {
        if Some(k) == remove_b_at {
            assert_eq!(w.remove_particles_where(|p| p.id == 1), 1);
        }
        w.step().unwrap();
    }
    w
}

#[test]
fn wall_contact_history_survives_rebuilds_and_removal() {
    let alone = incline(false, None);
    let crowded = incline(true, None);
    assert!(crowded.neighbour_rebuilds() > alone.neighbour_rebuilds() + 20, "B must force rebuilds");
    let removed = incline(true, Some(2000));
    let slot = |w: &World| w.slot_of(0).unwrap();
    // Bitwise: A's arithmetic does not depend on B, rebuilds or removal if history is kept.
    for w in [&crowded, &removed] {
        assert_eq!(w.positions()[slot(w)], alone.positions()[slot(&alone)]);
        assert_eq!(w.velocities()[slot(w)], alone.velocities()[slot(&alone)]);
        assert_eq!(w.angular_velocities()[slot(w)], alone.angular_velocities()[slot(&alone)]);
    }
    assert_eq!(removed.len(), 1);
}

/// Two spheres side by side on the floor, pressed together by tilted gravity along their line
/// (a loaded particle-particle spring), plus optionally a far sphere forcing rebuilds.
fn pair(with_far: bool) -> World {
    let mut c = config();
    c.gravity = Vec3::new(9.81 * 0.3f64.sin(), 9.81 * 0.1, -9.81 * 0.3f64.cos());
    let mut specs = vec![
        ParticleSpec::new(Vec3::new(0.0, 0.0, 0.005), 0.005, 1111.0),
        ParticleSpec::new(Vec3::new(0.01, 0.0, 0.005), 0.005, 1111.0),
    ];
    if with_far {
        specs.push(ParticleSpec::new(Vec3::new(-0.3, 0.2, 0.3), 0.005, 1111.0).with_velocity(Vec3::new(4.0, 0.0, 0.0)));
    }
    let mut w = World::new(c, &specs).unwrap();
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    w.add_wall(Wall::plane(Vec3::new(0.015, 0.0, 0.0), Vec3::new(-1.0, 0.0, 0.0)).unwrap());
    w.step_n(4000).unwrap();
    w
}

#[test]
fn pair_contact_history_survives_rebuilds_and_resorting() {
    let a = pair(false);
    let b = pair(true);
    // Rebuilds happen at other steps in the two runs; if history were lost at a rebuild they would differ.
    assert!(b.neighbour_rebuilds() > a.neighbour_rebuilds() + 20, "rebuilds {} vs {}", b.neighbour_rebuilds(), a.neighbour_rebuilds());
    for id in [0, 1] {
        let (xa, xb) = (a.positions()[a.slot_of(id).unwrap()], b.positions()[b.slot_of(id).unwrap()]);
        let (wa, wb) = (a.angular_velocities()[a.slot_of(id).unwrap()], b.angular_velocities()[b.slot_of(id).unwrap()]);
        // Equal up to summation order (a swapped pair evaluates its terms in another order).
        assert!((xa - xb).norm() < 1e-12, "sphere {id}: {xa:?} vs {xb:?}");
        assert!((wa - wb).norm() <= 1e-9 * wa.norm().max(1e-12), "sphere {id}: {wa:?} vs {wb:?}");
    }
    assert_eq!(a.contact_count().0, 1, "the pair is in contact");
    let spring = a.neighbour_list().pair_states().find(|(_, _, h)| h.touching).unwrap().2.spring;
    assert!(spring.norm() > 1e-4, "the pair's tangential spring is loaded: {spring:?}");
}
