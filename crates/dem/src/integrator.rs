//! Velocity Verlet for translation and rotation (spheres: no orientation is tracked).
//!
//! One step: half kick with the forces of the last evaluation and drift (one pass), new forces,
//! closing half kick. Between two steps nothing changes the forces, so the closing kick of one
//! and the opening half of the next can be one pass ([`close_and_open`]): both kicks add the
//! same `(F/m + g) dt/2`, computed once, and the particles are read once instead of twice.
//! The new forces see the half-step velocities for the tangential spring increment (that is the
//! actual displacement of the step) and a predicted end-of-step velocity
//! `v(t+dt/2) + a(t) dt/2` for the normal dashpot: with the half-step velocity alone (as LAMMPS
//! does) the dashpot's error is first order in `dt`; with the prediction it is second order.
//!
//! With `sleeping` ([`super::sleep`]: some particles are asleep) each pass skips the sleeping
//! particles, which neither move nor gain speed; without, the loops have no such test in them.

use super::isa;
use super::particles::Particles;
use super::vec3::Vec3;

/// The opening half of a step, in one pass: `v += (F/m + g) dt/2`, `w += T/I dt/2`, `x += v dt`,
/// and the predicted end-of-step velocity `v + (F/m + g) dt/2` (the forces still hold the last
/// evaluation). Returns the largest squared displacement from `reference` (the positions at the
/// last neighbour-list build) and the total momentum `sum m v` used (for the work of gravity).
pub fn kick_drift(p: &mut Particles, gravity: Vec3, dt: f64, reference: &[Vec3], sleeping: bool) -> (f64, Vec3) {
    let (_, max_d2, momentum) = open::<false>(p, gravity, dt, reference, sleeping);
    (max_d2, momentum)
}

/// The closing kick of a step and the opening half of the next as one pass, the same operations
/// as [`closing_half_kick`] then [`kick_drift`]: returns the kinetic energy at the end of the step
/// (as `closing_half_kick`), then what `kick_drift` returns.
pub fn close_and_open(p: &mut Particles, gravity: Vec3, dt: f64, reference: &[Vec3], sleeping: bool) -> ((f64, f64), f64, Vec3) {
    open::<true>(p, gravity, dt, reference, sleeping)
}

/// [`open_loop`] in the instruction set [`isa`] chooses, with or without the sleepers' test.
#[inline(always)]
fn open<const CLOSE: bool>(p: &mut Particles, gravity: Vec3, dt: f64, reference: &[Vec3], sleeping: bool) -> ((f64, f64), f64, Vec3) {
    if sleeping {
        isa::run(
            #[inline(always)]
            || open_loop::<CLOSE, true>(p, gravity, dt, reference),
        )
    } else {
        isa::run(
            #[inline(always)]
            || open_loop::<CLOSE, false>(p, gravity, dt, reference),
        )
    }
}

/// The opening half of a step, after the closing kick of the last one if `CLOSE` (which adds
/// `dv` to the velocity once more and sums the kinetic energy it leaves; else that is zero).
/// A sleeping particle adds nothing to the sums and has not moved since it fell asleep (so since
/// before the last rebuild or by less than half the skin: it cannot trigger a rebuild).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // one index over several arrays (SoA)
fn open_loop<const CLOSE: bool, const SLEEPING: bool>(p: &mut Particles, gravity: Vec3, dt: f64, reference: &[Vec3]) -> ((f64, f64), f64, Vec3) {
    let half_dt = 0.5 * dt;
    let (mut ke_t, mut ke_r) = (0.0, 0.0);
    let mut max_d2 = 0.0f64;
    let mut momentum = Vec3::ZERO;
    let n = p.len();
    let (x, v, vp, w) = (&mut p.position[..n], &mut p.velocity[..n], &mut p.velocity_predicted[..n], &mut p.angular_velocity[..n]);
    let (f, t, inv_m, inv_i, m, inertia) = (&p.force[..n], &p.torque[..n], &p.inv_mass[..n], &p.inv_inertia[..n], &p.mass[..n], &p.inertia[..n]);
    let reference = &reference[..n];
    let asleep: &[bool] = if SLEEPING { &p.sleep.asleep[..n] } else { &[] };
    for i in 0..n {
        if SLEEPING && asleep[i] {
            continue;
        }
        let dv = (f[i] * inv_m[i] + gravity) * half_dt;
        let dw = t[i] * (inv_i[i] * half_dt);
        let (mut v_end, mut w_end) = (v[i], w[i]);
        if CLOSE {
            (v_end, w_end) = (v_end + dv, w_end + dw);
            ke_t += m[i] * v_end.norm2();
            ke_r += inertia[i] * w_end.norm2();
        }
        let vi = v_end + dv;
        v[i] = vi;
        w[i] = w_end + dw;
        let xi = x[i] + vi * dt;
        x[i] = xi;
        vp[i] = vi + dv;
        momentum += vi * m[i];
        // Not `f64::max`: its NaN rule (a compare and a blend) sat on the loop's carried chain;
        // the result is the same, as a NaN displacement is skipped either way (measured 0.3-0.8 %
        // of the whole step faster).
        let d2 = (xi - reference[i]).norm2();
        if d2 > max_d2 {
            max_d2 = d2;
        }
    }
    ((0.5 * ke_t, 0.5 * ke_r), max_d2, momentum)
}

/// The closing kick of a step: `v += (F/m + g) dt/2`, `w += T/I dt/2` with the new forces;
/// returns the translational and rotational kinetic energy after it.
pub fn closing_half_kick(p: &mut Particles, gravity: Vec3, half_dt: f64, sleeping: bool) -> (f64, f64) {
    if sleeping {
        isa::run(
            #[inline(always)]
            || closing_half_kick_loop::<true>(p, gravity, half_dt),
        )
    } else {
        isa::run(
            #[inline(always)]
            || closing_half_kick_loop::<false>(p, gravity, half_dt),
        )
    }
}

#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn closing_half_kick_loop<const SLEEPING: bool>(p: &mut Particles, gravity: Vec3, half_dt: f64) -> (f64, f64) {
    let mut ke_t = 0.0;
    let mut ke_r = 0.0;
    let n = p.len();
    let (v, w) = (&mut p.velocity[..n], &mut p.angular_velocity[..n]);
    let (f, t, inv_m, inv_i, m, inertia) = (&p.force[..n], &p.torque[..n], &p.inv_mass[..n], &p.inv_inertia[..n], &p.mass[..n], &p.inertia[..n]);
    let asleep: &[bool] = if SLEEPING { &p.sleep.asleep[..n] } else { &[] };
    for i in 0..n {
        if SLEEPING && asleep[i] {
            continue;
        }
        let vi = v[i] + (f[i] * inv_m[i] + gravity) * half_dt;
        let wi = w[i] + t[i] * (inv_i[i] * half_dt);
        v[i] = vi;
        w[i] = wi;
        ke_t += m[i] * vi.norm2();
        ke_r += inertia[i] * wi.norm2();
    }
    (0.5 * ke_t, 0.5 * ke_r)
}
