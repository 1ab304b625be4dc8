//! `manifest.json`: what was planned, from what, and what the plan touched. Written by `uq plan`,
//! read (typed, the same struct) by the runner, `uq status`, `uq slurm` and the summaries.

use crate::error::InputError;
use crate::study::file::DesignSpec;
use crate::study::plan::{FrictionNote, InputNote};
use anyhow::Context;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub study: String,
    /// sha256 of `study.toml`: a changed study is refused against this plan.
    pub study_sha256: String,
    /// sha256 of the frozen scene file, for models that take one.
    pub scene_sha256: Option<String>,
    /// sha256 of each file a `command` study's runs read (templates, files, its scene), by its
    /// name under `command/`. Absent in folders planned before it existed (then not checked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command_sha256: Option<BTreeMap<String, String>>,
    pub model: String,
    pub seed: u64,
    pub design: DesignSpec,
    /// Every input (fixed ones too) with its distribution's own mean and sd and its planned range.
    pub inputs: Vec<InputNote>,
    /// The inputs the design varies, in design-column order.
    pub varied: Vec<String>,
    pub outputs: Vec<String>,
    pub primary_outputs: Vec<String>,
    pub n_samples: u64,
    pub n_runs: u64,
    /// Runs per claim: `claims/<k * claim_chunk>` covers runs `k * claim_chunk ..` (the last
    /// chunk may be shorter).
    pub claim_chunk: u64,
    pub code_version: String,
    /// How many samples the `dynamic <= static` policy changed, per contact type.
    pub friction: Vec<FrictionNote>,
}

impl Manifest {
    /// The note of input `name`.
    pub fn input(&self, name: &str) -> Option<&InputNote> {
        self.inputs.iter().find(|i| i.name == name)
    }

    /// The input that `name` copies in every run (a `same_as` input), if any.
    pub fn tied_to(&self, name: &str) -> Option<&str> {
        self.input(name).and_then(|i| i.dist.same_as())
    }
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

pub fn read_manifest(dir: &Path) -> anyhow::Result<Manifest> {
    let path = dir.join(super::MANIFEST_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        InputError::new("", format!("{} is not a results folder (no manifest.json: {e}); make one with `uq plan STUDY.toml`", dir.display()))
    })?;
    serde_json::from_str(&text).with_context(|| format!("reading {}", path.display()))
}

/// The names whose hashes differ between two manifests' `command_sha256` (or are in one only).
pub fn changed_files(old: Option<&BTreeMap<String, String>>, new: Option<&BTreeMap<String, String>>) -> Vec<String> {
    let empty = BTreeMap::new();
    let (old, new) = (old.unwrap_or(&empty), new.unwrap_or(&empty));
    let names: std::collections::BTreeSet<&String> = old.keys().chain(new.keys()).filter(|n| old.get(*n) != new.get(*n)).collect();
    names.into_iter().cloned().collect()
}
