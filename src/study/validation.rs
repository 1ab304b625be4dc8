//! The `[validation]` table of a study file: what a summary compares against.
//!
//! ```toml
//! [validation]
//! output = "angle_deg"                         # the output compared with the experiment
//! experiment = "table2.experiment"             # figures from studies/reference/paper.toml ...
//! # experiment = { n = 500, min = 35.6, max = 46.3, mean = 40.9, sd = 1.65 }   # ... or inline
//! simulation = "table2.simulation_parameters"  # the study's own simulation figures (optional)
//! assume = "normal"                            # the experiment's distribution: normal | truncated_normal
//! u_num = 0.35                                 # numerical uncertainty of the output (optional), or
//! # u_num = { value = 0.35, source = "results/numerics: dt/t_c 1/20 vs 1/80" }
//! # u_num = { from = ["results/numerics-dt", "results/numerics-stiffness"] }   # levels studies
//! #   (each at this study's own value of its swept input, or `level = [20, 2e8]`, one per folder)
//! outputs = ["angle_deg", "angle_fit_deg"]     # outputs to analyse (optional; default: all)
//! ```
//!
//! A string reference names a table of the study's figures, which are compiled into uq
//! (`studies/reference/paper.toml`), so a frozen `study.toml` in a results folder resolves the
//! same way wherever it is summarized.

use crate::error::{InputError, nearest};
use std::path::Path;

/// The source study's figures, built in.
pub const PAPER_TOML: &str = include_str!("../../studies/reference/paper.toml");

/// Summary figures of a distribution as a paper reports them (table 2's columns).
#[derive(Debug, Clone, PartialEq)]
pub struct Figures {
    /// Where they come from: the reference (`table2.experiment`) or `inline`.
    pub source: String,
    pub n: Option<u64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub mean: f64,
    pub sd: f64,
}

/// The distribution assumed for the experiment, of which only summary figures are known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Assumption {
    /// A normal with the experiment's mean and sd.
    Normal,
    /// That normal truncated to the experiment's reported min and max.
    TruncatedNormal,
}

impl Assumption {
    pub fn describe(self, f: &Figures) -> String {
        match self {
            Assumption::Normal => format!("normal(mean {}, sd {})", f.mean, f.sd),
            Assumption::TruncatedNormal => format!(
                "normal(mean {}, sd {}) truncated to [{}, {}]",
                f.mean,
                f.sd,
                f.min.unwrap_or(f64::NEG_INFINITY),
                f.max.unwrap_or(f64::INFINITY)
            ),
        }
    }
}

/// The numerical uncertainty `u_num` of V&V 20 and where it was estimated.
#[derive(Debug, Clone, PartialEq)]
pub struct Unum {
    pub value: f64,
    pub source: Option<String>,
}

/// `u_num = { from = [<results folders>], level = [...] }`: taken when summarizing from the
/// convergence analyses of other (levels) studies, see `uq::summary::levels::u_num_from`.
#[derive(Debug, Clone, PartialEq)]
pub struct UnumFrom {
    /// The results folders, relative to the current directory (as `uq summarize`'s own argument).
    pub folders: Vec<String>,
    /// The level of each folder this study's setting is; `None`: the study's own value of the
    /// folder's swept input, read from its plan or scene when summarizing.
    pub levels: Option<Vec<super::levels_spec::LevelRef>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ValidationSpec {
    pub output: String,
    pub experiment: Figures,
    pub simulation: Option<Figures>,
    pub assume: Assumption,
    pub u_num: Option<Unum>,
    /// Where `u_num` is to be read from, when the study names a levels study instead of a number.
    pub u_num_from: Option<UnumFrom>,
    /// Outputs to analyse; `None` means every output.
    pub outputs: Option<Vec<String>>,
}

impl ValidationSpec {
    /// The experiment's distribution as the spec assumes it.
    pub fn experiment_distribution(&self) -> crate::stats::Distribution {
        use crate::stats::{Distribution, Normal, TruncatedNormal};
        let e = &self.experiment;
        match self.assume {
            Assumption::Normal => {
                Distribution::Normal(Normal::new("validation.experiment", e.mean, e.sd).expect("checked when parsed"))
            }
            Assumption::TruncatedNormal => {
                let (lo, hi) = (e.min.unwrap_or(f64::NEG_INFINITY), e.max.unwrap_or(f64::INFINITY));
                Distribution::TruncatedNormal(
                    TruncatedNormal::new("validation.experiment", e.mean, e.sd, f64::INFINITY, (lo, hi)).expect("checked when parsed"),
                )
            }
        }
    }
}

const KEYS: [&str; 6] = ["output", "experiment", "simulation", "assume", "u_num", "outputs"];
const FIGURE_KEYS: [&str; 5] = ["n", "min", "max", "mean", "sd"];

/// Parses the `[validation]` table (`value`) of `study_file`. Errors name the file and the field.
/// Whether `output` (and `outputs`) are outputs of the study's model is for the caller to check.
pub fn parse_validation(value: &toml::Value, study_file: &Path) -> Result<ValidationSpec, InputError> {
    parse(value).map_err(|e| e.in_file(study_file))
}

fn parse(value: &toml::Value) -> Result<ValidationSpec, InputError> {
    let table = value.as_table().ok_or_else(|| InputError::new("validation", "must be a table"))?;
    for key in table.keys() {
        if !KEYS.contains(&key.as_str()) {
            return Err(unknown("validation", key, &KEYS));
        }
    }
    let output = match table.get("output") {
        Some(toml::Value::String(s)) if !s.is_empty() => s.clone(),
        Some(_) => return Err(InputError::new("validation.output", "must be an output's name, e.g. \"angle_deg\"")),
        None => return Err(InputError::new("validation.output", "is missing: name the output compared with the experiment")),
    };
    let experiment = figures(
        table.get("experiment").ok_or_else(|| {
            InputError::new("validation.experiment", "is missing: a reference such as \"table2.experiment\" or { mean, sd, ... }")
        })?,
        "validation.experiment",
    )?;
    let simulation = table.get("simulation").map(|v| figures(v, "validation.simulation")).transpose()?;
    let assume = match table.get("assume") {
        None => Assumption::Normal,
        Some(toml::Value::String(s)) if s == "normal" => Assumption::Normal,
        Some(toml::Value::String(s)) if s == "truncated_normal" => {
            if experiment.min.is_none() || experiment.max.is_none() {
                return Err(InputError::new("validation.assume", "truncated_normal needs the experiment's min and max"));
            }
            Assumption::TruncatedNormal
        }
        Some(v) => return Err(InputError::new("validation.assume", format!("{v} is not allowed: use \"normal\" or \"truncated_normal\""))),
    };
    let (u_num, u_num_from) = match table.get("u_num") {
        Some(v) => u_num(v, "validation.u_num")?,
        None => (None, None),
    };
    let outputs = match table.get("outputs") {
        None => None,
        Some(toml::Value::Array(a)) if !a.is_empty() => Some(
            a.iter()
                .map(|v| v.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| InputError::new("validation.outputs", "must be a list of output names"))?,
        ),
        Some(_) => return Err(InputError::new("validation.outputs", "must be a non-empty list of output names")),
    };
    Ok(ValidationSpec { output, experiment, simulation, assume, u_num, u_num_from, outputs })
}

pub(crate) fn unknown(field: &str, key: &str, allowed: &[&str]) -> InputError {
    let hint = nearest(key, allowed.iter().copied()).map(|n| format!(" (did you mean `{n}`?)")).unwrap_or_default();
    InputError::new(format!("{field}.{key}"), format!("unknown key{hint}; allowed: {}", allowed.join(", ")))
}

/// A `u_num` value in any of its forms (a number, `{ value, source }`, `{ from, level }`), at
/// `field`: a value, or where it is to be read from.
pub(crate) fn u_num(v: &toml::Value, field: &str) -> Result<(Option<Unum>, Option<UnumFrom>), InputError> {
    match v {
        toml::Value::Table(t) if t.contains_key("from") => Ok((None, Some(parse_u_num_from(t, field)?))),
        other => Ok((Some(parse_u_num(other, field)?), None)),
    }
}

fn parse_u_num_from(t: &toml::Table, field: &str) -> Result<UnumFrom, InputError> {
    if let Some(k) = t.keys().find(|k| *k != "from" && *k != "level") {
        return Err(unknown(field, k, &["from", "level"]));
    }
    let folder = |v: &toml::Value| match v {
        toml::Value::String(s) if !s.is_empty() => Ok(s.clone()),
        _ => Err(InputError::new(format!("{field}.from"), "must name results folders, e.g. [\"results/numerics-dt\", \"results/numerics-stiffness\"]")),
    };
    let folders: Vec<String> = match t.get("from") {
        Some(toml::Value::Array(a)) if !a.is_empty() => a.iter().map(folder).collect::<Result<_, _>>()?,
        Some(v @ toml::Value::String(_)) => vec![folder(v)?],
        _ => return Err(InputError::new(format!("{field}.from"), "must name results folders, e.g. [\"results/numerics-dt\", \"results/numerics-stiffness\"]")),
    };
    let parse = |v: &toml::Value| super::levels_spec::parse_level_ref(v, &format!("{field}.level"));
    let levels = match t.get("level") {
        None => None,
        Some(toml::Value::Array(a)) if a.len() == folders.len() => Some(a.iter().map(parse).collect::<Result<_, _>>()?),
        Some(toml::Value::Array(a)) => {
            return Err(InputError::new(format!("{field}.level"), format!("gives {} levels for {} folders: one level per folder", a.len(), folders.len())));
        }
        Some(v) if folders.len() == 1 => Some(vec![parse(v)?]),
        Some(_) => return Err(InputError::new(format!("{field}.level"), "must be a list, one level per folder")),
    };
    Ok(UnumFrom { folders, levels })
}

fn parse_u_num(v: &toml::Value, field: &str) -> Result<Unum, InputError> {
    let (value, source) = match v {
        toml::Value::Table(t) => {
            for key in t.keys() {
                if key != "value" && key != "source" {
                    return Err(unknown(field, key, &["value", "source"]));
                }
            }
            let value = t.get("value").ok_or_else(|| InputError::new(format!("{field}.value"), "is missing"))?;
            let source = match t.get("source") {
                None => None,
                Some(toml::Value::String(s)) => Some(s.clone()),
                Some(_) => return Err(InputError::new(format!("{field}.source"), "must be a string")),
            };
            (number(value, &format!("{field}.value"))?, source)
        }
        other => (number(other, field)?, None),
    };
    if !(value >= 0.0 && value.is_finite()) {
        return Err(InputError::new(field, format!("{value} is outside the allowed range [0, inf)")));
    }
    Ok(Unum { value, source })
}

pub(crate) fn number(v: &toml::Value, field: &str) -> Result<f64, InputError> {
    match v {
        toml::Value::Float(x) => Ok(*x),
        toml::Value::Integer(i) => Ok(*i as f64),
        _ => Err(InputError::new(field, format!("{v} is not a number"))),
    }
}

/// Figures given inline, or a reference into the built-in paper figures.
pub(crate) fn figures(v: &toml::Value, field: &str) -> Result<Figures, InputError> {
    match v {
        toml::Value::String(reference) => {
            let paper: toml::Table = toml::from_str(PAPER_TOML).expect("the built-in paper.toml parses");
            let table = lookup(&paper, reference).ok_or_else(|| {
                let known = figure_tables(&paper);
                let hint = nearest(reference, known.iter().map(String::as_str))
                    .map(|n| format!(" (did you mean \"{n}\"?)"))
                    .unwrap_or_default();
                InputError::new(field, format!("\"{reference}\" is not a table of the study's figures{hint}; known: {}", known.join(", ")))
            })?;
            figure_table(table, field, reference)
        }
        toml::Value::Table(t) => figure_table(t, field, "inline"),
        _ => Err(InputError::new(field, "must be a reference such as \"table2.experiment\" or a table { n, min, max, mean, sd }")),
    }
}

fn lookup<'a>(table: &'a toml::Table, dotted: &str) -> Option<&'a toml::Table> {
    dotted.split('.').try_fold(table, |t, key| t.get(key)?.as_table())
}

/// The dotted names of the paper's tables that carry a mean and an sd.
fn figure_tables(paper: &toml::Table) -> Vec<String> {
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<String>) {
        if t.contains_key("mean") && t.contains_key("sd") && t.contains_key("n") {
            out.push(prefix.to_string());
        }
        for (k, v) in t {
            if let Some(sub) = v.as_table() {
                let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                walk(&name, sub, out);
            }
        }
    }
    let mut out = Vec::new();
    walk("", paper, &mut out);
    out
}

fn figure_table(t: &toml::Table, field: &str, source: &str) -> Result<Figures, InputError> {
    for key in t.keys() {
        if !FIGURE_KEYS.contains(&key.as_str()) {
            return Err(unknown(field, key, &FIGURE_KEYS));
        }
    }
    let get = |k: &str| t.get(k).map(|v| number(v, &format!("{field}.{k}"))).transpose();
    let mean = get("mean")?.ok_or_else(|| InputError::new(format!("{field}.mean"), "is missing"))?;
    let sd = get("sd")?.ok_or_else(|| InputError::new(format!("{field}.sd"), "is missing"))?;
    if !mean.is_finite() {
        return Err(InputError::new(format!("{field}.mean"), "must be a finite number"));
    }
    if !(sd > 0.0 && sd.is_finite()) {
        return Err(InputError::new(format!("{field}.sd"), format!("{sd} is outside the allowed range (0, inf)")));
    }
    let n = match t.get("n") {
        None => None,
        Some(toml::Value::Integer(i)) if *i >= 2 => Some(*i as u64),
        Some(v) => return Err(InputError::new(format!("{field}.n"), format!("{v} is not allowed: an integer >= 2"))),
    };
    let (min, max) = (get("min")?, get("max")?);
    if let (Some(lo), Some(hi)) = (min, max)
        && !(lo <= mean && mean <= hi) {
            return Err(InputError::new(field, format!("min {lo} <= mean {mean} <= max {hi} does not hold")));
        }
    Ok(Figures { source: source.to_string(), n, min, max, mean, sd })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(s: &str) -> Result<ValidationSpec, InputError> {
        let t: toml::Table = toml::from_str(s).unwrap();
        parse_validation(&t["validation"], Path::new("studies/x.toml"))
    }

    #[test]
    fn references_resolve_to_the_papers_table2() {
        let v = parse_str(
            "[validation]\noutput = \"angle_deg\"\nexperiment = \"table2.experiment\"\nsimulation = \"table2.simulation_parameters\"\nu_num = 0.3",
        )
        .unwrap();
        assert_eq!(v.experiment, Figures { source: "table2.experiment".into(), n: Some(500), min: Some(35.6), max: Some(46.3), mean: 40.9, sd: 1.65 });
        assert_eq!(v.simulation.unwrap().mean, 39.2);
        assert_eq!(v.u_num, Some(Unum { value: 0.3, source: None }));
        assert_eq!(v.assume, Assumption::Normal);
    }

    #[test]
    fn inline_figures_and_u_num_table() {
        let v = parse_str(
            "[validation]\noutput = \"y\"\nexperiment = { mean = 1, sd = 0.5 }\nassume = \"normal\"\nu_num = { value = 0.1, source = \"grid\" }",
        )
        .unwrap();
        assert_eq!(v.experiment.mean, 1.0);
        assert_eq!(v.experiment.n, None);
        assert_eq!(v.u_num.unwrap().source.as_deref(), Some("grid"));
        let v = parse_str("[validation]\noutput = \"y\"\nexperiment = { mean = 1, sd = 0.5 }\nu_num = { from = \"results/dt\", level = 20 }").unwrap();
        assert_eq!(v.u_num, None);
        assert_eq!(v.u_num_from, Some(UnumFrom { folders: vec!["results/dt".into()], levels: Some(vec![super::super::levels_spec::LevelRef::Value(20.0)]) }));
        // Several folders, each at the study's own setting, or at the levels given one per folder.
        let v = parse_str("[validation]\noutput = \"y\"\nexperiment = { mean = 1, sd = 0.5 }\nu_num = { from = [\"results/dt\", \"results/e\"] }").unwrap();
        assert_eq!(v.u_num_from, Some(UnumFrom { folders: vec!["results/dt".into(), "results/e".into()], levels: None }));
        let e = parse_str("[validation]\noutput = \"y\"\nexperiment = { mean = 1, sd = 0.5 }\nu_num = { from = [\"results/dt\", \"results/e\"], level = [20] }").unwrap_err();
        assert_eq!(e.field, "validation.u_num.level");
        assert!(e.message.contains("one level per folder"), "{e}");
        let e = parse_str("[validation]\noutput = \"y\"\nexperiment = { mean = 1, sd = 0.5 }\nu_num = { from = [] }").unwrap_err();
        assert_eq!(e.field, "validation.u_num.from");
    }

    #[test]
    fn bad_input_names_file_field_and_what_is_allowed() {
        let e = parse_str("[validation]\noutput = \"a\"\nexperiment = \"table2.experimnt\"").unwrap_err();
        assert_eq!(e.field, "validation.experiment");
        assert!(e.message.contains("did you mean \"table2.experiment\""), "{}", e.message);
        assert_eq!(e.file.as_deref(), Some(Path::new("studies/x.toml")));

        let e = parse_str("[validation]\noutput = \"a\"\nexperiment = { mean = 1, sd = -1 }").unwrap_err();
        assert_eq!((e.field.as_str(), e.message.as_str()), ("validation.experiment.sd", "-1 is outside the allowed range (0, inf)"));

        let e = parse_str("[validation]\noutput = \"a\"\nexperimnt = \"table2.experiment\"").unwrap_err();
        assert!(e.message.contains("did you mean `experiment`"), "{}", e.message);

        let e = parse_str("[validation]\nexperiment = \"table2.experiment\"").unwrap_err();
        assert_eq!(e.field, "validation.output");

        let e = parse_str("[validation]\noutput = \"a\"\nexperiment = \"table2.experiment\"\nu_num = -0.2").unwrap_err();
        assert_eq!(e.field, "validation.u_num");

        let e = parse_str("[validation]\noutput = \"a\"\nexperiment = { mean = 1, sd = 1 }\nassume = \"truncated_normal\"").unwrap_err();
        assert_eq!(e.field, "validation.assume");

        let e = parse_str("[validation]\noutput = \"a\"\nexperiment = { mean = 5, sd = 1, min = 6, max = 7 }").unwrap_err();
        assert!(e.message.contains("does not hold"));
    }
}
