//! The `[command]` table of a study file as written (serde's view of it, before validation).

use super::*;

/// The `[command]` table of a study file, as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCommand {
    /// One command line (`["lmp", "-in", "in.deck"]`) or several run in order.
    pub(super) run: RunLines,
    #[serde(default)]
    pub(super) templates: Vec<String>,
    #[serde(default)]
    pub(super) files: Vec<String>,
    /// A scene file whose numbers become placeholders (`{box.length}`), under the study's inputs.
    #[serde(default)]
    pub(super) scene: Option<String>,
    #[serde(default)]
    pub(super) values: BTreeMap<String, f64>,
    /// A file name: uq's own initial placement of the scene for the run's placement seed, as a
    /// LAMMPS text dump, so both codes start from the same spheres.
    #[serde(default)]
    pub(super) placement: Option<String>,
    pub(super) outputs: BTreeMap<String, OutputSpec>,
    #[serde(default)]
    pub(super) primary: Vec<String>,
    /// Where the run's status comes from (`ok`, `no_heap`, ...); else `ok` when every command exits 0.
    #[serde(default)]
    pub(super) status: Option<OutputSpec>,
    #[serde(default)]
    pub(super) timeout_s: Option<f64>,
    #[serde(default)]
    pub(super) keep: Keep,
    #[serde(default = "default_keep_max")]
    pub(super) keep_max: usize,
    #[serde(default = "default_max_run_mb")]
    pub(super) max_run_mb: f64,
    #[serde(default = "default_stderr_lines")]
    pub(super) stderr_lines: usize,
    #[serde(default)]
    pub(super) damping_relation: DampingRelation,
}

pub(super) fn default_keep_max() -> usize {
    20
}
pub(super) fn default_max_run_mb() -> f64 {
    1024.0
}
pub(super) fn default_stderr_lines() -> usize {
    10
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub(super) enum RunLines {
    One(Vec<String>),
    Many(Vec<Vec<String>>),
}

/// Which run folders survive their run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Keep {
    /// Failed runs only (up to `keep_max` folders), for a post-mortem.
    #[default]
    Failed,
    /// Every run (still up to `keep_max` folders).
    Always,
    /// None.
    Never,
}
