//! Verification cases of the engine against analytic solutions (`uq verify`, `tests/engine_*.rs`).
//!
//! Each case builds a small world through the public engine API, runs it, and returns a
//! [`Record`]: what theory expects, what the engine measured, the relative error and the
//! tolerance the case must meet (each case's doc says why that tolerance).

pub mod collision;
pub mod conservation;
pub mod convergence;
pub mod dense;
pub mod friction;
pub mod incline;
pub mod restitution_relation;
pub mod rolling;
pub mod stability;

use serde::Serialize;
use std::time::Instant;

/// One verification result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Record {
    pub name: String,
    pub expected: f64,
    pub measured: f64,
    /// `|measured - expected| / |expected|` (absolute error where `expected` is 0).
    pub rel_error: f64,
    pub tolerance: f64,
    pub passed: bool,
    pub wall_s: f64,
    /// Anything else worth reading (settings, secondary values, messages).
    pub detail: String,
}

impl Record {
    /// A record that passes when the relative error is within `tolerance`.
    pub fn compare(name: impl Into<String>, expected: f64, measured: f64, tolerance: f64, started: Instant, detail: impl Into<String>) -> Record {
        let rel_error = relative_error(expected, measured);
        Record {
            name: name.into(),
            expected,
            measured,
            rel_error,
            tolerance,
            passed: rel_error <= tolerance,
            wall_s: started.elapsed().as_secs_f64(),
            detail: detail.into(),
        }
    }
}

/// `|m - e| / |e|`, or `|m - e|` when `e == 0`; NaN measurements give infinity (never a pass).
pub fn relative_error(expected: f64, measured: f64) -> f64 {
    let d = (measured - expected).abs();
    let r = if expected == 0.0 { d } else { d / expected.abs() };
    if r.is_nan() { f64::INFINITY } else { r }
}

/// A group of cases: runs them all.
pub type Group = fn() -> Vec<Record>;

/// The groups of cases, in the order `uq verify` runs them: `(group name, run)`.
pub fn groups() -> Vec<(&'static str, Group)> {
    vec![
        ("relation", restitution_relation::check_values),
        ("collision", collision::all),
        ("friction", friction::all),
        ("conservation", conservation::all),
        ("stability", stability::all),
        ("convergence", convergence::all),
        ("rolling", rolling::all),
    ]
}

/// Every case.
pub fn all() -> Vec<Record> {
    groups().into_iter().flat_map(|(_, run)| run()).collect()
}

/// A text table of records.
pub fn table(records: &[Record]) -> String {
    let w = records.iter().map(|r| r.name.len()).max().unwrap_or(4).max(48);
    let mut s = format!(
        "{:<w$}  {:>13}  {:>13}  {:>9}  {:>9}  {:>6}  {:>7}\n",
        "case", "expected", "measured", "rel_err", "tol", "result", "wall_s"
    );
    for r in records {
        s += &format!(
            "{:<w$}  {:>13.6e}  {:>13.6e}  {:>9.2e}  {:>9.2e}  {:>6}  {:>7.3}\n",
            r.name,
            r.expected,
            r.measured,
            r.rel_error,
            r.tolerance,
            if r.passed { "pass" } else { "FAIL" },
            r.wall_s
        );
    }
    s
}

/// The default scene's particle: radius [m], density [kg/m^3], Young's modulus [Pa] (E/10).
pub const RADIUS: f64 = 0.005;
pub const DENSITY: f64 = 1111.0;
pub const YOUNGS_MODULUS: f64 = 2.0e8;

/// Contact parameters with the default scene's stiffness.
pub fn params(restitution: f64, static_deg: f64, dynamic_deg: f64) -> uq_dem::ContactParams {
    uq_dem::ContactParams::new(restitution, static_deg, dynamic_deg, uq_dem::Stiffness::YoungsModulus(YOUNGS_MODULUS))
}
