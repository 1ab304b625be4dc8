//! The seam between the two halves: a model maps `(inputs, seeds) -> outputs`.
//!
//! The study runner knows nothing of DEM; it evaluates a [`Model`]. The repose box is one model
//! ([`repose`]); the analytic ones ([`analytic`]) have exact statistics, so the UQ machinery is
//! verified against known answers in seconds.

pub mod analytic;
pub mod command;
pub mod noop;
pub mod repose;

pub use uq_base::Status;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The seeds of one run, all derived from the study seed and the run's index by the planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Seeds {
    /// Seeds everything random in the run that is not the initial placement.
    pub run: u64,
    /// Seeds the initial placement (a study with one placement gives every run the same one).
    pub placement: u64,
}

/// One run's inputs: values in the order of [`Model::input_names`]-compatible names.
#[derive(Debug, Clone, Copy)]
pub struct RunInputs<'a> {
    /// The plan's index of the run (`plan.parquet`'s `run_id`), for models that name per-run files.
    pub run_id: u64,
    pub names: &'a [String],
    pub values: &'a [f64],
    pub seeds: Seeds,
}

impl RunInputs<'_> {
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names.iter().position(|n| n == name).map(|i| self.values[i])
    }
}

/// What the runner lends a model for one run.
pub struct RunContext<'a> {
    /// A model must give up (status `Timeout`) once this passes; checked every so often.
    pub deadline: Option<Instant>,
    /// Set on Ctrl-C: stop as soon as possible, status `Timeout`, the run is redone next time.
    pub cancel: &'a AtomicBool,
    /// A folder private to this study where a model may keep reusable work (settled placements).
    pub cache_dir: Option<&'a std::path::Path>,
}

/// One run's outcome. `outputs` are named numbers (the columns of the result row); a failed run
/// still reports what it knows (NaN where a value does not exist).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    pub status: Status,
    pub message: String,
    pub outputs: Vec<(String, f64)>,
}

impl RunOutput {
    pub fn get(&self, name: &str) -> Option<f64> {
        self.outputs.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

/// A model the study runner can evaluate. Must be deterministic in `(inputs, seeds)`.
pub trait Model: Send + Sync {
    /// The inputs this model understands (for validating study files, with "did you mean").
    fn input_names(&self) -> Vec<String>;
    /// The outputs every run reports, in column order.
    fn output_names(&self) -> Vec<String>;
    /// The outputs a summary should treat as the result of interest (e.g. `angle_deg`).
    fn primary_outputs(&self) -> Vec<String> {
        self.output_names()
    }
    fn evaluate(&self, inputs: &RunInputs, ctx: &RunContext) -> RunOutput;
}
