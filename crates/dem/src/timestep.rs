//! Collision time, default and critical time step (docs/physics.md, Time step and stability).
//!
//! For each contact type, on the stiffest pair the world holds (its lightest particle against a
//! twin, and against a wall):
//! - `w0 = sqrt(K_n/m*)`, `beta = eta w0`; collision time `t_c = pi / sqrt(w0^2 - beta^2)`
//!   (for an overdamped type, `eta >= 1`, the undamped `pi / w0` is used as its time scale);
//! - the tangential-rotational frequency `w_t^2 = K_s (1/m* + r_i^2/I_i + r_j^2/I_j)`;
//! - velocity Verlet with a dashpot is stable for `w0 dt < 2 (sqrt(1 + eta^2) - eta)` and, for
//!   the undamped tangential spring, `w_t dt < 2`.
//!
//! - with rolling resistance ([`super::rolling_resistance::stability`]), the rolling spring's
//!   `w_r^2 = k_r (1/I_i + 1/I_j)` adds to `w_t^2` (both act on the rotations) and the damped
//!   rolling mode has its own bound `2 (sqrt(1 + z_r^2) - z_r) / w_r`.
//!
//! The critical step is the smallest of these bounds over the contact types. It holds for one
//! contact; in a dense pile a sphere feels the springs and dashpots of all its neighbours at once,
//! and the coupled system's fastest mode is faster. By Gershgorin's theorem the largest
//! eigenvalue of the mass-scaled stiffness (and damping) matrix is at most `Z` times a single
//! contact's, `Z` the most contacts a sphere can have: so with `w0 -> sqrt(Z) w0` and
//! `eta -> sqrt(Z) eta` the same damped-oscillator limit bounds every packing,
//! `dt_stable = 2 (sqrt(1 + Z eta^2) - sqrt(Z) eta) / (sqrt(Z) w0)` (and `2 / (sqrt(Z) w_t)`,
//! the rolling mode likewise), with `Z = 12`, the most equal spheres that can touch one. For
//! lightly damped contacts this is about `t_c / 7`, far above the default `t_c / 20`; for
//! strongly damped ones (`eta > 1`) it falls as `1 / (Z eta w0)` and takes over.
//!
//! The automatic step is `min(t_c / n_c, dt_stable)`, `t_c` the shortest collision time; a step
//! set by hand above `dt_stable` is refused with that value in the message.

use super::material::{MaterialTable, PairLaw, PairPhysics};
use super::particles::Particles;
use super::rolling_resistance;
use uq_base::InputError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The most equal spheres that can touch one (the kissing number in three dimensions): the
/// coordination of the densest pile, for which [`Timing::dt_stable`] holds.
pub const MAX_COORDINATION: f64 = 12.0;

/// How a world's time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeStep {
    /// `dt = t_c / n_c`.
    CollisionFraction(f64),
    /// A requested `dt` [s]; refused above the critical step.
    Fixed(f64),
}

impl Default for TimeStep {
    fn default() -> Self {
        TimeStep::CollisionFraction(20.0)
    }
}

/// The time scales of a world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Shortest collision time over the contact types [s].
    pub t_c: f64,
    /// Critical (stability) step of a single contact [s].
    pub dt_critical: f64,
    /// The step in use [s].
    pub dt: f64,
    /// The largest step stable in any packing ([`MAX_COORDINATION`] contacts a sphere) [s].
    /// Last and defaulted: worlds stored before it existed (MessagePack arrays) still load.
    #[serde(default = "unknown_bound")]
    pub dt_stable: f64,
}

/// A stored world without the dense bound: none is known, none is imposed.
fn unknown_bound() -> f64 {
    f64::INFINITY
}

/// Velocity Verlet's limit for an oscillator of frequency `w` and damping ratio `zeta`.
fn damped_limit(w: f64, zeta: f64) -> f64 {
    2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / w
}

/// The rolling quantities of a pair type's stiffest pair: rolling radius, `1/I_i + 1/I_j` and the
/// rolling inertia's inverse (see [`rolling_resistance::stability`]).
struct RollingPair {
    r_eff: f64,
    inv_i: f64,
    inv_i_r: f64,
}

/// Collision time, single-contact stability bound and dense-pile bound of one pair type.
fn pair_scales(law: &PairLaw, phys: PairPhysics, m_star: f64, rot: f64, roll: RollingPair) -> (f64, f64, f64) {
    let w0 = (phys.kn / m_star).sqrt();
    let eta = law.eta;
    let t_c = if eta < 1.0 { PI / (w0 * (1.0 - eta * eta).sqrt()) } else { PI / w0 };
    // Without rolling resistance `wr2` is +0 and `dt_rolling` infinite: the bounds are bit for
    // bit those of the model without it.
    let (wr2, dt_rolling) = rolling_resistance::stability(law.mu_r, law.eta_r, phys.kn, roll.r_eff, roll.inv_i, roll.inv_i_r);
    let wt = (law.r_k * phys.kn * (1.0 / m_star + rot) + wr2).sqrt();
    let dt_normal = 2.0 * ((1.0 + eta * eta).sqrt() - eta) / w0;
    let dt_tangential = 2.0 / wt;
    let single = dt_normal.min(dt_tangential).min(dt_rolling);
    let z = MAX_COORDINATION.sqrt();
    let rolling = rolling_resistance::mode(law.mu_r, law.eta_r, phys.kn, roll.r_eff, roll.inv_i, roll.inv_i_r)
        .map_or(f64::INFINITY, |(_, w, zeta)| damped_limit(z * w, z * zeta));
    let dense = damped_limit(z * w0, z * eta).min(dt_tangential / z).min(rolling);
    (t_c, single, dense)
}

/// `(t_c, dt_critical, dt_stable)` over all particles' self-pairs and wall pairs (infinite if
/// there are none).
pub fn scales(materials: &MaterialTable, particles: &Particles) -> (f64, f64, f64) {
    let (mut t_c, mut dt_crit, mut dt_stable) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for i in 0..particles.len() {
        let (r, m, inertia) = (particles.radius[i], particles.mass[i], particles.inertia[i]);
        let r2_over_i = r * r / inertia;
        let inv_i_r = 1.0 / rolling_resistance::contact_inertia(inertia, m, r);
        let pp_roll = RollingPair { r_eff: rolling_resistance::pair_radius(r, r), inv_i: 2.0 / inertia, inv_i_r: 2.0 * inv_i_r };
        let pw_roll = RollingPair { r_eff: r, inv_i: 1.0 / inertia, inv_i_r };
        let pp = pair_scales(&materials.pp, materials.pp_physics(r, m, r, m), 0.5 * m, 2.0 * r2_over_i, pp_roll);
        let pw = pair_scales(&materials.pw, materials.pw_physics(r, m), m, r2_over_i, pw_roll);
        t_c = t_c.min(pp.0).min(pw.0);
        dt_crit = dt_crit.min(pp.1).min(pw.1);
        dt_stable = dt_stable.min(pp.2).min(pw.2);
    }
    (t_c, dt_crit, dt_stable)
}

/// The timing of a world: `t_c / n_c`, or `dt_stable` where that is smaller; a fixed `dt`
/// above `dt_stable` is refused (field `dt`) unless `allow_unstable` (used only to demonstrate
/// the run-time guards).
pub fn timing(choice: TimeStep, materials: &MaterialTable, particles: &Particles, allow_unstable: bool) -> Result<Timing, InputError> {
    let (t_c, dt_critical, dt_stable) = scales(materials, particles);
    let dt = match choice {
        TimeStep::CollisionFraction(n_c) => {
            if !(n_c >= 1.0 && n_c.is_finite()) {
                return Err(InputError::new("dt_fraction", format!("n_c = {n_c} is outside the allowed range [1, inf)")));
            }
            if !t_c.is_finite() {
                return Err(InputError::new("particles", "at least one particle is needed to derive dt = t_c / n_c"));
            }
            (t_c / n_c).min(dt_stable)
        }
        TimeStep::Fixed(dt) => dt,
    };
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(InputError::new("dt", format!("{dt} is outside the allowed range (0, {dt_stable:.6e}] s")));
    }
    if dt > dt_stable && !allow_unstable {
        return Err(InputError::new(
            "dt",
            format!(
                "{dt:.6e} s is above the largest step stable in a dense pile, {dt_stable:.6e} s (t_c = {t_c:.6e} s, one contact's critical step {dt_critical:.6e} s); allowed range (0, {dt_stable:.6e}] s"
            ),
        ));
    }
    Ok(Timing { t_c, dt_critical, dt, dt_stable })
}
