//! Summaries (`uq summarize`): distribution, validation and sensitivity tables, reports, figures.

pub mod read;
pub mod spec;

pub use spec::{parse_validation, ValidationSpec};
