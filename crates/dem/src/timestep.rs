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
//! The critical step is the smallest of these bounds over the contact types; the default step is
//! `t_c / n_c` with `t_c` the shortest collision time. Dense packings (several stiff contacts on
//! one particle) lower the true limit further: the default `n_c = 20` keeps far below it.

use super::material::{MaterialTable, PairLaw, PairPhysics};
use super::particles::Particles;
use super::rolling_resistance;
use uq_base::InputError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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
    /// Critical (stability) step [s].
    pub dt_critical: f64,
    /// The step in use [s].
    pub dt: f64,
}

/// The rolling quantities of a pair type's stiffest pair: rolling radius, `1/I_i + 1/I_j` and the
/// rolling inertia's inverse (see [`rolling_resistance::stability`]).
struct RollingPair {
    r_eff: f64,
    inv_i: f64,
    inv_i_r: f64,
}

/// Collision time and stability bound of one pair type.
fn pair_scales(law: &PairLaw, phys: PairPhysics, m_star: f64, rot: f64, roll: RollingPair) -> (f64, f64) {
    let w0 = (phys.kn / m_star).sqrt();
    let eta = law.eta;
    let t_c = if eta < 1.0 { PI / (w0 * (1.0 - eta * eta).sqrt()) } else { PI / w0 };
    // Without rolling resistance `wr2` is +0 and `dt_rolling` infinite: the bounds are bit for
    // bit those of the model without it.
    let (wr2, dt_rolling) = rolling_resistance::stability(law.mu_r, law.eta_r, phys.kn, roll.r_eff, roll.inv_i, roll.inv_i_r);
    let wt = (law.r_k * phys.kn * (1.0 / m_star + rot) + wr2).sqrt();
    let dt_normal = 2.0 * ((1.0 + eta * eta).sqrt() - eta) / w0;
    let dt_tangential = 2.0 / wt;
    (t_c, dt_normal.min(dt_tangential).min(dt_rolling))
}

/// `(t_c, dt_critical)` over all particles' self-pairs and wall pairs (infinite if there are none).
pub fn scales(materials: &MaterialTable, particles: &Particles) -> (f64, f64) {
    let (mut t_c, mut dt_crit) = (f64::INFINITY, f64::INFINITY);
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
    }
    (t_c, dt_crit)
}

/// The timing of a world; a fixed `dt` above the critical step is refused (field `dt`) unless
/// `allow_unstable` (used only to demonstrate the run-time guards).
pub fn timing(choice: TimeStep, materials: &MaterialTable, particles: &Particles, allow_unstable: bool) -> Result<Timing, InputError> {
    let (t_c, dt_critical) = scales(materials, particles);
    let dt = match choice {
        TimeStep::CollisionFraction(n_c) => {
            if !(n_c >= 1.0 && n_c.is_finite()) {
                return Err(InputError::new("dt_fraction", format!("n_c = {n_c} is outside the allowed range [1, inf)")));
            }
            if !t_c.is_finite() {
                return Err(InputError::new("particles", "at least one particle is needed to derive dt = t_c / n_c"));
            }
            t_c / n_c
        }
        TimeStep::Fixed(dt) => dt,
    };
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(InputError::new("dt", format!("{dt} is outside the allowed range (0, {dt_critical:.6e}] s")));
    }
    if dt > dt_critical && !allow_unstable {
        return Err(InputError::new(
            "dt",
            format!(
                "{dt:.6e} s is above the critical time step {dt_critical:.6e} s (t_c = {t_c:.6e} s); allowed range (0, {dt_critical:.6e}] s"
            ),
        ));
    }
    Ok(Timing { t_c, dt_critical, dt })
}
