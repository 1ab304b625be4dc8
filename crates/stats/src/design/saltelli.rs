//! The Saltelli design for Sobol indices (Saltelli 2002; Saltelli et al. 2010).
//!
//! From a `2d`-dimensional scrambled Sobol sequence of `N` points, `A` takes the first `d`
//! coordinates and `B` the last `d`; `AB_i` is `A` with column `i` taken from `B`. Every row is
//! labelled with its block and its sample index `j`, so an analysis can align `f(A)_j`, `f(B)_j`
//! and `f(AB_i)_j` and drop whole samples, never single rows.

use super::{Points, bad_design, sobol::Sobol};
use uq_base::InputError;

/// Which matrix of the Saltelli design a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Block {
    /// The base matrix `A`.
    A,
    /// The base matrix `B`.
    B,
    /// `A` with column `i` (0-based input position in the design) from `B`.
    AB(usize),
}

impl Block {
    /// The label a plan stores: `A`, `B`, `AB0`, `AB1`, ...
    pub fn label(&self) -> String {
        match self {
            Block::A => "A".into(),
            Block::B => "B".into(),
            Block::AB(i) => format!("AB{i}"),
        }
    }

    /// The inverse of [`Block::label`].
    pub fn parse(s: &str) -> Option<Block> {
        match s {
            "A" => Some(Block::A),
            "B" => Some(Block::B),
            _ => s.strip_prefix("AB").and_then(|i| i.parse().ok()).map(Block::AB),
        }
    }
}

/// A row's place in the Saltelli design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SaltelliLabel {
    /// The matrix the row belongs to.
    pub block: Block,
    /// The sample index `j` in `0..N`, shared by `A_j`, `B_j` and every `AB_i,j`.
    pub sample: usize,
}

/// A Saltelli design: `(d + 2) N` points of dimension `d` with their labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Saltelli {
    /// The base sample size `N`.
    pub n: usize,
    /// Rows grouped by sample: `A_j, B_j, AB_0,j, ..., AB_{d-1},j` for `j = 0..N`, so a partly
    /// finished study holds whole samples.
    pub points: Points,
    /// One label per row of `points`.
    pub labels: Vec<SaltelliLabel>,
}

/// The Saltelli design with base size `n` (a power of two, so `A` and `B` come from a balanced
/// Sobol block) for `d` inputs, scrambled from `seed`.
pub fn saltelli(n: usize, d: usize, seed: u64) -> Result<Saltelli, InputError> {
    if !n.is_power_of_two() {
        let below = if n > 1 { 1usize << (usize::BITS - 1 - n.leading_zeros()) } else { 1 };
        return Err(bad_design(
            "design.n",
            format!(
                "{n} is not a power of two (a Saltelli design needs N = 2^m, e.g. {below} or {})",
                below * 2
            ),
        ));
    }
    if d == 0 {
        return Err(bad_design("design", "a Saltelli design needs at least one random input".into()));
    }
    let base = Sobol::scrambled(2 * d, seed).map_err(|e| {
        bad_design("design", format!("{} (a Saltelli design uses 2 x {d} dimensions)", e.message))
    })?;
    let base = base.points(n);
    let mut data = Vec::with_capacity((d + 2) * n * d);
    let mut labels = Vec::with_capacity((d + 2) * n);
    for (j, row) in base.rows().enumerate() {
        let (a, b) = row.split_at(d);
        data.extend_from_slice(a);
        labels.push(SaltelliLabel { block: Block::A, sample: j });
        data.extend_from_slice(b);
        labels.push(SaltelliLabel { block: Block::B, sample: j });
        for i in 0..d {
            data.extend_from_slice(a);
            data[labels.len() * d + i] = b[i];
            labels.push(SaltelliLabel { block: Block::AB(i), sample: j });
        }
    }
    Ok(Saltelli { n, points: Points::new(d, data), labels })
}
