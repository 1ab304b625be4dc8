//! The models a study can name. Each entry says whether it needs a scene file and builds the
//! [`Model`] (from the frozen scene copy when `uq run` builds it from a results folder).

use crate::model::noop::Noop;
use crate::error::{nearest, InputError};
use crate::model::analytic::{Ishigami, Linear, Refinement, SobolG};
use crate::model::repose::ReposeModel;
use crate::model::Model;
use std::path::Path;

pub struct ModelEntry {
    pub name: &'static str,
    pub needs_scene: bool,
    /// A run takes well under a millisecond: runs are claimed and written in large chunks.
    pub fast: bool,
    pub about: &'static str,
    pub build: fn(Option<&Path>) -> anyhow::Result<Box<dyn Model>>,
}

/// The Sobol G coefficients of the `sobol-g` model (Saltelli et al. 2008's six-input example):
/// x3 matters most, x1 and x5 hardly at all.
pub const SOBOL_G_COEFFICIENTS: [f64; 6] = [78.0, 12.0, 0.5, 2.0, 97.0, 33.0];

pub const MODELS: &[ModelEntry] = &[
    ModelEntry {
        name: "ishigami",
        needs_scene: false,
        fast: true,
        about: "Ishigami function y = sin x1 + a sin^2 x2 + b x3^4 sin x1 (a = 7, b = 0.1 unless given)",
        build: |_| Ok(Box::new(Ishigami::default())),
    },
    ModelEntry {
        name: "sobol-g",
        needs_scene: false,
        fast: true,
        about: "Sobol G function of x1..x6 with a = 78, 12, 0.5, 2, 97, 33",
        build: |_| Ok(Box::new(SobolG::new(SOBOL_G_COEFFICIENTS.to_vec())?)),
    },
    ModelEntry {
        name: "linear",
        needs_scene: false,
        fast: true,
        about: "y = b1 x1 + ... + b8 x8 (b_i = 1 unless given; an absent x_i is 0): exact indices b_i^2 var(x_i) / sum",
        build: |_| Ok(Box::new(Linear::default())),
    },
    ModelEntry {
        name: "refinement",
        needs_scene: false,
        fast: true,
        about: "y = y0 + c h^p + sigma z (z from the placement seed), steps = 1/h: a refinement with known bias, order and inverse",
        build: |_| Ok(Box::new(Refinement)),
    },
    ModelEntry {
        name: "repose-box",
        needs_scene: true,
        fast: false,
        about: "the DEM repose box of the scene file: angle of repose",
        build: |scene| {
            let scene = scene.ok_or_else(|| InputError::new("scene", "the repose-box model needs a scene file"))?;
            Ok(Box::new(ReposeModel::from_file(scene)?))
        },
    },
    ModelEntry {
        name: "command",
        needs_scene: false,
        fast: false,
        about: "an external program (LAMMPS, a script) run per sample, configured by the study's [command] table",
        build: |_| anyhow::bail!("the command model is built from its study's [command] table (registry::build_study)"),
    },
    ModelEntry {
        name: "noop",
        needs_scene: false,
        fast: true,
        about: "does nothing (y = sum of inputs, u from the seed): the runner's own overhead",
        build: |_| Ok(Box::new(Noop)),
    },
];

/// The entry named `name`, or an input error suggesting the nearest one.
pub fn entry(name: &str) -> Result<&'static ModelEntry, InputError> {
    MODELS.iter().find(|m| m.name == name).ok_or_else(|| {
        let names: Vec<&str> = MODELS.iter().map(|m| m.name).collect();
        let hint = nearest(name, names.iter().copied()).map(|n| format!("; did you mean {n}?")).unwrap_or_default();
        InputError::new("model", format!("unknown model {name:?}{hint} (known: {})", names.join(", ")))
    })
}

/// Runs per claim for a study of `n_runs` runs of this model: one for a slow model (a worker
/// never sits on runs another could start), ~256 chunks for a fast one (claims cost a few file
/// operations each, a fast run much less).
pub fn claim_chunk(entry: &ModelEntry, n_runs: u64) -> u64 {
    if entry.fast { (n_runs / 256).clamp(1, 1024) } else { 1 }
}

/// Builds the model a study names.
pub fn build(name: &str, scene: Option<&Path>) -> anyhow::Result<Box<dyn Model>> {
    (entry(name)?.build)(scene)
}

/// The `command` model of a study's `[command]` table; `frozen` reads its files from the results
/// folder that holds `study_file` (see `CommandModel::freeze`) instead of beside the study.
pub fn build_command(
    table: Option<&toml::Value>,
    study_file: &Path,
    inputs: &[String],
    frozen: bool,
) -> Result<crate::model::command::CommandModel, InputError> {
    use crate::model::command::CommandModel;
    let table = table.ok_or_else(|| {
        InputError::new("command", "model command needs a [command] table (docs/external.md)").in_file(study_file)
    })?;
    if frozen {
        CommandModel::from_frozen(table, study_file, inputs)
    } else {
        CommandModel::from_study(table, study_file, inputs)
    }
}

/// Builds the model a validated study names.
pub fn build_study(study: &super::Study) -> anyhow::Result<Box<dyn Model>> {
    match study.model.as_str() {
        "command" => Ok(Box::new(build_command(study.command.as_ref(), &study.path, &study.input_names(), false)?)),
        name => build(name, study.scene.as_deref()),
    }
}

/// Writes what a `command` study's runs read (templates, files, scene) into the results folder
/// being planned at `dir`; nothing for other models.
pub fn freeze(study: &super::Study, dir: &Path) -> anyhow::Result<()> {
    if study.model == "command" {
        build_command(study.command.as_ref(), &study.path, &study.input_names(), false)?.freeze(dir)?;
    }
    Ok(())
}

/// The files `freeze` writes for `study` (name under the results folder's `command/`, bytes):
/// what the plan's hash covers besides the study and the scene. Empty for other models.
pub fn frozen_files(study: &super::Study) -> anyhow::Result<std::collections::BTreeMap<String, Vec<u8>>> {
    if study.model != "command" {
        return Ok(Default::default());
    }
    let model = build_command(study.command.as_ref(), &study.path, &study.input_names(), false)?;
    Ok(model.frozen_files().into_iter().map(|(n, b)| (n, b.to_vec())).collect())
}

