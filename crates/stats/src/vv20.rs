//! The ASME V&V 20-2009 comparison of simulation and experiment.
//!
//! `E = S - D` (simulation minus experimental value) and the validation uncertainty
//! `u_val = sqrt(u_num^2 + u_input^2 + u_D^2)`. The model error `delta_model` then lies in
//! `E +/- k u_val`. A component that is not known is reported as missing and left out of `u_val`,
//! which is then a lower bound (`complete == false`), never a silently smaller number.

/// The inputs of the comparison; `None` marks a component not available.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vv20Input {
    /// The simulation result `S` (e.g. the mean angle of a study).
    pub s: f64,
    /// The experimental value `D`.
    pub d: f64,
    /// Numerical uncertainty (from a numerical error study).
    pub u_num: Option<f64>,
    /// Uncertainty propagated from the inputs (e.g. the sd of a parameter study).
    pub u_input: Option<f64>,
    /// Experimental uncertainty of `D`.
    pub u_d: Option<f64>,
}

/// The outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Vv20 {
    /// The comparison error `E = S - D`.
    pub e: f64,
    /// `sqrt` of the sum of squares of the components present (NaN if none is).
    pub u_val: f64,
    /// `|E| / u_val`: below about 1 the model error is within the noise of the validation.
    pub e_over_u_val: f64,
    /// Names of the missing components (`u_num`, `u_input`, `u_D`).
    pub missing: Vec<&'static str>,
    /// Whether every component was present.
    pub complete: bool,
}

/// The V&V 20 comparison.
pub fn vv20(input: &Vv20Input) -> Vv20 {
    let parts = [("u_num", input.u_num), ("u_input", input.u_input), ("u_D", input.u_d)];
    let missing: Vec<&'static str> = parts.iter().filter(|(_, u)| u.is_none()).map(|(n, _)| *n).collect();
    let present: Vec<f64> = parts.iter().filter_map(|(_, u)| *u).collect();
    let u_val = if present.is_empty() { f64::NAN } else { present.iter().map(|u| u * u).sum::<f64>().sqrt() };
    let e = input.s - input.d;
    Vv20 { e, u_val, e_over_u_val: e.abs() / u_val, complete: missing.is_empty(), missing }
}
