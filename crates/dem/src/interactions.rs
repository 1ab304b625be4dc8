//! The force stage: every listed pair through its geometry and the contact law, forces and
//! torques accumulated on the particles. Sphere-sphere and sphere-wall share the law.
//!
//! Rolling resistance ([`super::rolling_resistance`]) is a compile-time switch of each kernel
//! (`const ROLLING: bool`), chosen once per evaluation from the contact type's law: a type without
//! it runs the loop that has no rolling code in it at all.
//!
//! Sleeping ([`super::sleep`]) is another such switch (`const SLEEPING: bool`), on only while some
//! particle sleeps: then a pair of two sleeping particles, and a sleeping particle's wall
//! contacts, are skipped (their springs kept as they are), and nothing else changes.

use super::contact_geometry::{Contact, WithContact, sphere_sphere, touching_spheres, wall_contact, with_wall_contact};
use super::contact_law::{LawLanes, SpringLanes, evaluate_lanes, separate};
use super::lanes::{Lanes, Vec3s, WIDTH};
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
    /// The force loops' scratch, kept from step to step (created on first use).
    found: Option<Box<Found>>,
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
    /// Read only while some particle sleeps (then of the particles' length).
    asleep: &'a [bool],
}

impl<'a> PairState<'a> {
    /// The read-only arrays and the force and torque, each a distinct slice of one length:
    /// distinct slices (not fields behind one `&mut`) tell the compiler nothing aliases, and one
    /// bounds check on an index serves every array.
    #[inline(always)]
    fn split(p: &'a mut Particles) -> (PairState<'a>, &'a mut [Vec3], &'a mut [Vec3]) {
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
            asleep: &p.sleep.asleep,
        };
        (state, &mut p.force[..n], &mut p.torque[..n])
    }
}

/// How many touching contacts a force loop's filter collects before the law takes them.
/// Filtering and evaluating in separate runs keeps each loop's values in registers, and the law
/// reads what the filter stored long after the stores (reading it back at once, each group of
/// lanes waited for its four stores to retire).
const CHUNK: usize = 64;

/// The touching contacts a force loop's filter found, in list order, for the law to take
/// [`WIDTH`] at a time: each with its list entry, its two bodies and five numbers of its
/// geometry, stored by field so that a group of lanes is one load per field.
#[derive(Clone, Debug)]
struct Found {
    len: usize,
    entry: [usize; CHUNK],
    body: [[usize; CHUNK]; 2],
    geometry: [[f64; CHUNK]; 5],
}

impl Found {
    /// The tally's, empty.
    fn of(slot: &mut Option<Box<Found>>) -> &mut Found {
        let found = slot.get_or_insert_with(|| Box::new(Found { len: 0, entry: [0; CHUNK], body: [[0; CHUNK]; 2], geometry: [[0.0; CHUNK]; 5] }));
        found.len = 0;
        found
    }
    /// Adds a touching contact; true when full. (Writing every listed entry and advancing by
    /// whether it touches, to spare the filter its branch, was tried: 9 % fewer mispredicted
    /// branches, 8.5 % more instructions, no time gained.)
    #[inline(always)]
    fn push(&mut self, entry: usize, a: usize, b: usize, geometry: [f64; 5]) -> bool {
        let m = self.len;
        self.entry[m] = entry;
        (self.body[0][m], self.body[1][m]) = (a, b);
        for (g, v) in self.geometry.iter_mut().zip(geometry) {
            g[m] = v;
        }
        self.len = m + 1;
        self.len == CHUNK
    }
    /// Hands the found contacts to `group` as groups of lanes `(first, count)`, in order, and
    /// empties the list. The last group's missing lanes repeat the first contact (evaluated on
    /// valid numbers, their results dropped).
    #[inline(always)]
    fn drain(&mut self, mut group: impl FnMut(&Found, usize, usize)) {
        let m = self.len;
        for slot in m..m.next_multiple_of(WIDTH) {
            self.entry[slot] = self.entry[0];
            (self.body[0][slot], self.body[1][slot]) = (self.body[0][0], self.body[1][0]);
            for g in &mut self.geometry {
                g[slot] = g[0];
            }
        }
        for g in (0..m).step_by(WIDTH) {
            group(self, g, WIDTH.min(m - g));
        }
        self.len = 0;
    }
    /// Geometry field `f` of the group starting at `g`.
    #[inline(always)]
    fn lanes(&self, f: usize, g: usize) -> Lanes<WIDTH> {
        Lanes(self.geometry[f][g..g + WIDTH].try_into().expect("a group of lanes"))
    }
    /// Body `b` of lane `l` of the group starting at `g`.
    #[inline(always)]
    fn body(&self, b: usize, g: usize, l: usize) -> usize {
        self.body[b][g + l]
    }
}

/// The sums of a force loop, kept in locals across its batches.
#[derive(Clone, Copy, Default)]
struct Sums {
    normal_dissipation: f64,
    friction_dissipation: f64,
    rolling_dissipation: f64,
    wall_work: f64,
    max_ratio: f64,
}

impl Sums {
    fn of(t: &ForceTally) -> Sums {
        Sums {
            normal_dissipation: t.normal_dissipation,
            friction_dissipation: t.friction_dissipation,
            rolling_dissipation: t.rolling_dissipation,
            wall_work: t.wall_work,
            max_ratio: t.max_overlap_ratio,
        }
    }
    fn store(self, t: &mut ForceTally) {
        t.normal_dissipation = self.normal_dissipation;
        t.friction_dissipation = self.friction_dissipation;
        t.rolling_dissipation = self.rolling_dissipation;
        t.wall_work = self.wall_work;
        t.max_overlap_ratio = self.max_ratio;
    }
}

/// What the pair and the wall loops share: the particle arrays, the list's physics, springs and
/// rolling springs, the law, and the sums.
struct LoopState<'a, const ROLLING: bool> {
    p: &'a PairState<'a>,
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
    phys: &'a [PairPhysics],
    hist: &'a mut [super::contact_history::TangentialState],
    /// The entries' rolling springs when `ROLLING` (else empty and never touched).
    roll: &'a mut [Vec3],
    law: &'a PairLaw,
    dt: f64,
    sums: Sums,
    impulses: &'a mut Vec<(u32, Vec3)>,
}

impl<const ROLLING: bool> LoopState<'_, ROLLING> {
    /// Entry `k` no longer touches: its tangential spring's energy is lost.
    #[inline(always)]
    fn lose_spring(&mut self, k: usize) {
        self.sums.friction_dissipation += separate(self.law.r_k * self.phys[k].kn, &mut self.hist[k]);
    }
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
                self.s.sums.rolling_dissipation += r.dissipation;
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

/// The law's constants for lane `l`'s pair physics.
#[inline(always)]
fn law_lanes(law: &PairLaw, phys: impl Fn(usize) -> PairPhysics) -> LawLanes<WIDTH> {
    let kn = Lanes(std::array::from_fn(|l| phys(l).kn));
    LawLanes { kn, cn: Lanes(std::array::from_fn(|l| phys(l).cn)), ks: Lanes::splat(law.r_k) * kn, mu_s: Lanes::splat(law.mu_s), mu_d: Lanes::splat(law.mu_d) }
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
    hist: &[super::contact_history::TangentialState],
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
    hist: &mut [super::contact_history::TangentialState],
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
    }
    tally.max_overlap_ratio = tally.max_overlap_ratio.max(sums.max_ratio);
}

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
                self.s.sums.rolling_dissipation += r.dissipation;
            }
        }
    }

    #[inline(always)]
    fn rolling(&self, kn: f64, i: usize) -> RollingCoefficients {
        rolling_resistance::pw_coefficients(self.s.law.mu_r, self.s.law.eta_r, kn, self.s.p.radius[i], self.s.p.mass[i], self.s.p.inertia[i])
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
