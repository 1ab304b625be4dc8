//! A results folder as a whole: planned once by [`write_plan`] (built under a temporary name and
//! renamed into place), opened by the runner and `uq status` ([`Results::open`], which refuses a
//! folder whose frozen files were edited) and read with its finished runs by the summaries
//! ([`Results::read`]).

use super::columns::{read_parquet, write_parquet};
use super::manifest::{Manifest, changed_files, read_manifest, sha256_hex};
use super::parts::{FinishedRun, finished_runs, output_columns, part_files};
use super::planned::{PlannedRun, plan_frame, plan_input_columns, planned_runs};
use super::{CLAIMS_DIR, MANIFEST_FILE, PLAN_FILE, RUNS_DIR, SCENE_FILE, STUDY_FILE, atomic};
use crate::error::InputError;
use crate::model::Model;
use crate::study::{Plan, Study, registry};
use anyhow::Context;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// The folder a study is planned into by default: `results/<name>`.
pub fn default_dir(study: &Study) -> PathBuf {
    Path::new("results").join(&study.name)
}

/// What `uq plan` did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanOutcome {
    Written,
    /// The folder already holds this very plan (same study and scene): nothing to do.
    AlreadyPlanned,
    /// The folder holds this plan and only the study's `[validation]` or `[levels]` changed:
    /// the frozen study took them, the runs are untouched.
    SummaryTablesUpdated,
}

/// How a study file compares with the one a folder was planned from. Comments and layout never
/// count; the `[validation]` and `[levels]` tables are read only by `uq summarize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyIdentity {
    Same,
    SummaryTablesDiffer,
    Different,
}

/// The tables of a study file that decide no run.
const SUMMARY_TABLES: [&str; 2] = ["validation", "levels"];

/// Compares two study files' contents (not their bytes).
pub fn study_identity(planned: &str, now: &str) -> StudyIdentity {
    let (Ok(mut a), Ok(mut b)) = (planned.parse::<toml::Table>(), now.parse::<toml::Table>()) else {
        return if planned == now { StudyIdentity::Same } else { StudyIdentity::Different };
    };
    if a == b {
        return StudyIdentity::Same;
    }
    for t in SUMMARY_TABLES {
        a.remove(t);
        b.remove(t);
    }
    if a == b { StudyIdentity::SummaryTablesDiffer } else { StudyIdentity::Different }
}

/// Whether the frozen scene file and `now` (a scene file's bytes) set every field alike.
fn same_scene_fields(frozen: &Path, now: Option<&[u8]>) -> bool {
    let parse = |bytes: &[u8]| std::str::from_utf8(bytes).ok().and_then(|t| uq_scene::SceneConfig::from_toml_str(t).ok());
    match (fs::read(frozen).ok().as_deref().and_then(parse), now.and_then(parse)) {
        (Some(a), Some(b)) => a == b,
        _ => false,
    }
}

/// Writes the results folder for `study` at `dir`, or refuses if `dir` holds a different plan.
pub fn write_plan(study: &Study, plan: &Plan, dir: &Path) -> anyhow::Result<PlanOutcome> {
    let model = registry::build_study(study)?;
    let scene = match &study.scene {
        Some(p) => Some(fs::read(p).with_context(|| format!("reading the scene {}", p.display()))?),
        None => None,
    };
    let frozen = registry::frozen_files(study)?;
    let manifest = Manifest {
        study: study.name.clone(),
        study_sha256: sha256_hex(study.source.as_bytes()),
        scene_sha256: scene.as_deref().map(sha256_hex),
        command_sha256: Some(&frozen).filter(|f| !f.is_empty()).map(|f| f.iter().map(|(n, b)| (n.clone(), sha256_hex(b))).collect()),
        model: study.model.clone(),
        seed: study.seed,
        design: study.design.clone(),
        inputs: plan.inputs.clone(),
        varied: study.varied().map(|i| i.name.clone()).collect(),
        outputs: model.output_names(),
        primary_outputs: model.primary_outputs(),
        n_samples: plan.n_samples,
        n_runs: plan.runs.len() as u64,
        claim_chunk: study.claim_chunk.unwrap_or_else(|| registry::claim_chunk(registry::entry(&study.model).expect("validated"), plan.runs.len() as u64)),
        code_version: crate::CODE_VERSION.to_string(),
        friction: plan.friction.clone(),
    };
    if dir.join(MANIFEST_FILE).exists() {
        let old = read_manifest(dir)?;
        let same_scene = old.scene_sha256 == manifest.scene_sha256 || same_scene_fields(&dir.join(SCENE_FILE), scene.as_deref());
        // A folder planned before the command files were hashed records none: not compared.
        let same_files = old.command_sha256.is_none() || old.command_sha256 == manifest.command_sha256;
        let frozen_study = fs::read_to_string(dir.join(STUDY_FILE)).unwrap_or_default();
        let identity = study_identity(&frozen_study, &study.source);
        if same_scene && same_files && identity == StudyIdentity::Same {
            return Ok(PlanOutcome::AlreadyPlanned);
        }
        if same_scene && same_files && identity == StudyIdentity::SummaryTablesDiffer {
            // Only what `uq summarize` reads changed: the runs are the same, so the frozen study
            // takes the new tables and the manifest its hash; nothing run is touched.
            let mut updated = old.clone();
            updated.study_sha256 = manifest.study_sha256.clone();
            atomic::write(&dir.join(STUDY_FILE), study.source.as_bytes(), atomic::Durability::Synced)?;
            atomic::write(&dir.join(MANIFEST_FILE), serde_json::to_string_pretty(&updated)?.as_bytes(), atomic::Durability::Synced)?;
            return Ok(PlanOutcome::SummaryTablesUpdated);
        }
        let what = if identity == StudyIdentity::Different {
            "study file".to_string()
        } else if !same_scene {
            "scene file".to_string()
        } else {
            let changed = changed_files(old.command_sha256.as_ref(), manifest.command_sha256.as_ref());
            format!("command file ({})", changed.join(", "))
        };
        return Err(InputError::new(
            "",
            format!(
                "{} already holds a plan of a different {what} (the {what} changed since it was planned); \
                 plan into another folder with --out, or remove {} to start over",
                dir.display(),
                dir.display()
            ),
        )
        .in_file(&study.path)
        .into());
    }
    if dir.exists() && fs::read_dir(dir)?.next().is_some() {
        return Err(InputError::new("", format!("{} exists and is not a results folder; choose another with --out", dir.display())).in_file(&study.path).into());
    }

    // Everything is built in a temporary sibling folder, then renamed into place: a crash leaves
    // no half-planned study behind.
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    fs::create_dir_all(parent)?;
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = parent.join(format!(".{name}.plan-{}.tmp", std::process::id()));
    let _ = fs::remove_dir_all(&tmp);
    fs::create_dir(&tmp)?;
    let result = (|| -> anyhow::Result<()> {
        atomic::write(&tmp.join(STUDY_FILE), study.source.as_bytes(), atomic::Durability::Synced)?;
        registry::freeze(study, &tmp)?;
        if let Some(s) = &scene {
            atomic::write(&tmp.join(SCENE_FILE), s, atomic::Durability::Synced)?;
        }
        atomic::write(&tmp.join(MANIFEST_FILE), serde_json::to_string_pretty(&manifest)?.as_bytes(), atomic::Durability::Synced)?;
        let mut df = plan_frame(&plan.input_names, &plan.runs)?;
        write_parquet(&mut df, &tmp.join(PLAN_FILE))?;
        fs::create_dir(tmp.join(RUNS_DIR))?;
        fs::create_dir(tmp.join(CLAIMS_DIR))?;
        if dir.exists() {
            fs::remove_dir(dir)?; // empty, checked above
        }
        fs::rename(&tmp, dir)?;
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_dir_all(&tmp);
    }
    result.map(|_| PlanOutcome::Written)
}

/// A planned results folder.
#[derive(Debug, Clone)]
pub struct Results {
    pub dir: PathBuf,
    pub manifest: Manifest,
    /// `study.toml` as planned.
    pub study: toml::Table,
    /// The inputs, in the plan's column order.
    pub inputs: Vec<String>,
    /// The model's outputs: the manifest's, then any column a newer model version added in the
    /// part files.
    pub outputs: Vec<String>,
    /// Every planned run, by `run_id`.
    pub plan: Vec<PlannedRun>,
    /// The finished runs' rows that count, by `run_id` (empty unless read by [`Results::read`]).
    pub finished: BTreeMap<u64, FinishedRun>,
}

impl Results {
    /// Opens `dir` for running: refuses it if its frozen study, scene or command files no longer
    /// match the manifest's hashes. The finished runs are not read (the runner indexes them).
    pub fn open(dir: &Path) -> anyhow::Result<Results> {
        let results = Self::plan_only(dir)?;
        let study = fs::read(dir.join(STUDY_FILE))?;
        if sha256_hex(&study) != results.manifest.study_sha256 {
            return Err(InputError::new(
                "",
                "the frozen study.toml was edited after planning (its sha256 differs from manifest.json); plan the changed study into a new folder",
            )
            .in_file(&dir.join(STUDY_FILE))
            .into());
        }
        check_frozen(dir, &results.manifest)?;
        Ok(results)
    }

    /// Reads `dir` with its finished runs, for a summary. A folder without part files is a
    /// study not run yet.
    pub fn read(dir: &Path) -> anyhow::Result<Results> {
        let mut results = Self::plan_only(dir)?;
        let frames: Vec<_> = part_files(&results.runs_dir())?.iter().map(|p| read_parquet(p)).collect::<anyhow::Result<_>>()?;
        for extra in output_columns(&frames, &results.inputs) {
            if !results.outputs.contains(&extra) {
                results.outputs.push(extra);
            }
        }
        drop(frames);
        results.finished = finished_runs(&results.runs_dir(), &results.outputs)?;
        Ok(results)
    }

    fn plan_only(dir: &Path) -> anyhow::Result<Results> {
        let manifest = read_manifest(dir)?;
        let study_file = dir.join(STUDY_FILE);
        let text = fs::read_to_string(&study_file)
            .map_err(|_| InputError::new("", "not a results folder: it has no study.toml (make one with `uq plan STUDY.toml`)").in_file(dir))?;
        let study: toml::Table = toml::from_str(&text).with_context(|| format!("{}: not valid TOML", study_file.display()))?;
        let df = read_parquet(&dir.join(PLAN_FILE))?;
        let inputs = plan_input_columns(&df);
        let plan = planned_runs(&df, &inputs).with_context(|| format!("reading {}", dir.join(PLAN_FILE).display()))?;
        let outputs = manifest.outputs.clone();
        Ok(Results { dir: dir.to_path_buf(), manifest, study, inputs, outputs, plan, finished: BTreeMap::new() })
    }

    /// The study's name.
    pub fn name(&self) -> &str {
        &self.manifest.study
    }

    /// The outputs a summary focuses on (the model's primary ones).
    pub fn primary_outputs(&self) -> Vec<String> {
        self.manifest.primary_outputs.iter().filter(|o| self.outputs.contains(o)).cloned().collect()
    }

    /// The frozen study file.
    pub fn study_file(&self) -> PathBuf {
        self.dir.join(STUDY_FILE)
    }

    /// The frozen scene file, if the model takes one.
    pub fn scene(&self) -> Option<PathBuf> {
        self.manifest.scene_sha256.as_ref().map(|_| self.dir.join(SCENE_FILE))
    }

    pub fn runs_dir(&self) -> PathBuf {
        self.dir.join(RUNS_DIR)
    }

    pub fn claims_dir(&self) -> PathBuf {
        self.dir.join(CLAIMS_DIR)
    }

    /// The input that input `j` copies in every run (a `same_as` input of the study), if any: it
    /// moves with its source, so it is not analysed as an input of its own.
    pub fn tied_to(&self, j: usize) -> Option<&str> {
        self.manifest.tied_to(&self.inputs[j])
    }

    /// The model the folder was planned for (a `command` study from its frozen files).
    pub fn model(&self) -> anyhow::Result<Box<dyn Model>> {
        if self.manifest.model != "command" {
            return registry::build(&self.manifest.model, self.scene().as_deref());
        }
        let study_file = self.study_file();
        Ok(Box::new(registry::build_command(self.study.get("command"), &study_file, &self.inputs, true)?))
    }
}

/// Refuses a folder whose frozen scene or command files no longer match the manifest's hashes
/// (edited after planning): a run must use what was planned.
fn check_frozen(dir: &Path, manifest: &Manifest) -> anyhow::Result<()> {
    let scene = manifest.scene_sha256.iter().map(|h| (dir.join(SCENE_FILE), h));
    let command_dir = dir.join(crate::model::command::FROZEN_DIR);
    let command = manifest.command_sha256.iter().flatten().map(|(name, h)| (command_dir.join(name), h));
    for (path, hash) in scene.chain(command) {
        let edited = match fs::read(&path) {
            Ok(bytes) => sha256_hex(&bytes) != *hash,
            Err(_) => true,
        };
        if edited {
            let what = if path.exists() { "was edited after planning (its sha256 differs from manifest.json)" } else { "is missing (manifest.json lists it)" };
            return Err(InputError::new("", format!("this frozen file {what}; a run must use what was planned: plan the changed study into a new folder"))
                .in_file(&path)
                .into());
        }
    }
    Ok(())
}
