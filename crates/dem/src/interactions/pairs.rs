//! Sphere-sphere forces: the pair list's rows through the filter and the law, kernel copies with
//! and without rolling resistance and sleeping.

use super::*;

/// Particle-particle forces (overwrites `force` and `torque`). `dt` is the spring increment's
/// step (0: evaluate without advancing the history).
pub(crate) fn particle_pairs(p: &mut Particles, nl: &mut NeighbourList, mat: &MaterialTable, dt: f64, sleeping: bool, tally: &mut ForceTally) {
    p.force.iter_mut().for_each(|f| *f = Vec3::ZERO);
    p.torque.iter_mut().for_each(|t| *t = Vec3::ZERO);
    if mat.pp.rolls() || sleeping {
        particle_pairs_rolling_or_sleeping(p, nl, mat, dt, sleeping, tally);
    } else {
        isa::run(
            #[inline(always)]
            || particle_pairs_with::<false, false>(p, nl, mat, dt, tally),
        );
    }
}

/// The rolling and the sleeping instances out of line, so that the plain one, inlined above, is
/// laid out as if it were the only loop (inlined side by side, rolling cost 0.56 % more
/// instructions).
#[inline(never)]
fn particle_pairs_rolling_or_sleeping(p: &mut Particles, nl: &mut NeighbourList, mat: &MaterialTable, dt: f64, sleeping: bool, tally: &mut ForceTally) {
    match (mat.pp.rolls(), sleeping) {
        (true, true) => isa::run(
            #[inline(always)]
            || particle_pairs_with::<true, true>(p, nl, mat, dt, tally),
        ),
        (true, false) => isa::run(
            #[inline(always)]
            || particle_pairs_with::<true, false>(p, nl, mat, dt, tally),
        ),
        _ => isa::run(
            #[inline(always)]
            || particle_pairs_with::<false, true>(p, nl, mat, dt, tally),
        ),
    }
}

#[inline(always)]
fn particle_pairs_with<const ROLLING: bool, const SLEEPING: bool>(p: &mut Particles, nl: &mut NeighbourList, mat: &MaterialTable, dt: f64, tally: &mut ForceTally) {
    let (state, force, torque) = PairState::split(p);
    let (row_start, nbr, phys, hist) = (&nl.row_start, &nl.nbr, &nl.phys, &mut nl.hist);
    let roll: &mut [Vec3] = if ROLLING { &mut nl.roll } else { &mut [] };
    pair_kernel::<ROLLING, SLEEPING>(&state, force, torque, row_start, nbr, phys, hist, roll, &mat.pp, dt, tally);
}

/// The rolling constants of the pair `(i, j)` with normal stiffness `kn`.
#[inline(always)]
fn pair_rolling(law: &PairLaw, kn: f64, p: &PairState, i: usize, j: usize) -> RollingCoefficients {
    let c = rolling_resistance::pp_coefficients(law.mu_r, law.eta_r, kn, p.radius[i], p.mass[i], p.inertia[i], p.radius[j], p.mass[j], p.inertia[j]);
    RollingCoefficients { law: law.rolling_law, ..c }
}

/// The pair loop's state, and the row whose force and torque are being summed (added to the
/// particle when the list moves past the row, as a row-by-row loop would: the same additions in
/// the same order).
struct PairLoop<'a, const ROLLING: bool> {
    s: LoopState<'a, ROLLING>,
    row: usize,
    fi: Vec3,
    ti: Vec3,
}

impl<const ROLLING: bool> PairLoop<'_, ROLLING> {
    /// The law for a group of found pairs, then their forces, torques and sums in list order.
    #[inline(always)]
    fn evaluate_group(&mut self, found: &Found, g: usize, count: usize) {
        let p = self.s.p;
        let (ie, je) = (|l: usize| found.body(0, g, l), |l: usize| found.body(1, g, l));
        let d = Vec3s { x: found.lanes(0, g), y: found.lanes(1, g), z: found.lanes(2, g) };
        let (nrm, s) = touching_spheres(d, found.lanes(3, g), found.lanes(4, g));
        let lanes = |f: &dyn Fn(usize) -> f64| Lanes::<WIDTH>(std::array::from_fn(f));
        let (ri, rj) = (lanes(&|l| p.radius[ie(l)]), lanes(&|l| p.radius[je(l)]));
        // Lever arms to the contact point, the middle of the overlap: `a_i = li n`,
        // `a_j = -lj n`, so `w_i x a_i - w_j x a_j = (li w_i + lj w_j) x n` (one cross product).
        let half = Lanes::splat(0.5);
        let (li, lj) = (ri - half * s, rj - half * s);
        let (wi, wj) = (Vec3s::from_fn(|l| p.angular_velocity[ie(l)]), Vec3s::from_fn(|l| p.angular_velocity[je(l)]));
        let vc = Vec3s::from_fn(|l| p.velocity[ie(l)]) - Vec3s::from_fn(|l| p.velocity[je(l)]) + (wi.scale(li) + wj.scale(lj)).cross(nrm);
        let approach = (Vec3s::from_fn(|l| p.velocity_predicted[ie(l)]) - Vec3s::from_fn(|l| p.velocity_predicted[je(l)])).dot(nrm);
        let k = |l: usize| found.entry[g + l];
        let c = law_lanes(self.s.law, |l| self.s.phys[k(l)]);
        let mut st = SpringLanes::from_fn(|l| self.s.hist[k(l)]);
        let out = evaluate_lanes(nrm, s, vc, approach, self.s.dt, &c, &mut st);
        let ratio = s * lanes(&|l| p.inv_radius[ie(l)]).max(lanes(&|l| p.inv_radius[je(l)]));
        // Torques `a_i x F` and `a_j x (-F)`: both along `n x F`.
        let nxf = nrm.cross(out.force);
        let (ti, tj) = (nxf.scale(li), nxf.scale(lj));
        // Contacts are born in few steps: one test per group spares every lane its impulse.
        let born = out.onset.0.iter().any(|&o| o != 0.0);
        for l in 0..count {
            let (k, i, j) = (k(l), ie(l), je(l));
            self.s.hist[k] = st.get(l);
            self.s.sums.normal_dissipation += out.normal_dissipation.0[l];
            self.s.sums.friction_dissipation += out.friction_dissipation.0[l];
            self.s.sums.max_ratio = self.s.sums.max_ratio.max(ratio.0[l]);
            let impulse = nrm.get(l) * out.onset.0[l];
            if born && impulse != Vec3::ZERO {
                self.s.impulses.push((i as u32, impulse));
                self.s.impulses.push((j as u32, -impulse));
            }
            if i != self.row {
                self.end_row();
                self.row = i;
            }
            let f = out.force.get(l);
            self.fi += f;
            self.ti += ti.get(l);
            self.s.force[j] -= f;
            self.s.torque[j] += tj.get(l);
            if ROLLING {
                let c = pair_rolling(self.s.law, self.s.phys[k].kn, p, i, j);
                let r = rolling_resistance::evaluate(nrm.get(l), p.angular_velocity[i] - p.angular_velocity[j], out.normal_force.0[l], self.s.dt, &c, &mut self.s.roll[k]);
                self.ti += r.torque;
                self.s.torque[j] -= r.torque;
                self.s.sums.roll(&r, self.s.dt > 0.0);
            }
        }
    }

    /// Adds the current row's sums to its particle. (Doing it without the branch on a new row,
    /// adding zero while the row goes on, removed 3 % of the mispredicted branches for 2 % more
    /// instructions: not kept.)
    #[inline(always)]
    fn end_row(&mut self) {
        if self.row < self.s.force.len() {
            self.s.force[self.row] += self.fi;
            self.s.torque[self.row] += self.ti;
        }
        (self.fi, self.ti) = (Vec3::ZERO, Vec3::ZERO);
    }

    /// Entry `k` of row `i` no longer touches: the spring's energy is lost.
    #[inline(always)]
    fn separate(&mut self, k: usize, i: usize, j: usize) {
        self.s.lose_spring(k);
        if ROLLING {
            self.s.sums.rolling_dissipation += rolling_resistance::separate(pair_rolling(self.s.law, self.s.phys[k].kn, self.s.p, i, j).kr, &mut self.s.roll[k]);
        }
    }
}

/// The pair loop's filter: from row `i`, entry `k` on, collects the touching pairs into `found`
/// until it holds [`CHUNK`] or an entry whose contact ended is met (returned as `(k, i, j)`, with
/// the cursor left on it); `(i, k)` is left where the scan stopped.
/// Out of line: inlined in the kernel, its cursor and pointers lived on the stack, reloaded in
/// every iteration, because the law's lanes need every register (measured: see
/// docs/performance.md). Scalar code, so its one copy serves both [`isa`] copies of the kernel.
/// With `SLEEPING`, a pair of two sleeping particles is passed over as if it were not listed.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn filter_pairs<const SLEEPING: bool>(
    position: &[Vec3],
    radius: &[f64],
    asleep: &[bool],
    row_start: &[u32],
    nbr: &[u32],
    hist: &[crate::contact_history::TangentialState],
    (i_cursor, k_cursor): (&mut usize, &mut usize),
    found: &mut Found,
) -> Option<(usize, usize, usize)> {
    let n = position.len();
    let radius = &radius[..n];
    let asleep = if SLEEPING { &asleep[..n] } else { asleep };
    let hist = &hist[..nbr.len()];
    let (mut i, mut k) = (*i_cursor, *k_cursor);
    let mut ended = None;
    'filter: while i < n {
        let xi = position[i];
        let ri = radius[i];
        let end = row_start[i + 1] as usize;
        let i_asleep = SLEEPING && asleep[i];
        while k < end {
            let j = nbr[k] as usize;
            if i_asleep && asleep[j] {
                k += 1;
                continue;
            }
            let cut = ri + radius[j];
            let d = position[j] - xi;
            let d2 = d.norm2();
            if d2 > cut * cut {
                if hist[k].touching {
                    ended = Some((k, i, j));
                    break 'filter;
                }
            } else if found.push(k, i, j, [d.x, d.y, d.z, d2, cut]) {
                k += 1;
                break 'filter;
            }
            k += 1;
        }
        i += 1;
    }
    (*i_cursor, *k_cursor) = (i, k);
    ended
}

/// `roll`: the pairs' rolling springs when `ROLLING` (else empty and never touched).
/// Inlined into its caller, where every particle slice is visibly of one length (one bounds
/// check on `j` serves them all); an out-of-line instance loses that and runs ~10 % slower.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pair_kernel<const ROLLING: bool, const SLEEPING: bool>(
    p: &PairState,
    force: &mut [Vec3],
    torque: &mut [Vec3],
    row_start: &[u32],
    nbr: &[u32],
    phys: &[PairPhysics],
    hist: &mut [crate::contact_history::TangentialState],
    roll: &mut [Vec3],
    law: &PairLaw,
    dt: f64,
    tally: &mut ForceTally,
) {
    let n = p.position.len();
    // The pair loop's sums start from zero (the tally's are added at the end), as they always have.
    let s = LoopState { p, force, torque, phys, hist, roll, law, dt, sums: Sums::default(), impulses: &mut tally.impulses };
    let mut lp = PairLoop::<ROLLING> { s, row: usize::MAX, fi: Vec3::ZERO, ti: Vec3::ZERO };
    let found = Found::of(&mut tally.found);
    // The filter runs until it has found CHUNK touching pairs or meets a contact that ended
    // (whose lost energy is summed after the contacts before it); then the law takes them.
    let (mut i, mut k) = (0, row_start.first().map_or(0, |&k| k as usize));
    while i < n {
        let ended = filter_pairs::<SLEEPING>(p.position, p.radius, p.asleep, row_start, nbr, lp.s.hist, (&mut i, &mut k), found);
        found.drain(
            // Inlined, or the law leaves the AVX2 copy (+32 % instructions, measured).
            #[inline(always)]
            |found, g, count| lp.evaluate_group(found, g, count),
        );
        if let Some((k_end, i_end, j_end)) = ended {
            lp.separate(k_end, i_end, j_end);
            k = k_end + 1;
        }
    }
    lp.end_row();
    let sums = lp.s.sums;
    tally.normal_dissipation += sums.normal_dissipation;
    tally.friction_dissipation += sums.friction_dissipation;
    if ROLLING {
        tally.rolling_dissipation += sums.rolling_dissipation;
        tally.rolling_dashpot_dissipation += sums.rolling_dashpot;
        tally.rolling_contacts += sums.rolling_contacts;
        tally.rolling_over_limit += sums.rolling_over_limit;
    }
    tally.max_overlap_ratio = tally.max_overlap_ratio.max(sums.max_ratio);
}
