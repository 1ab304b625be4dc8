//! The `[levels]` table of a study file: how `uq summarize` analyses a sweep on levels (a `grid`
//! design), read and checked at plan time like `[validation]`.
//!
//! ```toml
//! [levels]
//! output = "angle_deg"       # the output analysed (default: [validation] output, else the first primary output)
//! inputs = ["time.steps_per_collision"]   # the swept inputs that make a level (default: every input the grid varies)
//! cost = "wall_s"            # the output that measures a run's cost (default: wall_s when the model reports it;
//!                             # "cpu_s", the runner's CPU time of each run, is always allowed)
//!
//! [levels.convergence]       # bias against a reference level, GCI, recommended setting
//! reference = 80             # the reference level: a value of the swept input, or { input = value, ... }
//! refine = "time.steps_per_collision"     # the input of the Richardson / GCI series (default: the only swept input)
//! spacing = "inverse"        # the step h from the input: "value" (h = x) or "inverse" (h = 1/x); default: the reference is the finest
//! tolerance = 0.33           # |bias| that qualifies a level (default: the [validation] experiment's sd / 5)
//!
//! [levels.calibration]       # the input value where the mean reaches a target
//! input = "pp.rolling_friction"   # default: the only swept input
//! target = "experiment"      # a number, or "experiment" (the [validation] experiment mean; the default)
//! ```

use super::validation::{number, unknown};
use crate::error::InputError;
use std::path::Path;

/// The cost every run records whatever its model: its CPU seconds (a result row's `cpu_s`).
pub const CPU_S: &str = "cpu_s";

#[derive(Debug, Clone, PartialEq)]
pub struct LevelsSpec {
    pub output: Option<String>,
    pub inputs: Option<Vec<String>>,
    pub cost: Option<String>,
    pub convergence: Option<ConvergenceSpec>,
    pub calibration: Option<CalibrationSpec>,
}

/// A level named in a study file: the value of the only swept input, or values by input.
#[derive(Debug, Clone, PartialEq)]
pub enum LevelRef {
    Value(f64),
    Values(Vec<(String, f64)>),
}

/// How the refinement's step follows from the swept input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// `h = x` (a time step, a rest threshold).
    Value,
    /// `h = 1/x` (steps per collision, a stiffness).
    Inverse,
}

impl Spacing {
    pub fn h(self, x: f64) -> f64 {
        match self {
            Spacing::Value => x,
            Spacing::Inverse => 1.0 / x,
        }
    }
    pub fn as_str(self) -> &'static str {
        match self {
            Spacing::Value => "value",
            Spacing::Inverse => "inverse",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceSpec {
    pub reference: LevelRef,
    pub refine: Option<String>,
    pub spacing: Option<Spacing>,
    pub tolerance: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The `[validation]` experiment's mean.
    Experiment,
    Value(f64),
}

#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationSpec {
    pub input: Option<String>,
    pub target: Target,
}

const KEYS: [&str; 5] = ["output", "inputs", "cost", "convergence", "calibration"];
const CONVERGENCE_KEYS: [&str; 4] = ["reference", "refine", "spacing", "tolerance"];
const CALIBRATION_KEYS: [&str; 2] = ["input", "target"];

/// Parses the `[levels]` table (`value`) of `study_file`. Errors name the file and the field.
/// Whether the names are inputs and outputs of the study is for the caller to check.
pub fn parse_levels(value: &toml::Value, study_file: &Path) -> Result<LevelsSpec, InputError> {
    parse(value).map_err(|e| e.in_file(study_file))
}

fn table<'a>(v: &'a toml::Value, field: &str, keys: &[&str]) -> Result<&'a toml::Table, InputError> {
    let t = v.as_table().ok_or_else(|| InputError::new(field, "must be a table"))?;
    if let Some(k) = t.keys().find(|k| !keys.contains(&k.as_str())) {
        return Err(unknown(field, k, keys));
    }
    Ok(t)
}

fn name(v: Option<&toml::Value>, field: &str) -> Result<Option<String>, InputError> {
    match v {
        None => Ok(None),
        Some(toml::Value::String(s)) if !s.is_empty() => Ok(Some(s.clone())),
        Some(v) => Err(InputError::new(field, format!("{v} is not allowed: a name in quotes"))),
    }
}

fn parse(value: &toml::Value) -> Result<LevelsSpec, InputError> {
    let t = table(value, "levels", &KEYS)?;
    let inputs = match t.get("inputs") {
        None => None,
        Some(toml::Value::Array(a)) if !a.is_empty() => Some(
            a.iter()
                .map(|v| v.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| InputError::new("levels.inputs", "must be a list of input names"))?,
        ),
        Some(_) => return Err(InputError::new("levels.inputs", "must be a non-empty list of input names")),
    };
    let convergence = t
        .get("convergence")
        .map(|v| {
            let field = "levels.convergence";
            let c = table(v, field, &CONVERGENCE_KEYS)?;
            let reference = parse_level_ref(
                c.get("reference").ok_or_else(|| InputError::new(format!("{field}.reference"), "is missing: the reference level, e.g. 80 or { \"time.steps_per_collision\" = 80 }"))?,
                &format!("{field}.reference"),
            )?;
            let spacing = match c.get("spacing") {
                None => None,
                Some(toml::Value::String(s)) if s == "value" => Some(Spacing::Value),
                Some(toml::Value::String(s)) if s == "inverse" => Some(Spacing::Inverse),
                Some(v) => return Err(InputError::new(format!("{field}.spacing"), format!("{v} is not allowed: use \"value\" (h = x) or \"inverse\" (h = 1/x)"))),
            };
            let tolerance = c.get("tolerance").map(|v| number(v, &format!("{field}.tolerance"))).transpose()?;
            if let Some(tol) = tolerance
                && !(tol > 0.0 && tol.is_finite()) {
                    return Err(InputError::new(format!("{field}.tolerance"), format!("{tol} is outside the allowed range (0, inf)")));
                }
            Ok(ConvergenceSpec { reference, refine: name(c.get("refine"), &format!("{field}.refine"))?, spacing, tolerance })
        })
        .transpose()?;
    let calibration = t
        .get("calibration")
        .map(|v| {
            let field = "levels.calibration";
            let c = table(v, field, &CALIBRATION_KEYS)?;
            let target = match c.get("target") {
                None => Target::Experiment,
                Some(toml::Value::String(s)) if s == "experiment" => Target::Experiment,
                Some(v @ (toml::Value::Float(_) | toml::Value::Integer(_))) => {
                    let x = number(v, &format!("{field}.target"))?;
                    if !x.is_finite() {
                        return Err(InputError::new(format!("{field}.target"), "must be a finite number"));
                    }
                    Target::Value(x)
                }
                Some(v) => return Err(InputError::new(format!("{field}.target"), format!("{v} is not allowed: a number, or \"experiment\""))),
            };
            Ok(CalibrationSpec { input: name(c.get("input"), &format!("{field}.input"))?, target })
        })
        .transpose()?;
    Ok(LevelsSpec { output: name(t.get("output"), "levels.output")?, inputs, cost: name(t.get("cost"), "levels.cost")?, convergence, calibration })
}

/// A level: a number (the only swept input's value) or a table `{ input = value, ... }`.
pub fn parse_level_ref(v: &toml::Value, field: &str) -> Result<LevelRef, InputError> {
    match v {
        toml::Value::Table(t) if !t.is_empty() => Ok(LevelRef::Values(
            t.iter().map(|(k, v)| Ok((k.clone(), number(v, &format!("{field}.{k}"))?))).collect::<Result<_, InputError>>()?,
        )),
        toml::Value::Float(_) | toml::Value::Integer(_) => Ok(LevelRef::Value(number(v, field)?)),
        _ => Err(InputError::new(field, format!("{v} is not allowed: a value of the swept input, or {{ input = value, ... }}"))),
    }
}

/// The plan-time check of a study's `[levels]` table: its syntax, that the design is a grid, that
/// the names it uses are the study's varied inputs and the model's outputs, and that a target
/// taken from the experiment has a `[validation]` experiment to come from.
pub fn check(value: &toml::Value, grid: bool, varied: &[String], outputs: &[String], has_validation: bool) -> Result<LevelsSpec, InputError> {
    let spec = parse(value)?;
    if !grid {
        return Err(InputError::new("levels", "a per-level analysis needs a grid design (design.kind = \"grid\")"));
    }
    if spec.calibration.as_ref().is_some_and(|c| c.target == Target::Experiment) && !has_validation {
        return Err(InputError::new("levels.calibration.target", "is the [validation] experiment's mean by default, but the study has no [validation]: give a number"));
    }
    let is_input = |field: &str, n: &str| {
        if varied.iter().any(|v| v == n) {
            return Ok(());
        }
        let hint = crate::error::nearest(n, varied.iter().map(String::as_str)).map(|m| format!(" (did you mean {m:?}?)")).unwrap_or_default();
        Err(InputError::new(field, format!("{n:?} is not an input the grid varies{hint}; varied: {}", varied.join(", "))))
    };
    let is_output = |field: &str, n: &str| {
        if outputs.iter().any(|o| o == n) {
            return Ok(());
        }
        let hint = crate::error::nearest(n, outputs.iter().map(String::as_str)).map(|m| format!(" (did you mean {m:?}?)")).unwrap_or_default();
        Err(InputError::new(field, format!("{n:?} is not an output of the model{hint}; outputs: {}", outputs.join(", "))))
    };
    for n in spec.inputs.iter().flatten() {
        is_input("levels.inputs", n)?;
    }
    if let Some(o) = &spec.output {
        is_output("levels.output", o)?;
    }
    if let Some(o) = spec.cost.as_deref().filter(|&o| o != CPU_S) {
        is_output("levels.cost", o)?;
    }
    if let Some(c) = &spec.convergence {
        if let Some(r) = &c.refine {
            is_input("levels.convergence.refine", r)?;
        }
        if let LevelRef::Values(v) = &c.reference {
            for (n, _) in v {
                is_input(&format!("levels.convergence.reference.{n}"), n)?;
            }
        }
    }
    if let Some(i) = spec.calibration.as_ref().and_then(|c| c.input.as_ref()) {
        is_input("levels.calibration.input", i)?;
    }
    Ok(spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(s: &str) -> Result<LevelsSpec, InputError> {
        let t: toml::Table = toml::from_str(s).unwrap();
        parse_levels(&t["levels"], Path::new("studies/x.toml"))
    }

    #[test]
    fn full_table_parses() {
        let s = parse_str(
            "[levels]\noutput = \"y\"\ncost = \"steps\"\n[levels.convergence]\nreference = { h = 0.125 }\nspacing = \"value\"\ntolerance = 0.3\n[levels.calibration]\ntarget = 40.9\n",
        )
        .unwrap();
        let c = s.convergence.unwrap();
        assert_eq!(c.reference, LevelRef::Values(vec![("h".into(), 0.125)]));
        assert_eq!((c.spacing, c.tolerance), (Some(Spacing::Value), Some(0.3)));
        assert_eq!(s.calibration.unwrap().target, Target::Value(40.9));
        assert_eq!(parse_str("[levels]\n[levels.calibration]\n").unwrap().calibration.unwrap().target, Target::Experiment);
    }

    #[test]
    fn bad_input_names_the_field_and_what_is_allowed() {
        let e = parse_str("[levels]\noutptu = \"y\"").unwrap_err();
        assert_eq!(e.field, "levels.outptu");
        assert!(e.message.contains("did you mean `output`"), "{}", e.message);
        assert_eq!(e.file.as_deref(), Some(Path::new("studies/x.toml")));
        let e = parse_str("[levels.convergence]\nreference = 1\nspacing = \"log\"").unwrap_err();
        assert_eq!(e.field, "levels.convergence.spacing");
        assert!(e.message.contains("\"value\""), "{}", e.message);
        assert_eq!(parse_str("[levels.convergence]\nspacing = \"value\"").unwrap_err().field, "levels.convergence.reference");
        assert_eq!(parse_str("[levels.convergence]\nreference = 1\ntolerance = -1").unwrap_err().field, "levels.convergence.tolerance");
        assert_eq!(parse_str("[levels.calibration]\ntarget = \"mean\"").unwrap_err().field, "levels.calibration.target");
        let t: toml::Table = toml::from_str("[levels]\ninputs = [\"hh\"]").unwrap();
        let e = check(&t["levels"], true, &["h".into()], &["y".into()], true).unwrap_err();
        assert!(e.message.contains("did you mean \"h\"") && e.field == "levels.inputs", "{}", e.message);
        let e = check(&t["levels"], false, &["h".into()], &["y".into()], true).unwrap_err();
        assert_eq!(e.field, "levels");
        let t: toml::Table = toml::from_str("[levels.calibration]").unwrap();
        let e = check(&t["levels"], true, &["h".into()], &["y".into()], false).unwrap_err();
        assert_eq!(e.field, "levels.calibration.target");
    }
}
