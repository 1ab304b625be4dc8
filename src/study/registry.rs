//! The models a study can name. Each entry says whether it needs a scene file and builds the
//! [`Model`] (from the frozen scene copy when `uq run` builds it from a results folder).

use super::noop::Noop;
use crate::error::{nearest, InputError};
use crate::model::Model;
use std::path::Path;

pub struct ModelEntry {
    pub name: &'static str,
    pub needs_scene: bool,
    pub about: &'static str,
    pub build: fn(Option<&Path>) -> anyhow::Result<Box<dyn Model>>,
}

pub const MODELS: &[ModelEntry] = &[
    ModelEntry {
        name: "noop",
        needs_scene: false,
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

/// Builds the model a study names.
pub fn build(name: &str, scene: Option<&Path>) -> anyhow::Result<Box<dyn Model>> {
    (entry(name)?.build)(scene)
}
