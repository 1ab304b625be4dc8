//! Stability: a requested `dt` above the largest step stable in a dense pile is refused before
//! anything runs, and a run forced above the critical step ends `unstable` (the guards), never
//! with non-finite numbers.

use super::{DENSITY, RADIUS, Record, params};
use uq_dem::{ParticleSpec, TimeStep, Vec3, Wall, World, WorldConfig};
use std::time::Instant;

fn config(dt: TimeStep) -> WorldConfig {
    let mut c = WorldConfig::new(params(0.809, 35.5, 29.6), params(0.79, 27.2, 16.5));
    c.time_step = dt;
    c
}

fn sphere() -> ParticleSpec {
    ParticleSpec::new(Vec3::new(0.0, 0.0, RADIUS), RADIUS, DENSITY)
}

/// The critical step of two equal spheres by hand: `min(2 (sqrt(1+eta^2) - eta)/w0, 2/w_t)`,
/// `w0^2 = K_n / (m/2)`, `w_t^2 = 3.5 K_s / (m/2)`, for both contact types (pw: `m* = m`,
/// `w_t^2 = 3.5 K_s / m`).
pub fn critical_dt_by_hand() -> f64 {
    let w = World::new(config(TimeStep::default()), &[sphere()]).unwrap();
    let m = w.particles().mass[0];
    let mat = w.materials();
    let mut dt: f64 = f64::INFINITY;
    for (law, kn, m_star) in [
        (mat.pp, std::f64::consts::PI * RADIUS * super::YOUNGS_MODULUS / 2.0, 0.5 * m),
        (mat.pw, std::f64::consts::PI * RADIUS * super::YOUNGS_MODULUS, m),
    ] {
        let w0 = (kn / m_star).sqrt();
        let wt = (3.5 * law.r_k * kn / m_star).sqrt();
        dt = dt.min(2.0 * ((1.0 + law.eta * law.eta).sqrt() - law.eta) / w0).min(2.0 / wt);
    }
    dt
}

/// The dense-pile bound by hand: the single-contact limits with `w -> sqrt(12) w` and
/// `eta -> sqrt(12) eta` (Gershgorin: twelve equal contacts on one sphere at most).
pub fn stable_dt_by_hand() -> f64 {
    let w = World::new(config(TimeStep::default()), &[sphere()]).unwrap();
    let m = w.particles().mass[0];
    let mat = w.materials();
    let z = 12f64.sqrt();
    let mut dt: f64 = f64::INFINITY;
    for (law, kn, m_star) in [
        (mat.pp, std::f64::consts::PI * RADIUS * super::YOUNGS_MODULUS / 2.0, 0.5 * m),
        (mat.pw, std::f64::consts::PI * RADIUS * super::YOUNGS_MODULUS, m),
    ] {
        let (w0, eta) = (z * (kn / m_star).sqrt(), z * law.eta);
        let wt = z * (3.5 * law.r_k * kn / m_star).sqrt();
        dt = dt.min(2.0 * ((1.0 + eta * eta).sqrt() - eta) / w0).min(2.0 / wt);
    }
    dt
}

/// A `dt` 1 % above the dense-pile bound is refused with an error naming `dt` and stating the
/// limit; the limit must equal the hand computation (tolerance 1e-12: same formula, round-off).
pub fn stability_refusal() -> Record {
    let t = Instant::now();
    let expected = stable_dt_by_hand();
    let res = World::new(config(TimeStep::Fixed(1.01 * expected)), &[sphere()]);
    let accepted_below = World::new(config(TimeStep::Fixed(0.99 * expected)), &[sphere()]).is_ok();
    let (measured, detail, refused) = match res {
        Ok(_) => (f64::NAN, "dt above the limit was accepted".to_string(), false),
        Err(e) => {
            let limit = World::new(config(TimeStep::default()), &[sphere()]).unwrap().dt_stable();
            let names_limit = e.field == "dt" && e.message.contains(&format!("{limit:.6e}"));
            (limit, format!("{e}"), names_limit)
        }
    };
    let mut r = Record::compare("stability refusal", expected, measured, 1e-12, t, detail);
    r.passed &= refused && accepted_below;
    r
}

/// A sphere resting on the floor at 3x the critical step (allowed on purpose): the contact's
/// oscillation grows without bound, and the run must end with `Unstable` within 10^4 steps,
/// with all state finite when it stops. Measured: 1 if so, else 0.
pub fn forced_unstable() -> Record {
    let t = Instant::now();
    let mut c = config(TimeStep::Fixed(3.0 * critical_dt_by_hand()));
    c.allow_unstable_dt = true;
    let mut w = World::new(c, &[sphere()]).unwrap();
    w.add_wall(Wall::plane(Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0)).unwrap());
    let res = w.step_n(10_000);
    let finite = w.positions().iter().all(|x| x.is_finite()) && w.kinetic_energy_translational().is_finite();
    let (measured, detail) = match &res {
        Err(e) if finite => (1.0, e.to_string()),
        Err(e) => (0.0, format!("tripped only after the state went non-finite: {e}")),
        Ok(()) => (0.0, "10^4 steps ran without the guards tripping".into()),
    };
    Record::compare("stability forced unstable", 1.0, measured, 0.0, t, detail)
}

pub fn all() -> Vec<Record> {
    vec![stability_refusal(), forced_unstable()]
}
