//! The one place the planner meets [`crate::stats`]: marginals sampled by inverse CDF, design
//! points in [0,1)^d with their block labels, and seed derivation.
//! PLACEHOLDER until the stats branch lands: replaced by thin calls into `crate::stats`.

use super::file::{DesignKind, DesignSpec};
use super::inputs::{truncation_bounds, Dist, Input};
use rand::{RngExt, SeedableRng};
use statrs::distribution::{Continuous, ContinuousCDF, Normal};

/// An input's distribution, sampled by its inverse CDF so a design keeps its stratification.
pub struct Marginal {
    dist: Dist,
    lo: f64,
    hi: f64,
}

impl Marginal {
    pub fn new(input: &Input) -> Marginal {
        let (lo, hi) = match &input.dist {
            Dist::TruncatedNormal { mean, sd, sigmas, min, max } => {
                truncation_bounds(&input.range, *mean, *sd, *sigmas, *min, *max)
            }
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        Marginal { dist: input.dist.clone(), lo, hi }
    }

    pub fn quantile(&self, u: f64) -> f64 {
        match &self.dist {
            Dist::Fixed { value } => *value,
            Dist::Uniform { min, max } => min + u * (max - min),
            Dist::Normal { mean, sd } => Normal::new(*mean, *sd).unwrap().inverse_cdf(u),
            Dist::TruncatedNormal { mean, sd, .. } => {
                let n = Normal::new(*mean, *sd).unwrap();
                let (a, b) = (n.cdf(self.lo), n.cdf(self.hi));
                n.inverse_cdf(a + u * (b - a)).clamp(self.lo, self.hi)
            }
            Dist::Values { values } => values[((u * values.len() as f64) as usize).min(values.len() - 1)],
        }
    }

    /// The distribution's own mean and sd (for a truncated normal, not the parent's).
    pub fn moments(&self) -> (f64, f64) {
        match &self.dist {
            Dist::Fixed { value } => (*value, 0.0),
            Dist::Uniform { min, max } => ((min + max) / 2.0, (max - min) / 12f64.sqrt()),
            Dist::Normal { mean, sd } => (*mean, *sd),
            Dist::TruncatedNormal { mean, sd, .. } => {
                let s = Normal::standard();
                let (a, b) = ((self.lo - mean) / sd, (self.hi - mean) / sd);
                let z = s.cdf(b) - s.cdf(a);
                let pa = if a.is_finite() { s.pdf(a) } else { 0.0 };
                let pb = if b.is_finite() { s.pdf(b) } else { 0.0 };
                let aa = if a.is_finite() { a * pa } else { 0.0 };
                let bb = if b.is_finite() { b * pb } else { 0.0 };
                let m = mean + sd * (pa - pb) / z;
                let v = sd * sd * (1.0 + (aa - bb) / z - ((pa - pb) / z).powi(2));
                (m, v.sqrt())
            }
            Dist::Values { values } => {
                let n = values.len() as f64;
                let m = values.iter().sum::<f64>() / n;
                (m, (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt())
            }
        }
    }
}

/// One point of a design: its block label, its sample index and its coordinates in [0,1)^d.
pub struct DesignPoint {
    pub block: String,
    pub sample: u64,
    pub u: Vec<f64>,
}

/// The points of a design over `names` (the varied inputs, in order); `levels[j]` is input j's
/// level count on a grid.
pub fn design_points(spec: &DesignSpec, names: &[String], levels: &[usize], seed: u64) -> Vec<DesignPoint> {
    let d = names.len();
    let n = spec.n.unwrap_or(1) as usize;
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let block = spec.kind.as_str().to_string();
    let mut uniform = |k: usize| -> Vec<Vec<f64>> { (0..k).map(|_| (0..d).map(|_| rng.random::<f64>()).collect()).collect() };
    match spec.kind {
        DesignKind::Mc | DesignKind::Lhs | DesignKind::Sobol => uniform(n)
            .into_iter()
            .enumerate()
            .map(|(i, u)| DesignPoint { block: block.clone(), sample: i as u64, u })
            .collect(),
        DesignKind::Grid => {
            let total: usize = levels.iter().product();
            (0..total)
                .map(|i| {
                    let mut rest = i;
                    let u = levels
                        .iter()
                        .map(|&k| {
                            let j = rest % k;
                            rest /= k;
                            (j as f64 + 0.5) / k as f64
                        })
                        .collect();
                    DesignPoint { block: block.clone(), sample: i as u64, u }
                })
                .collect()
        }
        DesignKind::Saltelli => {
            let a = uniform(n);
            let b = uniform(n);
            let mut out = Vec::with_capacity(n * (d + 2));
            for i in 0..n {
                out.push(DesignPoint { block: "A".into(), sample: i as u64, u: a[i].clone() });
                out.push(DesignPoint { block: "B".into(), sample: i as u64, u: b[i].clone() });
                for j in 0..d {
                    let mut ab = a[i].clone();
                    ab[j] = b[i][j];
                    out.push(DesignPoint { block: format!("AB:{}", names[j]), sample: i as u64, u: ab });
                }
            }
            out
        }
    }
}

/// A seed for stream `stream`, item `index`, derived from the study seed (splitmix64 mixing).
pub fn derive_seed(study_seed: u64, stream: u64, index: u64) -> u64 {
    let mut z = study_seed
        .wrapping_add(stream.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(index.wrapping_mul(0xD1B5_4A32_D192_ED03));
    for _ in 0..2 {
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}
