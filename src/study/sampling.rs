//! The one place the planner meets [`crate::stats`]: marginals sampled by inverse CDF and design
//! points in (0,1)^d with their block labels. The statistics live there; this file only maps a
//! study's words onto them.

use super::file::{DesignKind, DesignSpec, Placement};
use super::inputs::{Dist, PhysicalRange};
use crate::error::InputError;
use crate::stats::design::{grid, latin_hypercube, monte_carlo, replicate, saltelli, sobol, Block, Sharing};
use crate::stats::{Distribution, Fixed, Normal, TruncatedNormal, Uniform};

/// An input's distribution, sampled by its inverse CDF so a design keeps its stratification.
#[derive(Debug, Clone, PartialEq)]
pub enum Marginal {
    Continuous(Distribution),
    /// Equally likely values: `u` in `[i/L, (i+1)/L)` picks value `i`.
    Values(Vec<f64>),
}

impl Marginal {
    /// Builds (and so checks) the distribution; `field` is `inputs.<name>`.
    pub fn new(field: &str, dist: &Dist, range: &PhysicalRange) -> Result<Marginal, InputError> {
        Ok(Marginal::Continuous(match *dist {
            Dist::Fixed { value } => Fixed::new(field, value)?.into(),
            Dist::Uniform { low, high } => Uniform::new(field, low, high)?.into(),
            Dist::Normal { mean, sd } => Normal::new(field, mean, sd)?.into(),
            Dist::TruncatedNormal { mean, sd, k, low, high } => {
                let lo = low.map_or(range.lo, |l| l.max(range.lo));
                let hi = high.map_or(range.hi, |h| h.min(range.hi));
                TruncatedNormal::new(field, mean, sd, k.unwrap_or(f64::INFINITY), (lo, hi))?.into()
            }
            Dist::Values { ref values } | Dist::Points { ref values } => {
                if values.is_empty() {
                    return Err(InputError::new(format!("{field}.values"), "the list of values is empty"));
                }
                if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                    return Err(InputError::new(format!("{field}.values"), format!("{v} is not a finite number")));
                }
                return Ok(Marginal::Values(values.clone()));
            }
            Dist::SameAs { .. } => unreachable!("a same_as input takes its source's marginal (Input::tied)"),
        }))
    }

    pub fn quantile(&self, u: f64) -> f64 {
        match self {
            Marginal::Continuous(d) => d.quantile(u),
            Marginal::Values(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
        }
    }

    /// The distribution's own mean and sd (for a truncated normal, not its parent's).
    pub fn moments(&self) -> (f64, f64) {
        match self {
            Marginal::Continuous(d) => (d.mean(), d.sd()),
            Marginal::Values(v) => {
                let n = v.len() as f64;
                let m = v.iter().sum::<f64>() / n;
                (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt())
            }
        }
    }

    pub fn support(&self) -> (f64, f64) {
        match self {
            Marginal::Continuous(d) => d.support(),
            Marginal::Values(v) => v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x))),
        }
    }

    /// Grid levels: a list's own length, else the design's `levels`.
    pub fn levels(&self, design_levels: usize) -> usize {
        match self {
            Marginal::Values(v) => v.len(),
            Marginal::Continuous(_) => design_levels,
        }
    }
}

/// One row of a parameter design: its block label, its sample index and its point in (0,1)^d.
pub struct DesignRow {
    pub block: String,
    pub sample: u64,
    pub u: Vec<f64>,
}

/// The rows of a design over the varied inputs `names` (`levels[j]`: input j's grid levels).
/// Saltelli rows are labelled `A`, `B`, `AB:<input>`, grouped by sample.
pub fn design_rows(spec: &DesignSpec, names: &[String], levels: &[usize], seed: u64) -> Result<Vec<DesignRow>, InputError> {
    let d = names.len();
    let n = spec.n.unwrap_or(1) as usize;
    let plain = |block: &str, points: crate::stats::Points| -> Vec<DesignRow> {
        (0..points.n())
            .map(|i| DesignRow { block: block.to_string(), sample: i as u64, u: points.row(i).to_vec() })
            .collect()
    };
    // A design with no varied input is one point (the fixed values) repeated n times.
    if d == 0 && spec.kind != DesignKind::Saltelli {
        return Ok((0..n).map(|i| DesignRow { block: spec.kind.as_str().into(), sample: i as u64, u: vec![] }).collect());
    }
    Ok(match spec.kind {
        DesignKind::Mc => plain("mc", monte_carlo(n, d, seed)),
        DesignKind::Lhs => plain("lhs", latin_hypercube(n, d, seed)),
        DesignKind::Sobol => plain("sobol", sobol(n, d, seed)?),
        DesignKind::Grid => plain("grid", grid(levels)?),
        DesignKind::Saltelli => {
            let s = saltelli(n, d, seed)?;
            s.labels
                .iter()
                .enumerate()
                .map(|(i, l)| DesignRow {
                    block: match l.block {
                        Block::A => "A".into(),
                        Block::B => "B".into(),
                        Block::AB(j) => format!("AB:{}", names[j]),
                    },
                    sample: l.sample as u64,
                    u: s.points.row(i).to_vec(),
                })
                .collect()
        }
    })
}

/// For each of `n_samples` parameter samples, its `(replicate, placement index)` pairs.
pub fn placements(n_samples: usize, replicates: usize, placement: Placement) -> Result<Vec<Vec<(u64, u64)>>, InputError> {
    let sharing = match placement {
        Placement::Nested => Sharing::Nested,
        Placement::Shared => Sharing::Shared,
    };
    let mut out = vec![Vec::with_capacity(replicates); n_samples];
    for r in replicate(n_samples, replicates, sharing)? {
        out[r.param].push((r.replicate as u64, r.placement as u64));
    }
    Ok(out)
}
