//! The split of output variance between initial placement and parameters in a nested design,
//! by one-way random-effects ANOVA (e.g. Searle, Casella & McCulloch 1992, ch. 3).
//!
//! Groups are parameter samples; the runs within a group differ only in their placement. With
//! `G` groups, `N` runs, group sizes `n_g`, group means `m_g` and grand mean `m`:
//! - `MSW = sum_g sum_r (y_gr - m_g)^2 / (N - G)` estimates the placement variance `s2_place`;
//! - `MSB = sum_g n_g (m_g - m)^2 / (G - 1)` has expectation `s2_place + n0 s2_param`, with
//!   `n0 = (N - sum_g n_g^2 / N) / (G - 1)` (= `n` for balanced groups);
//! - so `s2_param = (MSB - MSW) / n0`. **Negative-variance rule:** when `MSB < MSW` the estimate is
//!   negative; it is set to 0 and the split is flagged `truncated` (the usual truncated ANOVA
//!   estimator; the data then show no parameter effect beyond placement noise).
//!
//! Placements must be nested in parameters (each group its own placements, [`Sharing::Nested`]);
//! with shared placements the placement effect cancels from the group means and `s2_param` is
//! biased low by `s2_place / n`.
//!
//! Intervals: a cluster bootstrap that resamples whole groups (each drawn group keeps all its
//! runs), so both levels of variation are reproduced.
//!
//! [`Sharing::Nested`]: crate::stats::design::Sharing::Nested

use crate::stats::bootstrap::{Bootstrap, Estimate, bootstrap_weighted};

/// The variance split of a nested design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarianceSplit {
    /// Number of groups (parameter samples) `G`.
    pub groups: usize,
    /// Number of runs `N`.
    pub n: usize,
    pub ms_between: f64,
    pub ms_within: f64,
    /// Variance due to the parameters, `max(0, (MSB - MSW) / n0)`.
    pub parameter_var: f64,
    /// Variance due to the placement, `MSW`.
    pub placement_var: f64,
    /// `parameter_var / (parameter_var + placement_var)`.
    pub parameter_fraction: f64,
    /// Whether the negative-variance rule set `parameter_var` to 0.
    pub truncated: bool,
}

/// The split with intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarianceSplitEstimate {
    pub split: VarianceSplit,
    pub parameter_var: Estimate,
    pub placement_var: Estimate,
    pub parameter_fraction: Estimate,
}

/// Per group: size, mean, within sum of squares.
struct Groups {
    size: Vec<f64>,
    mean: Vec<f64>,
    ss: Vec<f64>,
}

impl Groups {
    fn new(group: &[usize], y: &[f64]) -> Groups {
        let g = group.iter().map(|&g| g + 1).max().unwrap_or(0);
        let (mut size, mut sum) = (vec![0.0; g], vec![0.0; g]);
        for (&k, &v) in group.iter().zip(y) {
            size[k] += 1.0;
            sum[k] += v;
        }
        // groups absent from the data are dropped
        let mean: Vec<f64> = sum.iter().zip(&size).map(|(s, n)| s / n).collect();
        let mut ss = vec![0.0; g];
        for (&k, &v) in group.iter().zip(y) {
            ss[k] += (v - mean[k]) * (v - mean[k]);
        }
        let present: Vec<usize> = (0..g).filter(|&k| size[k] > 0.0).collect();
        Groups {
            size: present.iter().map(|&k| size[k]).collect(),
            mean: present.iter().map(|&k| mean[k]).collect(),
            ss: present.iter().map(|&k| ss[k]).collect(),
        }
    }

    /// The split when group `g` is counted `w[g]` times (each copy a distinct group).
    fn split(&self, w: &[f64]) -> VarianceSplit {
        let groups: f64 = w.iter().sum();
        let n: f64 = w.iter().zip(&self.size).map(|(w, n)| w * n).sum();
        let sum_n2: f64 = w.iter().zip(&self.size).map(|(w, n)| w * n * n).sum();
        let grand = w.iter().zip(&self.size).zip(&self.mean).map(|((w, n), m)| w * n * m).sum::<f64>() / n;
        let ssb: f64 =
            w.iter().zip(&self.size).zip(&self.mean).map(|((w, n), m)| w * n * (m - grand).powi(2)).sum();
        let ssw: f64 = w.iter().zip(&self.ss).map(|(w, s)| w * s).sum();
        let ms_between = ssb / (groups - 1.0);
        let ms_within = ssw / (n - groups);
        let n0 = (n - sum_n2 / n) / (groups - 1.0);
        let raw = (ms_between - ms_within) / n0;
        let truncated = raw < 0.0;
        let parameter_var = raw.max(0.0);
        VarianceSplit {
            groups: groups as usize,
            n: n as usize,
            ms_between,
            ms_within,
            parameter_var,
            placement_var: ms_within,
            parameter_fraction: parameter_var / (parameter_var + ms_within),
            truncated,
        }
    }
}

/// The variance split of runs `y` grouped by parameter sample `group[r]` (any ids; groups may
/// differ in size). Needs at least two groups and one group with two runs, else fields are NaN.
pub fn variance_split(group: &[usize], y: &[f64]) -> VarianceSplit {
    let g = Groups::new(group, y);
    g.split(&vec![1.0; g.size.len()])
}

/// [`variance_split`] with cluster-bootstrap intervals (resampling groups).
pub fn variance_split_bootstrap(group: &[usize], y: &[f64], cfg: &Bootstrap) -> VarianceSplitEstimate {
    let g = Groups::new(group, y);
    let split = g.split(&vec![1.0; g.size.len()]);
    let ci = bootstrap_weighted(g.size.len(), 3, cfg, |w, out| {
        let s = g.split(w);
        out.copy_from_slice(&[s.parameter_var, s.placement_var, s.parameter_fraction]);
    });
    VarianceSplitEstimate {
        split,
        parameter_var: Estimate::new(split.parameter_var, ci[0]),
        placement_var: Estimate::new(split.placement_var, ci[1]),
        parameter_fraction: Estimate::new(split.parameter_fraction, ci[2]),
    }
}
