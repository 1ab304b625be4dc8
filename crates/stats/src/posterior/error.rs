//! The one error type of the module: what the caller passed cannot be used.

use std::fmt;

/// Why a calibration could not be run or summarised.
#[derive(Debug, Clone, PartialEq)]
pub enum PosteriorError {
    /// The prior of input `input` (0-based) is not a valid distribution.
    Prior { input: usize, reason: String },
    /// No prior was given: nothing to calibrate.
    NoInputs,
    /// An option is outside its allowed range.
    Option { name: &'static str, reason: String },
    /// A given starting point cannot be used.
    Start { chain: usize, reason: String },
    /// No starting point with a finite log posterior was found for `chain` among `tries` prior
    /// draws: the likelihood is `-inf` or NaN nearly everywhere in the prior.
    NoFiniteStart { chain: usize, tries: usize },
    /// Two arguments disagree in the number of inputs.
    Dimension { expected: usize, found: usize },
}

impl fmt::Display for PosteriorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PosteriorError::Prior { input, reason } => write!(f, "prior of input {input}: {reason}"),
            PosteriorError::NoInputs => write!(f, "no calibrated inputs (the list of priors is empty)"),
            PosteriorError::Option { name, reason } => write!(f, "option {name}: {reason}"),
            PosteriorError::Start { chain, reason } => write!(f, "start of chain {chain}: {reason}"),
            PosteriorError::NoFiniteStart { chain, tries } => write!(
                f,
                "chain {chain}: none of {tries} prior draws has a finite log likelihood (is the likelihood -inf or NaN on the whole prior?)"
            ),
            PosteriorError::Dimension { expected, found } => {
                write!(f, "expected {expected} inputs, found {found}")
            }
        }
    }
}

impl std::error::Error for PosteriorError {}
