//! Summaries (`uq summarize`): distribution, validation and sensitivity tables, reports, figures.

pub mod read;
pub mod selection;
pub mod spec;

pub use spec::{ValidationSpec, parse_validation};
