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

mod pairs;
mod walls;

pub(crate) use pairs::particle_pairs;
pub(crate) use walls::wall_pairs;
use walls::wall_rolling;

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
    /// The rolling dashpots' part of `rolling_dissipation`.
    pub rolling_dashpot_dissipation: f64,
    /// Touching contacts that resist rolling, evaluated with a step ...
    pub rolling_contacts: u64,
    /// ... and those of them whose torque exceeded the limit.
    pub rolling_over_limit: u64,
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
        self.rolling_dashpot_dissipation = 0.0;
        self.rolling_contacts = 0;
        self.rolling_over_limit = 0;
        self.wall_work = 0.0;
        self.max_overlap_ratio = 0.0;
    }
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
    rolling_dashpot: f64,
    rolling_contacts: u64,
    rolling_over_limit: u64,
    wall_work: f64,
    max_ratio: f64,
}

impl Sums {
    /// Books one rolling evaluation of a touching contact.
    #[inline(always)]
    fn roll(&mut self, r: &rolling_resistance::RollingOutput, stepped: bool) {
        self.rolling_dissipation += r.dissipation;
        self.rolling_dashpot += r.dashpot_dissipation;
        self.rolling_contacts += stepped as u64;
        self.rolling_over_limit += r.over_limit as u64;
    }

    fn of(t: &ForceTally) -> Sums {
        Sums {
            normal_dissipation: t.normal_dissipation,
            friction_dissipation: t.friction_dissipation,
            rolling_dissipation: t.rolling_dissipation,
            rolling_dashpot: t.rolling_dashpot_dissipation,
            rolling_contacts: t.rolling_contacts,
            rolling_over_limit: t.rolling_over_limit,
            wall_work: t.wall_work,
            max_ratio: t.max_overlap_ratio,
        }
    }
    fn store(self, t: &mut ForceTally) {
        t.normal_dissipation = self.normal_dissipation;
        t.friction_dissipation = self.friction_dissipation;
        t.rolling_dissipation = self.rolling_dissipation;
        t.rolling_dashpot_dissipation = self.rolling_dashpot;
        t.rolling_contacts = self.rolling_contacts;
        t.rolling_over_limit = self.rolling_over_limit;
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
    hist: &'a mut [crate::contact_history::TangentialState],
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

/// The law's constants for lane `l`'s pair physics.
#[inline(always)]
fn law_lanes(law: &PairLaw, phys: impl Fn(usize) -> PairPhysics) -> LawLanes<WIDTH> {
    let kn = Lanes(std::array::from_fn(|l| phys(l).kn));
    LawLanes { kn, cn: Lanes(std::array::from_fn(|l| phys(l).cn)), ks: Lanes::splat(law.r_k) * kn, mu_s: Lanes::splat(law.mu_s), mu_d: Lanes::splat(law.mu_d) }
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
