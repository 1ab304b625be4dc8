//! The plan: a study's design points turned into runs with input values and seeds.
//!
//! Design points in [0,1)^d become input values through each distribution's quantile; the
//! `dynamic <= static` rule is applied per contact type; every sample is repeated over its
//! placement replicates; each run's seeds derive from the study seed and its index, so nothing
//! depends on which worker runs what.

use super::file::{FrictionPolicy, Study};
use super::inputs::{Dist, Kind};
use super::sampling::{design_rows, placements};
use crate::error::InputError;
use crate::model::Seeds;
use crate::stats::seed::{derive_seed, rng, stream, uniform_open};
use serde::{Deserialize, Serialize};

/// The seed stream of the `resample` policy's redraws (the others are in [`stream`]).
const STREAM_RESAMPLE: u64 = 101;

/// How many times `resample` may redraw one sample before the study is declared infeasible.
const MAX_RESAMPLE: usize = 10_000;

#[derive(Debug, Clone, PartialEq)]
pub struct PlannedRun {
    pub run_id: u64,
    pub block: String,
    pub sample: u64,
    pub replicate: u64,
    pub seeds: Seeds,
    /// One value per [`Plan::input_names`].
    pub values: Vec<f64>,
}

/// What the plan reports about one input: its distribution and that distribution's own moments
/// (a truncated normal's, not its parent's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputNote {
    pub name: String,
    pub dist: Dist,
    pub mean: f64,
    pub sd: f64,
    /// The smallest and largest planned values.
    pub planned_min: f64,
    pub planned_max: f64,
    /// Its kind of uncertainty; written only when it is not the default, so a study that does
    /// not name kinds plans the same manifest as before kinds existed.
    #[serde(default, skip_serializing_if = "Kind::is_fixed_unknown")]
    pub kind: Kind,
}

/// How many samples the `dynamic <= static` policy changed, per contact type.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrictionNote {
    pub contact: String,
    pub policy: FrictionPolicy,
    pub samples: u64,
    pub touched: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub input_names: Vec<String>,
    pub n_samples: u64,
    pub runs: Vec<PlannedRun>,
    pub inputs: Vec<InputNote>,
    pub friction: Vec<FrictionNote>,
}

/// The contact types whose static and dynamic friction angles are both inputs: `(prefix,
/// static index, dynamic index)` into the study's inputs.
fn friction_pairs(names: &[String]) -> Vec<(String, usize, usize)> {
    names
        .iter()
        .enumerate()
        .filter_map(|(i, n)| {
            let prefix = n.strip_suffix("static_friction_deg")?;
            let j = names.iter().position(|m| *m == format!("{prefix}dynamic_friction_deg"))?;
            Some((prefix.trim_end_matches('.').to_string(), i, j))
        })
        .collect()
}

impl Plan {
    pub fn new(study: &Study) -> Result<Plan, InputError> {
        let names = study.input_names();
        let varied: Vec<usize> = (0..names.len()).filter(|&i| study.inputs[i].is_varied()).collect();
        let ties: Vec<(usize, usize)> = (0..names.len())
            .filter_map(|i| {
                let source = study.inputs[i].source()?;
                Some((i, names.iter().position(|n| n == source)?))
            })
            .collect();
        // Inputs given as points take their sample's value; the design varies the others.
        let given = |i: usize| match &study.inputs[i].dist {
            Dist::Points { values } => Some(values),
            _ => None,
        };
        let varied: Vec<usize> = varied.into_iter().filter(|&i| given(i).is_none()).collect();
        let varied_names: Vec<String> = varied.iter().map(|&i| names[i].clone()).collect();
        let marginals: Vec<_> = study.inputs.iter().map(|i| &i.marginal).collect();
        let levels: Vec<usize> =
            varied.iter().map(|&i| marginals[i].levels(study.design.levels.unwrap_or(1) as usize)).collect();
        let points = design_rows(&study.design, &varied_names, &levels, derive_seed(study.seed, stream::DESIGN, 0))?;

        let value_at = |i: usize, sample: u64, u: &[f64]| match (given(i), varied.iter().position(|&v| v == i)) {
            (Some(values), _) => values[sample as usize],
            (None, Some(k)) => marginals[i].quantile(u[k]),
            (None, None) => marginals[i].quantile(0.5),
        };
        let value_of = |i: usize, u: &[f64]| value_at(i, 0, u);
        let pairs = friction_pairs(&names);
        for (contact, s, d) in &pairs {
            if study.inputs[*s].is_fixed() && study.inputs[*d].is_fixed() {
                let (vs, vd) = (value_of(*s, &[]), value_of(*d, &[]));
                if vd > vs {
                    return Err(InputError::new(
                        format!("inputs.{}", names[*d]),
                        format!("fixed at {vd} above the static angle {vs} of {contact}: dynamic <= static is required"),
                    ));
                }
            }
        }
        let mut touched = vec![0u64; pairs.len()];
        let mut samples = Vec::with_capacity(points.len());
        for p in &points {
            let mut values: Vec<f64> = (0..names.len()).map(|i| value_at(i, p.sample, &p.u)).collect();
            let tie = |values: &mut Vec<f64>| ties.iter().for_each(|&(i, src)| values[i] = values[src]);
            tie(&mut values);
            for (k, (contact, s, d)) in pairs.iter().enumerate() {
                if values[*d] <= values[*s] {
                    continue;
                }
                touched[k] += 1;
                match study.friction_policy {
                    FrictionPolicy::Clamp => values[*d] = values[*s],
                    FrictionPolicy::Resample => {
                        let mut rng = rng(derive_seed(
                            study.seed,
                            STREAM_RESAMPLE,
                            p.sample * pairs.len() as u64 + k as u64,
                        ));
                        let mut tries = 0;
                        while values[*d] > values[*s] {
                            tries += 1;
                            if tries > MAX_RESAMPLE {
                                return Err(InputError::new(
                                    "dynamic_exceeds_static",
                                    format!("{contact}: no dynamic <= static pair in {MAX_RESAMPLE} draws; use \"clamp\""),
                                ));
                            }
                            for &i in [s, d] {
                                if study.inputs[i].is_varied() && given(i).is_none() {
                                    values[i] = marginals[i].quantile(uniform_open(&mut rng));
                                }
                            }
                        }
                    }
                }
            }
            tie(&mut values);
            // A tie cannot bend to the friction rule without breaking; one that would break it
            // is refused rather than silently changed.
            for (contact, s, d) in &pairs {
                if values[*d] > values[*s] {
                    return Err(InputError::new(
                        format!("inputs.{}", names[*d]),
                        format!(
                            "{} above the static angle {} of {contact} in sample {} through same_as: dynamic <= static is required",
                            values[*d], values[*s], p.sample
                        ),
                    ));
                }
            }
            samples.push(values);
        }

        // Placements are keyed by sample, so the rows of one Saltelli sample (A, B, every AB)
        // share theirs: the settled pile then cancels from their differences (not the chaos after it).
        let n_samples = points.iter().map(|p| p.sample + 1).max().unwrap_or(0);
        let reps = study.design.replicates as usize;
        let by_sample = placements(n_samples as usize, reps, study.design.placement)?;
        let mut runs = Vec::with_capacity(points.len() * reps);
        for (p, values) in points.iter().zip(&samples) {
            for &(r, placement_index) in &by_sample[p.sample as usize] {
                let run_id = runs.len() as u64;
                runs.push(PlannedRun {
                    run_id,
                    block: p.block.clone(),
                    sample: p.sample,
                    replicate: r,
                    seeds: Seeds {
                        run: derive_seed(study.seed, stream::RUN, run_id),
                        placement: derive_seed(study.seed, stream::PLACEMENT, placement_index),
                    },
                    values: values.clone(),
                });
            }
        }
        let inputs = study
            .inputs
            .iter()
            .enumerate()
            .map(|(i, input)| {
                let (mean, sd) = marginals[i].moments();
                let column = samples.iter().map(|v| v[i]);
                InputNote {
                    name: input.name.clone(),
                    dist: input.dist.clone(),
                    mean,
                    sd,
                    planned_min: column.clone().fold(f64::INFINITY, f64::min),
                    planned_max: column.fold(f64::NEG_INFINITY, f64::max),
                    kind: input.kind,
                }
            })
            .collect();
        let friction = pairs
            .iter()
            .zip(&touched)
            .map(|((contact, _, _), &t)| FrictionNote {
                contact: contact.clone(),
                policy: study.friction_policy,
                samples: samples.len() as u64,
                touched: t,
            })
            .collect();
        Ok(Plan { input_names: names, n_samples, runs, inputs, friction })
    }
}
