//! What every layer of uq shares: the input error that names the file and the field, the status
//! a run ends with, and the code version recorded with every result.

pub mod error;
pub mod status;

pub use error::{InputError, nearest};
pub use status::Status;

/// The code version recorded in every result row and in every settled-placement key.
pub const CODE_VERSION: &str = concat!("uq ", env!("CARGO_PKG_VERSION"));
