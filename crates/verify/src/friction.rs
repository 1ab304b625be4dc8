//! Tangential law against rigid-body mechanics: a sphere sliding into rolling on a plane, and a
//! sphere on an incline sticking (rolling without slip) or slipping, on each side of the
//! threshold `tan theta = 3.5 mu_s` (docs/physics.md, Tangential).
//!
//! Materials: the default scene's particle-wall pair (e = 0.79, 27.2 deg static, 16.5 deg dynamic,
//! E = 2e8 Pa, r_K = 2/7), dt = t_c/20 as the scene runs. The sphere starts at its equilibrium
//! overlap so no bounce disturbs the measurement.

use super::{DENSITY, RADIUS, Record, incline, params};
use uq_dem::{ParticleSpec, Vec3, Wall, World, WorldConfig};
use std::time::Instant;

const G: f64 = 9.81;
/// Tolerance of every friction case (see each case for why).
pub const TOLERANCE: f64 = 1e-3;
/// Launch speed of the sliding case [m/s].
const V0: f64 = 0.5;

fn config() -> WorldConfig {
    WorldConfig::new(params(0.809, 35.5, 29.6), params(0.79, 27.2, 16.5))
}

/// A sphere resting on the floor `z = 0` under gravity `g_normal` along -z, moving at `v`.
fn sphere_on_floor(v: Vec3, g_normal: f64) -> World {
    let mut c = config();
    c.gravity = Vec3::new(0.0, 0.0, -g_normal);
    let probe = World::new(c.clone(), &[ParticleSpec::new(Vec3::new(0.0, 0.0, 1.0), RADIUS, DENSITY)]).unwrap();
    let m = probe.particles().mass[0];
    let kn = probe.materials().pw_physics(RADIUS, m).kn;
    let z = RADIUS - m * g_normal / kn;
    let mut w = World::new(c, &[ParticleSpec::new(Vec3::new(0.0, 0.0, z), RADIUS, DENSITY).with_velocity(v)]).unwrap();
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    w
}

/// Slip speed of the contact point, `v_x - r_a w_y` (positive: the sphere slides forward).
fn slip(w: &World) -> f64 {
    let arm = w.positions()[0].z; // the distance from the centre to the floor
    w.velocities()[0].x - arm * w.angular_velocities()[0].y
}

struct SlidingRun {
    t_roll: f64,
    v_roll: f64,
    mu_d: f64,
}

fn sliding_run() -> SlidingRun {
    let mut w = sphere_on_floor(Vec3::new(V0, 0.0, 0.0), G);
    let mu_d = w.materials().pw.mu_d;
    let dt = w.dt();
    let mut prev = (w.time(), slip(&w));
    let mut t_roll = f64::NAN;
    let limit = (4.0 * V0 / (7.0 * mu_d * G) / dt) as u64;
    for _ in 0..limit {
        w.step().expect("stable");
        let now = (w.time(), slip(&w));
        if now.1 <= 0.0 {
            // Linear interpolation of the zero crossing of the slip speed.
            t_roll = prev.0 + (now.0 - prev.0) * prev.1 / (prev.1 - now.1);
            break;
        }
        prev = now;
    }
    // Rolling speed: mean over 10 ms of rolling (the undamped tangential spring keeps a small
    // oscillation; its mean is the rigid-body value).
    let n = (0.01 / dt) as u64;
    let mut sum = 0.0;
    for _ in 0..n {
        w.step().expect("stable");
        sum += w.velocities()[0].x;
    }
    SlidingRun { t_roll, v_roll: sum / n as f64, mu_d }
}

// Rolling speed after sliding: `5/7 v0` (angular momentum about the contact point is conserved).
// Time at which sliding ends: `2 v0 / (7 mu_d g)`, from the interpolated zero crossing of the
// slip speed. Tolerance 1e-3 for both (0.5 % and 1 % are asked): the errors left are a
// fraction of one step over the sliding time (`dt / t ~ 4e-5`) and the residual oscillation of
// the undamped tangential spring (~2e-4 of the speed, averaged out); measured ~1e-5 and below.

/// Outcome of one incline run.
pub struct InclineRun {
    pub theta: f64,
    pub acceleration: f64,
    /// Slip speed at the end over the speed: ~0 when rolling without slip.
    pub slip_fraction: f64,
    pub mu_s: f64,
    pub mu_d: f64,
}

/// A sphere on a plane tilted so that `tan theta = ratio * 3.5 mu_s` ([`incline::tilt`]); the
/// acceleration is the least-squares slope of `v(t)` over 20 ms after the tilt.
pub fn incline_run(ratio: f64) -> InclineRun {
    let mut w = sphere_on_floor(Vec3::ZERO, G);
    let (mu_s, mu_d) = (w.materials().pw.mu_s, w.materials().pw.mu_d);
    let theta = (ratio * 3.5 * mu_s).atan();
    incline::tilt(&mut w, G, theta);
    let acceleration = incline::fitted_acceleration(&mut w, 0.02);
    InclineRun { theta, acceleration, slip_fraction: slip(&w) / w.velocities()[0].x, mu_s, mu_d }
}

/// Threshold ratios of the two incline cases: 5 % on either side of `tan theta = 3.5 mu_s`.
pub const STICK_RATIO: f64 = 0.95;
pub const SLIP_RATIO: f64 = 1.05;

/// Incline below the threshold: rolls without slip at `5/7 g sin theta` (static friction holds);
/// above it: slides with `g (sin theta - mu_d cos theta)` (dynamic friction acts). Tolerance
/// 1e-3 (0.5 % is asked): the forces are constant once the tilt is on, so velocity Verlet
/// is exact up to the residual tangential oscillation, which the slope fit averages out
/// (measured 1e-7 and below).
pub fn incline() -> Vec<Record> {
    let t = Instant::now();
    let s = incline_run(STICK_RATIO);
    let stick = Record::compare(
        "incline stick",
        5.0 / 7.0 * G * s.theta.sin(),
        s.acceleration,
        TOLERANCE,
        t,
        format!(
            "tan(theta) = {STICK_RATIO} * 3.5 mu_s (theta = {:.3} deg, mu_s = {:.4}); slip/speed at end {:.1e}",
            s.theta.to_degrees(),
            s.mu_s,
            s.slip_fraction
        ),
    );
    let t = Instant::now();
    let s = incline_run(SLIP_RATIO);
    let slip_rec = Record::compare(
        "incline slip",
        G * (s.theta.sin() - s.mu_d * s.theta.cos()),
        s.acceleration,
        TOLERANCE,
        t,
        format!(
            "tan(theta) = {SLIP_RATIO} * 3.5 mu_s (theta = {:.3} deg, mu_d = {:.4}); slip/speed at end {:.2}",
            s.theta.to_degrees(),
            s.mu_d,
            s.slip_fraction
        ),
    );
    vec![stick, slip_rec]
}

/// All friction cases (the sliding run is shared by its two records).
pub fn all() -> Vec<Record> {
    let t = Instant::now();
    let r = sliding_run();
    let wall_s = t.elapsed().as_secs_f64();
    let mut speed = Record::compare(
        "sliding to rolling",
        5.0 / 7.0 * V0,
        r.v_roll,
        TOLERANCE,
        t,
        format!("v0 = {V0} m/s, mu_d = {:.4}: rolling speed 5/7 v0", r.mu_d),
    );
    speed.wall_s = wall_s;
    let mut time = Record::compare(
        "sliding to rolling time",
        2.0 * V0 / (7.0 * r.mu_d * G),
        r.t_roll,
        TOLERANCE,
        t,
        format!("v0 = {V0} m/s, mu_d = {:.4}: 2 v0 / (7 mu_d g)", r.mu_d),
    );
    time.wall_s = wall_s;
    let mut out = vec![speed, time];
    out.extend(incline());
    out
}
