//! A full-factorial grid, for numerical sweeps (time step, stiffness factor, ...).

use super::{Points, bad_design};
use uq_base::InputError;

/// Every combination of level indices, row-major with the last factor varying fastest:
/// `levels = [2, 3]` gives `(0,0) (0,1) (0,2) (1,0) (1,1) (1,2)`. A study that lists explicit
/// values for a factor indexes them with these.
pub fn grid_levels(levels: &[usize]) -> Result<Vec<Vec<usize>>, InputError> {
    if let Some(i) = levels.iter().position(|&l| l == 0) {
        return Err(bad_design(
            &format!("design.levels[{i}]"),
            "0 is outside the allowed range [1, inf)".into(),
        ));
    }
    let n: usize = levels.iter().product();
    Ok((0..n)
        .map(|mut k| {
            let mut idx = vec![0; levels.len()];
            for (slot, &l) in idx.iter_mut().zip(levels).rev() {
                *slot = k % l;
                k /= l;
            }
            idx
        })
        .collect())
}

/// The grid as points in `(0, 1)^d`: level `i` of `L` sits at the cell midpoint `(i + 1/2) / L`,
/// so through a uniform distribution the levels are the midpoints of `L` equal cells.
pub fn grid(levels: &[usize]) -> Result<Points, InputError> {
    let data = grid_levels(levels)?
        .into_iter()
        .flat_map(|idx| {
            idx.into_iter().zip(levels).map(|(i, &l)| (i as f64 + 0.5) / l as f64).collect::<Vec<_>>()
        })
        .collect();
    Ok(Points::new(levels.len(), data))
}
