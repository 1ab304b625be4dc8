//! Analytic test models (Ishigami, Sobol G, linear) with exact sensitivity indices.
//!
//! They let the UQ machinery be checked against known answers in seconds. Each takes an optional
//! per-run delay (the input `delay_s`, else the model's own `delay`) that sleeps in small steps,
//! polling the run's cancel flag and deadline, so resume and kill tests can interrupt a run in the
//! middle; and an optional noise (the input `noise_sd`): a standard normal times `noise_sd` is
//! added to the output, so a noisy model scatters across placements the way a DEM heap does while
//! its noise-free part keeps its exact indices. The normal is drawn from the run's placement seed
//! (runs that share a placement share it, as a settled pile is shared), or, with the study's
//! `noise_seed = "run"` ([`NOISE_SEED_INPUT`]), from the run's own seed: as the discharge's chaos
//! behaves, different in every run, the rows of one Saltelli sample included.

use super::{Model, RunContext, RunInputs, RunOutput, Status};
use crate::error::InputError;
use std::f64::consts::PI;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// The input that overrides a model's per-run delay, in seconds.
pub const DELAY_INPUT: &str = "delay_s";

/// The input that adds `noise_sd` times a standard normal (from the placement seed) to `y`.
pub const NOISE_INPUT: &str = "noise_sd";

/// The input that draws the noise from the run's own seed when it is 1 (the study file's
/// `noise_seed = "run"`, `crate::study::file`); absent, the noise is the placement's.
pub const NOISE_SEED_INPUT: &str = "noise_seed";

/// How often a delayed run looks at its cancel flag and deadline.
const POLL: Duration = Duration::from_millis(5);

/// Sleeps `delay`, giving up early with `Timeout` when the run is cancelled or past its deadline.
fn wait(delay: Duration, ctx: &RunContext) -> Result<(), RunOutput> {
    let end = Instant::now() + delay;
    loop {
        if ctx.cancel.load(Ordering::Relaxed) {
            return Err(stopped("cancelled"));
        }
        let now = Instant::now();
        if ctx.deadline.is_some_and(|d| now >= d) {
            return Err(stopped("run timeout"));
        }
        if now >= end {
            return Ok(());
        }
        std::thread::sleep(POLL.min(end - now));
    }
}

fn stopped(why: &str) -> RunOutput {
    RunOutput { status: Status::Timeout, message: why.into(), outputs: vec![("y".into(), f64::NAN)] }
}

fn failed(message: String) -> RunOutput {
    RunOutput { status: Status::Failed, message, outputs: vec![("y".into(), f64::NAN)] }
}

/// The run's delay: the `delay_s` input if given, else the model's default.
fn delay_of(inputs: &RunInputs, default: Duration) -> Result<Duration, RunOutput> {
    match inputs.get(DELAY_INPUT) {
        None => Ok(default),
        Some(s) => Duration::try_from_secs_f64(s)
            .map_err(|_| failed(format!("{DELAY_INPUT} = {s} is not a duration >= 0"))),
    }
}

/// Reads `x1..x{k}`; a missing one fails the run.
fn xs(inputs: &RunInputs, k: usize) -> Result<Vec<f64>, RunOutput> {
    (1..=k)
        .map(|i| inputs.get(&format!("x{i}")).ok_or_else(|| failed(format!("missing input x{i}"))))
        .collect()
}

/// The standard normal of a run's placement seed: runs that share a placement share it.
pub fn placement_normal(inputs: &RunInputs) -> f64 {
    use crate::stats::seed::{rng, standard_normal};
    standard_normal(&mut rng(inputs.seeds.placement))
}

/// The standard normal of a run's own seed: no two runs share it.
pub fn run_normal(inputs: &RunInputs) -> f64 {
    use crate::stats::seed::{rng, standard_normal};
    standard_normal(&mut rng(inputs.seeds.run))
}

/// The noise the `noise_sd` input adds to a run's output (0 without the input).
fn noise_of(inputs: &RunInputs) -> Result<f64, RunOutput> {
    let z = |inputs: &RunInputs| if inputs.get(NOISE_SEED_INPUT) == Some(1.0) { run_normal(inputs) } else { placement_normal(inputs) };
    match inputs.get(NOISE_INPUT) {
        None => Ok(0.0),
        Some(sd) if sd >= 0.0 && sd.is_finite() => Ok(if sd == 0.0 { 0.0 } else { sd * z(inputs) }),
        Some(sd) => Err(failed(format!("{NOISE_INPUT} = {sd} is outside the allowed range [0, inf)"))),
    }
}

/// Evaluates `f` after the delay, plus the run's noise, as a one-output run.
fn run(
    inputs: &RunInputs,
    ctx: &RunContext,
    default_delay: Duration,
    k: usize,
    f: impl Fn(&[f64]) -> f64,
) -> RunOutput {
    let result = (|| {
        let delay = delay_of(inputs, default_delay)?;
        let x = xs(inputs, k)?;
        let noise = noise_of(inputs)?;
        wait(delay, ctx)?;
        Ok(f(&x) + noise)
    })();
    match result {
        Ok(y) => RunOutput { status: Status::Ok, message: String::new(), outputs: vec![("y".into(), y)] },
        Err(out) => out,
    }
}

/// The Ishigami function (Ishigami & Homma 1990),
/// `y = sin x1 + a sin^2 x2 + b x3^4 sin x1` with `x_i ~ U(-pi, pi)`.
///
/// Inputs `x1, x2, x3`; optional inputs `a`, `b` override the model's own (default 7 and 0.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ishigami {
    /// Coefficient of the `sin^2 x2` term (default 7).
    pub a: f64,
    /// Coefficient of the `x3^4 sin x1` term (default 0.1).
    pub b: f64,
    /// Default per-run delay (overridden by the `delay_s` input).
    pub delay: Duration,
}

impl Default for Ishigami {
    fn default() -> Self {
        Ishigami { a: 7.0, b: 0.1, delay: Duration::ZERO }
    }
}

impl Ishigami {
    /// The function itself.
    pub fn value(a: f64, b: f64, x: [f64; 3]) -> f64 {
        x[0].sin() * (1.0 + b * x[2].powi(4)) + a * x[1].sin().powi(2)
    }

    /// Partial variances `(V1, V2, V13, V)`: `V1 = (1 + b pi^4/5)^2 / 2`, `V2 = a^2/8`,
    /// `V13 = 8 b^2 pi^8 / 225`, `V = V1 + V2 + V13`.
    fn partial_variances(&self) -> (f64, f64, f64, f64) {
        let pi4 = PI.powi(4);
        let v1 = 0.5 * (1.0 + self.b * pi4 / 5.0).powi(2);
        let v2 = self.a * self.a / 8.0;
        let v13 = 8.0 * self.b * self.b * pi4 * pi4 / 225.0;
        (v1, v2, v13, v1 + v2 + v13)
    }

    /// The exact mean `a / 2`.
    pub fn mean(&self) -> f64 {
        self.a / 2.0
    }

    /// The exact variance.
    pub fn variance(&self) -> f64 {
        self.partial_variances().3
    }

    /// Exact first-order indices `[V1/V, V2/V, 0]` (a = 7, b = 0.1: 0.3139, 0.4424, 0).
    pub fn first_order(&self) -> [f64; 3] {
        let (v1, v2, _, v) = self.partial_variances();
        [v1 / v, v2 / v, 0.0]
    }

    /// Exact total indices `[(V1+V13)/V, V2/V, V13/V]` (a = 7, b = 0.1: 0.5576, 0.4424, 0.2437).
    pub fn total_order(&self) -> [f64; 3] {
        let (v1, v2, v13, v) = self.partial_variances();
        [(v1 + v13) / v, v2 / v, v13 / v]
    }
}

impl Model for Ishigami {
    fn input_names(&self) -> Vec<String> {
        ["x1", "x2", "x3", "a", "b", NOISE_INPUT, NOISE_SEED_INPUT, DELAY_INPUT].map(String::from).to_vec()
    }
    fn output_names(&self) -> Vec<String> {
        vec!["y".into()]
    }
    fn evaluate(&self, inputs: &RunInputs, ctx: &RunContext) -> RunOutput {
        let a = inputs.get("a").unwrap_or(self.a);
        let b = inputs.get("b").unwrap_or(self.b);
        run(inputs, ctx, self.delay, 3, |x| Ishigami::value(a, b, [x[0], x[1], x[2]]))
    }
}

/// The Sobol G function (Sobol 1993; Saltelli & Sobol 1995),
/// `y = prod_i (|4 x_i - 2| + a_i) / (1 + a_i)` with `x_i ~ U(0, 1)`; small `a_i` means important.
///
/// Inputs `x1..xk` for `k` coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolG {
    a: Vec<f64>,
    /// Default per-run delay (overridden by the `delay_s` input).
    pub delay: Duration,
}

impl SobolG {
    /// A G function with coefficients `a` (each `>= 0`; at least one).
    pub fn new(a: Vec<f64>) -> Result<Self, InputError> {
        if a.is_empty() {
            return Err(InputError::new("model.a", "needs at least one coefficient"));
        }
        if let Some((i, v)) = a.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v >= 0.0)) {
            return Err(InputError::new(
                format!("model.a[{i}]"),
                format!("{v} is outside the allowed range [0, inf)"),
            ));
        }
        Ok(SobolG { a, delay: Duration::ZERO })
    }

    /// The coefficients.
    pub fn coefficients(&self) -> &[f64] {
        &self.a
    }

    /// The function itself (`x.len()` must equal the number of coefficients).
    pub fn value(&self, x: &[f64]) -> f64 {
        self.a.iter().zip(x).map(|(a, x)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a)).product()
    }

    /// Partial variances `V_i = 1 / (3 (1 + a_i)^2)`.
    fn partial_variances(&self) -> Vec<f64> {
        self.a.iter().map(|a| 1.0 / (3.0 * (1.0 + a).powi(2))).collect()
    }

    /// The exact variance `prod (1 + V_i) - 1` (the mean is 1).
    pub fn variance(&self) -> f64 {
        self.partial_variances().iter().map(|v| 1.0 + v).product::<f64>() - 1.0
    }

    /// Exact first-order indices `V_i / V`.
    pub fn first_order(&self) -> Vec<f64> {
        let v = self.variance();
        self.partial_variances().iter().map(|vi| vi / v).collect()
    }

    /// Exact total indices `V_i prod_{j != i} (1 + V_j) / V`.
    pub fn total_order(&self) -> Vec<f64> {
        let vs = self.partial_variances();
        let v = self.variance();
        let all: f64 = vs.iter().map(|v| 1.0 + v).product();
        vs.iter().map(|vi| vi * all / (1.0 + vi) / v).collect()
    }
}

impl Model for SobolG {
    fn input_names(&self) -> Vec<String> {
        (1..=self.a.len()).map(|i| format!("x{i}")).chain([NOISE_INPUT, NOISE_SEED_INPUT, DELAY_INPUT].map(String::from)).collect()
    }
    fn output_names(&self) -> Vec<String> {
        vec!["y".into()]
    }
    fn evaluate(&self, inputs: &RunInputs, ctx: &RunContext) -> RunOutput {
        run(inputs, ctx, self.delay, self.a.len(), |x| self.value(x))
    }
}

/// A linear model `y = sum_i b_i x_i` over `x1..x8` (an absent `x_i` counts 0; `b_i`, the input
/// `b{i}`, is 1 unless given). With independent inputs its exact indices are
/// `S1_i = ST_i = b_i^2 var(x_i) / sum_j b_j^2 var(x_j)` ([`Linear::indices`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Linear {
    /// Default per-run delay (overridden by the `delay_s` input).
    pub delay: Duration,
}

impl Linear {
    /// How many inputs (and coefficients) the model has.
    pub const K: usize = 8;

    /// The exact first-order (= total) indices for coefficients `b` and input variances `var`.
    pub fn indices(b: &[f64], var: &[f64]) -> Vec<f64> {
        let parts: Vec<f64> = b.iter().zip(var).map(|(b, v)| b * b * v).collect();
        let total: f64 = parts.iter().sum();
        parts.iter().map(|p| p / total).collect()
    }
}

impl Model for Linear {
    fn input_names(&self) -> Vec<String> {
        let xs = (1..=Self::K).map(|i| format!("x{i}"));
        let bs = (1..=Self::K).map(|i| format!("b{i}"));
        xs.chain(bs).chain([NOISE_INPUT, NOISE_SEED_INPUT, DELAY_INPUT].map(String::from)).collect()
    }
    fn output_names(&self) -> Vec<String> {
        vec!["y".into()]
    }
    fn evaluate(&self, inputs: &RunInputs, ctx: &RunContext) -> RunOutput {
        let result = (|| {
            let delay = delay_of(inputs, self.delay)?;
            let noise = noise_of(inputs)?;
            wait(delay, ctx)?;
            let y: f64 = (1..=Self::K)
                .map(|i| inputs.get(&format!("b{i}")).unwrap_or(1.0) * inputs.get(&format!("x{i}")).unwrap_or(0.0))
                .sum();
            Ok(y + noise)
        })();
        match result {
            Ok(y) => RunOutput { status: Status::Ok, message: String::new(), outputs: vec![("y".into(), y)] },
            Err(out) => out,
        }
    }
}

/// A refinement with a known answer, for convergence and calibration checks:
/// `y = y0 + c h^p + sigma z`, with `z` a standard normal drawn from the run's *placement* seed
/// (so placement replicates scatter like a DEM pile's, and levels sharing a placement share
/// their `z`), and `steps = 1/h`, the work a run with step `h` would do (its cost measure).
///
/// Inputs `h` (> 0) and the optional `y0`, `c`, `p`, `sigma` (defaults 40, 1, 2, 0). The bias of
/// level `h` against level `h_ref` is `c (h^p - h_ref^p)`, the observed order is `p`, the
/// extrapolation `y0`, and the mean reaches `t` at `h = ((t - y0)/c)^(1/p)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Refinement;

impl Refinement {
    pub const INPUTS: [&'static str; 5] = ["h", "y0", "c", "p", "sigma"];
}

impl Model for Refinement {
    fn input_names(&self) -> Vec<String> {
        Refinement::INPUTS.map(String::from).to_vec()
    }
    fn output_names(&self) -> Vec<String> {
        vec!["y".into(), "steps".into()]
    }
    fn primary_outputs(&self) -> Vec<String> {
        vec!["y".into()]
    }
    fn evaluate(&self, inputs: &RunInputs, _ctx: &RunContext) -> RunOutput {
        let get = |name: &str, default: f64| inputs.get(name).unwrap_or(default);
        let h = get("h", f64::NAN);
        if !(h > 0.0 && h.is_finite()) {
            let mut out = failed(format!("h = {h} is not a step > 0"));
            out.outputs.push(("steps".into(), f64::NAN));
            return out;
        }
        let z = placement_normal(inputs);
        let y = get("y0", 40.0) + get("c", 1.0) * h.powf(get("p", 2.0)) + get("sigma", 0.0) * z;
        RunOutput { status: Status::Ok, message: String::new(), outputs: vec![("y".into(), y), ("steps".into(), 1.0 / h)] }
    }
}
