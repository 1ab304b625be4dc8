//! The results folder's format, owned in one place (docs/results-format.md): its file names, the
//! typed manifest, the planned and finished runs, the part files with the one rule for the row
//! that counts, and the atomic write everything in it is made with.
//!
//! ```text
//! results/<study>/
//!   study.toml  scene.toml  manifest.json  plan.parquet   written once by `uq plan`
//!   runs/part-*.parquet                                   finished runs, never rewritten
//!   claims/                                               who is running what
//!   cache/                                                settled placements (repose-box)
//!   summary/                                              `uq summarize`, replaced whole
//! ```

pub mod atomic;
pub mod columns;
pub mod folder;
pub mod manifest;
pub mod parts;
pub mod planned;

pub use folder::{PlanOutcome, Results, StudyIdentity, default_dir, study_identity, write_plan};
pub use manifest::{Manifest, sha256_hex};
pub use parts::{FinishedRun, PartIndex, Recorded, counts_over};
pub use planned::PlannedRun;

pub const STUDY_FILE: &str = "study.toml";
pub const SCENE_FILE: &str = "scene.toml";
pub const MANIFEST_FILE: &str = "manifest.json";
pub const PLAN_FILE: &str = "plan.parquet";
pub const RUNS_DIR: &str = "runs";
pub const CLAIMS_DIR: &str = "claims";
pub const CACHE_DIR: &str = "cache";
pub const SUMMARY_DIR: &str = "summary";
