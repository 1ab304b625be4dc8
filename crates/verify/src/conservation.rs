//! Conservation: with no damping (e = 1), no friction (0 deg), no gravity, a box of colliding
//! spheres keeps its total energy (kinetic + elastic), and without walls its momentum.
//! 10^5 steps.

use super::{DENSITY, RADIUS, Record, params};
use uq_dem::{ParticleSpec, TimeStep, Vec3, Wall, World, WorldConfig};
use rand::{RngExt, SeedableRng};
use std::time::Instant;

/// Steps of each conservation run.
pub const STEPS: u64 = 100_000;
/// Spheres per edge of the initial lattice (5^3 = 125 spheres).
const SIDE: usize = 5;
/// Lattice spacing [m]: 1.2 diameters, so spheres collide within a few ms.
const SPACING: f64 = 2.4 * RADIUS;

/// A seeded elastic, frictionless gas of spheres on a jittered lattice with random velocities
/// (rms ~0.5 m/s), at `t_c/n_c`; walls at the faces of the lattice's box if asked.
pub fn elastic_gas(walls: bool, n_c: f64, seed: u64) -> World {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let p = params(1.0, 0.0, 0.0);
    let mut c = WorldConfig::new(p, p);
    c.gravity = Vec3::ZERO;
    c.time_step = TimeStep::CollisionFraction(n_c);
    let mut specs = Vec::new();
    let mut u = || rng.random::<f64>() - 0.5;
    for i in 0..SIDE {
        for j in 0..SIDE {
            for k in 0..SIDE {
                let x = Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * SPACING;
                let jitter = Vec3::new(u(), u(), u()) * (0.1 * RADIUS);
                let v = Vec3::new(u(), u(), u()) * 1.7;
                specs.push(ParticleSpec::new(x + jitter, RADIUS, DENSITY).with_velocity(v));
            }
        }
    }
    let mut w = World::new(c, &specs).expect("valid gas");
    if walls {
        let l = SIDE as f64 * SPACING;
        for axis in [Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0)] {
            w.add_wall(Wall::plane(Vec3::ZERO, axis).unwrap());
            w.add_wall(Wall::plane(axis * l, -axis).unwrap());
        }
    }
    w
}

fn total_energy(w: &World) -> f64 {
    w.kinetic_energy_translational() + w.kinetic_energy_rotational() + w.elastic_energy()
}

/// Energy drift in a walled box at the default scene's step `t_c/20`: the largest
/// `|E(t) - E(0)| / E(0)` sampled every 100 steps. Velocity Verlet is symplectic, so the error
/// stays bounded (no secular drift) at O((w dt)^2) of the energy held in contacts at any moment:
/// `(pi/20)^2 ~ 2.5 %` of a few per cent of the total. Tolerance 1e-3 of the total (measured
/// ~4e-4; ~9e-5 at t_c/50, the (dt)^2 scaling).
pub fn energy_conservation() -> Record {
    let t = Instant::now();
    let mut w = elastic_gas(true, 20.0, 7);
    let e0 = total_energy(&w);
    let mut worst: f64 = 0.0;
    for _ in 0..STEPS / 100 {
        w.step_n(100).expect("stable");
        worst = worst.max((total_energy(&w) - e0).abs() / e0);
    }
    let final_err = (total_energy(&w) - e0) / e0;
    Record::compare(
        "energy conservation",
        0.0,
        worst,
        1e-3,
        t,
        format!("{} spheres, {STEPS} steps at t_c/20, 6 walls; final (E-E0)/E0 = {final_err:.2e}", w.len()),
    )
}

/// Momentum with the walls removed: pair forces are equal and opposite, so the total changes
/// only by round-off. Measured `|P(t) - P(0)|` over `sum m |v(0)|`; tolerance 1e-12 (10^5
/// steps of sums of ~100 terms at 1e-16 each).
pub fn momentum_conservation() -> Record {
    let t = Instant::now();
    let mut w = elastic_gas(false, 20.0, 11);
    let p0 = w.momentum();
    let scale: f64 = (0..w.len()).map(|i| w.particles().mass[i] * w.velocities()[i].norm()).sum();
    let e0 = total_energy(&w);
    let mut worst: f64 = 0.0;
    for _ in 0..STEPS / 100 {
        w.step_n(100).expect("stable");
        worst = worst.max((w.momentum() - p0).norm() / scale);
    }
    Record::compare(
        "momentum conservation",
        0.0,
        worst,
        1e-12,
        t,
        format!("{} spheres, {STEPS} steps at t_c/20, no walls; (E-E0)/E0 at end = {:.2e}", w.len(), (total_energy(&w) - e0) / e0),
    )
}

pub fn all() -> Vec<Record> {
    vec![energy_conservation(), momentum_conservation()]
}
