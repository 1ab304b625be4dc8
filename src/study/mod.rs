//! Study files and plans (`uq plan`). Owned by the study-runner work (issue 4).
//!
//! A study file ([`file`]) names a model ([`registry`]), its uncertain inputs ([`inputs`]) and a
//! design; [`plan`] turns it into runs (through [`sampling`], the seam to [`crate::stats`]), and
//! [`folder`] freezes it into a results folder.

pub mod file;
pub mod folder;
pub mod inputs;
pub mod noop;
pub mod plan;
pub mod registry;
pub mod sampling;

pub use file::Study;
pub use folder::{Manifest, Results};
pub use plan::{Plan, PlannedRun};
