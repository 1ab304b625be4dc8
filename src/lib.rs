//! uq: verification and validation of DEM simulations of the angle of repose.
//!
//! Two halves meet at one narrow seam, [`model::Model`]:
//! - the DEM engine ([`dem`]) and the repose-box scene ([`scene`]) are pure: state in, state out,
//!   no files, no threads of their own;
//! - the study half ([`study`] -> [`runner`] -> [`summary`]) does the IO, the pools and progress,
//!   and uses the pure statistics in [`stats`].
//!
//! Data flows one way: study file -> plan -> runs -> summaries.

pub mod cli;
pub mod cpu_time;
pub mod dem;
pub mod error;
pub mod model;
pub mod plot;
pub mod runner;
pub mod scene;
pub mod stats;
pub mod study;
pub mod summary;
pub mod verify;

/// The code version recorded in every result row.
pub const CODE_VERSION: &str = concat!(env!("CARGO_PKG_NAME"), " ", env!("CARGO_PKG_VERSION"));
