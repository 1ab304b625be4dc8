//! The study file: TOML read with serde (`deny_unknown_fields`), then validated into a [`Study`].
//!
//! Every error is an [`InputError`] naming the file, the field, what is allowed and the line
//! (from toml's spans), so `uq plan` can refuse a bad study before it writes anything.

use super::inputs::{Dist, Input, Kind};
use super::registry;
use crate::error::{nearest, InputError};
use crate::model::analytic::NOISE_SEED_INPUT;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The design of a study, as written in `[design]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    pub kind: DesignKind,
    /// Parameter samples (Saltelli: the base sample size N, a power of two; runs = N (d + 2)).
    #[serde(default)]
    pub n: Option<u64>,
    /// Grid: levels per varied input (an input given as `values` uses its own list instead).
    #[serde(default)]
    pub levels: Option<u64>,
    /// Initial-placement replicates nested in each parameter sample.
    #[serde(default = "one")]
    pub replicates: u64,
    /// `nested`: each (sample, replicate) has its own placement; `shared`: replicate r of every
    /// sample uses placement r (with one replicate: one placement for the whole study).
    #[serde(default)]
    pub placement: Placement,
}

fn one() -> u64 {
    1
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DesignKind {
    Mc,
    Lhs,
    Sobol,
    Saltelli,
    Grid,
}

impl DesignKind {
    pub fn as_str(self) -> &'static str {
        match self {
            DesignKind::Mc => "mc",
            DesignKind::Lhs => "lhs",
            DesignKind::Sobol => "sobol",
            DesignKind::Saltelli => "saltelli",
            DesignKind::Grid => "grid",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    #[default]
    Nested,
    Shared,
}

/// What to do with a sample whose dynamic friction angle exceeds its static one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionPolicy {
    /// Set dynamic = static (keeps every design's structure).
    #[default]
    Clamp,
    /// Draw the pair again (plain Monte Carlo only: it changes the joint distribution, not a design).
    Resample,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    name: String,
    model: String,
    #[serde(default)]
    scene: Option<String>,
    seed: u64,
    design: DesignSpec,
    #[serde(default)]
    inputs: toml::Table,
    #[serde(default)]
    dynamic_exceeds_static: FrictionPolicy,
    #[serde(default)]
    validation: Option<toml::Value>,
    /// The per-level analysis of a grid (read by `uq summarize`, checked here).
    #[serde(default)]
    levels: Option<toml::Value>,
    #[serde(default)]
    claim_chunk: Option<u64>,
    /// The `command` model's table (docs/external.md).
    #[serde(default)]
    command: Option<toml::Value>,
}

/// A validated study.
#[derive(Debug, Clone)]
pub struct Study {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its text, byte for byte (frozen into the results folder; its sha256 is the study hash).
    pub source: String,
    pub name: String,
    pub model: String,
    /// The scene file, resolved against the study file's folder.
    pub scene: Option<PathBuf>,
    pub seed: u64,
    pub design: DesignSpec,
    /// Sorted by name.
    pub inputs: Vec<Input>,
    pub friction_policy: FrictionPolicy,
    /// Kept as written; `uq summarize` interprets it.
    pub validation: Option<toml::Value>,
    /// Runs per claim, if the study sets it (else the model's default, see
    /// [`super::registry::claim_chunk`]). Changes how work is shared, never a result.
    pub claim_chunk: Option<u64>,
    /// The `[command]` table of a `command` study.
    pub command: Option<toml::Value>,
}

impl Study {
    /// Reads and validates a study file.
    pub fn load(path: &Path) -> anyhow::Result<Study> {
        let source = std::fs::read_to_string(path)
            .map_err(|e| InputError::new("", format!("cannot read the study file: {e}")).in_file(path))?;
        Ok(Study::parse(&source, path)?)
    }

    /// Parses and validates study text; `path` names the file in errors and anchors `scene`.
    pub fn parse(source: &str, path: &Path) -> Result<Study, InputError> {
        let with_line = |e: InputError| locate(e, source).in_file(path);
        let at = |e: &toml::de::Error| match e.span() {
            Some(s) => {
                let line = line_of_offset(source, s.start);
                let col = s.start - source[..s.start.min(source.len())].rfind('\n').map_or(0, |i| i + 1) + 1;
                format!("line {line}, column {col}: ")
            }
            None => String::new(),
        };
        let one_line = |e: &toml::de::Error| e.message().trim().replace('\n', " ");
        if let Err(e) = toml::de::DeTable::parse(source) {
            return Err(InputError::new("", format!("TOML syntax error at {}{}", at(&e), one_line(&e))).in_file(path));
        }
        let raw: RawStudy = toml::from_str(source)
            .map_err(|e| InputError::new("", format!("invalid study: {}{}", at(&e), one_line(&e))).in_file(path))?;
        validate(raw, source, path).map_err(with_line)
    }

    /// Attributes an error found later (by the planner) to this file and its line.
    pub fn locate(&self, e: InputError) -> InputError {
        locate(e, &self.source).in_file(&self.path)
    }

    /// The inputs drawn from a distribution (the design's dimensions), in order.
    pub fn varied(&self) -> impl Iterator<Item = &Input> {
        self.inputs.iter().filter(|i| i.is_varied())
    }

    pub fn input_names(&self) -> Vec<String> {
        self.inputs.iter().map(|i| i.name.clone()).collect()
    }
}

fn validate(raw: RawStudy, source: &str, path: &Path) -> Result<Study, InputError> {
    if raw.name.is_empty()
        || !raw.name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        || raw.name.starts_with('.')
    {
        return Err(InputError::new(
            "name",
            format!("{:?} cannot name a results folder: use letters, digits, '-', '_', '.'", raw.name),
        ));
    }
    let entry = registry::entry(&raw.model)?;
    let scene = match (&raw.scene, entry.needs_scene) {
        (Some(s), true) => {
            let dir = path.parent().unwrap_or(Path::new("."));
            let p = dir.join(s);
            if !p.is_file() {
                return Err(InputError::new(
                    "scene",
                    format!("scene file {} does not exist (a path relative to the study file)", p.display()),
                ));
            }
            Some(p)
        }
        (None, true) => {
            return Err(InputError::new("scene", format!("model {} needs a scene file", raw.model)));
        }
        (Some(_), false) => {
            return Err(InputError::new("scene", format!("model {} takes no scene file", raw.model)));
        }
        (None, false) => None,
    };
    let model: Box<dyn crate::model::Model> = match (raw.model.as_str(), &raw.command) {
        ("command", table) => {
            let mut leaves = Vec::new();
            flatten_inputs(&raw.inputs, "", &mut leaves)?;
            let names: Vec<String> = leaves.into_iter().map(|l| l.name).collect();
            Box::new(registry::build_command(table.as_ref(), path, &names, false)?)
        }
        (_, Some(_)) => return Err(InputError::new("command", format!("model {} takes no [command] table", raw.model))),
        _ => (entry.build)(scene.as_deref()).map_err(|e| InputError::new("scene", format!("{e:#}")))?,
    };
    let known = model.input_names();

    let mut table = raw.inputs.clone();
    let mut leaves = Vec::new();
    if raw.model != "command" && table.contains_key(NOISE_SEED_INPUT) && !known.iter().any(|n| n == NOISE_SEED_INPUT) {
        return Err(InputError::new(
            format!("inputs.{NOISE_SEED_INPUT}"),
            format!("model {} has no input {NOISE_SEED_INPUT}: it chooses where the analytic models' noise_sd is drawn from", raw.model),
        ));
    }
    if known.iter().any(|n| n == NOISE_SEED_INPUT)
        && let Some(v) = table.remove(NOISE_SEED_INPUT)
        && noise_seed(&v)? == NoiseSeed::Run
    {
        // carried to the model as a fixed input, so the plan records it beside noise_sd; the
        // default ("placement") adds nothing, and leaves every earlier plan as it was
        leaves.push(Leaf { name: NOISE_SEED_INPUT.to_string(), dist: Dist::Fixed { value: 1.0 }, kind: None });
    }
    flatten_inputs(&table, "", &mut leaves)?;
    if let Some(Leaf { name, .. }) = leaves.iter().find(|l| !known.contains(&l.name)) {
        let hint = match nearest(name, known.iter().map(String::as_str)) {
            Some(n) => format!("; did you mean {n}?"),
            None => String::new(),
        };
        return Err(InputError::new(
            format!("inputs.{name}"),
            format!("model {} has no input {name}{hint} (its inputs: {})", raw.model, known.join(", ")),
        ));
    }
    // Tied inputs copy the distribution of an untied one, so those are built first; the study
    // file's order is kept, as it is the plan's column order.
    let untied: Vec<Input> = leaves
        .iter()
        .filter(|l| !matches!(l.dist, Dist::SameAs { .. }))
        .map(|l| Input::new(&l.name, l.dist.clone())?.with_kind(l.kind))
        .collect::<Result<_, _>>()?;
    let inputs: Vec<Input> = leaves
        .iter()
        .map(|l| match &l.dist {
            Dist::SameAs { input } => Input::tied(&l.name, input, &untied)?.with_kind(l.kind),
            _ => Ok(untied.iter().find(|i| i.name == l.name).expect("built above").clone()),
        })
        .collect::<Result<_, _>>()?;

    let d = &raw.design;
    let needs_n = d.kind != DesignKind::Grid;
    match (needs_n, d.n) {
        (true, None) => {
            return Err(InputError::new("design.n", format!("a {} design needs n, the number of samples", d.kind.as_str())))
        }
        (true, Some(0)) => return Err(InputError::new("design.n", "n must be at least 1")),
        (false, Some(_)) => {
            return Err(InputError::new("design.n", "a grid takes levels (per input), not n"));
        }
        _ => {}
    }
    if d.levels.is_some() && d.kind != DesignKind::Grid {
        return Err(InputError::new("design.levels", "levels belong to a grid design only"));
    }
    let given: Vec<&Input> = inputs.iter().filter(|i| matches!(i.dist, Dist::Points { .. })).collect();
    if let Some(i) = given.first() {
        if !matches!(d.kind, DesignKind::Mc | DesignKind::Lhs | DesignKind::Sobol) {
            return Err(InputError::new(format!("inputs.{}", i.name), format!("given points need an mc, lhs or sobol design (one value per sample), not {}", d.kind.as_str())));
        }
        for i in &given {
            let Dist::Points { values } = &i.dist else { unreachable!() };
            if values.len() as u64 != d.n.unwrap_or(0) {
                return Err(InputError::new(format!("inputs.{}.values", i.name), format!("{} values for design.n = {} samples: give one per sample", values.len(), d.n.unwrap_or(0))));
            }
        }
    }
    if d.kind == DesignKind::Grid {
        let continuous = inputs.iter().any(|i| !matches!(i.dist, Dist::Fixed { .. } | Dist::Values { .. } | Dist::SameAs { .. }));
        match d.levels {
            None if continuous => {
                return Err(InputError::new("design.levels", "a grid over a continuous input needs levels >= 1"));
            }
            Some(0) => return Err(InputError::new("design.levels", "levels must be at least 1")),
            _ => {}
        }
    }
    if d.replicates == 0 {
        return Err(InputError::new("design.replicates", "replicates must be at least 1"));
    }
    if raw.claim_chunk == Some(0) {
        return Err(InputError::new("claim_chunk", "0 is outside the allowed range [1, inf)"));
    }
    if raw.dynamic_exceeds_static == FrictionPolicy::Resample && d.kind != DesignKind::Mc {
        return Err(InputError::new(
            "dynamic_exceeds_static",
            format!(
                "\"resample\" keeps only plain Monte Carlo (kind = \"mc\") exact; a {} design would lose its structure: use \"clamp\"",
                d.kind.as_str()
            ),
        ));
    }
    // Refused now, not when summarizing: a plan must not be written for a study whose report
    // cannot be made.
    if let Some(v) = &raw.validation {
        let spec = super::validation::parse_validation(v, path)?;
        let outputs = model.output_names();
        let named = std::iter::once(("validation.output", &spec.output))
            .chain(spec.outputs.iter().flatten().map(|o| ("validation.outputs", o)));
        for (field, name) in named {
            if !outputs.contains(name) {
                let hint = crate::error::nearest(name, outputs.iter().map(String::as_str))
                    .map(|n| format!(" (did you mean {n:?}?)"))
                    .unwrap_or_default();
                return Err(InputError::new(
                    field,
                    format!("{name:?} is not an output of model {}{hint}; its outputs: {}", raw.model, outputs.join(", ")),
                ));
            }
        }
    }
    if let Some(v) = &raw.levels {
        let varied: Vec<String> = inputs.iter().filter(|i| i.is_varied()).map(|i| i.name.clone()).collect();
        super::levels_spec::check(v, d.kind == DesignKind::Grid, &varied, &model.output_names(), raw.validation.is_some())?;
    }
    Ok(Study {
        path: path.to_path_buf(),
        source: source.to_string(),
        name: raw.name,
        model: raw.model,
        scene,
        seed: raw.seed,
        design: raw.design,
        inputs,
        friction_policy: raw.dynamic_exceeds_static,
        validation: raw.validation,
        claim_chunk: raw.claim_chunk,
        command: raw.command,
    })
}

/// Walks `[inputs]` into `(dotted name, distribution)` leaves: a number is fixed, a table with
/// `dist` is a distribution, any other table is a group (`[inputs.pp]`).
/// Where an analytic model's noise is drawn from: `noise_seed` in `[inputs]`, beside `noise_sd`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseSeed {
    /// The run's placement seed: the runs of one placement (a Saltelli sample's rows) share it.
    Placement,
    /// The run's own seed: every run its own, as the discharge's chaos behaves.
    Run,
}

fn noise_seed(v: &toml::Value) -> Result<NoiseSeed, InputError> {
    let field = format!("inputs.{NOISE_SEED_INPUT}");
    let allowed = "allowed: \"placement\" (the default: runs sharing a placement share their noise) or \"run\" (each run its own)";
    match v.as_str() {
        Some("placement") => Ok(NoiseSeed::Placement),
        Some("run") => Ok(NoiseSeed::Run),
        Some(other) => Err(InputError::new(field, format!("{other:?} is not a noise seed; {allowed}"))),
        None => Err(InputError::new(field, format!("expected a string, found a {}; {allowed}", v.type_str()))),
    }
}

/// One leaf of `[inputs]`: a dotted name, its distribution and the kind the file gives it.
struct Leaf {
    name: String,
    dist: Dist,
    kind: Option<Kind>,
}

fn flatten_inputs(table: &toml::Table, prefix: &str, out: &mut Vec<Leaf>) -> Result<(), InputError> {
    for (key, value) in table {
        let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match value {
            toml::Value::Float(x) => out.push(Leaf { name, dist: Dist::Fixed { value: *x }, kind: None }),
            toml::Value::Integer(x) => out.push(Leaf { name, dist: Dist::Fixed { value: *x as f64 }, kind: None }),
            toml::Value::Table(t) if t.contains_key("dist") => {
                // `kind` says what the uncertainty is, not how it is drawn: it is read beside
                // the distribution rather than inside it
                let mut t = t.clone();
                let kind = t.remove("kind").map(|k| Kind::parse(&name, &k)).transpose()?;
                let dist: Dist = toml::Value::Table(t).try_into().map_err(|e: toml::de::Error| {
                    InputError::new(format!("inputs.{name}"), e.message().trim().replace('\n', " "))
                })?;
                out.push(Leaf { name, dist, kind });
            }
            toml::Value::Table(t) => flatten_inputs(t, &name, out)?,
            other => {
                return Err(InputError::new(
                    format!("inputs.{name}"),
                    format!("expected a number or a table with `dist`, found a {}", other.type_str()),
                ))
            }
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(())
}

fn line_of_offset(source: &str, offset: usize) -> usize {
    source[..offset.min(source.len())].matches('\n').count() + 1
}

/// Appends the line of the error's field (its deepest part present in the file) to the message.
pub(crate) fn locate(mut e: InputError, source: &str) -> InputError {
    if let Some(line) = line_of_field(source, &e.field) {
        e.message = format!("{} (line {line})", e.message);
    }
    e
}

fn line_of_field(source: &str, field: &str) -> Option<usize> {
    let doc = toml::de::DeTable::parse(source).ok()?;
    let mut table = doc.get_ref();
    let mut offset = None;
    for part in field.split('.') {
        // `name[k]`: the k-th table of an array of tables (`[[name]]`).
        let (key, index) = match part.split_once('[') {
            Some((key, rest)) => (key, rest.strip_suffix(']').and_then(|i| i.parse::<usize>().ok())),
            None => (part, None),
        };
        let Some((k, mut v)) = table.iter().find(|(k, _)| k.get_ref().as_ref() == key) else { break };
        offset = Some(k.span().start);
        if let Some(i) = index {
            let Some(item) = v.get_ref().as_array().and_then(|a| a.get(i)) else { break };
            offset = Some(item.span().start);
            v = item;
        }
        match v.get_ref().as_table() {
            Some(t) => table = t,
            None => break,
        }
    }
    offset.map(|o| line_of_offset(source, o))
}
