//! The calibration file: what to calibrate, against what, and in how many rounds.
//!
//! ```toml
//! name = "rolling-width"            # the calibration folder's name (results/<name>)
//! model = "repose-box"
//! scene = "scenes/repose-box.toml"  # relative to this file, as in a study file
//! seed = 2701
//!
//! [calibrate.pp]                    # the calibrated inputs and their priors
//! rolling_friction = { prior = "uniform", low = 0.0, high = 0.1 }
//! [calibrate.box]
//! width = { prior = "truncated_normal", mean = 0.025, sd = 0.01, low = 0.012, high = 0.05 }
//!
//! [inputs]                          # every other input, as a study file gives it: fixed, or
//! pw.rolling_friction = { dist = "same_as", input = "pp.rolling_friction" }   # nuisance drawn
//!
//! [target]
//! output = "angle_deg"
//! experiment = "table2.experiment"  # or { mean = 40.9, sd = 1.65, n = 500 }
//! sd = false                        # true: the experiment's sd is a target too
//!
//! [rounds]
//! max_rounds = 4                    # rounds of runs before the predictive check
//! runs_per_round = 30
//! replicates = 2                    # placements per point of a round: pairs of runs that differ
//!                                   # only by their placement let the emulator tell noise from signal
//! tolerance = 0.05                  # converged when no posterior mean or sd moves more than this
//!                                   # fraction of its prior's width between rounds
//! predictive_runs = 30              # the final check: real runs at posterior draws
//!
//! [condition.box]                   # optional: also the posterior of the other calibrated
//! width = 0.025                     # inputs with these held, on the same surrogate; held
//!                                   # values may be of calibrated inputs or of nuisance inputs
//!                                   # the surrogate is over ([[condition]]: several, each its own)
//!
//! [surrogate]                       # optional: drawn nuisance inputs the surrogate leaves out,
//! as_noise = ["pp.restitution"]     # their effect read as part of its noise
//! ```
//!
//! Errors name the file, the field, its line and what is allowed, before any run.

use crate::error::{InputError, nearest};
use crate::stats::posterior::Prior;
use crate::study::inputs::PhysicalRange;
use crate::study::validation::{Figures, figures, number};
use std::path::{Path, PathBuf};

/// One calibrated input.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibrated {
    pub name: String,
    pub prior: Prior,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub output: String,
    pub experiment: Figures,
    /// The experiment's sd is a target as well as its mean.
    pub sd: bool,
    /// The numerical uncertainty of the output for the predictive check's V&V 20 statement, as
    /// written (any form `[validation] u_num` takes); `None`: the statement goes without it.
    pub u_num: Option<toml::Value>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rounds {
    pub max_rounds: usize,
    pub runs_per_round: usize,
    /// Placements per point of a design round (`runs_per_round` is a multiple of it).
    pub replicates: usize,
    pub tolerance: f64,
    pub predictive_runs: usize,
}

#[derive(Debug, Clone)]
pub struct CalibrationSpec {
    pub path: PathBuf,
    pub source: String,
    pub name: String,
    pub model: String,
    /// The scene file, resolved against the calibration file.
    pub scene: Option<PathBuf>,
    pub seed: u64,
    pub friction_policy: Option<String>,
    pub calibrated: Vec<Calibrated>,
    /// The `[inputs]` table as written: the rounds' studies take it whole.
    pub inputs: toml::Table,
    pub target: Target,
    pub rounds: Rounds,
    /// Each `[condition]` (one table, or several as `[[condition]]`): inputs held at a value for
    /// a conditional posterior of the free calibrated inputs; the held calibrated inputs first
    /// in their order, then the held nuisance inputs.
    pub conditions: Vec<Vec<(String, f64)>>,
    /// Drawn nuisance inputs left out of the surrogate (`[surrogate] as_noise`): still drawn in
    /// every run, their effect is read as part of the surrogate's noise.
    pub as_noise: Vec<String>,
}

const TOP_KEYS: [&str; 12] = ["name", "model", "scene", "seed", "dynamic_exceeds_static", "calibrate", "inputs", "target", "rounds", "condition", "surrogate", "claim_chunk"];
const TARGET_KEYS: [&str; 4] = ["output", "experiment", "sd", "u_num"];
const ROUND_KEYS: [&str; 5] = ["max_rounds", "runs_per_round", "replicates", "tolerance", "predictive_runs"];

impl CalibrationSpec {
    pub fn load(path: &Path) -> Result<CalibrationSpec, InputError> {
        let source = std::fs::read_to_string(path).map_err(|e| InputError::new("", format!("cannot read the calibration file: {e}")).in_file(path))?;
        Self::parse(&source, path)
    }

    pub fn parse(source: &str, path: &Path) -> Result<CalibrationSpec, InputError> {
        let locate = |e: InputError| crate::study::file::locate(e, source).in_file(path);
        let doc: toml::Table = source.parse().map_err(|e: toml::de::Error| InputError::new("", format!("invalid calibration file: {}", e.message().trim())).in_file(path))?;
        parse(&doc, source, path).map_err(locate)
    }
}

fn string(doc: &toml::Table, key: &str) -> Result<String, InputError> {
    match doc.get(key) {
        Some(toml::Value::String(s)) if !s.is_empty() => Ok(s.clone()),
        Some(_) => Err(InputError::new(key, "must be a non-empty string")),
        None => Err(InputError::new(key, "is missing")),
    }
}

fn positive_integer(t: &toml::Table, key: &str, field: &str, default: Option<usize>) -> Result<usize, InputError> {
    match t.get(key) {
        Some(toml::Value::Integer(i)) if *i >= 1 => Ok(*i as usize),
        Some(v) => Err(InputError::new(field, format!("{v} is outside the allowed range [1, inf): a whole number"))),
        None => default.ok_or_else(|| InputError::new(field, "is missing")),
    }
}

fn parse(doc: &toml::Table, source: &str, path: &Path) -> Result<CalibrationSpec, InputError> {
    if let Some(k) = doc.keys().find(|k| !TOP_KEYS.contains(&k.as_str())) {
        let hint = nearest(k, TOP_KEYS.iter().copied()).map(|n| format!(" (did you mean `{n}`?)")).unwrap_or_default();
        return Err(InputError::new(k.as_str(), format!("unknown key{hint}; allowed: {}", TOP_KEYS.join(", "))));
    }
    let name = string(doc, "name")?;
    if !name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')) || name.starts_with('.') {
        return Err(InputError::new("name", format!("{name:?} cannot name a results folder: use letters, digits, '-', '_', '.'")));
    }
    let model = string(doc, "model")?;
    let entry = crate::study::registry::entry(&model)?;
    let scene = match doc.get("scene") {
        Some(toml::Value::String(s)) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(s);
            if !p.is_file() {
                return Err(InputError::new("scene", format!("scene file {} does not exist (a path relative to the calibration file)", p.display())));
            }
            Some(p)
        }
        Some(_) => return Err(InputError::new("scene", "must be a path")),
        None if entry.needs_scene => return Err(InputError::new("scene", format!("model {model} needs a scene file"))),
        None => None,
    };
    let seed = match doc.get("seed") {
        Some(toml::Value::Integer(i)) if *i >= 0 => *i as u64,
        Some(v) => return Err(InputError::new("seed", format!("{v} is outside the allowed range [0, 2^63)"))),
        None => return Err(InputError::new("seed", "is missing")),
    };
    let friction_policy = doc.get("dynamic_exceeds_static").and_then(|v| v.as_str()).map(str::to_string);
    let built = (entry.build)(scene.as_deref()).map_err(|e| InputError::new("scene", format!("{e:#}")))?;
    let known = built.input_names();

    let mut calibrated = Vec::new();
    let table = doc.get("calibrate").and_then(|v| v.as_table()).ok_or_else(|| InputError::new("calibrate", "is missing: a table of the inputs to calibrate with their priors"))?;
    collect_priors(table, "", &mut calibrated, &known, &model)?;
    if calibrated.is_empty() {
        return Err(InputError::new("calibrate", "names no input: give at least one, e.g. [calibrate.pp] rolling_friction = { prior = \"uniform\", low = 0.0, high = 0.1 }"));
    }
    let inputs = match doc.get("inputs") {
        Some(toml::Value::Table(t)) => t.clone(),
        Some(_) => return Err(InputError::new("inputs", "must be a table")),
        None => toml::Table::new(),
    };
    for c in &calibrated {
        if lookup(&inputs, &c.name).is_some() {
            return Err(InputError::new(format!("inputs.{}", c.name), "is calibrated: give it in [calibrate] only"));
        }
    }

    let t = doc.get("target").and_then(|v| v.as_table()).ok_or_else(|| InputError::new("target", "is missing: output and experiment"))?;
    if let Some(k) = t.keys().find(|k| !TARGET_KEYS.contains(&k.as_str())) {
        return Err(crate::study::validation::unknown("target", k, &TARGET_KEYS));
    }
    let output = match t.get("output") {
        Some(toml::Value::String(s)) => s.clone(),
        _ => return Err(InputError::new("target.output", "is missing: the output to match, e.g. \"angle_deg\"")),
    };
    let outputs = built.output_names();
    if !outputs.contains(&output) {
        let hint = nearest(&output, outputs.iter().map(String::as_str)).map(|n| format!(" (did you mean {n:?}?)")).unwrap_or_default();
        return Err(InputError::new("target.output", format!("{output:?} is not an output of model {model}{hint}; its outputs: {}", outputs.join(", "))));
    }
    let experiment = figures(t.get("experiment").ok_or_else(|| InputError::new("target.experiment", "is missing: a reference such as \"table2.experiment\" or { mean, sd, n }"))?, "target.experiment")?;
    let sd = match t.get("sd") {
        None => false,
        Some(toml::Value::Boolean(b)) => *b,
        Some(_) => return Err(InputError::new("target.sd", "must be true or false")),
    };
    if experiment.n.is_none_or(|n| n < 2) {
        return Err(InputError::new("target.experiment.n", "the experiment's number of trials (at least 2) is needed: its mean's standard error is sd / sqrt(n)"));
    }
    let u_num = t.get("u_num").cloned();
    if let Some(v) = &u_num {
        // read when the predictive check is summarized, hours later: its folders must be there now
        if let (_, Some(from)) = crate::study::validation::u_num(v, "target.u_num")?
            && let Some(f) = from.folders.iter().find(|f| !Path::new(f).join(crate::results::STUDY_FILE).is_file())
        {
            return Err(InputError::new("target.u_num.from", format!("{f:?} is not a results folder (no {} in it, relative to the current directory)", crate::results::STUDY_FILE)));
        }
    }

    let r = match doc.get("rounds") {
        Some(toml::Value::Table(r)) => r.clone(),
        Some(_) => return Err(InputError::new("rounds", "must be a table")),
        None => toml::Table::new(),
    };
    if let Some(k) = r.keys().find(|k| !ROUND_KEYS.contains(&k.as_str())) {
        return Err(crate::study::validation::unknown("rounds", k, &ROUND_KEYS));
    }
    let tolerance = match r.get("tolerance") {
        None => 0.05,
        Some(v) => {
            let x = number(v, "rounds.tolerance")?;
            if !(x > 0.0 && x < 1.0) {
                return Err(InputError::new("rounds.tolerance", format!("{x} is outside the allowed range (0, 1): a fraction of each prior's width")));
            }
            x
        }
    };
    let rounds = Rounds {
        max_rounds: positive_integer(&r, "max_rounds", "rounds.max_rounds", Some(4))?,
        runs_per_round: positive_integer(&r, "runs_per_round", "rounds.runs_per_round", Some(30))?,
        replicates: positive_integer(&r, "replicates", "rounds.replicates", Some(1))?,
        tolerance,
        predictive_runs: positive_integer(&r, "predictive_runs", "rounds.predictive_runs", Some(30))?,
    };
    if !rounds.runs_per_round.is_multiple_of(rounds.replicates) {
        return Err(InputError::new(
            "rounds.replicates",
            format!("{} does not divide runs_per_round = {}: each point of a round has the same number of placements", rounds.replicates, rounds.runs_per_round),
        ));
    }
    let as_noise = match doc.get("surrogate") {
        None => Vec::new(),
        Some(toml::Value::Table(t)) => as_noise(t, &inputs)?,
        Some(_) => return Err(InputError::new("surrogate", "must be a table: as_noise = [the nuisance inputs the surrogate reads as noise]")),
    };
    let d = calibrated.len() + drawn_leaves(&inputs) - as_noise.len();
    if rounds.runs_per_round < super::emulator::min_runs(d) {
        return Err(InputError::new(
            "rounds.runs_per_round",
            format!(
                "{} is outside the allowed range [{}, inf) for {d} varied inputs of the surrogate ({} calibrated, {} nuisance): the first round's emulator needs 2 x {d} + 4 runs",
                rounds.runs_per_round,
                super::emulator::min_runs(d),
                calibrated.len(),
                d - calibrated.len()
            ),
        ));
    }
    let conditions = match doc.get("condition") {
        None => Vec::new(),
        Some(toml::Value::Table(t)) => vec![condition(t, "condition", &calibrated, &inputs, &as_noise)?],
        Some(toml::Value::Array(list)) => list
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let field = format!("condition[{k}]");
                let t = v.as_table().ok_or_else(|| InputError::new(field.clone(), "must be a table of inputs and the values to hold them at"))?;
                condition(t, &field, &calibrated, &inputs, &as_noise)
            })
            .collect::<Result<_, _>>()?,
        Some(_) => return Err(InputError::new("condition", "must be a table of inputs and the values to hold them at ([[condition]] for several)")),
    };
    Ok(CalibrationSpec {
        path: path.to_path_buf(),
        source: source.to_string(),
        name,
        model,
        scene,
        seed,
        friction_policy,
        calibrated,
        inputs,
        target: Target { output, experiment, sd, u_num },
        rounds,
        conditions,
        as_noise,
    })
}

/// `[surrogate] as_noise`: each a drawn nuisance input of `[inputs]`, named once.
fn as_noise(t: &toml::Table, inputs: &toml::Table) -> Result<Vec<String>, InputError> {
    if let Some(k) = t.keys().find(|k| k.as_str() != "as_noise") {
        return Err(crate::study::validation::unknown("surrogate", k, &["as_noise"]));
    }
    let Some(v) = t.get("as_noise") else { return Ok(Vec::new()) };
    let list = v.as_array().ok_or_else(|| InputError::new("surrogate.as_noise", "must be a list of input names, e.g. [\"pp.restitution\"]"))?;
    let mut out: Vec<String> = Vec::new();
    for v in list {
        let name = v.as_str().ok_or_else(|| InputError::new("surrogate.as_noise", format!("{v} is not an input name (a string)")))?;
        let drawn = lookup(inputs, name).and_then(|v| v.as_table()).and_then(|t| t.get("dist")).is_some_and(|d| d.as_str() != Some("same_as"));
        if !drawn {
            return Err(InputError::new("surrogate.as_noise", format!("{name:?} is not a drawn nuisance input: only an input of [inputs] with a distribution (not same_as) can be read as noise")));
        }
        if out.iter().any(|n| n == name) {
            return Err(InputError::new("surrogate.as_noise", format!("{name:?} is named twice")));
        }
        out.push(name.to_string());
    }
    Ok(out)
}

/// One `[condition]` (at `field`): calibrated inputs held inside their priors, and nuisance
/// inputs of the surrogate (drawn, not read as noise) held inside their distribution's support,
/// with at least one calibrated input left free.
fn condition(t: &toml::Table, field: &str, calibrated: &[Calibrated], inputs: &toml::Table, as_noise: &[String]) -> Result<Vec<(String, f64)>, InputError> {
    fn leaves(t: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
        for (k, v) in t {
            let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v.as_table() {
                Some(sub) => leaves(sub, &name, out),
                None => out.push((name, v.clone())),
            }
        }
    }
    let mut given = Vec::new();
    leaves(t, "", &mut given);
    let mut out = Vec::new();
    for c in calibrated {
        if let Some((_, v)) = given.iter().find(|(n, _)| *n == c.name) {
            let field = format!("{field}.{}", c.name);
            let x = number(v, &field)?;
            let (lo, hi) = c.prior.bounds();
            if !(lo..=hi).contains(&x) {
                return Err(InputError::new(field, format!("{x} is outside the allowed range [{lo}, {hi}]: the prior's bounds")));
            }
            out.push((c.name.clone(), x));
        }
    }
    if !out.is_empty() && out.len() == calibrated.len() {
        return Err(InputError::new(field, "holds every calibrated input: leave at least one free"));
    }
    for (n, v) in given.iter().filter(|(n, _)| !calibrated.iter().any(|c| c.name == *n)) {
        let f = format!("{field}.{n}");
        let x = number(v, &f)?;
        let (lo, hi) = nuisance_support(inputs, as_noise, n).map_err(|why| {
            let names: Vec<&str> = calibrated.iter().map(|c| c.name.as_str()).collect();
            InputError::new(f.clone(), format!("{why}; a condition holds calibrated inputs ({}) or nuisance inputs the surrogate is over", names.join(", ")))
        })?;
        if !(lo..=hi).contains(&x) {
            return Err(InputError::new(f, format!("{x} is outside the allowed range [{lo}, {hi}]: its distribution's support, where the runs are")));
        }
        out.push((n.clone(), x));
    }
    Ok(out)
}

/// The support of the drawn nuisance input `name` that the surrogate is over, or why it is not one.
fn nuisance_support(inputs: &toml::Table, as_noise: &[String], name: &str) -> Result<(f64, f64), String> {
    let v = lookup(inputs, name).ok_or("is not a calibrated input or an input of [inputs]")?;
    let drawn = v.as_table().and_then(|t| t.get("dist")).is_some_and(|d| d.as_str() != Some("same_as"));
    if !drawn {
        return Err("is not drawn (a fixed or same_as input)".into());
    }
    if as_noise.iter().any(|n| n == name) {
        return Err("is read as noise ([surrogate] as_noise): the surrogate is not over it".into());
    }
    let dist: crate::study::inputs::Dist = v.clone().try_into().map_err(|e| format!("has no distribution the study files allow ({e})"))?;
    let marginal = crate::study::sampling::Marginal::new(&format!("inputs.{name}"), &dist, &PhysicalRange::of(name)).map_err(|e| e.message)?;
    Ok(marginal.support())
}

/// The inputs of `[inputs]` a design draws (a `dist` other than `same_as`, which copies another).
fn drawn_leaves(t: &toml::Table) -> usize {
    t.values()
        .filter_map(|v| v.as_table())
        .map(|t| match t.get("dist") {
            Some(d) => usize::from(d.as_str() != Some("same_as")),
            None => drawn_leaves(t),
        })
        .sum()
}

/// The value at a dotted name in a nested table.
pub fn lookup<'a>(t: &'a toml::Table, name: &str) -> Option<&'a toml::Value> {
    let mut parts = name.split('.').peekable();
    let mut table = t;
    while let Some(p) = parts.next() {
        let v = table.get(p)?;
        if parts.peek().is_none() {
            return Some(v);
        }
        table = v.as_table()?;
    }
    None
}

/// Walks `[calibrate]`: a leaf is a table with `prior`; anything else a group of inputs.
fn collect_priors(t: &toml::Table, prefix: &str, out: &mut Vec<Calibrated>, known: &[String], model: &str) -> Result<(), InputError> {
    for (k, v) in t {
        let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        let field = format!("calibrate.{name}");
        match v {
            toml::Value::Table(leaf) if leaf.contains_key("prior") => {
                if !known.contains(&name) {
                    let hint = nearest(&name, known.iter().map(String::as_str)).map(|n| format!("; did you mean {n}?")).unwrap_or_default();
                    return Err(InputError::new(field, format!("model {model} has no input {name}{hint}")));
                }
                out.push(Calibrated { name: name.clone(), prior: prior(leaf, &field, &name)? });
            }
            toml::Value::Table(group) => collect_priors(group, &name, out, known, model)?,
            _ => return Err(InputError::new(field, "must be a table with a prior, e.g. { prior = \"uniform\", low = 0.0, high = 0.1 }")),
        }
    }
    Ok(())
}

/// A prior: `uniform` on `[low, high]` or `truncated_normal` to `[low, high]`, inside the input's
/// physical range (a calibrated input needs finite bounds: they are the sampler's range).
fn prior(t: &toml::Table, field: &str, name: &str) -> Result<Prior, InputError> {
    let kind = t.get("prior").and_then(|v| v.as_str()).unwrap_or("");
    let allowed: &[&str] = match kind {
        "uniform" => &["prior", "low", "high"],
        "truncated_normal" => &["prior", "mean", "sd", "low", "high"],
        other => return Err(InputError::new(format!("{field}.prior"), format!("{other:?} is not a prior: \"uniform\" or \"truncated_normal\""))),
    };
    if let Some(k) = t.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(crate::study::validation::unknown(field, k, allowed));
    }
    let get = |k: &str| t.get(k).map(|v| number(v, &format!("{field}.{k}"))).transpose()?.ok_or_else(|| InputError::new(format!("{field}.{k}"), "is missing"));
    let (lo, hi) = (get("low")?, get("high")?);
    let range = PhysicalRange::of(name);
    for (k, x) in [("low", lo), ("high", hi)] {
        if !(x.is_finite() && range.contains(x)) {
            return Err(InputError::new(format!("{field}.{k}"), format!("{x} is outside the physical range of {name}, {range}")));
        }
    }
    // NaN bounds fail too.
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Err(InputError::new(format!("{field}.high"), format!("{hi} must be above low = {lo}")));
    }
    let p = match kind {
        "uniform" => Prior::Uniform { lo, hi },
        _ => {
            let (mean, sd) = (get("mean")?, get("sd")?);
            if !(mean >= lo && mean <= hi) {
                return Err(InputError::new(format!("{field}.mean"), format!("{mean} is outside the prior's range [{lo}, {hi}]")));
            }
            if !(sd > 0.0 && sd.is_finite()) {
                return Err(InputError::new(format!("{field}.sd"), format!("{sd} is outside the allowed range (0, inf)")));
            }
            Prior::TruncatedNormal { mean, sd, lo, hi }
        }
    };
    p.check().map_err(|m| InputError::new(field.to_string(), m))?;
    Ok(p)
}
