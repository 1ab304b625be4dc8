//! Placement replicates nested in a parameter design: each parameter sample is run with `R`
//! initial placements.

use super::bad_design;
use uq_base::InputError;

/// Whether parameter samples share their placements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sharing {
    /// Every parameter sample gets its own `R` placements (placement index `param * R + r`):
    /// placements are nested in parameters, which is what the one-way variance split assumes.
    Nested,
    /// Every parameter sample uses the same `R` placements (placement index `r`): cheaper when a
    /// settled placement is cached, but placements are then crossed with parameters.
    Shared,
}

/// One run of a replicated design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Replicate {
    /// The row of the parameter design.
    pub param: usize,
    /// The replicate number `0..R` within that row.
    pub replicate: usize,
    /// The placement index; its seed is `derive_seed(study_seed, stream::PLACEMENT, placement)`.
    pub placement: usize,
}

/// `n_params * replicates` runs, grouped by parameter sample (all replicates of sample 0 first).
pub fn replicate(n_params: usize, replicates: usize, sharing: Sharing) -> Result<Vec<Replicate>, InputError> {
    if replicates == 0 {
        return Err(bad_design("design.replicates", "0 is outside the allowed range [1, inf)".into()));
    }
    Ok((0..n_params)
        .flat_map(|param| {
            (0..replicates).map(move |r| Replicate {
                param,
                replicate: r,
                placement: match sharing {
                    Sharing::Nested => param * replicates + r,
                    Sharing::Shared => r,
                },
            })
        })
        .collect())
}
