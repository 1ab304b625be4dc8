//! Study files and plans (`uq plan`).
//!
//! A study file ([`file`]) names a model ([`registry`]), its uncertain inputs ([`inputs`]) and a
//! design; [`plan`] turns it into runs (through [`sampling`], the seam to [`crate::stats`]);
//! [`crate::results`] freezes the plan into a results folder.

pub mod file;
pub mod inputs;
pub mod levels_spec;
pub mod plan;
pub mod registry;
pub mod sampling;
pub mod validation;

pub use file::Study;
pub use plan::{Plan, PlannedRun};
