//! A study's inputs: each fixed or drawn from a distribution, checked against its physical range.
//!
//! Inputs are written as a tree in the study file (`[inputs.pp] restitution = {...}`) and named by
//! their dotted path (`pp.restitution`), the form a model's [`crate::model::Model::input_names`]
//! uses. A leaf is a number (fixed) or a table with a `dist` key, and optionally a `kind`.

use super::sampling::Marginal;
use crate::error::InputError;
use serde::{Deserialize, Serialize};

/// How one input is given in the study file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "dist", rename_all = "snake_case", deny_unknown_fields)]
pub enum Dist {
    Fixed {
        value: f64,
    },
    /// Uniform on `[low, high)`.
    Uniform {
        low: f64,
        high: f64,
    },
    Normal {
        mean: f64,
        sd: f64,
    },
    /// A normal truncated to `mean +/- k sd`, to `[low, high]` and to the physical range,
    /// whichever are given (the intersection of all of them).
    TruncatedNormal {
        mean: f64,
        sd: f64,
        #[serde(default)]
        k: Option<f64>,
        #[serde(default)]
        low: Option<f64>,
        #[serde(default)]
        high: Option<f64>,
    },
    /// Equally likely listed values (a grid design takes exactly these as its levels).
    Values {
        values: Vec<f64>,
    },
    /// Given values, one per parameter sample in order: sample `i` takes `values[i]`. Not a
    /// dimension of the design (the design's points vary the other inputs), so a study can
    /// place runs where it chooses (a calibration's next round at posterior draws).
    Points {
        values: Vec<f64>,
    },
    /// The value another input of the study takes in the same run: two inputs that must move
    /// together (a material's rolling friction on particles and walls) are one dimension of
    /// the design, not two crossed ones.
    SameAs {
        input: String,
    },
}

impl Dist {
    /// The input this one copies, for a `same_as` input.
    pub fn same_as(&self) -> Option<&str> {
        match self {
            Dist::SameAs { input } => Some(input),
            _ => None,
        }
    }

    pub fn is_fixed(&self) -> bool {
        matches!(self, Dist::Fixed { .. })
    }

    /// Drawn by the design: neither fixed nor tied to another input.
    pub fn is_varied(&self) -> bool {
        !matches!(self, Dist::Fixed { .. } | Dist::SameAs { .. })
    }
}

/// What a drawn input's uncertainty is in the experiment being predicted (Oberkampf & Roy
/// 2010, ch. 2 and 13): one value there that is not known (epistemic), or a value that changes
/// from trial to trial (aleatory). A nested design draws the first in its outer loop and varies
/// the second, with the placement, in its inner one; a validation compares only the second
/// with the experiment's trial-to-trial spread.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// The default for every drawn input: the inputs of uq's models are properties of one
    /// material, one apparatus or one numerical setting, which an experiment's trials share.
    #[default]
    FixedUnknown,
    Varies,
}

impl Kind {
    pub fn is_fixed_unknown(&self) -> bool {
        *self == Kind::FixedUnknown
    }

    /// Parses the `kind` of `inputs.<name>`.
    pub fn parse(name: &str, v: &toml::Value) -> Result<Kind, InputError> {
        let field = format!("inputs.{name}.kind");
        let allowed = "allowed: \"fixed_unknown\" (one value in the experiment, not known; the default) or \"varies\" (from trial to trial)";
        match v.as_str() {
            Some("fixed_unknown") => Ok(Kind::FixedUnknown),
            Some("varies") => Ok(Kind::Varies),
            Some(other) => Err(InputError::new(field, format!("{other:?} is not a kind of uncertainty; {allowed}"))),
            None => Err(InputError::new(field, format!("expected a string, found a {}; {allowed}", v.type_str()))),
        }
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

    /// Restitution is in (0, 1]; a friction angle in degrees is in [0, 90); a rolling friction
    /// coefficient or damping ratio is in [0, 1]; a delay or a noise sd is >= 0; anything else is
    /// free (a scene checks its own fields again for every planned run).
    pub fn of(name: &str) -> PhysicalRange {
        let leaf = name.rsplit('.').next().unwrap_or(name);
        if leaf == "restitution" {
            PhysicalRange { lo: 0.0, lo_open: true, hi: 1.0, hi_open: false }
        } else if leaf.ends_with("friction_deg") {
            PhysicalRange { lo: 0.0, lo_open: false, hi: 90.0, hi_open: true }
        } else if let Some(c) = uq_scene::fields::choices(leaf) {
            PhysicalRange { lo: 0.0, lo_open: false, hi: (c.len() - 1) as f64, hi_open: false }
        } else if leaf == "rolling_friction" || leaf == "rolling_damping" {
            PhysicalRange { lo: 0.0, lo_open: false, hi: 1.0, hi_open: false }
        } else if leaf == "delay_s" || leaf == "noise_sd" {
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

/// One input of a study, validated, with the distribution it is sampled from.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Dotted name, as the model knows it.
    pub name: String,
    pub dist: Dist,
    pub range: PhysicalRange,
    pub marginal: Marginal,
    /// Its kind of uncertainty (a tied input's is its source's; a fixed one is known).
    pub kind: Kind,
}

impl Input {
    /// Checks a distribution against the input's physical range (the distribution's own
    /// parameters are checked by [`Marginal::new`]). Errors name `inputs.<name>.<field>`.
    pub fn new(name: &str, dist: Dist) -> Result<Input, InputError> {
        let range = PhysicalRange::of(name);
        let field = |f: &str| format!("inputs.{name}.{f}");
        let in_range = |f: &str, x: f64| {
            if range.contains(x) || !x.is_finite() {
                Ok(())
            } else {
                Err(InputError::new(field(f), format!("{x} is outside the physical range of {name}, {range}")))
            }
        };
        if let Some(choices) = uq_scene::fields::choices(name.rsplit('.').next().unwrap_or(name)) {
            let listed: Vec<String> = choices.iter().enumerate().map(|(i, c)| format!("{i} ({c})")).collect();
            let index = |f: &str, x: f64| {
                if x.fract() == 0.0 && x >= 0.0 && (x as usize) < choices.len() {
                    Ok(())
                } else {
                    Err(InputError::new(field(f), format!("{x} is not a choice of {name}; allowed: {}", listed.join(", "))))
                }
            };
            match &dist {
                Dist::Fixed { value } => index("value", *value)?,
                Dist::Values { values } => values.iter().try_for_each(|v| index("values", *v))?,
                _ => {
                    return Err(InputError::new(
                        field("dist"),
                        format!("{name} is a choice ({}): give it a fixed index or dist = \"values\"", listed.join(", ")),
                    ));
                }
            }
        }
        match &dist {
            Dist::Fixed { value } => in_range("value", *value)?,
            Dist::Uniform { low, high } => {
                in_range("low", *low)?;
                in_range("high", *high)?;
            }
            Dist::Normal { .. } if range.is_bounded() => {
                return Err(InputError::new(
                    field("dist"),
                    format!("a normal is unbounded but {name} must lie in {range}: use dist = \"truncated_normal\""),
                ));
            }
            Dist::Values { values } | Dist::Points { values } => {
                for v in values {
                    in_range("values", *v)?;
                }
            }
            // A mean outside the physical range is a mistake in the file, not a distribution to
            // repair by cutting it: the cut would move its mean to wherever the range ends.
            Dist::TruncatedNormal { mean, .. } => in_range("mean", *mean)?,
            Dist::Normal { .. } => {}
            Dist::SameAs { .. } => unreachable!("a same_as input is built by Input::tied"),
        }
        let marginal = Marginal::new(&format!("inputs.{name}"), &dist, &range)?;
        Ok(Input { name: name.to_string(), dist, range, marginal, kind: Kind::default() })
    }

    /// The input with its kind of uncertainty as the study file gives it (`None`: the default).
    /// A fixed input is known, and a tied one takes its source's kind: neither takes one.
    pub fn with_kind(mut self, kind: Option<Kind>) -> Result<Input, InputError> {
        let Some(kind) = kind else { return Ok(self) };
        let why = match self.dist {
            Dist::Fixed { .. } => Some("a fixed input is known: only a drawn input has a kind of uncertainty"),
            Dist::SameAs { .. } => Some("a same_as input takes the kind of the input it copies"),
            _ => None,
        };
        if let Some(why) = why {
            return Err(InputError::new(format!("inputs.{}.kind", self.name), why));
        }
        self.kind = kind;
        Ok(self)
    }

    /// An input whose value is `source`'s in every run; it takes `source`'s distribution, which
    /// must lie in its own physical range. `source` is one of `inputs` (the untied ones).
    pub fn tied(name: &str, source: &str, inputs: &[Input]) -> Result<Input, InputError> {
        let field = format!("inputs.{name}.input");
        let Some(src) = inputs.iter().find(|i| i.name == source) else {
            let names: Vec<&str> = inputs.iter().map(|i| i.name.as_str()).collect();
            let known = match crate::error::nearest(source, names.iter().copied()) {
                _ if names.is_empty() => "the study has no fixed or drawn input to name".to_string(),
                Some(n) => format!("did you mean {n}? same_as names one of: {}", names.join(", ")),
                None => format!("same_as names one of: {}", names.join(", ")),
            };
            return Err(InputError::new(field, format!("{source:?} is not an input of this study that is fixed or drawn ({known})")));
        };
        let range = PhysicalRange::of(name);
        let (lo, hi) = src.marginal.support();
        if !(range.contains(lo) && range.contains(hi)) {
            return Err(InputError::new(
                field,
                format!("{source} reaches [{lo}, {hi}], outside the physical range of {name}, {range}"),
            ));
        }
        let dist = Dist::SameAs { input: source.to_string() };
        Ok(Input { name: name.to_string(), dist, range, marginal: src.marginal.clone(), kind: src.kind })
    }

    pub fn is_fixed(&self) -> bool {
        self.dist.is_fixed()
    }

    pub fn is_varied(&self) -> bool {
        self.dist.is_varied()
    }

    /// The input this one copies, if it is tied.
    pub fn source(&self) -> Option<&str> {
        match &self.dist {
            Dist::SameAs { input } => Some(input),
            _ => None,
        }
    }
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
    fn truncation_intersects_k_sd_and_the_physical_range() {
        // pw.dynamic_friction_deg of table 1: 16.5 - 3 * 7.35 reaches below 0 degrees.
        let i = Input::new(
            "pw.dynamic_friction_deg",
            Dist::TruncatedNormal { mean: 16.5, sd: 7.35, k: Some(3.0), low: None, high: None },
        )
        .unwrap();
        let (lo, hi) = i.marginal.support();
        assert_eq!(lo, 0.0);
        assert!((hi - 38.55).abs() < 1e-12, "{hi}");
    }

    #[test]
    fn a_mean_or_a_whole_range_outside_the_physical_range_is_refused() {
        let e = Input::new("pp.static_friction_deg", Dist::TruncatedNormal { mean: 95.0, sd: 3.82, k: Some(3.0), low: None, high: None }).unwrap_err();
        assert_eq!(e.field, "inputs.pp.static_friction_deg.mean");
        assert!(e.message.contains("95") && e.message.contains("[0, 90)"), "{e}");
        // Inside, but reaching past 90: cut there, its own mean below the parent's.
        let i = Input::new("pp.static_friction_deg", Dist::TruncatedNormal { mean: 88.0, sd: 3.82, k: Some(3.0), low: None, high: None }).unwrap();
        assert!(i.marginal.support().1 <= 90.0 && i.marginal.moments().0 < 88.0);
        // A range that lies wholly outside, whatever the mean: nothing to sample.
        let e = Input::new("pw.restitution", Dist::TruncatedNormal { mean: 0.9, sd: 0.01, k: Some(3.0), low: Some(1.2), high: Some(1.5) }).unwrap_err();
        assert!(e.field.starts_with("inputs.pw.restitution"), "{e}");
        let e = Input::new("pp.rolling_friction", Dist::Uniform { low: 0.5, high: 1.5 }).unwrap_err();
        assert_eq!(e.field, "inputs.pp.rolling_friction.high");
        assert!(e.message.contains("[0, 1]"), "{e}");
    }

    #[test]
    fn bad_distributions_are_refused_with_their_field() {
        let e = Input::new("pp.restitution", Dist::Fixed { value: 1.2 }).unwrap_err();
        assert_eq!(e.field, "inputs.pp.restitution.value");
        let e = Input::new("x1", Dist::Normal { mean: 0.0, sd: -1.0 }).unwrap_err();
        assert_eq!(e.field, "inputs.x1.sd");
        let e = Input::new(
            "pp.restitution",
            Dist::TruncatedNormal { mean: 1.5, sd: 0.1, k: Some(3.0), low: None, high: None },
        )
        .unwrap_err();
        assert_eq!(e.field, "inputs.pp.restitution.mean");
        assert!(e.message.contains("outside the physical range"), "{}", e.message);
    }
}
