//! The initial placement: spheres at random non-overlapping positions in a box (random sequential
//! addition), from an explicit seed, so one seed always gives the same placement.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Why a placement could not be made.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementFull {
    pub placed: usize,
    pub attempts: u64,
}

/// `n` centres of spheres of radius `r` inside `[0, hi[0]] x [0, hi[1]] x [0, hi[2]]`, touching
/// neither each other nor the box, in placement order. Overlap is checked on a cell grid of one
/// diameter, so each trial costs a few distance checks whatever `n` is.
pub fn random_sequential(n: usize, r: f64, hi: [f64; 3], seed: u64, max_attempts: u64) -> Result<Vec<[f64; 3]>, PlacementFull> {
    let d = 2.0 * r;
    let span = hi.map(|h| h - d);
    if span.iter().any(|s| *s < 0.0) {
        return Err(PlacementFull { placed: 0, attempts: 0 });
    }
    let cells = span.map(|s| (s / d).floor() as usize + 1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); cells[0] * cells[1] * cells[2]];
    let cell_of = |p: &[f64; 3]| -> [usize; 3] {
        std::array::from_fn(|k| (((p[k] - r) / d) as usize).min(cells[k] - 1))
    };
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut placed: Vec<[f64; 3]> = Vec::with_capacity(n);
    let mut attempts = 0u64;
    while placed.len() < n {
        if attempts == max_attempts {
            return Err(PlacementFull { placed: placed.len(), attempts });
        }
        attempts += 1;
        let p: [f64; 3] = std::array::from_fn(|k| r + rng.random::<f64>() * span[k]);
        let c = cell_of(&p);
        let free = neighbours(c, cells).all(|cell| {
            grid[cell].iter().all(|&j| {
                let q = &placed[j as usize];
                let dist2 = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>();
                dist2 >= d * d
            })
        });
        if free {
            grid[(c[0] * cells[1] + c[1]) * cells[2] + c[2]].push(placed.len() as u32);
            placed.push(p);
        }
    }
    Ok(placed)
}

/// Flat indices of the up-to-27 cells around `c`.
fn neighbours(c: [usize; 3], cells: [usize; 3]) -> impl Iterator<Item = usize> {
    let range = move |k: usize| c[k].saturating_sub(1)..=(c[k] + 1).min(cells[k] - 1);
    range(0).flat_map(move |i| range(1).flat_map(move |j| range(2).map(move |l| (i * cells[1] + j) * cells[2] + l)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_is_non_overlapping_inside_and_seeded() {
        let (r, hi) = (0.005, [0.2, 0.025, 0.3]);
        let a = random_sequential(800, r, hi, 7, 2_000_000).unwrap();
        assert_eq!(a.len(), 800);
        for (i, p) in a.iter().enumerate() {
            for k in 0..3 {
                assert!(p[k] >= r && p[k] <= hi[k] - r, "particle {i} outside the box");
            }
            for q in &a[..i] {
                let d2: f64 = (0..3).map(|k| (p[k] - q[k]).powi(2)).sum();
                assert!(d2 >= 4.0 * r * r, "overlap");
            }
        }
        assert_eq!(a, random_sequential(800, r, hi, 7, 2_000_000).unwrap());
        assert_ne!(a, random_sequential(800, r, hi, 8, 2_000_000).unwrap());
    }

    #[test]
    fn an_overfull_box_is_reported_not_looped() {
        // A cube of side 2d holds at most 8 spheres of diameter d.
        let e = random_sequential(9, 0.5, [2.0, 2.0, 2.0], 1, 100_000).unwrap_err();
        assert!(e.placed <= 8);
        assert_eq!(e.attempts, 100_000);
    }
}
