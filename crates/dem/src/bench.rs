//! The benchmark workload: a dense settled pile of spheres, stepped on one thread.
//!
//! Spheres of the default scene (d = 10 mm, 1111 kg/m^3, E = 2e8 Pa, pp e = 0.809,
//! 35.5/29.6 deg, pw e = 0.79, 27.2/16.5 deg, r_K = 2/7, dt = t_c/20) are stacked face-centred
//! cubic (square layers, each shifted by half a spacing: the densest packing, 12 contacts in the
//! bulk, so the force loop does at least as much work as in a random pile) in a box of five
//! walls, a 0.01 % gap between neighbours. They settle under gravity, then the measured steps run.

use super::world::MemoryUse;
use super::{ContactParams, ParticleSpec, Stiffness, Vec3, Wall, World, WorldConfig};
use serde::Serialize;
use std::time::Instant;

/// What to run.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct BenchSpec {
    pub particles: usize,
    pub settle_steps: u64,
    pub measure_steps: u64,
}

/// Wall time of one stage of the step.
#[derive(Clone, Debug, Serialize)]
pub struct StageTime {
    pub stage: String,
    pub seconds: f64,
}

/// What was measured (over the measured steps only).
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub particles: usize,
    pub steps: u64,
    pub wall_s: f64,
    /// CPU time of the measured steps, if the caller's clock gives one [s].
    pub cpu_s: Option<f64>,
    pub particle_steps_per_s: f64,
    /// Particle-steps per CPU second (what the machine's load does not change).
    pub particle_steps_per_cpu_s: Option<f64>,
    pub neighbour_rebuilds: u64,
    /// Wall time per stage over the measured steps.
    pub stages: Vec<StageTime>,
    pub heap_bytes: usize,
    pub bytes_per_particle: f64,
    /// The heap bytes by part (state, neighbour list, contact history, walls).
    pub memory: MemoryUse,
    /// Listed neighbour pairs (half list) per particle.
    pub pairs_per_particle: f64,
    /// Touching particle-particle contacts per particle (each counted once).
    pub contacts_per_particle: f64,
    pub dt: f64,
    /// Translational kinetic energy per particle when the measurement started [J].
    pub kinetic_energy_per_particle: f64,
    pub settle_wall_s: f64,
}

const RADIUS: f64 = 0.005;
const DENSITY: f64 = 1111.0;
const E: f64 = 2.0e8;

/// The pile of `n` spheres and its box, unsettled.
pub fn pile(n: usize) -> World {
    let pp = ContactParams::new(0.809, 35.5, 29.6, Stiffness::YoungsModulus(E));
    let pw = ContactParams::new(0.79, 27.2, 16.5, Stiffness::YoungsModulus(E));
    let config = WorldConfig::new(pp, pw);
    let s = 2.0 * RADIUS * (1.0 + 1e-4);
    // Side of a square layer: about twice as many layers as spheres per side.
    let k = ((n as f64 / 2.0).cbrt() * 1.26).ceil().max(1.0) as usize;
    let mut specs = Vec::with_capacity(n);
    let mut layer = 0;
    while specs.len() < n {
        let off = 0.5 * (layer % 2) as f64;
        for i in 0..k {
            for j in 0..k {
                if specs.len() < n {
                    let x = Vec3::new((i as f64 + 0.5 + off) * s, (j as f64 + 0.5 + off) * s, RADIUS + layer as f64 * s / 2f64.sqrt());
                    specs.push(ParticleSpec::new(x, RADIUS, DENSITY));
                }
            }
        }
        layer += 1;
    }
    let mut w = World::new(config, &specs).expect("valid pile");
    let side = (k as f64 + 0.5) * s;
    let top = RADIUS + layer as f64 * s;
    let x = Vec3::new(side, 0.0, 0.0);
    let y = Vec3::new(0.0, side, 0.0);
    let z = Vec3::new(0.0, 0.0, top);
    for wall in [
        Wall::rectangle(Vec3::ZERO, x, y),
        Wall::rectangle(Vec3::ZERO, y, z),
        Wall::rectangle(x, y, z),
        Wall::rectangle(Vec3::ZERO, x, z),
        Wall::rectangle(y, x, z),
    ] {
        w.add_wall(wall.expect("valid box"));
    }
    w
}

/// Builds, settles and measures; `cpu_clock` reads the thread's CPU time [s] if the platform
/// has one (the engine itself reads no clocks but `Instant`).
pub fn run(spec: BenchSpec, cpu_clock: &dyn Fn() -> Option<f64>) -> Result<BenchReport, super::Unstable> {
    let mut w = pile(spec.particles);
    let t = Instant::now();
    w.step_n(spec.settle_steps)?;
    let settle_wall_s = t.elapsed().as_secs_f64();
    let before = *w.counters();
    let ke = w.kinetic_energy_translational() / w.len() as f64;
    let cpu0 = cpu_clock();
    let t = Instant::now();
    w.step_n(spec.measure_steps)?;
    let wall_s = t.elapsed().as_secs_f64();
    let cpu_s = cpu_clock().zip(cpu0).map(|(b, a)| b - a);
    let after = *w.counters();
    let n = w.len();
    let stages = after.stages().iter().zip(before.stages()).map(|(a, b)| StageTime { stage: a.0.to_string(), seconds: a.1 - b.1 }).collect();
    Ok(BenchReport {
        particles: n,
        steps: spec.measure_steps,
        wall_s,
        cpu_s,
        particle_steps_per_s: (after.particle_steps - before.particle_steps) as f64 / wall_s,
        particle_steps_per_cpu_s: cpu_s.map(|c| (after.particle_steps - before.particle_steps) as f64 / c),
        neighbour_rebuilds: after.neighbour_rebuilds - before.neighbour_rebuilds,
        stages,
        heap_bytes: w.heap_bytes(),
        memory: w.memory(),
        bytes_per_particle: w.heap_bytes() as f64 / n as f64,
        pairs_per_particle: w.neighbour_list().pair_count() as f64 / n as f64,
        contacts_per_particle: w.contact_count().0 as f64 / n as f64,
        dt: w.dt(),
        kinetic_energy_per_particle: ke,
        settle_wall_s,
    })
}
