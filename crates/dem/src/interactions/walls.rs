//! Sphere-wall forces: each wall's listed particles through the same filter-then-law batching as
//! the pairs, with the wall's velocity in the sliding and the work it does.

use super::*;

/// Particle-wall forces, added to `force` and `torque`.
pub(crate) fn wall_pairs(p: &mut Particles, nl: &mut NeighbourList, walls: &[Option<Wall>], mat: &MaterialTable, dt: f64, sleeping: bool, tally: &mut ForceTally) {
    for (w, wall) in walls.iter().enumerate() {
        let Some(wall) = wall else { continue };
        // One loop per geometry, chosen once per wall (the repose box's walls are all aligned).
        match (mat.pw.rolls(), sleeping) {
            (true, true) => with_wall_contact(wall, WallPass::<true, true> { p, nl, w, wall, law: &mat.pw, dt, tally }),
            (true, false) => with_wall_contact(wall, WallPass::<true, false> { p, nl, w, wall, law: &mat.pw, dt, tally }),
            (false, true) => with_wall_contact(wall, WallPass::<false, true> { p, nl, w, wall, law: &mat.pw, dt, tally }),
            (false, false) => with_wall_contact(wall, WallPass::<false, false> { p, nl, w, wall, law: &mat.pw, dt, tally }),
        }
    }
}

/// One wall's force loop, waiting for the wall's contact function.
struct WallPass<'a, const ROLLING: bool, const SLEEPING: bool> {
    p: &'a mut Particles,
    nl: &'a mut NeighbourList,
    w: usize,
    wall: &'a Wall,
    law: &'a PairLaw,
    dt: f64,
    tally: &'a mut ForceTally,
}

impl<const ROLLING: bool, const SLEEPING: bool> WithContact for WallPass<'_, ROLLING, SLEEPING> {
    type Output = ();
    fn with(self, contact: impl Fn(Vec3, f64) -> Option<Contact>) {
        isa::run(
            #[inline(always)]
            || wall_kernel::<ROLLING, SLEEPING>(self.p, self.nl, self.w, self.wall, self.law, self.dt, self.tally, contact),
        );
    }
}

/// One wall's loop state (as [`PairLoop`], without rows: every entry acts on one particle).
struct WallLoop<'a, const ROLLING: bool> {
    s: LoopState<'a, ROLLING>,
    /// The wall's velocity.
    vw: Vec3,
}

impl<const ROLLING: bool> WallLoop<'_, ROLLING> {
    /// The law for a group of found contacts, then their forces, torques and sums in list order.
    #[inline(always)]
    fn evaluate_group(&mut self, found: &Found, g: usize, count: usize) {
        let p = self.s.p;
        let ie = |l: usize| found.body(0, g, l);
        let nrm = Vec3s { x: found.lanes(0, g), y: found.lanes(1, g), z: found.lanes(2, g) };
        let s = found.lanes(3, g);
        let a = nrm.scale(Lanes(std::array::from_fn(|l| p.radius[ie(l)])) - s);
        let vw = Vec3s::splat(self.vw);
        let vc = Vec3s::from_fn(|l| p.velocity[ie(l)]) + Vec3s::from_fn(|l| p.angular_velocity[ie(l)]).cross(a) - vw;
        let approach = (Vec3s::from_fn(|l| p.velocity_predicted[ie(l)]) - vw).dot(nrm);
        let k = |l: usize| found.entry[g + l];
        let c = law_lanes(self.s.law, |l| self.s.phys[k(l)]);
        let mut st = SpringLanes::from_fn(|l| self.s.hist[k(l)]);
        let out = evaluate_lanes(nrm, s, vc, approach, self.s.dt, &c, &mut st);
        let work = out.force.dot(vw) * Lanes::splat(self.s.dt);
        let ratio = s * Lanes(std::array::from_fn(|l| p.inv_radius[ie(l)]));
        let torque = a.cross(out.force);
        // Contacts are born in few steps: one test per group spares every lane its impulse.
        let born = out.onset.0.iter().any(|&o| o != 0.0);
        for l in 0..count {
            let (k, i) = (k(l), ie(l));
            self.s.hist[k] = st.get(l);
            self.s.sums.normal_dissipation += out.normal_dissipation.0[l];
            self.s.sums.friction_dissipation += out.friction_dissipation.0[l];
            self.s.sums.wall_work += work.0[l];
            self.s.sums.max_ratio = self.s.sums.max_ratio.max(ratio.0[l]);
            let impulse = nrm.get(l) * out.onset.0[l];
            if born && impulse != Vec3::ZERO {
                self.s.impulses.push((i as u32, impulse));
            }
            self.s.force[i] += out.force.get(l);
            self.s.torque[i] += torque.get(l);
            if ROLLING {
                // A wall does not rotate: the relative rotation is the particle's own.
                let c = self.rolling(self.s.phys[k].kn, i);
                let r = rolling_resistance::evaluate(nrm.get(l), p.angular_velocity[i], out.normal_force.0[l], self.s.dt, &c, &mut self.s.roll[k]);
                self.s.torque[i] += r.torque;
                self.s.sums.roll(&r, self.s.dt > 0.0);
            }
        }
    }

    #[inline(always)]
    fn rolling(&self, kn: f64, i: usize) -> RollingCoefficients {
        let c = rolling_resistance::pw_coefficients(self.s.law.mu_r, self.s.law.eta_r, kn, self.s.p.radius[i], self.s.p.mass[i], self.s.p.inertia[i]);
        RollingCoefficients { law: self.s.law.rolling_law, ..c }
    }

    /// Entry `k` (particle `i`) no longer touches: the spring's energy is lost.
    #[inline(always)]
    fn separate(&mut self, k: usize, i: usize) {
        self.s.lose_spring(k);
        if ROLLING {
            self.s.sums.rolling_dissipation += rolling_resistance::separate(self.rolling(self.s.phys[k].kn, i).kr, &mut self.s.roll[k]);
        }
    }
}

/// One wall's listed particles through `contact` and the law (and, if `ROLLING`, the rolling
/// resistance, with the springs in `nl.wall_roll`). Like the pair loop: every particle array a
/// distinct slice of one length, and the sums kept in locals that continue the tally's in the
/// same order (the same bits as adding to the tally entry by entry).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn wall_kernel<const ROLLING: bool, const SLEEPING: bool>(
    p: &mut Particles,
    nl: &mut NeighbourList,
    w: usize,
    wall: &Wall,
    law: &PairLaw,
    dt: f64,
    tally: &mut ForceTally,
    contact: impl Fn(Vec3, f64) -> Option<Contact>,
) {
    let (state, force, torque) = PairState::split(p);
    let entries = nl.wall_start[w] as usize..nl.wall_start[w + 1] as usize;
    let particles = &nl.wall_particle[entries.clone()];
    let phys = &nl.wall_phys[entries.clone()];
    let hist = &mut nl.wall_hist[entries.clone()];
    let roll: &mut [Vec3] = if ROLLING { &mut nl.wall_roll[entries] } else { &mut [] };
    let sums = Sums::of(tally);
    let mut lp = WallLoop::<ROLLING> { s: LoopState { p: &state, force, torque, phys, hist, roll, law, dt, sums, impulses: &mut tally.impulses }, vw: wall.velocity };
    let found = Found::of(&mut tally.found);
    let asleep = if SLEEPING { &state.asleep[..state.position.len()] } else { state.asleep };
    let mut k = 0;
    while k < particles.len() {
        // As in the pair loop: filter until CHUNK are found or a contact ended, then the law.
        // (Out of line, as the pair filter is, it measured 4 % slower: docs/performance.md.)
        let mut ended = None;
        while k < particles.len() {
            let i = particles[k] as usize;
            // Only fixed walls have sleeping particles near them.
            if SLEEPING && asleep[i] {
                k += 1;
                continue;
            }
            let Some(c) = contact(state.position[i], state.radius[i]) else {
                if lp.s.hist[k].touching {
                    ended = Some((k, i));
                    break;
                }
                k += 1;
                continue;
            };
            k += 1;
            if found.push(k - 1, i, i, [c.normal.x, c.normal.y, c.normal.z, c.overlap, 0.0]) {
                break;
            }
        }
        found.drain(
            #[inline(always)]
            |found, g, count| lp.evaluate_group(found, g, count),
        );
        if let Some((k_end, i)) = ended {
            lp.separate(k_end, i);
            k = k_end + 1;
        }
    }
    let sums = lp.s.sums;
    sums.store(tally);
}

/// The rolling constants of particle `i` against a wall with normal stiffness `kn`.
#[inline(always)]
pub(super) fn wall_rolling(law: &PairLaw, kn: f64, p: &Particles, i: usize) -> RollingCoefficients {
    let c = rolling_resistance::pw_coefficients(law.mu_r, law.eta_r, kn, p.radius[i], p.mass[i], p.inertia[i]);
    RollingCoefficients { law: law.rolling_law, ..c }
}
