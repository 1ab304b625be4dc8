//! Velocity Verlet for translation and rotation (spheres: no orientation is tracked).
//!
//! One step: half kick with the forces of the last evaluation, drift, new forces, half kick.
//! The new forces see the half-step velocities for the tangential spring increment (that is the
//! actual displacement of the step) and a predicted end-of-step velocity
//! `v(t+dt/2) + a(t) dt/2` for the normal dashpot: with the half-step velocity alone (as LAMMPS
//! does) the dashpot's error is first order in `dt`; with the prediction it is second order.

use super::particles::Particles;
use super::vec3::Vec3;

/// `v += (F/m + g) dt/2`, `w += T/I dt/2` (the first kick of a step).
#[inline]
pub fn half_kick(p: &mut Particles, gravity: Vec3, half_dt: f64) {
    for i in 0..p.len() {
        p.velocity[i] += (p.force[i] * p.inv_mass[i] + gravity) * half_dt;
        p.angular_velocity[i] += p.torque[i] * (p.inv_inertia[i] * half_dt);
    }
}

/// The closing kick of a step: as [`half_kick`], and returns the translational and rotational
/// kinetic energy after it.
#[inline]
pub fn closing_half_kick(p: &mut Particles, gravity: Vec3, half_dt: f64) -> (f64, f64) {
    let mut ke_t = 0.0;
    let mut ke_r = 0.0;
    for i in 0..p.len() {
        let v = p.velocity[i] + (p.force[i] * p.inv_mass[i] + gravity) * half_dt;
        let w = p.angular_velocity[i] + p.torque[i] * (p.inv_inertia[i] * half_dt);
        p.velocity[i] = v;
        p.angular_velocity[i] = w;
        ke_t += p.mass[i] * v.norm2();
        ke_r += p.inertia[i] * w.norm2();
    }
    (0.5 * ke_t, 0.5 * ke_r)
}

/// `x += v dt`, and the predicted end-of-step velocity (the forces still hold the last
/// evaluation). Returns the largest squared displacement from `reference` (the positions at the
/// last neighbour-list build) and the total momentum `sum m v` used (for the work of gravity).
#[inline]
#[allow(clippy::needless_range_loop)] // one index over several arrays (SoA)
pub fn drift(p: &mut Particles, gravity: Vec3, dt: f64, reference: &[Vec3]) -> (f64, Vec3) {
    let mut max_d2 = 0.0f64;
    let mut momentum = Vec3::ZERO;
    let half_dt = 0.5 * dt;
    for i in 0..p.len() {
        let v = p.velocity[i];
        let x = p.position[i] + v * dt;
        p.position[i] = x;
        p.velocity_predicted[i] = v + (p.force[i] * p.inv_mass[i] + gravity) * half_dt;
        momentum += v * p.mass[i];
        max_d2 = max_d2.max((x - reference[i]).norm2());
    }
    (max_d2, momentum)
}
