//! Validation against the experiment's summary figures: the difference of means in units of
//! the experimental sd, the variance ratio, the area metric (Ferson et al. 2008) against an
//! assumed experimental distribution, and the ASME V&V 20 comparison.
//!
//! V&V 20 compares one simulated value `S` with one measured value `D`; here both are means:
//! `S` the mean of the runs, `D` the experiment's mean, `E = S - D`, and
//! `u_val = sqrt(u_num^2 + u_input^2 + u_D^2)` with
//! - `u_D = sd_D / sqrt(n_D)`, the standard uncertainty of the experimental mean (`sd_D` when
//!   the experiment's `n` is not given);
//! - `u_input` the propagated input uncertainty: the sd of the runs when the design varies inputs
//!   (V&V 20's sampling propagation); when only the placement varies no input is uncertain and
//!   what is left is the sampling error of the mean, `sd_S / sqrt(n)`;
//! - `u_num` from the study's `[validation] u_num` (a numerical error study); when it is not
//!   given it is reported missing and `u_val` is computed without it.

use super::distribution::Row;
use super::selection::{Design, Selection};
use super::spec::{Figures, Unum, ValidationSpec};
use super::{Estimate, Options};
use crate::stats;

#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    pub output: String,
    pub experiment: Figures,
    /// The study's own simulation figures, shown beside uq's.
    pub study_simulation: Option<Figures>,
    /// The experiment's assumed distribution, in words.
    pub assumption: String,
    /// Runs compared.
    pub n: usize,
    /// Simulation mean and sd.
    pub s: f64,
    pub sd_s: f64,
    /// Experiment mean.
    pub d: f64,
    /// `S - D`.
    pub e: f64,
    /// `(S - D) / sd_D`.
    pub mean_diff_sd: Estimate,
    /// `sd_S^2 / sd_D^2`.
    pub variance_ratio: Estimate,
    pub area_metric: Estimate,
    pub u_num: Option<Unum>,
    pub u_input: f64,
    pub u_d: f64,
    /// With `u_num` when given, else without it (then a lower bound).
    pub u_val: f64,
    /// `|E| / u_val`.
    pub e_over_u_val: f64,
}

/// The validation of `spec.output`, whose distribution row (with its bootstrap intervals) is
/// `row`, over the values `x` of the runs used.
pub fn validate(
    x: &[f64],
    row: &Row,
    selection: &Selection,
    spec: &ValidationSpec,
    options: &Options,
    seed: u64,
    notes: &mut Vec<String>,
) -> Option<Validation> {
    if x.len() < 2 {
        notes.push(format!("validation of `{}` needs at least 2 ok runs; {} available", spec.output, x.len()));
        return None;
    }
    let exp = &spec.experiment;
    let experiment = spec.experiment_distribution();
    let area_metric = stats::area_metric::bootstrap_area_metric(x, &experiment, &options.bootstrap(seed));
    let (mean, sd, n) = (row.mean, row.sd, row.n);
    let inputs_vary = !matches!(selection.design, Design::Placement);
    let u_input = if inputs_vary { sd.value } else { sd.value / (n as f64).sqrt() };
    let u_d = exp.n.map_or(exp.sd, |n| exp.sd / (n as f64).sqrt());
    let vv = stats::vv20(&stats::Vv20Input {
        s: mean.value,
        d: exp.mean,
        u_num: spec.u_num.as_ref().map(|u| u.value),
        u_input: Some(u_input),
        u_d: Some(u_d),
    });
    let in_sd = |m: f64| (m - exp.mean) / exp.sd;
    let ratio = |s: f64| s * s / (exp.sd * exp.sd);
    Some(Validation {
        output: spec.output.clone(),
        experiment: exp.clone(),
        study_simulation: spec.simulation.clone(),
        assumption: spec.assume.describe(exp),
        n,
        s: mean.value,
        sd_s: sd.value,
        d: exp.mean,
        e: vv.e,
        mean_diff_sd: Estimate { value: in_sd(mean.value), lo: in_sd(mean.lo), hi: in_sd(mean.hi) },
        variance_ratio: Estimate { value: ratio(sd.value), lo: ratio(sd.lo), hi: ratio(sd.hi) },
        area_metric,
        u_num: spec.u_num.clone(),
        u_input,
        u_d,
        u_val: vv.u_val,
        e_over_u_val: vv.e_over_u_val,
    })
}
