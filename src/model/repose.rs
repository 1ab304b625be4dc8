//! The DEM repose box as a [`super::Model`]: a scene file, plus a run's inputs by their dotted
//! scene names (`pp.restitution`, `box.lip_height`, ...), gives both angles of repose.
//!
//! The settled initial placement depends only on the placement seed and the fill-stage inputs
//! ([`FillKey`]); it is computed once per key and reused, in memory and (given
//! `RunContext::cache_dir`) on disk, so a parameter study at one placement settles once. A
//! cached placement is used only when its stored key equals the run's key field for field.
//! `Seeds::run` is not used: nothing in the scene is random but the placement.

use super::{Model, RunContext, RunInputs, RunOutput};
use crate::error::InputError;
use crate::scene::SceneConfig;
use crate::scene::stages::{self, Control, FillKey, Outcome, Quiet, SettleEnd, Settled};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

/// How many settled placements are kept in memory (each is a few hundred kB for 800 spheres).
const MEMORY_SLOTS: usize = 16;

/// One placement's place in memory; locked while it settles, so concurrent runs on one
/// placement wait for it instead of settling it twice.
type Slot = Arc<Mutex<Option<Arc<Settled>>>>;

pub struct ReposeModel {
    scene: SceneConfig,
    /// Settled placements by key digest.
    settled: Mutex<HashMap<String, Slot>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic in another run must not take every later run down with it.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl ReposeModel {
    pub fn new(scene: SceneConfig) -> ReposeModel {
        ReposeModel { scene, settled: Mutex::new(HashMap::new()) }
    }

    /// The shipped default scene (`studies/scenes/repose-box.toml`).
    pub fn default_scene() -> ReposeModel {
        ReposeModel::new(SceneConfig::default_scene())
    }

    pub fn from_file(path: &Path) -> Result<ReposeModel, InputError> {
        SceneConfig::from_file(path).map(ReposeModel::new)
    }

    pub fn scene(&self) -> &SceneConfig {
        &self.scene
    }

    /// The scene with a run's inputs applied, validated as a scene file is.
    pub fn scene_for(&self, inputs: &RunInputs) -> Result<SceneConfig, InputError> {
        let mut scene = self.scene.clone();
        scene.set_many(inputs.names.iter().map(String::as_str).zip(inputs.values.iter().copied()))?;
        Ok(scene)
    }

    fn slot(&self, digest: &str) -> Slot {
        let mut map = lock(&self.settled);
        if !map.contains_key(digest) && map.len() >= MEMORY_SLOTS {
            map.retain(|_, slot| Arc::strong_count(slot) > 1);
        }
        map.entry(digest.to_string()).or_default().clone()
    }

    /// The settled placement for `key`: from memory, from the disk cache, or settled now.
    /// `Err` carries the outcome of a settle that did not succeed.
    fn settled(&self, scene: &SceneConfig, key: FillKey, ctx: &RunContext, ctl: &Control) -> Result<(Arc<Settled>, bool), Box<Outcome>> {
        let digest = key.digest();
        let slot = self.slot(&digest);
        let mut held = lock(&slot);
        if let Some(s) = held.as_ref().filter(|s| s.key == key) {
            return Ok((s.clone(), true));
        }
        let file = ctx.cache_dir.map(|d| cache_file(d, &digest));
        if let Some(s) = file.as_deref().and_then(|f| load(f, &key)) {
            let s = Arc::new(s);
            *held = Some(s.clone());
            return Ok((s, true));
        }
        match stages::settle(scene, key.seed, ctl, &mut Quiet) {
            Ok(SettleEnd::Settled(s)) => {
                if let Some(f) = &file {
                    // A cache that cannot be written costs time, not results.
                    let _ = store(f, &s);
                }
                let s: Arc<Settled> = Arc::new(*s);
                *held = Some(s.clone());
                Ok((s, false))
            }
            Ok(SettleEnd::Failed(o)) => Err(o),
            Err(e) => Err(Box::new(failed_outcome(e))),
        }
    }
}

fn failed_outcome(e: InputError) -> Outcome {
    let mut o = Outcome::failed();
    o.message = e.to_string();
    o
}

fn cache_file(dir: &Path, digest: &str) -> PathBuf {
    dir.join(format!("settled-{digest}.msgpack"))
}

/// MessagePack keeps every f64 bit for bit, so a placement read back discharges exactly as the
/// one that was settled.
fn load(file: &Path, key: &FillKey) -> Option<Settled> {
    let bytes = std::fs::read(file).ok()?;
    let s: Settled = rmp_serde::from_slice(&bytes).ok()?;
    (s.key == *key).then_some(s)
}

/// Written atomically: a reader never sees half a file.
fn store(file: &Path, s: &Settled) -> anyhow::Result<()> {
    let bytes = rmp_serde::to_vec(s)?;
    crate::results::atomic::write(file, &bytes, crate::results::atomic::Durability::Unsynced)
}

impl Model for ReposeModel {
    fn input_names(&self) -> Vec<String> {
        crate::scene::settable_names()
    }

    fn output_names(&self) -> Vec<String> {
        Outcome::output_names()
    }

    fn primary_outputs(&self) -> Vec<String> {
        vec!["angle_deg".into(), "angle_fit_deg".into()]
    }

    fn evaluate(&self, inputs: &RunInputs, ctx: &RunContext) -> RunOutput {
        let outcome = match self.scene_for(inputs) {
            Err(e) => failed_outcome(e),
            Ok(scene) => {
                let ctl = Control { deadline: ctx.deadline, cancel: Some(ctx.cancel) };
                let key = FillKey::new(&scene, inputs.seeds.placement);
                match self.settled(&scene, key, ctx, &ctl) {
                    Ok((settled, reused)) => {
                        stages::discharge(&scene, &settled, reused, &ctl, &mut Quiet).unwrap_or_else(failed_outcome)
                    }
                    Err(o) => *o,
                }
            }
        };
        RunOutput { status: outcome.status, message: outcome.message.clone(), outputs: outcome.outputs() }
    }
}
