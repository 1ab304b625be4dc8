//! Neighbour search: a cell grid builds a Verlet list with a skin; the list is rebuilt only when
//! some particle (or a moving wall) has moved more than half the skin since the last build, so
//! every pair that can touch before then is already listed.
//!
//! - Half list: each particle pair once, in the row of its lower slot (`i < j`), stored as CSR
//!   rows with the pair's physics and tangential history beside each entry.
//! - At each rebuild particles are re-sorted by grid cell (neighbours in memory are neighbours in
//!   space); the history of touching contacts is carried through the permutation, as it is
//!   through particle removal (the same code path, with the removed slots dropped).
//! - Walls keep their own list: per wall, the particles within `r + skin` of it, built at the same
//!   rebuilds, so each wall is tested only against particles near it.
//! - Rolling resistance's springs (one torque per entry) live in arrays of their own beside the
//!   pairs, allocated only for a contact type that resists rolling, and are carried like the
//!   tangential history.

use super::contact_history::{REMOVED, SavedPair, SavedWallPair, TangentialState};
use super::material::{MaterialTable, PairPhysics};
use super::particles::Particles;
use super::vec3::Vec3;
use super::walls::Wall;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NeighbourList {
    pub(crate) skin: f64,
    /// Row `i` is `row_start[i]..row_start[i + 1]`.
    pub(crate) row_start: Vec<u32>,
    pub(crate) nbr: Vec<u32>,
    pub(crate) phys: Vec<PairPhysics>,
    pub(crate) hist: Vec<TangentialState>,
    /// Wall slot `w`'s particles are `wall_particle[wall_start[w]..wall_start[w + 1]]`, ascending.
    pub(crate) wall_start: Vec<u32>,
    pub(crate) wall_particle: Vec<u32>,
    pub(crate) wall_phys: Vec<PairPhysics>,
    pub(crate) wall_hist: Vec<TangentialState>,
    /// Positions of particles and wall centres at the last build.
    pub(crate) reference: Vec<Vec3>,
    pub(crate) wall_reference: Vec<Vec3>,
    /// Rolling springs (torque on the first body) beside `nbr` and `wall_particle`; empty for a
    /// contact type without rolling resistance.
    #[serde(default)]
    pub(crate) roll: Vec<Vec3>,
    #[serde(default)]
    pub(crate) wall_roll: Vec<Vec3>,
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        NeighbourList { skin, ..Default::default() }
    }

    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Number of listed particle pairs (within contact distance + skin at the last build).
    pub fn pair_count(&self) -> usize {
        self.nbr.len()
    }

    /// Number of listed particle-wall pairs.
    pub fn wall_pair_count(&self) -> usize {
        self.wall_particle.len()
    }

    /// The listed particle pairs `(i, j)`, `i < j`, as slots.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.row_start.len().saturating_sub(1)).flat_map(move |i| {
            (self.row_start[i]..self.row_start[i + 1]).map(move |k| (i, self.nbr[k as usize] as usize))
        })
    }

    /// The listed particle pairs with their tangential state.
    pub fn pair_states(&self) -> impl Iterator<Item = (usize, usize, &TangentialState)> + '_ {
        self.pairs().zip(&self.hist).map(|((i, j), h)| (i, j, h))
    }

    /// The listed particle-wall pairs `(wall slot, particle slot)`.
    pub fn wall_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.wall_start.len().saturating_sub(1)).flat_map(move |w| {
            (self.wall_start[w]..self.wall_start[w + 1]).map(move |k| (w, self.wall_particle[k as usize] as usize))
        })
    }

    /// Has any moving wall moved more than half the skin since the last build?
    pub(crate) fn walls_moved(&self, walls: &[Option<Wall>]) -> bool {
        let limit = 0.25 * self.skin * self.skin;
        walls.iter().zip(&self.wall_reference).any(|(w, r)| w.as_ref().is_some_and(|w| (w.centre - *r).norm2() > limit))
    }

    /// Touching contacts, by current slots, and (for a type that has them) their rolling springs,
    /// in the same order.
    fn save(&self) -> Saved {
        let mut saved = Saved::default();
        for i in 0..self.row_start.len().saturating_sub(1) {
            for k in self.row_start[i] as usize..self.row_start[i + 1] as usize {
                if self.hist[k].touching {
                    saved.pairs.push(SavedPair { i: i as u32, j: self.nbr[k], state: self.hist[k] });
                    if let Some(r) = self.roll.get(k) {
                        saved.roll.push(*r);
                    }
                }
            }
        }
        for w in 0..self.wall_start.len().saturating_sub(1) {
            for k in self.wall_start[w] as usize..self.wall_start[w + 1] as usize {
                if self.wall_hist[k].touching {
                    saved.walls.push(SavedWallPair { wall: w as u32, particle: self.wall_particle[k], state: self.wall_hist[k] });
                    if let Some(r) = self.wall_roll.get(k) {
                        saved.wall_roll.push(*r);
                    }
                }
            }
        }
        saved
    }

    /// Rebuilds both lists, re-sorting the particles by cell and dropping those with
    /// `keep[i] == false`. History of touching contacts between kept bodies is carried over.
    pub(crate) fn rebuild(&mut self, p: &mut Particles, walls: &[Option<Wall>], mat: &MaterialTable, keep: Option<&[bool]>) {
        let saved = self.save();
        let old_len = p.len();
        let kept: Vec<u32> = (0..old_len as u32).filter(|&i| keep.is_none_or(|k| k[i as usize])).collect();

        let grid = Grid::new(&kept, p, self.skin);
        // Counting sort by cell (stable: ties keep their order, so the result is deterministic).
        let keys: Vec<u32> = kept.iter().map(|&i| grid.key(p.position[i as usize])).collect();
        let mut cell_start = vec![0u32; grid.cells + 1];
        for &k in &keys {
            cell_start[k as usize + 1] += 1;
        }
        for c in 0..grid.cells {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut order = vec![0u32; kept.len()];
        for (n, &k) in keys.iter().enumerate() {
            order[fill[k as usize] as usize] = kept[n];
            fill[k as usize] += 1;
        }
        p.reorder(&order);
        let mut old_to_new = vec![REMOVED; old_len];
        for (new, &old) in order.iter().enumerate() {
            old_to_new[old as usize] = new as u32;
        }

        self.build_pairs(p, mat, &grid, &cell_start);
        self.build_walls(p, walls, mat);

        // A rolling spring is kept only where both the old and the new list have rolling arrays
        // (a change of parameters that turns rolling resistance on starts every spring at zero).
        let carry_roll = !saved.roll.is_empty() && !self.roll.is_empty();
        for (n, s) in saved.pairs.iter().enumerate() {
            if let Some((i, j, state)) = s.remap(&old_to_new) {
                let row = self.row_start[i as usize] as usize..self.row_start[i as usize + 1] as usize;
                if let Some(k) = row.clone().find(|&k| self.nbr[k] == j) {
                    self.hist[k] = state;
                    if carry_roll {
                        // The torque acts on the first body: a pair whose order flipped negates it.
                        let flipped = old_to_new[s.i as usize] > old_to_new[s.j as usize];
                        self.roll[k] = if flipped { -saved.roll[n] } else { saved.roll[n] };
                    }
                }
            }
        }
        let carry_wall_roll = !saved.wall_roll.is_empty() && !self.wall_roll.is_empty();
        for (n, s) in saved.walls.iter().enumerate() {
            let i = old_to_new[s.particle as usize];
            let w = s.wall as usize;
            if i == REMOVED || w + 1 >= self.wall_start.len() {
                continue;
            }
            let range = self.wall_start[w] as usize..self.wall_start[w + 1] as usize;
            if let Ok(k) = self.wall_particle[range.clone()].binary_search(&i) {
                self.wall_hist[range.start + k] = s.state;
                if carry_wall_roll {
                    self.wall_roll[range.start + k] = saved.wall_roll[n];
                }
            }
        }

        self.reference.clear();
        self.reference.extend_from_slice(&p.position);
        self.wall_reference = walls.iter().map(|w| w.as_ref().map_or(Vec3::ZERO, |w| w.centre)).collect();
    }

    fn build_pairs(&mut self, p: &Particles, mat: &MaterialTable, grid: &Grid, cell_start: &[u32]) {
        let n = p.len();
        self.row_start.clear();
        self.nbr.clear();
        self.phys.clear();
        self.row_start.push(0);
        let skin = self.skin;
        for i in 0..n {
            let xi = p.position[i];
            let ri = p.radius[i];
            let (cx, cy, cz) = grid.coords(xi);
            let own = grid.index(cx, cy, cz);
            for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let (x, y, z) = (cx as i64 + dx, cy as i64 + dy, cz as i64 + dz);
                        if x < 0 || y < 0 || z < 0 || x >= grid.n[0] as i64 || y >= grid.n[1] as i64 || z >= grid.n[2] as i64 {
                            continue;
                        }
                        let c = grid.index(x as usize, y as usize, z as usize);
                        // Cells before ours hold only lower slots: those pairs live in their rows.
                        if c < own {
                            continue;
                        }
                        let first = if c == own { i + 1 } else { cell_start[c] as usize };
                        for j in first..cell_start[c + 1] as usize {
                            let cut = ri + p.radius[j] + skin;
                            if (p.position[j] - xi).norm2() < cut * cut {
                                self.nbr.push(j as u32);
                                self.phys.push(mat.pp_physics(ri, p.mass[i], p.radius[j], p.mass[j]));
                            }
                        }
                    }
                }
            }
            self.row_start.push(self.nbr.len() as u32);
        }
        self.hist.clear();
        self.hist.resize(self.nbr.len(), TangentialState::default());
        rolling_springs(&mut self.roll, mat.pp.rolls(), self.nbr.len());
    }

    fn build_walls(&mut self, p: &Particles, walls: &[Option<Wall>], mat: &MaterialTable) {
        self.wall_start.clear();
        self.wall_particle.clear();
        self.wall_phys.clear();
        self.wall_start.push(0);
        for w in walls {
            if let Some(w) = w {
                for i in 0..p.len() {
                    if w.distance(p.position[i]) < p.radius[i] + self.skin {
                        self.wall_particle.push(i as u32);
                        self.wall_phys.push(mat.pw_physics(p.radius[i], p.mass[i]));
                    }
                }
            }
            self.wall_start.push(self.wall_particle.len() as u32);
        }
        self.wall_hist.clear();
        self.wall_hist.resize(self.wall_particle.len(), TangentialState::default());
        rolling_springs(&mut self.wall_roll, mat.pw.rolls(), self.wall_particle.len());
    }

    /// Heap bytes held (capacity) by the list itself: rows, neighbour indices, pair physics,
    /// wall lists and reference positions (the contact history apart: [`Self::history_bytes`]).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        4 * (self.row_start.capacity() + self.nbr.capacity() + self.wall_start.capacity() + self.wall_particle.capacity())
            + size_of::<PairPhysics>() * (self.phys.capacity() + self.wall_phys.capacity())
            + size_of::<Vec3>() * (self.reference.capacity() + self.wall_reference.capacity())
    }

    /// Heap bytes held (capacity) by the contact history stored beside the pair entries: the
    /// tangential springs, and the rolling springs of a type that has them.
    pub fn history_bytes(&self) -> usize {
        std::mem::size_of::<TangentialState>() * (self.hist.capacity() + self.wall_hist.capacity())
            + std::mem::size_of::<Vec3>() * (self.roll.capacity() + self.wall_roll.capacity())
    }
}

/// The contacts saved across a rebuild.
#[derive(Default)]
struct Saved {
    pairs: Vec<SavedPair>,
    walls: Vec<SavedWallPair>,
    /// Rolling springs of `pairs` / `walls`, in their order (empty for a type without them).
    roll: Vec<Vec3>,
    wall_roll: Vec<Vec3>,
}

/// Zeroed rolling springs for `len` entries if the type resists rolling, else no array at all.
fn rolling_springs(springs: &mut Vec<Vec3>, on: bool, len: usize) {
    if on {
        springs.clear();
        springs.resize(len, Vec3::ZERO);
    } else if springs.capacity() > 0 {
        *springs = Vec::new();
    }
}

/// The cell grid over the particles' bounding box; cells at least one pair cutoff wide.
struct Grid {
    lo: Vec3,
    inv_h: f64,
    n: [usize; 3],
    cells: usize,
}

impl Grid {
    fn new(kept: &[u32], p: &Particles, skin: f64) -> Grid {
        let mut lo = Vec3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        let mut r_max = 0.0f64;
        for &i in kept {
            let x = p.position[i as usize];
            lo = Vec3::new(lo.x.min(x.x), lo.y.min(x.y), lo.z.min(x.z));
            hi = Vec3::new(hi.x.max(x.x), hi.y.max(x.y), hi.z.max(x.z));
            r_max = r_max.max(p.radius[i as usize]);
        }
        if kept.is_empty() {
            lo = Vec3::ZERO;
            hi = Vec3::ZERO;
        }
        let mut h = (2.0 * r_max + skin).max(1e-300);
        // A stray particle far away must not make the grid huge: widen cells to keep
        // the cell count near the particle count.
        let limit = 4 * kept.len() + 64;
        let dims = |h: f64| -> [usize; 3] {
            let e = hi - lo;
            [(e.x / h) as usize + 1, (e.y / h) as usize + 1, (e.z / h) as usize + 1]
        };
        let mut n = dims(h);
        while n[0].saturating_mul(n[1]).saturating_mul(n[2]) > limit {
            h *= 1.26;
            n = dims(h);
        }
        Grid { lo, inv_h: 1.0 / h, n, cells: n[0] * n[1] * n[2] }
    }

    #[inline]
    fn coords(&self, x: Vec3) -> (usize, usize, usize) {
        let c = |v: f64, lo: f64, n: usize| (((v - lo) * self.inv_h).max(0.0) as usize).min(n - 1);
        (c(x.x, self.lo.x, self.n[0]), c(x.y, self.lo.y, self.n[1]), c(x.z, self.lo.z, self.n[2]))
    }

    #[inline]
    fn index(&self, x: usize, y: usize, z: usize) -> usize {
        (z * self.n[1] + y) * self.n[0] + x
    }

    fn key(&self, x: Vec3) -> u32 {
        let (a, b, c) = self.coords(x);
        self.index(a, b, c) as u32
    }
}
