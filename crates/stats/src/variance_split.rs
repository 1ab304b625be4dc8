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
//! biased low by `s2_place / n`: use the crossed split [`variance_split_crossed`] for those.
//!
//! Intervals: a cluster bootstrap that resamples whole groups (each drawn group keeps all its
//! runs), so both levels of variation are reproduced.
//!
//! [`Sharing::Nested`]: crate::design::Sharing::Nested

use crate::bootstrap::{Bootstrap, Estimate, bootstrap_weighted, percentile_interval};
use crate::seed::{below, rng};

/// The variance split of a nested design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarianceSplit {
    /// Number of groups (parameter samples) `G`.
    pub groups: usize,
    /// Number of runs `N`.
    pub n: usize,
    /// Mean square between groups `MSB`.
    pub ms_between: f64,
    /// Mean square within groups `MSW`.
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
    /// The point estimates.
    pub split: VarianceSplit,
    /// Parameter variance with its interval.
    pub parameter_var: Estimate,
    /// Placement variance with its interval.
    pub placement_var: Estimate,
    /// Parameter share of the variance with its interval.
    pub parameter_fraction: Estimate,
}

/// The distinct ids, ascending.
fn distinct(ids: &[usize]) -> Vec<usize> {
    let mut u = ids.to_vec();
    u.sort_unstable();
    u.dedup();
    u
}

/// Per group: size, mean, within sum of squares.
struct Groups {
    size: Vec<f64>,
    mean: Vec<f64>,
    ss: Vec<f64>,
}

impl Groups {
    fn new(group: &[usize], y: &[f64]) -> Groups {
        // ids may be anything: number the groups present in id order
        let ids = distinct(group);
        let g = ids.len();
        let (mut size, mut sum) = (vec![0.0; g], vec![0.0; g]);
        let slot: Vec<usize> = group.iter().map(|id| ids.binary_search(id).expect("id is present")).collect();
        for (&k, &v) in slot.iter().zip(y) {
            size[k] += 1.0;
            sum[k] += v;
        }
        let mean: Vec<f64> = sum.iter().zip(&size).map(|(s, n)| s / n).collect();
        let mut ss = vec![0.0; g];
        for (&k, &v) in slot.iter().zip(y) {
            ss[k] += (v - mean[k]) * (v - mean[k]);
        }
        Groups { size, mean, ss }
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

/// The variance split of a crossed design: every parameter sample run with the same placements
/// ([`Sharing::Shared`]). Two-way random-effects ANOVA without replication:
/// `y_ij = m + P_i + Q_j + (PQ)_ij` over `a` parameter samples and `b` placements, with
/// `E[MS_P] = s2_PQ + b s2_P`, `E[MS_Q] = s2_PQ + a s2_Q`, `E[MS_E] = s2_PQ` (the interaction, which
/// in a deterministic model is all the residual). Each component is `max(0, .)` (the same
/// negative-variance rule as the nested split).
///
/// [`Sharing::Shared`]: crate::design::Sharing::Shared
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossedSplit {
    /// Parameter samples `a` used (the table is complete).
    pub params: usize,
    /// Placements `b` used.
    pub placements: usize,
    /// Parameter samples dropped because some placement was missing.
    pub dropped: usize,
    /// Variance due to the parameters `s2_P`.
    pub parameter_var: f64,
    /// Variance due to the placement `s2_Q`.
    pub placement_var: f64,
    /// Interaction (residual) variance `s2_PQ`.
    pub interaction_var: f64,
    /// `parameter_var / (parameter_var + placement_var + interaction_var)`.
    pub parameter_fraction: f64,
    /// Whether the negative-variance rule set a component to 0.
    pub truncated: bool,
}

/// The crossed split with intervals from the pigeonhole bootstrap (Owen 2007): parameter samples
/// and placements are resampled independently, each drawn one keeping its whole row or column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossedSplitEstimate {
    /// The point estimates.
    pub split: CrossedSplit,
    /// Parameter variance with its interval.
    pub parameter_var: Estimate,
    /// Placement variance with its interval.
    pub placement_var: Estimate,
    /// Interaction variance with its interval.
    pub interaction_var: Estimate,
    /// Parameter share of the variance with its interval.
    pub parameter_fraction: Estimate,
}

/// A complete `a x b` table, row-major.
struct Table {
    a: usize,
    b: usize,
    y: Vec<f64>,
    dropped: usize,
}

impl Table {
    fn new(param: &[usize], placement: &[usize], y: &[f64]) -> Table {
        let (rows, cols) = (distinct(param), distinct(placement));
        let (a, b) = (rows.len(), cols.len());
        let mut cells = vec![f64::NAN; a * b];
        for ((p, q), v) in param.iter().zip(placement).zip(y) {
            let (i, j) = (rows.binary_search(p).unwrap(), cols.binary_search(q).unwrap());
            cells[i * b + j] = *v;
        }
        let complete: Vec<&[f64]> =
            cells.chunks_exact(b.max(1)).filter(|r| r.iter().all(|v| v.is_finite())).collect();
        Table { a: complete.len(), b, y: complete.concat(), dropped: a - complete.len() }
    }

    /// The split with row weights `u` and column weights `v` (each copy a distinct level).
    fn split(&self, u: &[f64], v: &[f64]) -> CrossedSplit {
        let (a, b) = (self.a, self.b);
        let (sa, sb): (f64, f64) = (u.iter().sum(), v.iter().sum());
        let row = |i: usize| &self.y[i * b..(i + 1) * b];
        let row_mean: Vec<f64> =
            (0..a).map(|i| row(i).iter().zip(v).map(|(y, v)| v * y).sum::<f64>() / sb).collect();
        let mut col_mean = vec![0.0; b];
        for (i, ui) in u.iter().enumerate() {
            for (c, y) in col_mean.iter_mut().zip(row(i)) {
                *c += ui * y / sa;
            }
        }
        let grand = row_mean.iter().zip(u).map(|(m, u)| u * m).sum::<f64>() / sa;
        let ss_p = sb * row_mean.iter().zip(u).map(|(m, u)| u * (m - grand).powi(2)).sum::<f64>();
        let ss_q = sa * col_mean.iter().zip(v).map(|(m, v)| v * (m - grand).powi(2)).sum::<f64>();
        let mut ss_e = 0.0;
        for (i, (ui, mi)) in u.iter().zip(&row_mean).enumerate() {
            for ((y, c), vj) in row(i).iter().zip(&col_mean).zip(v) {
                ss_e += ui * vj * (y - mi - c + grand).powi(2);
            }
        }
        let ms_p = ss_p / (sa - 1.0);
        let ms_q = ss_q / (sb - 1.0);
        let ms_e = ss_e / ((sa - 1.0) * (sb - 1.0));
        let (raw_p, raw_q) = ((ms_p - ms_e) / sb, (ms_q - ms_e) / sa);
        let (parameter_var, placement_var, interaction_var) = (raw_p.max(0.0), raw_q.max(0.0), ms_e);
        CrossedSplit {
            params: a,
            placements: b,
            dropped: self.dropped,
            parameter_var,
            placement_var,
            interaction_var,
            parameter_fraction: parameter_var / (parameter_var + placement_var + interaction_var),
            truncated: raw_p < 0.0 || raw_q < 0.0,
        }
    }
}

/// The crossed split of runs `y` labelled by parameter sample `param[r]` and placement
/// `placement[r]`. Parameter samples missing a placement (or with a non-finite output) are
/// dropped whole. Needs at least two of each.
pub fn variance_split_crossed(param: &[usize], placement: &[usize], y: &[f64]) -> CrossedSplit {
    let t = Table::new(param, placement, y);
    t.split(&vec![1.0; t.a], &vec![1.0; t.b])
}

/// [`variance_split_crossed`] with pigeonhole-bootstrap intervals.
pub fn variance_split_crossed_bootstrap(
    param: &[usize],
    placement: &[usize],
    y: &[f64],
    cfg: &Bootstrap,
) -> CrossedSplitEstimate {
    let t = Table::new(param, placement, y);
    let split = t.split(&vec![1.0; t.a], &vec![1.0; t.b]);
    // rows and columns are resampled independently, each its own multinomial draw
    let mut r = rng(cfg.seed);
    let (mut u, mut v) = (vec![0.0; t.a], vec![0.0; t.b]);
    let mut reps: [Vec<f64>; 4] = Default::default();
    for _ in 0..cfg.resamples {
        for w in [&mut u, &mut v] {
            w.fill(0.0);
            for _ in 0..w.len() {
                let k = below(&mut r, w.len() as u64) as usize;
                w[k] += 1.0;
            }
        }
        let s = t.split(&u, &v);
        for (rep, x) in
            reps.iter_mut().zip([s.parameter_var, s.placement_var, s.interaction_var, s.parameter_fraction])
        {
            rep.push(x);
        }
    }
    let [p, q, e, f] = reps.map(|mut rep| percentile_interval(&mut rep, cfg.level));
    CrossedSplitEstimate {
        split,
        parameter_var: Estimate::new(split.parameter_var, p),
        placement_var: Estimate::new(split.placement_var, q),
        interaction_var: Estimate::new(split.interaction_var, e),
        parameter_fraction: Estimate::new(split.parameter_fraction, f),
    }
}
