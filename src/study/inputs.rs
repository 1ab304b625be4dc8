//! A study's inputs: each fixed or drawn from a distribution, checked against its physical range.
//!
//! Inputs are written as a tree in the study file (`[inputs.pp] restitution = {...}`) and named by
//! their dotted path (`pp.restitution`), the form a model's [`crate::model::Model::input_names`]
//! uses. A leaf is a number (fixed) or a table with a `dist` key.

use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// How one input is given in the study file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "dist", rename_all = "snake_case", deny_unknown_fields)]
pub enum Dist {
    Fixed {
        value: f64,
    },
    Uniform {
        min: f64,
        max: f64,
    },
    Normal {
        mean: f64,
        sd: f64,
    },
    /// A normal truncated to `mean +/- sigmas * sd`, to `[min, max]` and to the physical range,
    /// whichever are given (the intersection of all of them).
    TruncatedNormal {
        mean: f64,
        sd: f64,
        #[serde(default)]
        sigmas: Option<f64>,
        #[serde(default)]
        min: Option<f64>,
        #[serde(default)]
        max: Option<f64>,
    },
    /// Equally likely listed values (a grid design takes exactly these as its levels).
    Values {
        values: Vec<f64>,
    },
}

impl Dist {
    pub fn is_fixed(&self) -> bool {
        matches!(self, Dist::Fixed { .. })
    }
}

/// The physically allowed values of an input, known from its name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalRange {
    pub lo: f64,
    pub lo_open: bool,
    pub hi: f64,
    pub hi_open: bool,
}

impl PhysicalRange {
    const ANY: PhysicalRange =
        PhysicalRange { lo: f64::NEG_INFINITY, lo_open: true, hi: f64::INFINITY, hi_open: true };

    /// Restitution is in (0, 1]; a friction angle in degrees is in [0, 90); anything else is free.
    pub fn of(name: &str) -> PhysicalRange {
        let leaf = name.rsplit('.').next().unwrap_or(name);
        if leaf == "restitution" {
            PhysicalRange { lo: 0.0, lo_open: true, hi: 1.0, hi_open: false }
        } else if leaf.ends_with("friction_deg") {
            PhysicalRange { lo: 0.0, lo_open: false, hi: 90.0, hi_open: true }
        } else if leaf.ends_with("delay_s") {
            PhysicalRange { lo: 0.0, lo_open: false, hi: f64::INFINITY, hi_open: true }
        } else {
            PhysicalRange::ANY
        }
    }

    pub fn is_bounded(&self) -> bool {
        self.lo.is_finite() || self.hi.is_finite()
    }

    pub fn contains(&self, x: f64) -> bool {
        let above = if self.lo_open { x > self.lo } else { x >= self.lo };
        let below = if self.hi_open { x < self.hi } else { x <= self.hi };
        above && below
    }
}

impl std::fmt::Display for PhysicalRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let open = if self.lo_open { '(' } else { '[' };
        let close = if self.hi_open { ')' } else { ']' };
        let lo = if self.lo.is_finite() { self.lo.to_string() } else { "-inf".into() };
        let hi = if self.hi.is_finite() { self.hi.to_string() } else { "inf".into() };
        write!(f, "{open}{lo}, {hi}{close}")
    }
}

/// One input of a study, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Dotted name, as the model knows it.
    pub name: String,
    pub dist: Dist,
    pub range: PhysicalRange,
}

impl Input {
    /// Checks a distribution against the input's physical range. Errors name `inputs.<name>.<field>`.
    pub fn new(name: &str, dist: Dist) -> Result<Input, InputError> {
        let range = PhysicalRange::of(name);
        let field = |f: &str| format!("inputs.{name}.{f}");
        let finite = |f: &str, x: f64| {
            if x.is_finite() { Ok(()) } else { Err(InputError::new(field(f), format!("{x} is not a finite number"))) }
        };
        let in_range = |f: &str, x: f64| {
            if range.contains(x) {
                Ok(())
            } else {
                Err(InputError::new(
                    field(f),
                    format!("{x} is outside the physical range of {name}, {range}"),
                ))
            }
        };
        let positive_sd = |sd: f64| {
            finite("sd", sd)?;
            if sd > 0.0 {
                Ok(())
            } else {
                Err(InputError::new(field("sd"), format!("sd = {sd}: a standard deviation must be > 0")))
            }
        };
        match &dist {
            Dist::Fixed { value } => {
                finite("value", *value)?;
                in_range("value", *value)?;
            }
            Dist::Uniform { min, max } => {
                finite("min", *min)?;
                finite("max", *max)?;
                if min >= max {
                    return Err(InputError::new(field("max"), format!("max = {max} must be > min = {min}")));
                }
                in_range("min", *min)?;
                in_range("max", *max)?;
            }
            Dist::Normal { mean, sd } => {
                finite("mean", *mean)?;
                positive_sd(*sd)?;
                if range.is_bounded() {
                    return Err(InputError::new(
                        field("dist"),
                        format!(
                            "a normal is unbounded but {name} must lie in {range}; use dist = \"truncated_normal\""
                        ),
                    ));
                }
            }
            Dist::TruncatedNormal { mean, sd, sigmas, min, max } => {
                finite("mean", *mean)?;
                positive_sd(*sd)?;
                if let Some(k) = sigmas {
                    if !(k.is_finite() && *k > 0.0) {
                        return Err(InputError::new(field("sigmas"), format!("sigmas = {k} must be > 0")));
                    }
                }
                let (lo, hi) = truncation_bounds(&range, *mean, *sd, *sigmas, *min, *max);
                if !(lo < hi) {
                    return Err(InputError::new(
                        field("sigmas"),
                        format!(
                            "the truncation is empty: mean +/- sigmas*sd, [min, max] and the physical range {range} do not overlap (lower {lo}, upper {hi})"
                        ),
                    ));
                }
            }
            Dist::Values { values } => {
                if values.is_empty() {
                    return Err(InputError::new(field("values"), "the list of values is empty"));
                }
                for v in values {
                    finite("values", *v)?;
                    in_range("values", *v)?;
                }
            }
        }
        Ok(Input { name: name.to_string(), dist, range })
    }

    pub fn is_fixed(&self) -> bool {
        self.dist.is_fixed()
    }
}

/// The interval a truncated normal is restricted to: `mean +/- sigmas*sd`, `[min, max]` and the
/// physical range, intersected.
pub fn truncation_bounds(
    range: &PhysicalRange,
    mean: f64,
    sd: f64,
    sigmas: Option<f64>,
    min: Option<f64>,
    max: Option<f64>,
) -> (f64, f64) {
    let mut lo = range.lo;
    let mut hi = range.hi;
    if let Some(k) = sigmas {
        lo = lo.max(mean - k * sd);
        hi = hi.min(mean + k * sd);
    }
    if let Some(m) = min {
        lo = lo.max(m);
    }
    if let Some(m) = max {
        hi = hi.min(m);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_follow_the_name() {
        assert!(PhysicalRange::of("pp.restitution").contains(1.0));
        assert!(!PhysicalRange::of("pp.restitution").contains(0.0));
        assert!(!PhysicalRange::of("pw.static_friction_deg").contains(90.0));
        assert!(PhysicalRange::of("x1").contains(-1e300));
    }

    #[test]
    fn truncation_intersects_sigmas_and_physical_range() {
        // pw.dynamic_friction_deg of table 1: 16.5 +/- 3 * 7.35 reaches below 0 degrees.
        let r = PhysicalRange::of("pw.dynamic_friction_deg");
        let (lo, hi) = truncation_bounds(&r, 16.5, 7.35, Some(3.0), None, None);
        assert_eq!(lo, 0.0);
        assert!((hi - 38.55).abs() < 1e-12);
    }

    #[test]
    fn bad_distributions_are_refused_with_their_field() {
        let e = Input::new("pp.restitution", Dist::Fixed { value: 1.2 }).unwrap_err();
        assert_eq!(e.field, "inputs.pp.restitution.value");
        let e = Input::new("x1", Dist::Normal { mean: 0.0, sd: -1.0 }).unwrap_err();
        assert_eq!(e.field, "inputs.x1.sd");
        let e = Input::new(
            "pp.restitution",
            Dist::TruncatedNormal { mean: 1.5, sd: 0.1, sigmas: Some(3.0), min: None, max: None },
        )
        .unwrap_err();
        assert!(e.message.contains("empty"), "{}", e.message);
    }
}
