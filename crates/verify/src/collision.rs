//! Head-on binary collisions: the engine must reproduce the requested restitution (the first
//! verification case of docs/physics.md, Restitution and the damping ratio), and its error must fall as `dt` shrinks.
//!
//! Tolerance 0.2 % at `dt = t_c/200`. Why it can be met: the Schwager-Poeschel relation
//! is exact for the clamped linear spring-dashpot, so the only error is the time discretisation —
//! velocity Verlet with the dashpot seeing half-step velocities, and contact onset/end falling
//! between steps — both vanish as `dt -> 0`. The observed order is measured, not assumed, on the
//! worst of several onset phases (where in a step the contact begins).

use super::{DENSITY, RADIUS, Record, params};
use uq_dem::{TimeStep, Vec3, Wall, World, WorldConfig};
use std::time::Instant;

/// Restitutions of the sphere-sphere sweep.
pub const PP_RESTITUTIONS: [f64; 6] = [0.1, 0.3, 0.5, 0.809, 0.95, 0.99];
/// Restitution of the sphere-wall case (the study's particle-wall mean).
pub const PW_RESTITUTION: f64 = 0.79;
/// The `t_c / dt` ladder of the convergence study.
pub const LADDER: [f64; 4] = [20.0, 50.0, 100.0, 200.0];
/// Tolerance at the finest step.
pub const TOLERANCE: f64 = 2e-3;
/// Tolerance at the coarser steps (down to the default scene's `t_c/20`): 1 %, below the
/// experiment's own scatter of restitution (table 1: sd/mean 1.4 % pp, 3.5 % pw), so the
/// default step does not bias restitution by more than the measurement could resolve.
pub const COARSE_TOLERANCE: f64 = 1e-2;

/// Approach speed [m/s] (of the order of the repose box's impacts).
const SPEED: f64 = 0.5;

fn config(e: f64, n_c: f64) -> WorldConfig {
    // Both contact types get the same parameters so that t_c is the tested type's.
    let p = params(e, 0.0, 0.0);
    let mut c = WorldConfig::new(p, p);
    c.gravity = Vec3::ZERO;
    c.time_step = TimeStep::CollisionFraction(n_c);
    c
}

/// The time step of `config(e, n_c)`.
fn step_of(e: f64, n_c: f64) -> f64 {
    World::new(config(e, n_c), &[uq_dem::ParticleSpec::new(Vec3::ZERO, RADIUS, DENSITY)]).unwrap().dt()
}

/// Measured restitution of two equal spheres colliding head-on at relative speed `SPEED`; contact
/// begins `phase` (in [0, 1)) of a step before a step ends.
pub fn measure_pp(e: f64, n_c: f64, phase: f64) -> f64 {
    let gap = (1.0 - phase) * SPEED * step_of(e, n_c);
    let a = uq_dem::ParticleSpec::new(Vec3::ZERO, RADIUS, DENSITY).with_velocity(Vec3::new(0.5 * SPEED, 0.0, 0.0));
    let b = uq_dem::ParticleSpec::new(Vec3::new(2.0 * RADIUS + gap, 0.0, 0.0), RADIUS, DENSITY)
        .with_velocity(Vec3::new(-0.5 * SPEED, 0.0, 0.0));
    let mut w = World::new(config(e, n_c), &[a, b]).expect("valid collision setup");
    let separated = |w: &World| {
        let x = w.positions();
        (x[0].x - x[1].x).abs() > 2.0 * RADIUS + gap
    };
    let mut touched = false;
    for _ in 0..1_000_000 {
        w.step().expect("a stable collision");
        touched |= w.overlap_ratio() > 0.0;
        if touched && separated(&w) {
            break;
        }
    }
    let (ia, ib) = (w.slot_of(0).unwrap(), w.slot_of(1).unwrap());
    let v = w.velocities();
    (v[ib].x - v[ia].x) / SPEED
}

/// Measured restitution of a sphere hitting a plane wall normally at `SPEED`, contact beginning
/// `phase` of a step before a step ends.
pub fn measure_pw(e: f64, n_c: f64, phase: f64) -> f64 {
    let gap = (1.0 - phase) * SPEED * step_of(e, n_c);
    let s = uq_dem::ParticleSpec::new(Vec3::new(0.0, 0.0, RADIUS + gap), RADIUS, DENSITY).with_velocity(Vec3::new(0.0, 0.0, -SPEED));
    let mut w = World::new(config(e, n_c), &[s]).expect("valid collision setup");
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    let mut touched = false;
    for _ in 0..1_000_000 {
        w.step().expect("a stable collision");
        touched |= w.overlap_ratio() > 0.0;
        if touched && w.positions()[0].z > RADIUS + gap {
            break;
        }
    }
    w.velocities()[0].z / SPEED
}

/// Onset phases tried per setting: contact begins `k/PHASES` of a step before a step ends.
pub const PHASES: usize = 8;

/// The measured restitution farthest from `e` over [`PHASES`] onset phases (in a real run
/// contacts begin anywhere within a step; the worst phase is what a user can rely on).
pub fn worst_phase(e: f64, n_c: f64, measure: fn(f64, f64, f64) -> f64) -> f64 {
    (0..PHASES)
        .map(|k| measure(e, n_c, k as f64 / PHASES as f64))
        .max_by(|a, b| (a - e).abs().total_cmp(&(b - e).abs()))
        .unwrap()
}

/// Least-squares slope of `log err` against `log dt`: the observed order of convergence.
pub fn observed_order(n_c: &[f64], errors: &[f64]) -> f64 {
    let xs: Vec<f64> = n_c.iter().map(|n| (1.0 / n).ln()).collect();
    let ys: Vec<f64> = errors.iter().map(|e| e.max(1e-300).ln()).collect();
    let k = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// The ladder for one contact type: a record per step size (the finest must meet [`TOLERANCE`],
/// the coarser ones [`COARSE_TOLERANCE`]), and one for the order:
/// the error must fall at every refinement and the fitted order must be at least 1.5 (the scheme
/// is second order with the onset correction of [`uq_dem::contact_law`]; without it, first).
fn ladder(label: &str, e: f64, measure: fn(f64, f64, f64) -> f64) -> Vec<Record> {
    let measure = |e, n_c| worst_phase(e, n_c, measure);
    let mut out = Vec::new();
    let mut errors = Vec::new();
    let t_all = Instant::now();
    for &n_c in &LADDER {
        let t = Instant::now();
        let m = measure(e, n_c);
        let finest = n_c == LADDER[LADDER.len() - 1];
        let name = if finest { format!("restitution {label} e={e}") } else { format!("restitution {label} e={e} dt=t_c/{n_c}") };
        let tolerance = if finest { TOLERANCE } else { COARSE_TOLERANCE };
        let r = Record::compare(name, e, m, tolerance, t, format!("dt = t_c/{n_c}, {PHASES} onset phases"));
        errors.push(r.rel_error);
        out.push(r);
    }
    let order = observed_order(&LADDER, &errors);
    let monotone = errors.windows(2).all(|w| w[1] < w[0]);
    out.push(Record {
        name: format!("restitution {label} e={e} convergence order"),
        expected: 2.0,
        measured: order,
        rel_error: super::relative_error(2.0, order),
        tolerance: 0.25,
        passed: order >= 1.5 && monotone,
        wall_s: t_all.elapsed().as_secs_f64(),
        detail: format!(
            "rel errors at t_c/{LADDER:?}: [{}]; falls at every step: {monotone}; pass: order >= 1.5",
            errors.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>().join(", ")
        ),
    });
    out
}

/// One restitution record at `t_c/200` for each sphere-sphere restitution, the ladders for
/// e = 0.809 (sphere-sphere) and e = 0.79 (sphere-wall).
pub fn all() -> Vec<Record> {
    let mut out = Vec::new();
    for &e in &PP_RESTITUTIONS {
        if e == 0.809 {
            out.extend(ladder("sphere-sphere", e, measure_pp));
        } else {
            let t = Instant::now();
            let m = worst_phase(e, 200.0, measure_pp);
            out.push(Record::compare(format!("restitution sphere-sphere e={e}"), e, m, TOLERANCE, t, format!("dt = t_c/200, {PHASES} onset phases")));
        }
    }
    out.extend(ladder("sphere-wall", PW_RESTITUTION, measure_pw));
    out
}

