//! uq: verification and validation of DEM simulations of the angle of repose.
//!
//! The layers are crates, so nothing can import against the flow (docs/architecture.md):
//! - [`base`] (`uq-base`): input errors, run statuses, the code version;
//! - [`dem`] (`uq-dem`): the DEM engine, pure: state in, state out, no files, no threads;
//! - [`scene`] (`uq-scene`): the repose box on the engine, its stages and angle measurement;
//! - [`verify`] (`uq-verify`): the engine's verification cases against analytic solutions;
//! - [`stats`] (`uq-stats`): the statistics, pure functions of slices and seeds.
//!
//! This crate is the shell over them: the models a study evaluates ([`model`]), study files and
//! plans ([`study`]), the results folder's format ([`results`]), the batch runner ([`runner`]),
//! the summaries and reports ([`summary`], [`plot`]), calibration in rounds ([`calibrate`]) and the
//! command line ([`cli`]). Data flows one way: study file -> plan -> runs -> summaries ->
//! surrogate -> calibration.

pub use uq_base as base;
pub use uq_dem as dem;
pub use uq_scene as scene;
pub use uq_stats as stats;
pub use uq_verify as verify;

pub use uq_base::CODE_VERSION;
pub use uq_base::error;

pub mod calibrate;
pub mod cli;
pub mod cpu_time;
pub mod failpoint;
pub mod model;
pub mod plot;
pub mod results;
pub mod runner;
pub mod snapshot;
pub mod study;
pub mod summary;
pub mod xml;
