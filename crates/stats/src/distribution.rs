//! Input distributions, sampled by inverse CDF so a design's structure (strata, nets) carries
//! over to the inputs.
//!
//! Every constructor validates its parameters and returns an [`InputError`] naming the field
//! (`<field>.sd`, `<field>.k`, ...) and the allowed range, so a study file's mistake reads as one
//! line. `field` is the dotted name of the input in the study file (e.g. `inputs.pp.restitution`).

// `!(a < b)` on purpose throughout: a NaN parameter must fail every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use uq_base::InputError;
use crate::normal;

/// A distribution of one input. Construct it with the checked constructors of its variants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// A fixed value.
    Fixed(Fixed),
    /// A uniform distribution.
    Uniform(Uniform),
    /// A normal distribution.
    Normal(Normal),
    /// A normal truncated to `mean +/- k sd` and a physical range.
    TruncatedNormal(TruncatedNormal),
}

/// One value, always.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixed {
    value: f64,
}

/// Uniform between `low` and `high`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    low: f64,
    high: f64,
}

/// Normal with mean `mean` and standard deviation `sd`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normal {
    mean: f64,
    sd: f64,
}

/// A normal `N(mean, sd^2)` restricted to `[lower, upper]`, where `lower = max(mean - k sd, lo)`
/// and `upper = min(mean + k sd, hi)` for a physical range `[lo, hi]` given by the caller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruncatedNormal {
    mean: f64,
    sd: f64,
    k: f64,
    lower: f64,
    upper: f64,
    /// Standardised bounds `(lower - mean) / sd`, `(upper - mean) / sd`.
    alpha: f64,
    beta: f64,
    /// Probability mass of the parent normal inside the bounds.
    mass: f64,
}

fn field_of(field: &str, name: &str) -> String {
    if field.is_empty() { name.to_string() } else { format!("{field}.{name}") }
}

fn finite(field: &str, name: &str, x: f64) -> Result<f64, InputError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(InputError::new(field_of(field, name), format!("{x} is not a finite number")))
    }
}

fn positive_sd(field: &str, sd: f64) -> Result<f64, InputError> {
    if sd.is_finite() && sd > 0.0 {
        Ok(sd)
    } else {
        Err(InputError::new(
            field_of(field, "sd"),
            format!("{sd} is outside the allowed range (0, inf) (for no spread use a fixed value)"),
        ))
    }
}

impl Fixed {
    /// A fixed value; it must be finite.
    pub fn new(field: &str, value: f64) -> Result<Self, InputError> {
        Ok(Fixed { value: finite(field, "value", value)? })
    }
    /// The value.
    pub fn value(&self) -> f64 {
        self.value
    }
}

impl Uniform {
    /// Uniform between `low` and `high`; both finite, `low < high`.
    pub fn new(field: &str, low: f64, high: f64) -> Result<Self, InputError> {
        let low = finite(field, "low", low)?;
        let high = finite(field, "high", high)?;
        if !(low < high) {
            return Err(InputError::new(
                field_of(field, "high"),
                format!("{high} must be greater than low = {low}"),
            ));
        }
        Ok(Uniform { low, high })
    }
    /// The lower end.
    pub fn low(&self) -> f64 {
        self.low
    }
    /// The upper end.
    pub fn high(&self) -> f64 {
        self.high
    }
}

impl Normal {
    /// A normal; `mean` finite, `sd > 0`.
    pub fn new(field: &str, mean: f64, sd: f64) -> Result<Self, InputError> {
        Ok(Normal { mean: finite(field, "mean", mean)?, sd: positive_sd(field, sd)? })
    }
    /// The mean.
    pub fn mean(&self) -> f64 {
        self.mean
    }
    /// The standard deviation.
    pub fn sd(&self) -> f64 {
        self.sd
    }
}

impl TruncatedNormal {
    /// `N(mean, sd^2)` truncated to `mean +/- k sd` intersected with the physical range
    /// `[lo, hi]` (either end may be infinite).
    ///
    /// Errors: `sd <= 0`, `k <= 0`, `lo >= hi`, and an empty truncation (the window misses the
    /// physical range, or keeps no probability mass in floating point). A mean outside the
    /// physical range is allowed as long as the window meets it.
    pub fn new(field: &str, mean: f64, sd: f64, k: f64, (lo, hi): (f64, f64)) -> Result<Self, InputError> {
        let mean = finite(field, "mean", mean)?;
        let sd = positive_sd(field, sd)?;
        if !(k > 0.0) {
            return Err(InputError::new(
                field_of(field, "k"),
                format!("{k} is outside the allowed range (0, inf]"),
            ));
        }
        if !(lo < hi) {
            return Err(InputError::new(field, format!("the physical range [{lo}, {hi}] is empty")));
        }
        let lower = (mean - k * sd).max(lo);
        let upper = (mean + k * sd).min(hi);
        let empty = || {
            InputError::new(
                field,
                format!(
                    "empty truncation: mean +/- k sd = [{}, {}] leaves nothing inside the physical range [{lo}, {hi}]",
                    mean - k * sd,
                    mean + k * sd
                ),
            )
        };
        if !(lower < upper) {
            return Err(empty());
        }
        let alpha = (lower - mean) / sd;
        let beta = (upper - mean) / sd;
        // the mass between two points, computed in the tail where it keeps its digits
        let mass = if alpha >= 0.0 {
            normal::sf(alpha) - normal::sf(beta)
        } else if beta <= 0.0 {
            normal::cdf(beta) - normal::cdf(alpha)
        } else {
            1.0 - normal::cdf(alpha) - normal::sf(beta)
        };
        if !(mass > 0.0) {
            return Err(empty());
        }
        Ok(TruncatedNormal { mean, sd, k, lower, upper, alpha, beta, mass })
    }

    /// The parent normal's mean (not the truncated distribution's: see [`Distribution::mean`]).
    pub fn parent_mean(&self) -> f64 {
        self.mean
    }
    /// The parent normal's sd.
    pub fn parent_sd(&self) -> f64 {
        self.sd
    }
    /// The truncation half-width in parent sds.
    pub fn k(&self) -> f64 {
        self.k
    }
    /// The lower bound actually used, `max(mean - k sd, lo)`.
    pub fn lower(&self) -> f64 {
        self.lower
    }
    /// The upper bound actually used, `min(mean + k sd, hi)`.
    pub fn upper(&self) -> f64 {
        self.upper
    }
    /// The parent's probability mass inside `[lower, upper]`.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    fn quantile(&self, u: f64) -> f64 {
        let z = if self.alpha >= 0.0 {
            // upper tail: count down from sf(alpha) so small masses keep their digits
            normal::isf(normal::sf(self.alpha) - u * self.mass)
        } else {
            normal::quantile(normal::cdf(self.alpha) + u * self.mass)
        };
        (self.mean + self.sd * z).clamp(self.lower, self.upper)
    }

    fn cdf(&self, x: f64) -> f64 {
        if x <= self.lower {
            return 0.0;
        }
        if x >= self.upper {
            return 1.0;
        }
        let z = (x - self.mean) / self.sd;
        let p = if self.alpha >= 0.0 {
            normal::sf(self.alpha) - normal::sf(z)
        } else {
            normal::cdf(z) - normal::cdf(self.alpha)
        };
        (p / self.mass).clamp(0.0, 1.0)
    }

    /// `int_lower^x F(t) dt` for `x` in the support: `[sd (I(z) - I(alpha)) - (x - lower) Phi(alpha)] / Z`
    /// with `I` the antiderivative of `Phi`.
    fn cdf_integral_inside(&self, x: f64) -> f64 {
        let z = (x - self.mean) / self.sd;
        // with no lower bound Phi(alpha) = 0 and the term vanishes (not inf * 0)
        let below = if self.lower.is_finite() { (x - self.lower) * normal::cdf(self.alpha) } else { 0.0 };
        (self.sd * (normal::cdf_integral(z) - normal::cdf_integral(self.alpha)) - below) / self.mass
    }

    fn moments(&self) -> (f64, f64) {
        // x phi(x) -> 0 at infinite bounds
        let xphi = |x: f64| if x.is_finite() { x * normal::pdf(x) } else { 0.0 };
        let lambda = (normal::pdf(self.alpha) - normal::pdf(self.beta)) / self.mass;
        let mean = self.mean + self.sd * lambda;
        let var =
            self.sd * self.sd * (1.0 + (xphi(self.alpha) - xphi(self.beta)) / self.mass - lambda * lambda);
        (mean, var.max(0.0).sqrt())
    }
}

impl Distribution {
    /// The inverse CDF at `u` in [0, 1]; designs give `u` in (0, 1), so unbounded distributions
    /// stay finite.
    pub fn quantile(&self, u: f64) -> f64 {
        match self {
            Distribution::Fixed(d) => d.value,
            Distribution::Uniform(d) => d.low + u * (d.high - d.low),
            Distribution::Normal(d) => d.mean + d.sd * normal::quantile(u),
            Distribution::TruncatedNormal(d) => d.quantile(u),
        }
    }

    /// The CDF at `x`.
    pub fn cdf(&self, x: f64) -> f64 {
        match self {
            Distribution::Fixed(d) => {
                if x >= d.value {
                    1.0
                } else {
                    0.0
                }
            }
            Distribution::Uniform(d) => ((x - d.low) / (d.high - d.low)).clamp(0.0, 1.0),
            Distribution::Normal(d) => normal::cdf((x - d.mean) / d.sd),
            Distribution::TruncatedNormal(d) => d.cdf(x),
        }
    }

    /// `C(x) = int_{-inf}^x F(t) dt`, the antiderivative of the CDF (finite for every
    /// distribution here). The area metric integrates `|F_n - F|` piecewise with it.
    pub fn cdf_integral(&self, x: f64) -> f64 {
        match self {
            Distribution::Fixed(d) => (x - d.value).max(0.0),
            Distribution::Uniform(d) => {
                let w = d.high - d.low;
                if x <= d.low {
                    0.0
                } else if x >= d.high {
                    0.5 * w + (x - d.high)
                } else {
                    0.5 * (x - d.low) * (x - d.low) / w
                }
            }
            Distribution::Normal(d) => d.sd * normal::cdf_integral((x - d.mean) / d.sd),
            Distribution::TruncatedNormal(d) => {
                if x <= d.lower {
                    0.0
                } else if x >= d.upper {
                    d.cdf_integral_inside(d.upper) + (x - d.upper)
                } else {
                    d.cdf_integral_inside(x)
                }
            }
        }
    }

    /// The distribution's own mean (for a truncated normal, the analytic truncated mean).
    pub fn mean(&self) -> f64 {
        match self {
            Distribution::Fixed(d) => d.value,
            Distribution::Uniform(d) => 0.5 * (d.low + d.high),
            Distribution::Normal(d) => d.mean,
            Distribution::TruncatedNormal(d) => d.moments().0,
        }
    }

    /// The distribution's own standard deviation (for a truncated normal, the analytic one:
    /// `sd^2 [1 + (a phi(a) - b phi(b))/Z - ((phi(a) - phi(b))/Z)^2]`).
    pub fn sd(&self) -> f64 {
        match self {
            Distribution::Fixed(_) => 0.0,
            Distribution::Uniform(d) => (d.high - d.low) / 12f64.sqrt(),
            Distribution::Normal(d) => d.sd,
            Distribution::TruncatedNormal(d) => d.moments().1,
        }
    }

    /// The smallest and largest values the distribution can take.
    pub fn support(&self) -> (f64, f64) {
        match self {
            Distribution::Fixed(d) => (d.value, d.value),
            Distribution::Uniform(d) => (d.low, d.high),
            Distribution::Normal(_) => (f64::NEG_INFINITY, f64::INFINITY),
            Distribution::TruncatedNormal(d) => (d.lower, d.upper),
        }
    }

    /// Whether the input varies, i.e. needs a dimension of the design.
    pub fn is_random(&self) -> bool {
        !matches!(self, Distribution::Fixed(_))
    }

    /// The name a study file uses for the kind: `fixed`, `uniform`, `normal`, `truncated_normal`.
    pub fn kind(&self) -> &'static str {
        match self {
            Distribution::Fixed(_) => "fixed",
            Distribution::Uniform(_) => "uniform",
            Distribution::Normal(_) => "normal",
            Distribution::TruncatedNormal(_) => "truncated_normal",
        }
    }
}

impl From<Fixed> for Distribution {
    fn from(d: Fixed) -> Self {
        Distribution::Fixed(d)
    }
}
impl From<Uniform> for Distribution {
    fn from(d: Uniform) -> Self {
        Distribution::Uniform(d)
    }
}
impl From<Normal> for Distribution {
    fn from(d: Normal) -> Self {
        Distribution::Normal(d)
    }
}
impl From<TruncatedNormal> for Distribution {
    fn from(d: TruncatedNormal) -> Self {
        Distribution::TruncatedNormal(d)
    }
}
