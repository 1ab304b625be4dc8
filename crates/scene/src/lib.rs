//! The repose-box scene, its stages and the study's angle-of-repose measurement (pure: no files,
//! no threads; a run's snapshots are handed to an observer as [`frame::ParticleFrame`]s).
//!
//! - [`config`]: the scene file's schema and validation; [`fields`]: setting a field by name;
//! - [`placement`]: the seeded initial placement; [`geometry`]: the walls of each stage;
//! - [`angle`]: the two angle-of-repose estimators; [`energy`]: the run's energy balance;
//! - [`frame`]: a snapshot of the particles; the pictures and VTK files of a run are the CLI's
//!   (`uq::snapshot`).

pub mod angle;
pub mod config;
pub mod energy;
pub mod fields;
pub mod frame;
pub mod geometry;
pub mod placement;
pub mod stages;

pub use config::SceneConfig;
pub use fields::settable_names;
