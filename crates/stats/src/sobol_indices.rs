//! Sobol sensitivity indices from a Saltelli design: first order by Saltelli et al. (2010),
//! total by Jansen (1999), with bootstrap intervals.
//!
//! With `f_A`, `f_B`, `f_ABi` the outputs of sample `j` in blocks `A`, `B`, `AB_i`, and `f0`, `V`
//! the mean and variance of all `f_A` and `f_B` together:
//! - `S1_i = mean_j[ (f_B - f0) (f_ABi - f_A) ] / V`   (Saltelli et al. 2010, table 2 (b), centred)
//! - `ST_i = mean_j[ (f_A - f_ABi)^2 ] / (2 V)`       (Jansen 1999; Saltelli et al. 2010 (f))
//!
//! The centring is what keeps `S1` usable on an output far from zero: uncentred,
//! `mean_j[ f_B (f_ABi - f_A) ]` carries `f0 mean_j(f_ABi - f_A)`, whose expectation is zero but
//! whose sd is `f0 sqrt(2 (V_Ti + sigma^2) / N)`, i.e. it grows with the output's mean over its
//! sd. On `35 + x1 + 2 x2 + 3 x3` with independent noise sd 0.5 at `N = 1024` that is an error
//! of sd ~0.6 against ~0.02 centred. Jansen's `ST` is a function of differences and needs no
//! centring.
//!
//! When the output is `g(x) + e` with a noise `e` (variance `sigma^2`) drawn independently for
//! every row, so that it does not cancel between a sample's `A`, `B` and `AB_i` rows (a DEM
//! discharge's chaos), `V` estimates `V_g + sigma^2` and
//! - `S1_i` estimates `V_i / (V_g + sigma^2)`: `e_B` is independent of `f_ABi - f_A`, so the
//!   noise enters the denominator only; this is the noisy output's first-order index;
//! - `ST_i` estimates `(V_Ti + sigma^2) / (V_g + sigma^2)`: `e_A - e_ABi` has variance
//!   `2 sigma^2`, so every input's total index holds the whole noise variance too (the noise
//!   acts as an interaction with every input).
//!
//! Noise that is a function of a seed the rows share (the analytic models' placement noise)
//! cancels in the differences and leaves `V_i / (V_g + sigma^2)` and `V_Ti / (V_g + sigma^2)`.
//!
//! The bootstrap resamples sample indices `j`, each carrying all its blocks, so `A_j`, `B_j` and
//! `AB_i,j` stay aligned; each replicate centres on its own `f0`, as the estimator it
//! replicates does.

use crate::bootstrap::{Bootstrap, Estimate, bootstrap_weighted};
use crate::design::{Block, SaltelliLabel};

/// The outputs of the complete samples of a Saltelli design, aligned by sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliOutputs {
    d: usize,
    f_a: Vec<f64>,
    f_b: Vec<f64>,
    /// Row-major `n x d`: `f_ab[j d + i] = f(AB_i)_j`.
    f_ab: Vec<f64>,
    /// The design's sample indices that were kept, in order.
    pub samples: Vec<usize>,
    /// How many sample indices were dropped because some block was missing or not finite.
    pub dropped: usize,
}

impl SaltelliOutputs {
    /// Groups labelled result rows (`labels[r]`, output `y[r]`) of a design with `d` inputs into
    /// samples. A sample is kept only when `A`, `B` and every `AB_i` are present with finite
    /// outputs; otherwise all its rows are dropped (never single rows). Rows may come in any order.
    pub fn from_rows(labels: &[SaltelliLabel], y: &[f64], d: usize) -> Self {
        let n_samples = labels.iter().map(|l| l.sample + 1).max().unwrap_or(0);
        let width = d + 2;
        let mut slots = vec![f64::NAN; n_samples * width];
        for (l, &v) in labels.iter().zip(y) {
            let col = match l.block {
                Block::A => 0,
                Block::B => 1,
                Block::AB(i) if i < d => 2 + i,
                Block::AB(_) => continue,
            };
            slots[l.sample * width + col] = v;
        }
        let mut out =
            SaltelliOutputs { d, f_a: vec![], f_b: vec![], f_ab: vec![], samples: vec![], dropped: 0 };
        let mut seen = vec![false; n_samples];
        for l in labels {
            seen[l.sample] = true;
        }
        for (j, row) in slots.chunks_exact(width).enumerate() {
            if row.iter().all(|v| v.is_finite()) {
                out.f_a.push(row[0]);
                out.f_b.push(row[1]);
                out.f_ab.extend_from_slice(&row[2..]);
                out.samples.push(j);
            } else if seen[j] {
                out.dropped += 1;
            }
        }
        out
    }

    /// Complete samples given directly: `f_ab[j][i] = f(AB_i)_j`.
    pub fn new(f_a: Vec<f64>, f_b: Vec<f64>, f_ab: Vec<Vec<f64>>) -> Self {
        let d = f_ab.first().map_or(0, Vec::len);
        assert!(f_a.len() == f_b.len() && f_ab.len() == f_a.len() && f_ab.iter().all(|r| r.len() == d));
        let samples = (0..f_a.len()).collect();
        SaltelliOutputs { d, f_a, f_b, f_ab: f_ab.concat(), samples, dropped: 0 }
    }

    /// The number of complete samples `N`.
    pub fn n(&self) -> usize {
        self.f_a.len()
    }

    /// The number of inputs `d`.
    pub fn dim(&self) -> usize {
        self.d
    }

    /// `S1` (first `d` entries), `ST` (next `d`) and `V` (last) with sample weights `w`.
    fn indices_weighted(&self, w: &[f64], out: &mut [f64]) {
        let d = self.d;
        let total: f64 = w.iter().sum();
        // variance of f_A and f_B pooled: 2 total weight, n - 1 style denominator
        let mean =
            self.f_a.iter().zip(&self.f_b).zip(w).map(|((a, b), w)| w * (a + b)).sum::<f64>() / (2.0 * total);
        let ss: f64 = self
            .f_a
            .iter()
            .zip(&self.f_b)
            .zip(w)
            .map(|((a, b), w)| w * ((a - mean).powi(2) + (b - mean).powi(2)))
            .sum();
        let v = ss / (2.0 * total - 1.0);
        out[..2 * d].fill(0.0);
        for (j, &wj) in w.iter().enumerate() {
            if wj == 0.0 {
                continue;
            }
            let (a, b) = (self.f_a[j], self.f_b[j]);
            for (i, &ab) in self.f_ab[j * d..(j + 1) * d].iter().enumerate() {
                out[i] += wj * (b - mean) * (ab - a);
                out[d + i] += wj * (a - ab) * (a - ab);
            }
        }
        for i in 0..d {
            out[i] /= total * v;
            out[d + i] /= 2.0 * total * v;
        }
        out[2 * d] = v;
    }
}

/// Point estimates of the Sobol indices.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndices {
    /// First-order indices `S1_i`.
    pub s1: Vec<f64>,
    /// Total indices `ST_i`.
    pub st: Vec<f64>,
    /// The output variance `V` they are fractions of.
    pub variance: f64,
}

/// The Sobol indices of one output.
pub fn sobol_indices(out: &SaltelliOutputs) -> SobolIndices {
    let d = out.d;
    let mut v = vec![0.0; 2 * d + 1];
    out.indices_weighted(&vec![1.0; out.n()], &mut v);
    SobolIndices { s1: v[..d].to_vec(), st: v[d..2 * d].to_vec(), variance: v[2 * d] }
}

/// `S1` and `ST` of one input with their intervals (SALib's `S1`, `S1_conf`, ... as intervals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolEstimate {
    /// First-order index `S1` with its interval.
    pub s1: Estimate,
    /// Total index `ST` with its interval.
    pub st: Estimate,
}

/// Sobol indices with percentile-bootstrap intervals, one per input, resampling sample indices.
/// Costs `O(N d)` per resample.
pub fn sobol_bootstrap(out: &SaltelliOutputs, cfg: &Bootstrap) -> Vec<SobolEstimate> {
    let d = out.d;
    let point = sobol_indices(out);
    let ci = bootstrap_weighted(out.n(), 2 * d + 1, cfg, |w, o| out.indices_weighted(w, o));
    (0..d)
        .map(|i| SobolEstimate {
            s1: Estimate::new(point.s1[i], ci[i]),
            st: Estimate::new(point.st[i], ci[d + i]),
        })
        .collect()
}
