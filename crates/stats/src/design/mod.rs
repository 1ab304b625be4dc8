//! Designs: point sets in the open unit cube `(0, 1)^d`, deterministic from a seed.
//!
//! A design knows nothing of inputs: the planner maps coordinate `j` of a point through input
//! `j`'s [`crate::Distribution::quantile`]. Points never touch 0 or 1, so unbounded inverse
//! CDFs stay finite. Rows are in run order.

mod grid;
pub mod joe_kuo;
mod latin_hypercube;
mod monte_carlo;
mod replicates;
mod saltelli;
mod sobol;

pub use grid::{grid, grid_levels};
pub use latin_hypercube::latin_hypercube;
pub use monte_carlo::monte_carlo;
pub use replicates::{Replicate, Sharing, replicate};
pub use saltelli::{Block, Saltelli, SaltelliLabel, saltelli};
pub use sobol::{MAX_SOBOL_DIM, Sobol, sobol};

/// `n` points of dimension `d`, stored row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Points {
    dim: usize,
    data: Vec<f64>,
}

impl Points {
    /// Wraps row-major `data`; its length must be a multiple of `dim`.
    pub fn new(dim: usize, data: Vec<f64>) -> Self {
        assert!(dim == 0 && data.is_empty() || dim > 0 && data.len().is_multiple_of(dim), "ragged points");
        Points { dim, data }
    }
    /// The number of points.
    pub fn n(&self) -> usize {
        self.data.len().checked_div(self.dim).unwrap_or(0)
    }
    /// The dimension of each point.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Point `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }
    /// All points in order.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &[f64]> {
        self.data.chunks_exact(self.dim.max(1))
    }
    /// Coordinate `j` of every point.
    pub fn column(&self, j: usize) -> impl ExactSizeIterator<Item = f64> + '_ {
        assert!(j < self.dim);
        self.data.iter().skip(j).step_by(self.dim).copied()
    }
    /// The row-major values.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }
}

/// The error for a design size that is not usable.
fn bad_design(field: &str, message: String) -> uq_base::InputError {
    uq_base::InputError::new(field, message)
}
