//! The force stage: every listed pair through its geometry and the contact law, forces and
//! torques accumulated on the particles. Sphere-sphere and sphere-wall share the law.
//!
//! Rolling resistance ([`super::rolling_resistance`]) is a compile-time switch of each kernel
//! (`const ROLLING: bool`), chosen once per evaluation from the contact type's law: a type without
//! it runs the loop that has no rolling code in it at all.

use super::contact_geometry::{Contact, WithContact, sphere_sphere, wall_contact, with_wall_contact};
use super::contact_law::{LawCoefficients, evaluate, separate};
use super::isa;
use super::material::{MaterialTable, PairLaw, PairPhysics};
use super::neighbour::NeighbourList;
use super::particles::Particles;
use super::rolling_resistance::{self, RollingCoefficients};
use super::vec3::Vec3;
use super::walls::Wall;

/// Sums over one force evaluation.
#[derive(Clone, Debug, Default)]
pub(crate) struct ForceTally {
    /// Onset impulses `(slot, J)` of contacts born in this step (applied with the second kick).
    pub impulses: Vec<(u32, Vec3)>,
    pub normal_dissipation: f64,
    pub friction_dissipation: f64,
    pub rolling_dissipation: f64,
    /// Work done by moving walls on the particles.
    pub wall_work: f64,
    /// Largest overlap / radius of the smaller body.
    pub max_overlap_ratio: f64,
}

impl ForceTally {
    pub fn reset(&mut self) {
        self.impulses.clear();
        self.normal_dissipation = 0.0;
        self.friction_dissipation = 0.0;
        self.rolling_dissipation = 0.0;
        self.wall_work = 0.0;
        self.max_overlap_ratio = 0.0;
    }
}

#[inline(always)]
fn coefficients(law: &PairLaw, phys: PairPhysics) -> LawCoefficients {
    LawCoefficients { kn: phys.kn, cn: phys.cn, ks: law.r_k * phys.kn, mu_s: law.mu_s, mu_d: law.mu_d }
}

/// Particle-particle forces (overwrites `force` and `torque`). `dt` is the spring increment's
/// step (0: evaluate without advancing the history).
pub(crate) fn particle_pairs(p: &mut Particles, nl: &mut NeighbourList, mat: &MaterialTable, dt: f64, tally: &mut ForceTally) {
    p.force.iter_mut().for_each(|f| *f = Vec3::ZERO);
    p.torque.iter_mut().for_each(|t| *t = Vec3::ZERO);
    if mat.pp.rolls() {
        particle_pairs_rolling(p, nl, mat, dt, tally);
    } else {
        isa::run(
            #[inline(always)]
            || particle_pairs_with::<false>(p, nl, mat, dt, tally),
        );
    }
}

/// The rolling instance out of line, so that the rolling-free one, inlined above, is laid out
/// as if it were the only loop (inlined side by side, it cost 0.56 % more instructions).
#[inline(never)]
fn particle_pairs_rolling(p: &mut Particles, nl: &mut NeighbourList, mat: &MaterialTable, dt: f64, tally: &mut ForceTally) {
    isa::run(
        #[inline(always)]
        || particle_pairs_with::<true>(p, nl, mat, dt, tally),
    );
}

#[inline(always)]
fn particle_pairs_with<const ROLLING: bool>(p: &mut Particles, nl: &mut NeighbourList, mat: &MaterialTable, dt: f64, tally: &mut ForceTally) {
    // Distinct slices (not fields behind one `&mut`) tell the compiler nothing aliases.
    // All of one length: one bounds check on `j` serves every array.
    let n = p.len();
    let state = PairState {
        position: &p.position[..n],
        velocity: &p.velocity[..n],
        velocity_predicted: &p.velocity_predicted[..n],
        angular_velocity: &p.angular_velocity[..n],
        radius: &p.radius[..n],
        inv_radius: &p.inv_radius[..n],
        mass: &p.mass[..n],
        inertia: &p.inertia[..n],
    };
    let (force, torque) = (&mut p.force[..n], &mut p.torque[..n]);
    let (row_start, nbr, phys, hist) = (&nl.row_start, &nl.nbr, &nl.phys, &mut nl.hist);
    let roll: &mut [Vec3] = if ROLLING { &mut nl.roll } else { &mut [] };
    pair_kernel::<ROLLING>(&state, force, torque, row_start, nbr, phys, hist, roll, &mat.pp, dt, tally);
}

/// The rolling constants of the pair `(i, j)` with normal stiffness `kn`.
#[inline(always)]
fn pair_rolling(law: &PairLaw, kn: f64, p: &PairState, i: usize, j: usize) -> RollingCoefficients {
    rolling_resistance::pp_coefficients(law.mu_r, law.eta_r, kn, p.radius[i], p.mass[i], p.inertia[i], p.radius[j], p.mass[j], p.inertia[j])
}

/// The read-only particle arrays of the force loop.
struct PairState<'a> {
    position: &'a [Vec3],
    velocity: &'a [Vec3],
    velocity_predicted: &'a [Vec3],
    angular_velocity: &'a [Vec3],
    radius: &'a [f64],
    inv_radius: &'a [f64],
    /// Read by the rolling resistance only.
    mass: &'a [f64],
    inertia: &'a [f64],
}

/// `roll`: the pairs' rolling springs when `ROLLING` (else empty and never touched).
/// Inlined into its caller, where every particle slice is visibly of one length (one bounds
/// check on `j` serves them all); an out-of-line instance loses that and runs ~10 % slower.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pair_kernel<const ROLLING: bool>(
    p: &PairState,
    force: &mut [Vec3],
    torque: &mut [Vec3],
    row_start: &[u32],
    nbr: &[u32],
    phys: &[PairPhysics],
    hist: &mut [super::contact_history::TangentialState],
    roll: &mut [Vec3],
    law: &PairLaw,
    dt: f64,
    tally: &mut ForceTally,
) {
    let n = p.position.len();
    let (mut normal_dissipation, mut friction_dissipation, mut max_ratio) = (0.0, 0.0, 0.0f64);
    let mut rolling_dissipation = 0.0;
    for i in 0..n {
        let xi = p.position[i];
        let inv_ri = p.inv_radius[i];
        let vi = p.velocity[i];
        let vpi = p.velocity_predicted[i];
        let wi = p.angular_velocity[i];
        let ri = p.radius[i];
        let mut fi = Vec3::ZERO;
        let mut ti = Vec3::ZERO;
        for k in row_start[i] as usize..row_start[i + 1] as usize {
            let j = nbr[k] as usize;
            let rj = p.radius[j];
            let d = p.position[j] - xi;
            let state = &mut hist[k];
            let Some(c) = sphere_sphere(d, d.norm2(), ri + rj) else {
                if state.touching {
                    friction_dissipation += separate(law.r_k * phys[k].kn, state);
                    if ROLLING {
                        rolling_dissipation += rolling_resistance::separate(pair_rolling(law, phys[k].kn, p, i, j).kr, &mut roll[k]);
                    }
                }
                continue;
            };
            let (nrm, s) = (c.normal, c.overlap);
            // Lever arms to the contact point, the middle of the overlap: `a_i = li n`,
            // `a_j = -lj n`, so `w_i x a_i - w_j x a_j = (li w_i + lj w_j) x n` (one cross product).
            let (li, lj) = (ri - 0.5 * s, rj - 0.5 * s);
            let vc = vi - p.velocity[j] + (wi * li + p.angular_velocity[j] * lj).cross(nrm);
            let approach = (vpi - p.velocity_predicted[j]).dot(nrm);
            let out = evaluate(nrm, s, vc, approach, dt, &coefficients(law, phys[k]), state);
            normal_dissipation += out.normal_dissipation;
            friction_dissipation += out.friction_dissipation;
            max_ratio = max_ratio.max(s * inv_ri.max(p.inv_radius[j]));
            if out.onset_impulse != Vec3::ZERO {
                tally.impulses.push((i as u32, out.onset_impulse));
                tally.impulses.push((j as u32, -out.onset_impulse));
            }
            // Torques `a_i x F` and `a_j x (-F)`: both along `n x F`.
            let nxf = nrm.cross(out.force);
            fi += out.force;
            ti += nxf * li;
            force[j] -= out.force;
            torque[j] += nxf * lj;
            if ROLLING {
                let c = pair_rolling(law, phys[k].kn, p, i, j);
                let r = rolling_resistance::evaluate(nrm, wi - p.angular_velocity[j], out.normal_force, dt, &c, &mut roll[k]);
                ti += r.torque;
                torque[j] -= r.torque;
                rolling_dissipation += r.dissipation;
            }
        }
        force[i] += fi;
        torque[i] += ti;
    }
    tally.normal_dissipation += normal_dissipation;
    tally.friction_dissipation += friction_dissipation;
    if ROLLING {
        tally.rolling_dissipation += rolling_dissipation;
    }
    tally.max_overlap_ratio = tally.max_overlap_ratio.max(max_ratio);
}

/// Particle-wall forces, added to `force` and `torque`.
pub(crate) fn wall_pairs(p: &mut Particles, nl: &mut NeighbourList, walls: &[Option<Wall>], mat: &MaterialTable, dt: f64, tally: &mut ForceTally) {
    for (w, wall) in walls.iter().enumerate() {
        let Some(wall) = wall else { continue };
        // One loop per geometry, chosen once per wall (the repose box's walls are all aligned).
        if mat.pw.rolls() {
            with_wall_contact(wall, WallPass::<true> { p, nl, w, wall, law: &mat.pw, dt, tally });
        } else {
            with_wall_contact(wall, WallPass::<false> { p, nl, w, wall, law: &mat.pw, dt, tally });
        }
    }
}

/// One wall's force loop, waiting for the wall's contact function.
struct WallPass<'a, const ROLLING: bool> {
    p: &'a mut Particles,
    nl: &'a mut NeighbourList,
    w: usize,
    wall: &'a Wall,
    law: &'a PairLaw,
    dt: f64,
    tally: &'a mut ForceTally,
}

impl<const ROLLING: bool> WithContact for WallPass<'_, ROLLING> {
    type Output = ();
    fn with(self, contact: impl Fn(Vec3, f64) -> Option<Contact>) {
        isa::run(
            #[inline(always)]
            || wall_kernel::<ROLLING>(self.p, self.nl, self.w, self.wall, self.law, self.dt, self.tally, contact),
        );
    }
}

/// One wall's listed particles through `contact` and the law (and, if `ROLLING`, the rolling
/// resistance, with the springs in `nl.wall_roll`). Like the pair loop: every particle array a
/// distinct slice of one length (one bounds check on `i` serves them all), the wall's entries
/// zipped, and the sums kept in locals that continue the tally's in the same order (the same
/// bits as adding to the tally entry by entry).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn wall_kernel<const ROLLING: bool>(
    p: &mut Particles,
    nl: &mut NeighbourList,
    w: usize,
    wall: &Wall,
    law: &PairLaw,
    dt: f64,
    tally: &mut ForceTally,
    contact: impl Fn(Vec3, f64) -> Option<Contact>,
) {
    let n = p.len();
    let (position, velocity, velocity_predicted, angular_velocity) = (&p.position[..n], &p.velocity[..n], &p.velocity_predicted[..n], &p.angular_velocity[..n]);
    let (radius, inv_radius, mass, inertia) = (&p.radius[..n], &p.inv_radius[..n], &p.mass[..n], &p.inertia[..n]);
    let (force, torque) = (&mut p.force[..n], &mut p.torque[..n]);
    let entries = nl.wall_start[w] as usize..nl.wall_start[w + 1] as usize;
    let particles = &nl.wall_particle[entries.clone()];
    let phys = &nl.wall_phys[entries.clone()];
    let hist = &mut nl.wall_hist[entries.clone()];
    let roll: &mut [Vec3] = if ROLLING { &mut nl.wall_roll[entries] } else { &mut [] };
    let rolling = |kn: f64, i: usize| rolling_resistance::pw_coefficients(law.mu_r, law.eta_r, kn, radius[i], mass[i], inertia[i]);
    let vw = wall.velocity;
    let mut normal_dissipation = tally.normal_dissipation;
    let mut friction_dissipation = tally.friction_dissipation;
    let mut rolling_dissipation = tally.rolling_dissipation;
    let mut wall_work = tally.wall_work;
    let mut max_ratio = tally.max_overlap_ratio;
    for (k, ((&i, phys), state)) in particles.iter().zip(phys).zip(hist.iter_mut()).enumerate() {
        let i = i as usize;
        let ri = radius[i];
        let Some(c) = contact(position[i], ri) else {
            if state.touching {
                friction_dissipation += separate(law.r_k * phys.kn, state);
                if ROLLING {
                    rolling_dissipation += rolling_resistance::separate(rolling(phys.kn, i).kr, &mut roll[k]);
                }
            }
            continue;
        };
        let (nrm, s) = (c.normal, c.overlap);
        let a = nrm * (ri - s);
        let wi = angular_velocity[i];
        let vc = velocity[i] + wi.cross(a) - vw;
        let approach = (velocity_predicted[i] - vw).dot(nrm);
        let out = evaluate(nrm, s, vc, approach, dt, &coefficients(law, *phys), state);
        normal_dissipation += out.normal_dissipation;
        friction_dissipation += out.friction_dissipation;
        wall_work += out.force.dot(vw) * dt;
        max_ratio = max_ratio.max(s * inv_radius[i]);
        if out.onset_impulse != Vec3::ZERO {
            tally.impulses.push((i as u32, out.onset_impulse));
        }
        force[i] += out.force;
        torque[i] += a.cross(out.force);
        if ROLLING {
            // A wall does not rotate: the relative rotation is the particle's own.
            let r = rolling_resistance::evaluate(nrm, wi, out.normal_force, dt, &rolling(phys.kn, i), &mut roll[k]);
            torque[i] += r.torque;
            rolling_dissipation += r.dissipation;
        }
    }
    tally.normal_dissipation = normal_dissipation;
    tally.friction_dissipation = friction_dissipation;
    tally.rolling_dissipation = rolling_dissipation;
    tally.wall_work = wall_work;
    tally.max_overlap_ratio = max_ratio;
}

/// The rolling constants of particle `i` against a wall with normal stiffness `kn`.
#[inline(always)]
fn wall_rolling(law: &PairLaw, kn: f64, p: &Particles, i: usize) -> RollingCoefficients {
    rolling_resistance::pw_coefficients(law.mu_r, law.eta_r, kn, p.radius[i], p.mass[i], p.inertia[i])
}

/// Elastic energy stored in the touching contacts: `K_n s^2 / 2 + |F_s|^2 / (2 K_s)`, and
/// `|M_k|^2 / (2 k_r)` in the rolling springs [J].
pub(crate) fn elastic_energy(p: &Particles, nl: &NeighbourList, walls: &[Option<Wall>], mat: &MaterialTable) -> f64 {
    let mut e = 0.0;
    for i in 0..p.len() {
        for k in nl.row_start[i] as usize..nl.row_start[i + 1] as usize {
            let j = nl.nbr[k] as usize;
            let d = p.position[j] - p.position[i];
            if let Some(c) = sphere_sphere(d, d.norm2(), p.radius[i] + p.radius[j]) {
                let kn = nl.phys[k].kn;
                e += 0.5 * kn * c.overlap * c.overlap;
                if nl.hist[k].touching {
                    e += nl.hist[k].spring.norm2() / (2.0 * mat.pp.r_k * kn);
                    if let Some(&m) = nl.roll.get(k) {
                        let c = rolling_resistance::pp_coefficients(mat.pp.mu_r, mat.pp.eta_r, kn, p.radius[i], p.mass[i], p.inertia[i], p.radius[j], p.mass[j], p.inertia[j]);
                        e += rolling_resistance::stored_energy(c.kr, m);
                    }
                }
            }
        }
    }
    for (w, wall) in walls.iter().enumerate() {
        let Some(wall) = wall else { continue };
        for k in nl.wall_start[w] as usize..nl.wall_start[w + 1] as usize {
            let i = nl.wall_particle[k] as usize;
            if let Some((c, _)) = wall_contact(wall, p.position[i], p.radius[i]) {
                let kn = nl.wall_phys[k].kn;
                e += 0.5 * kn * c.overlap * c.overlap;
                if nl.wall_hist[k].touching {
                    e += nl.wall_hist[k].spring.norm2() / (2.0 * mat.pw.r_k * kn);
                    if let Some(&m) = nl.wall_roll.get(k) {
                        e += rolling_resistance::stored_energy(wall_rolling(&mat.pw, kn, p, i).kr, m);
                    }
                }
            }
        }
    }
    e
}
