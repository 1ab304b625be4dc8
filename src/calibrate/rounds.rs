//! The study file of each round: an ordinary study (its own results folder, resumable, runnable
//! with `uq run` or `uq slurm`), generated from the calibration file. Round 0 draws the calibrated
//! inputs from their priors by a Latin hypercube; every later round, and the predictive check,
//! gives them as points (posterior draws); the other inputs are drawn as the calibration file
//! says, so the nuisance is sampled anew in every run.

use super::spec::CalibrationSpec;
use crate::stats::derive_seed;
use crate::stats::posterior::Prior;

/// The seed stream of the rounds' study seeds (the predictive check is index `u64::MAX`).
const ROUND_STREAM: u64 = 31;

/// Which round a study is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Round {
    Design(usize),
    Predictive,
}

impl Round {
    /// The round's folder (and study file stem) under the calibration folder.
    pub fn folder(self) -> String {
        match self {
            Round::Design(k) => format!("round-{k}"),
            Round::Predictive => "predictive".into(),
        }
    }

    fn seed_index(self) -> u64 {
        match self {
            Round::Design(k) => k as u64,
            Round::Predictive => u64::MAX,
        }
    }
}

/// The study text of `round`: the calibrated inputs from their priors (`points = None`) or at
/// `points` (one row per run, in the calibrated inputs' order).
pub fn study_text(spec: &CalibrationSpec, round: Round, points: Option<&[Vec<f64>]>) -> String {
    let mut doc = toml::Table::new();
    doc.insert("name".into(), format!("{}-{}", spec.name, round.folder()).into());
    doc.insert("model".into(), spec.model.clone().into());
    if spec.scene.is_some() {
        doc.insert("scene".into(), "scene.toml".into());
    }
    doc.insert("seed".into(), toml::Value::Integer((derive_seed(spec.seed, ROUND_STREAM, round.seed_index()) >> 1) as i64));
    if let Some(p) = &spec.friction_policy {
        doc.insert("dynamic_exceeds_static".into(), p.clone().into());
    }
    let n = points.map_or(spec.rounds.runs_per_round / spec.rounds.replicates, |p| p.len());
    // the predictive check's runs are each a fresh posterior draw: no replicates there
    let replicates = if round == Round::Predictive { 1 } else { spec.rounds.replicates };
    let mut design = toml::Table::new();
    design.insert("kind".into(), "lhs".into());
    design.insert("n".into(), toml::Value::Integer(n as i64));
    if replicates > 1 {
        design.insert("replicates".into(), toml::Value::Integer(replicates as i64));
    }
    design.insert("placement".into(), "nested".into());
    doc.insert("design".into(), design.into());
    let mut inputs = spec.inputs.clone();
    for (j, c) in spec.calibrated.iter().enumerate() {
        let mut leaf = toml::Table::new();
        match (points, c.prior) {
            (Some(p), _) => {
                leaf.insert("dist".into(), "points".into());
                leaf.insert("values".into(), toml::Value::Array(p.iter().map(|row| row[j].into()).collect()));
            }
            (None, Prior::Uniform { lo, hi }) => {
                leaf.insert("dist".into(), "uniform".into());
                leaf.insert("low".into(), lo.into());
                leaf.insert("high".into(), hi.into());
            }
            (None, Prior::TruncatedNormal { mean, sd, lo, hi }) => {
                leaf.insert("dist".into(), "truncated_normal".into());
                leaf.insert("mean".into(), mean.into());
                leaf.insert("sd".into(), sd.into());
                leaf.insert("low".into(), lo.into());
                leaf.insert("high".into(), hi.into());
            }
        }
        insert(&mut inputs, &c.name, leaf.into());
    }
    doc.insert("inputs".into(), inputs.into());
    let e = &spec.target.experiment;
    let mut experiment = toml::Table::new();
    experiment.insert("mean".into(), e.mean.into());
    experiment.insert("sd".into(), e.sd.into());
    if let Some(n) = e.n {
        experiment.insert("n".into(), toml::Value::Integer(n as i64));
    }
    for (k, v) in [("min", e.min), ("max", e.max)] {
        if let Some(v) = v {
            experiment.insert(k.into(), v.into());
        }
    }
    let mut validation = toml::Table::new();
    validation.insert("output".into(), spec.target.output.clone().into());
    validation.insert("experiment".into(), experiment.into());
    // V&V 20 is a statement about the calibrated model: the design rounds, spread over the
    // prior, compare with the experiment only in passing
    if let (Round::Predictive, Some(u)) = (round, &spec.target.u_num) {
        validation.insert("u_num".into(), u.clone());
    }
    doc.insert("validation".into(), validation.into());
    let what = match round {
        Round::Design(0) => "round 0: the calibrated inputs from their priors".to_string(),
        Round::Design(k) => format!("round {k}: the calibrated inputs at draws from the posterior after round {}", k - 1),
        Round::Predictive => "the predictive check: the calibrated inputs at draws from the final posterior".to_string(),
    };
    format!(
        "# Calibration {} ({}), {what}.\n# Written by `uq calibrate`, which plans, runs and reads it; do not edit.\n{}",
        spec.name,
        spec.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        toml::to_string(&doc).expect("a study table serialises")
    )
}

/// Puts `value` at the dotted `name` in `t`, making the groups on the way.
fn insert(t: &mut toml::Table, name: &str, value: toml::Value) {
    match name.split_once('.') {
        None => {
            t.insert(name.to_string(), value);
        }
        Some((head, rest)) => {
            let sub = t.entry(head.to_string()).or_insert_with(|| toml::Table::new().into());
            if let Some(sub) = sub.as_table_mut() {
                insert(sub, rest, value);
            }
        }
    }
}
