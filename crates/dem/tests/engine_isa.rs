//! The AVX2 copy of the hot loops (`uq_dem::isa`) against the baseline copy: whole runs, with
//! every kind of contact the loops have (sphere-sphere, aligned walls, a tilted wall, a cuboid,
//! rolling resistance on and off), must agree to the last bit. A second method for the same
//! numbers: the two copies are compiled separately from the same source.
//! (One test: the switch is process-wide, and this file is its own process.)

use uq_dem::contact_geometry::sphere_wall;
use uq_dem::{ContactParams, ParticleSpec, Stiffness, Vec3, Wall, World, WorldConfig, isa};

/// 60 spheres thrown into a box of aligned rectangles with a tilted plate and a cuboid block
/// inside: faces, edges and corners of walls of all three kinds, at several axis permutations.
fn world(pp: ContactParams, pw: ContactParams) -> World {
    let mut specs = Vec::new();
    for k in 0..60 {
        let (i, j, l) = (k % 4, (k / 4) % 3, k / 12);
        let jitter = 1e-4 * ((k * 37 % 11) as f64 - 5.0);
        let v = Vec3::new(0.05 * ((k * 7 % 5) as f64 - 2.0), 0.03 * ((k * 3 % 4) as f64 - 1.5), -0.2);
        specs.push(ParticleSpec::new(Vec3::new(0.006 + 0.011 * i as f64 + jitter, 0.006 + 0.011 * j as f64, 0.02 + 0.011 * l as f64), 0.005, 1111.0).with_velocity(v));
    }
    let mut w = World::new(WorldConfig::new(pp, pw), &specs).unwrap();
    let (lx, ly, h) = (0.046, 0.035, 0.1);
    let z = Vec3::new(0.0, 0.0, h);
    w.add_wall(Wall::rectangle(Vec3::ZERO, Vec3::new(lx, 0.0, 0.0), Vec3::new(0.0, ly, 0.0)).unwrap());
    w.add_wall(Wall::rectangle(Vec3::ZERO, Vec3::new(0.0, ly, 0.0), z).unwrap());
    w.add_wall(Wall::rectangle(Vec3::new(lx, 0.0, 0.0), z, Vec3::new(0.0, ly, 0.0)).unwrap());
    w.add_wall(Wall::rectangle(Vec3::ZERO, z, Vec3::new(lx, 0.0, 0.0)).unwrap());
    w.add_wall(Wall::rectangle(Vec3::new(0.0, ly, 0.0), Vec3::new(lx, 0.0, 0.0), z).unwrap());
    w.add_wall(Wall::rectangle(Vec3::new(0.0, 0.0, 0.012), Vec3::new(0.015, 0.0, -0.01), Vec3::new(0.0, ly, 0.0)).unwrap());
    w.add_wall(Wall::cuboid(Vec3::new(0.03, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.006), Vec3::new(0.0, 0.02, 0.0), Vec3::new(0.008, 0.0, 0.0)).unwrap());
    w
}

fn params(e: f64, s: f64, d: f64) -> ContactParams {
    ContactParams::new(e, s, d, Stiffness::YoungsModulus(2.0e8))
}

/// Every particle's state, the ledger (all dissipation sums) and the counters of work, as text
/// that keeps every bit (`{:?}` of an `f64` reads back to the same number).
fn run(pp: ContactParams, pw: ContactParams, baseline: bool) -> String {
    isa::force_baseline(baseline);
    let mut w = world(pp, pw);
    // The general path (the tilted plate) and the cuboid must be in the comparison: count the
    // checks, every 1000 steps, at which some sphere touches them.
    let mut touched = [0; 2];
    for _ in 0..60 {
        w.step_n(1000).unwrap();
        for (k, (_, wall)) in w.walls().skip(5).enumerate() {
            touched[k] += (0..w.len()).any(|i| sphere_wall(wall, w.positions()[i], w.radii()[i]).is_some()) as usize;
        }
    }
    isa::force_baseline(false);
    assert!(touched.iter().all(|&n| n > 0), "checks with a sphere on the tilted plate, on the cuboid: {touched:?}");
    let contacts = w.contact_count();
    format!(
        "{:?} {:?} {:?} {:?} {:?} {} {} {:?}",
        w.positions(),
        w.velocities(),
        w.angular_velocities(),
        w.energy_ledger(),
        w.elastic_energy(),
        w.counters().particle_steps,
        w.len(),
        contacts
    )
}

#[test]
#[cfg_attr(not(uq_host_avx2), ignore = "this CPU has no AVX2: only the baseline copy runs here")]
fn the_avx2_loops_give_the_baseline_bit_for_bit() {
    isa::force_baseline(false);
    assert!(isa::uses_avx2(), "the build found AVX2 on this CPU, the engine did not");
    let (pp, pw) = (params(0.809, 35.5, 29.6), params(0.79, 27.2, 16.5));
    let (rpp, rpw) = (pp.with_rolling(0.1, 0.3), pw.with_rolling(0.05, 0.3));
    for (name, pp, pw) in [("no rolling", pp, pw), ("rolling", rpp, rpw)] {
        let avx2 = run(pp, pw, false);
        let baseline = run(pp, pw, true);
        assert!(avx2 == baseline, "{name}: the AVX2 and baseline runs differ");
    }
    // The comparison can fail: one ulp in one restitution changes the run.
    let nudged = params(f64::from_bits(0.809f64.to_bits() + 1), 35.5, 29.6);
    assert_ne!(run(pp, pw, false), run(nudged, pw, false));
}
