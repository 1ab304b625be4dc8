//! Rolling resistance: the elastic-plastic spring-dashpot torque (EPSD, "type C" of Ai, Chen,
//! Rotter & Ooi 2011, Powder Technol. 206, 269-282), optional per contact type.
//!
//! A contact resists the relative rolling of its bodies with a torque on the first body
//! `M_r = M_k + M_d`:
//! - the spring, incremental like the tangential one: `M_k(t) = M_k(t-dt) - k_r dtheta`,
//!   `dtheta = w_t dt`, `w_t` the part of `w_i - w_j` in the tangent plane (twisting about the
//!   normal is not rolling and is not resisted); the stored torque is first turned into the
//!   current tangent plane, its length kept;
//! - its limit, full mobilisation: `|M_k| <= mu_r r_eff F_n` (the spring is rescaled to it);
//! - the dashpot `M_d = -C_r w_t`.
//!
//! Two laws differ in what the limit caps ([`RollingLaw`]):
//! - `Epsd` (Ai's type C with `f = 0`, LIGGGHTS' `epsd`): the limit caps the spring; the dashpot
//!   acts only while the spring holds and is added on top of it, so a moving contact whose
//!   spring is near the limit can carry more than `mu_r r_eff F_n`;
//! - `Sds` (LAMMPS' `rolling sds`): the limit caps spring plus dashpot together, and the spring is
//!   set back to the capped total minus the dashpot, so the torque never exceeds the limit.
//!
//! Below the limit the two are the same law. Without damping they are the same law everywhere.
//!
//! The stated rules (docs/rolling.md says why):
//! - rolling radius `r_eff = r_i r_j / (r_i + r_j)`, against a wall `r_i`;
//! - stiffness `k_r = 2.25 k_n mu_r^2 r_eff^2` (Ai et al.; LIGGGHTS' `epsd`, its 3D prefactor);
//! - damping `C_r = 2 eta_r sqrt(I_r k_r)`, `eta_r` the rolling damping ratio and
//!   `I_r = (1/(I_i + m_i r_i^2) + 1/(I_j + m_j r_j^2))^-1` the rolling inertia about the
//!   contact (against a wall the particle's own `I_i + m_i r_i^2`).
//!
//! Everything here is a pure function of its arguments; the force loop calls it only for a
//! contact type whose `mu_r > 0`, and a world keeps no rolling state otherwise.

use super::vec3::Vec3;
use serde::{Deserialize, Serialize};

/// Which torque the limit `mu_r r_eff F_n` caps (see the module's text).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RollingLaw {
    /// The spring alone; the dashpot only while the spring holds (Ai et al. type C, LIGGGHTS `epsd`).
    #[default]
    Epsd,
    /// Spring plus dashpot (LAMMPS `rolling sds`).
    Sds,
}

impl RollingLaw {
    pub fn as_str(self) -> &'static str {
        match self {
            RollingLaw::Epsd => "epsd",
            RollingLaw::Sds => "sds",
        }
    }
}

/// Prefactor of the rolling stiffness `k_r = ROLLING_STIFFNESS_FACTOR k_n mu_r^2 r_eff^2` (3D).
pub const ROLLING_STIFFNESS_FACTOR: f64 = 2.25;

/// The rolling constants of one contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingCoefficients {
    /// Rolling stiffness `k_r` [N m / rad].
    pub kr: f64,
    /// Rolling damping coefficient `C_r` [N m s / rad].
    pub cr: f64,
    /// `mu_r r_eff` [m]: the limit torque is this times `F_n`.
    pub arm: f64,
    pub law: RollingLaw,
}

/// Rolling radius of a particle pair.
#[inline(always)]
pub fn pair_radius(ri: f64, rj: f64) -> f64 {
    ri * rj / (ri + rj)
}

/// Moment of inertia of a sphere about a point of its surface: `I + m r^2`.
#[inline(always)]
pub fn contact_inertia(inertia: f64, mass: f64, radius: f64) -> f64 {
    inertia + mass * radius * radius
}

/// The constants of a contact with normal stiffness `kn`, rolling radius `r_eff` and rolling
/// inertia `i_r` (`f64::INFINITY` terms drop out: pass `1/i_r` as the sum of the bodies' inverses).
#[inline(always)]
pub fn coefficients(mu_r: f64, eta_r: f64, kn: f64, r_eff: f64, inv_i_r: f64) -> RollingCoefficients {
    let arm = mu_r * r_eff;
    let kr = ROLLING_STIFFNESS_FACTOR * kn * arm * arm;
    RollingCoefficients { kr, cr: 2.0 * eta_r * (kr / inv_i_r).sqrt(), arm, law: RollingLaw::Epsd }
}

/// Constants of a particle-particle contact.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pp_coefficients(mu_r: f64, eta_r: f64, kn: f64, ri: f64, mi: f64, ii: f64, rj: f64, mj: f64, ij: f64) -> RollingCoefficients {
    let inv = 1.0 / contact_inertia(ii, mi, ri) + 1.0 / contact_inertia(ij, mj, rj);
    coefficients(mu_r, eta_r, kn, pair_radius(ri, rj), inv)
}

/// Constants of a particle-wall contact (the wall neither moves under contacts nor rotates).
#[inline(always)]
pub fn pw_coefficients(mu_r: f64, eta_r: f64, kn: f64, ri: f64, mi: f64, ii: f64) -> RollingCoefficients {
    coefficients(mu_r, eta_r, kn, ri, 1.0 / contact_inertia(ii, mi, ri))
}

/// What one evaluation returns besides the updated spring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollingOutput {
    /// Torque on the first body (the second gets its opposite).
    pub torque: Vec3,
    /// Energy dissipated during the step [J]: the dashpot's, and the plastic work (spring work
    /// minus what it stores more) at full mobilisation.
    pub dissipation: f64,
    /// The dashpot's part of `dissipation`: `C_r |w_t|^2 dt` while the limit does not bind.
    pub dashpot_dissipation: f64,
    /// The spring is at its limit (full mobilisation).
    pub saturated: bool,
    /// The torque exceeds the limit `mu_r r_eff F_n` (`Epsd` only: its dashpot on a spring
    /// near the limit).
    pub over_limit: bool,
}

/// Evaluates the torque of a touching contact. `n`: unit normal; `w_rel`: `w_i - w_j` over the
/// step (the half-step angular velocities: `w_rel dt` is the step's relative rotation); `fn_`: the
/// contact's normal force; `dt`: the spring increment's step (0 evaluates without advancing the
/// spring); `spring`: the stored spring torque on the first body (zero for a new contact).
#[inline(always)]
pub fn evaluate(n: Vec3, w_rel: Vec3, fn_: f64, dt: f64, c: &RollingCoefficients, spring: &mut Vec3) -> RollingOutput {
    let wt = w_rel - n * w_rel.dot(n);
    let mut m = tangent_part(*spring, n);
    let stored = m;
    let dtheta = wt * dt;
    m -= dtheta * c.kr;
    let limit = c.arm * fn_.max(0.0);
    let m2 = m.norm2();
    // Without damping `sds` is `epsd`: it takes `epsd`'s branch, whose spring trapezoid books the
    // step on which the spring saturates more closely.
    let (damping, dissipation, dashpot, saturated) = if dt > 0.0 && c.law == RollingLaw::Sds && c.cr > 0.0 {
        let damping = wt * -c.cr;
        let dashpot = c.cr * wt.norm2() * dt;
        let total = m + damping;
        let t2 = total.norm2();
        if t2 > limit * limit {
            // As LAMMPS: the total is capped and the spring set to what is left of it.
            // The dashpot's and the spring's work are then one slip at the limit torque, booked
            // as plastic: a dashpot torque above the limit winds the spring against it, so
            // neither part alone means anything. The work is the capped total's over the step
            // (it changes little from step to step at the limit), less what the spring stores
            // more; splitting it into the spring's trapezoid and the dashpot's current torque
            // would book half the dashpot's change over each step (0.6 % of a roll's work).
            let capped = total * (limit / t2.sqrt());
            m = capped - damping;
            let plastic = (stored.norm2() - m.norm2()) / (2.0 * c.kr) - capped.dot(dtheta);
            (damping, plastic, 0.0, true)
        } else {
            (damping, dashpot, dashpot, false)
        }
    } else if dt > 0.0 && m2 > limit * limit {
        m *= if m2 > 0.0 { limit / m2.sqrt() } else { 0.0 };
        // Trapezoid work of the torque on the relative rotation, minus the spring energy gained:
        // exactly zero while the spring holds; the plastic work `M_max |dtheta|` at the limit.
        let plastic = (stored.norm2() - m.norm2()) / (2.0 * c.kr) - 0.5 * (stored + m).dot(dtheta);
        (Vec3::ZERO, plastic, 0.0, true)
    } else if dt > 0.0 {
        let damping = wt * -c.cr;
        let dashpot = c.cr * wt.norm2() * dt;
        (damping, dashpot, dashpot, false)
    } else {
        // A pure evaluation (after particles, walls or parameters changed) cannot know whether
        // the last step ended at the limit, where the dashpot is off: the spring alone acts,
        // which is within the limit either way. (With the dashpot, a sphere rolling at 0.1 m/s
        // would get ~800 times the limit torque for that half step.)
        (Vec3::ZERO, 0.0, 0.0, false)
    };
    *spring = m;
    let torque = m + damping;
    // Relative slack for rounding: a capped torque is the limit to a few ulps.
    let over_limit = damping != Vec3::ZERO && torque.norm2() > limit * limit * (1.0 + 1e-9);
    RollingOutput { torque, dissipation, dashpot_dissipation: dashpot, saturated, over_limit }
}

/// The stored torque turned into the plane normal to `n`, its length kept.
#[inline(always)]
fn tangent_part(m: Vec3, n: Vec3) -> Vec3 {
    let mn = m.dot(n);
    if mn == 0.0 {
        return m;
    }
    let t = m - n * mn;
    let t2 = t.norm2();
    if t2 > 0.0 { t * (m.norm2() / t2).sqrt() } else { Vec3::ZERO }
}

/// Ends a contact whose bodies separated: the spring is forgotten; returns its energy [J].
#[inline(always)]
pub fn separate(kr: f64, spring: &mut Vec3) -> f64 {
    let lost = if kr > 0.0 { spring.norm2() / (2.0 * kr) } else { 0.0 };
    *spring = Vec3::ZERO;
    lost
}

/// Elastic energy held by a rolling spring [J].
#[inline]
pub fn stored_energy(kr: f64, spring: Vec3) -> f64 {
    if kr > 0.0 { spring.norm2() / (2.0 * kr) } else { 0.0 }
}

/// The rolling terms of a contact type's critical step, on the pair with stiffness `kn`, rolling
/// radius `r_eff`, `inv_i` = `1/I_i + 1/I_j` (the bodies' own inertias: relative rotation with the
/// centres held is the stiffest rolling mode) and `inv_i_r` the rolling inertia's inverse (for
/// the damping ratio, as [`coefficients`] defines it).
/// Returns `(w_r^2, dt_r)`: the squared rolling frequency, which adds to the tangential one (both
/// springs act on the same rotations: the largest eigenvalue of a sum is at most the sum of the
/// largest), and the damped Verlet bound of the rolling mode alone, `2 (sqrt(1+z^2) - z) / w_r`.
pub fn stability(mu_r: f64, eta_r: f64, kn: f64, r_eff: f64, inv_i: f64, inv_i_r: f64) -> (f64, f64) {
    match mode(mu_r, eta_r, kn, r_eff, inv_i, inv_i_r) {
        None => (0.0, f64::INFINITY),
        Some((w2, w, zeta)) => (w2, 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / w),
    }
}

/// The rolling mode's squared frequency, frequency and damping ratio, or `None` without rolling
/// resistance.
pub fn mode(mu_r: f64, eta_r: f64, kn: f64, r_eff: f64, inv_i: f64, inv_i_r: f64) -> Option<(f64, f64, f64)> {
    if !(mu_r > 0.0) {
        return None;
    }
    let c = coefficients(mu_r, eta_r, kn, r_eff, inv_i_r);
    let w2 = c.kr * inv_i;
    let w = w2.sqrt();
    let zeta = 0.5 * c.cr * inv_i / w; // C_r / (2 sqrt(k_r I)), I = 1 / inv_i
    Some((w2, w, zeta))
}

#[cfg(test)]
mod tests {
    use super::*;

    const N: Vec3 = Vec3 { x: 0.0, y: 0.0, z: -1.0 };

    fn coeffs(eta: f64) -> RollingCoefficients {
        // A 10 mm sphere of 1111 kg/m^3 on a wall, E = 2e8 Pa: k_n = pi r E.
        let (r, rho) = (0.005, 1111.0);
        let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let kn = std::f64::consts::PI * r * 2.0e8;
        pw_coefficients(0.1, eta, kn, r, m, 0.4 * m * r * r)
    }

    #[test]
    fn rules_give_the_stated_constants() {
        // k_r = 2.25 k_n mu_r^2 r_eff^2 and C_r = 2 eta sqrt(I_r k_r), by hand.
        let c = pp_coefficients(0.2, 0.5, 1.0e6, 0.004, 2.0e-3, 1.28e-8, 0.006, 3.0e-3, 4.32e-8);
        let r_eff = 0.004 * 0.006 / 0.010;
        let kr = 2.25 * 1.0e6 * 0.04 * r_eff * r_eff;
        let i_r = 1.0 / (1.0 / (1.28e-8 + 2.0e-3 * 1.6e-5) + 1.0 / (4.32e-8 + 3.0e-3 * 3.6e-5));
        assert!((c.kr - kr).abs() <= 1e-14 * kr);
        assert!((c.cr - 2.0 * 0.5 * (i_r * kr).sqrt()).abs() <= 1e-14 * c.cr);
        assert!((c.arm - 0.2 * r_eff).abs() <= 1e-18);
    }

    #[test]
    fn spring_phase_is_linear_and_conservative() {
        // Below the limit the torque is -k_r theta (theta the accumulated relative rotation),
        // nothing is dissipated without damping, and turning back restores the spring to zero.
        let c = coeffs(0.0);
        let mut spring = Vec3::ZERO;
        let w = Vec3::new(0.0, 1.0e-3, 0.0);
        let dt = 1.0e-6;
        let fn_ = 1.0; // N: limit 0.1 * 0.005 = 5e-4 N m, far above k_r * 1e-9 rad
        let mut total = 0.0;
        for _ in 0..10 {
            let out = evaluate(N, w, fn_, dt, &c, &mut spring);
            assert!(!out.saturated);
            total += out.dissipation;
        }
        let theta = 10.0 * 1.0e-3 * dt;
        assert!((spring.y + c.kr * theta).abs() <= 1e-12 * c.kr * theta, "{spring:?}");
        assert_eq!((spring.x, spring.z), (0.0, 0.0));
        assert_eq!(total, 0.0);
        for _ in 0..10 {
            evaluate(N, -w, fn_, dt, &c, &mut spring);
        }
        assert!(spring.norm() <= 1e-12 * c.kr * theta);
    }

    #[test]
    fn twisting_is_not_resisted() {
        let c = coeffs(0.3);
        let mut spring = Vec3::ZERO;
        let out = evaluate(N, Vec3::new(0.0, 0.0, 5.0), 1.0, 1.0e-6, &c, &mut spring);
        assert_eq!(out.torque, Vec3::ZERO);
        assert_eq!(spring, Vec3::ZERO);
        assert_eq!(out.dissipation, 0.0);
    }

    #[test]
    fn limit_is_mu_r_r_eff_f_n_and_the_plastic_work_is_booked() {
        let c = coeffs(0.3);
        let fn_ = 0.0057; // the weight of the sphere, about
        let limit = c.arm * fn_;
        let mut spring = Vec3::ZERO;
        let w = Vec3::new(0.0, 20.0, 0.0); // a sphere rolling at 0.1 m/s
        let dt = 2.0e-6;
        // The spring saturates after limit / (k_r w) of rotation.
        let steps_to_saturate = (limit / (c.kr * w.y * dt)).ceil() as usize;
        let mut plastic = 0.0;
        for k in 0..steps_to_saturate + 100 {
            let out = evaluate(N, w, fn_, dt, &c, &mut spring);
            if k > steps_to_saturate {
                assert!(out.saturated);
                assert!((out.torque.norm() - limit).abs() <= 1e-15, "{:e}", out.torque.norm());
                assert!(out.torque.y < 0.0, "opposes the rolling");
                plastic += out.dissipation;
            }
        }
        // At the limit the dissipation is the plastic work M_max |dtheta| per step.
        let expected = limit * w.y * dt * 99.0;
        assert!((plastic - expected).abs() <= 1e-12 * expected, "{plastic:e} vs {expected:e}");
    }

    #[test]
    fn damping_dissipates_c_r_w_squared() {
        let c = coeffs(0.5);
        let mut spring = Vec3::ZERO;
        let w = Vec3::new(1.0e-3, 0.0, 0.0);
        let out = evaluate(N, w, 1.0, 1.0e-6, &c, &mut spring);
        assert!(!out.saturated);
        assert_eq!(out.dissipation, c.cr * 1.0e-6 * 1.0e-6);
        assert!((out.torque.x - (-c.kr * 1.0e-9 - c.cr * 1.0e-3)).abs() <= 1e-15);
    }

    #[test]
    fn stored_torque_follows_the_normal_and_keeps_its_length() {
        let c = coeffs(0.0);
        let mut spring = Vec3::new(3.0e-5, 0.0, 0.0);
        // The normal tilted by 0.01 rad about y: the stored torque loses its normal part only.
        let n = Vec3::new(0.01f64.sin(), 0.0, -0.01f64.cos());
        evaluate(n, Vec3::ZERO, 1.0, 1.0e-6, &c, &mut spring);
        assert!(spring.dot(n).abs() <= 1e-20);
        assert!((spring.norm() - 3.0e-5).abs() <= 1e-19);
    }

    #[test]
    fn a_pure_evaluation_keeps_the_spring() {
        let c = coeffs(0.3);
        let mut spring = Vec3::new(0.0, 1.0e-9, 0.0);
        let out = evaluate(N, Vec3::new(0.0, 7.0, 0.0), 1.0, 0.0, &c, &mut spring);
        assert_eq!(spring, Vec3::new(0.0, 1.0e-9, 0.0));
        assert_eq!(out.torque, spring, "the spring alone: no dashpot without a step");
        assert_eq!(out.dissipation, 0.0);
        assert!(!out.saturated);
    }

    #[test]
    fn separation_returns_the_stored_energy() {
        let c = coeffs(0.0);
        let mut spring = Vec3::new(0.0, 2.0e-5, 0.0);
        let e = stored_energy(c.kr, spring);
        assert_eq!(separate(c.kr, &mut spring), e);
        assert!((e - 4.0e-10 / (2.0 * c.kr)).abs() <= 1e-15 * e);
        assert_eq!(spring, Vec3::ZERO);
    }

    #[test]
    fn stability_bound_is_the_undamped_two_over_w_without_damping() {
        let (w2, dt) = stability(0.1, 0.0, 1.0e6, 0.005, 1.0 / 1.0e-8, 1.0 / 3.5e-8);
        let kr = 2.25 * 1.0e6 * (0.1 * 0.005f64).powi(2);
        assert!((w2 - kr / 1.0e-8).abs() <= 1e-14 * w2);
        assert!((dt - 2.0 / w2.sqrt()).abs() <= 1e-15 * dt);
        // Damping lowers it; off, nothing.
        assert!(stability(0.1, 0.5, 1.0e6, 0.005, 1.0 / 1.0e-8, 1.0 / 3.5e-8).1 < dt);
        assert_eq!(stability(0.0, 0.5, 1.0e6, 0.005, 1.0, 1.0), (0.0, f64::INFINITY));
    }

    /// A contact at its limit, turning fast: `epsd` adds its dashpot on top of the capped
    /// spring; `sds` keeps the total at the limit and books the same plastic work per step.
    #[test]
    fn sds_caps_spring_plus_dashpot_and_epsd_does_not() {
        let fn_ = 0.0057;
        let w = Vec3::new(0.0, 20.0, 0.0);
        let dt = 2.0e-6;
        for (law, over) in [(RollingLaw::Epsd, true), (RollingLaw::Sds, false)] {
            let c = RollingCoefficients { law, ..coeffs(0.3) };
            let limit = c.arm * fn_;
            // Just below the limit, so this step's increment does not saturate the spring.
            let mut spring = Vec3::new(0.0, -0.999 * limit + c.kr * w.y * dt, 0.0);
            let out = evaluate(N, w, fn_, dt, &c, &mut spring);
            assert_eq!(out.over_limit, over, "{law:?}");
            let ratio = out.torque.norm() / limit;
            match law {
                // the dashpot's C_r w over the limit, 800 times it here
                RollingLaw::Epsd => assert!(ratio > 1.5, "{ratio}"),
                RollingLaw::Sds => assert!((ratio - 1.0).abs() <= 1e-12 && out.saturated, "{ratio}"),
            }
            let below_limit = if law == RollingLaw::Epsd { c.cr * w.norm2() * dt } else { 0.0 };
            assert_eq!(out.dashpot_dissipation, below_limit, "{law:?}");
        }
    }

    /// In steady rolling at the limit the `sds` torque is the limit, its spring stays put, and
    /// what it dissipates per step is `M_max |dtheta|`, all of it slip at the limit.
    #[test]
    fn sds_at_the_limit_dissipates_the_limit_torque_s_work() {
        let c = RollingCoefficients { law: RollingLaw::Sds, ..coeffs(0.3) };
        let fn_ = 0.0057;
        let limit = c.arm * fn_;
        let (w, dt) = (Vec3::new(0.0, 20.0, 0.0), 2.0e-6);
        let mut spring = Vec3::ZERO;
        let (mut total, mut dashpot) = (0.0, 0.0);
        for k in 0..2000 {
            let out = evaluate(N, w, fn_, dt, &c, &mut spring);
            if k >= 1000 {
                assert!(out.saturated && (out.torque.norm() - limit).abs() <= 1e-15);
                total += out.dissipation;
                dashpot += out.dashpot_dissipation;
            }
        }
        let expected = limit * w.y * dt * 1000.0;
        assert!((total - expected).abs() <= 1e-12 * expected, "{total:e} vs {expected:e}");
        assert_eq!(dashpot, 0.0);
    }

    /// Below the limit, and without damping anywhere, the two laws are one law to the bit.
    #[test]
    fn the_laws_agree_below_the_limit_and_without_damping() {
        // 300 steps at 1e-3 rad/s stay at 0.4 of the limit; at 20 rad/s the spring saturates.
        for (eta, w) in [(0.3, Vec3::new(0.0, 1.0e-3, 0.0)), (0.0, Vec3::new(0.0, 20.0, 0.0))] {
            let (a, b) = (coeffs(eta), RollingCoefficients { law: RollingLaw::Sds, ..coeffs(eta) });
            let (mut sa, mut sb) = (Vec3::ZERO, Vec3::ZERO);
            for _ in 0..300 {
                let (oa, ob) = (evaluate(N, w, 0.0057, 2.0e-6, &a, &mut sa), evaluate(N, w, 0.0057, 2.0e-6, &b, &mut sb));
                assert_eq!((oa.torque, oa.dissipation, oa.saturated), (ob.torque, ob.dissipation, ob.saturated), "eta {eta}");
                assert!(!oa.over_limit);
            }
        }
    }
}
