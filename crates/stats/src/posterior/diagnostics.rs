//! Convergence diagnostics of several chains of one quantity: split R-hat and the effective
//! sample size.
//!
//! Each chain of `n` draws is split into halves of `N = floor(n / 2)` (the middle draw of an odd
//! chain is left out), giving `M = 2 x chains` sequences; a chain that drifts then disagrees with
//! itself. With sequence means `m_j`, variances `s_j^2` (`N - 1` denominator),
//! `W = mean_j s_j^2` and `B / N = var_j m_j` (`M - 1` denominator),
//!
//! - `var+ = (N - 1) / N W + B / N` (the pooled variance, over-estimated while the chains have
//!   not mixed);
//! - split R-hat `= sqrt(var+ / W)` (Gelman & Rubin 1992; the split form of Gelman et al.,
//!   *Bayesian Data Analysis*, 3rd ed., 2013, sec. 11.4). It tends to 1 as the chains mix; 1.01
//!   (Vehtari et al. 2021) or the classic 1.1 are the usual thresholds.
//! - the effective sample size `ESS = M N / tau`, `tau = -1 + 2 sum_k P_k`, where
//!   `P_k = rho_2k + rho_2k+1` are Geyer's (1992) initial positive pairs, made monotone, of the
//!   multi-chain autocorrelation `rho_t = 1 - (W - mean_j gamma_j,t) / var+` (`gamma_j,t` the
//!   lag-`t` autocovariance of sequence `j` with the `1 / N` denominator; BDA3 sec. 11.5, the
//!   estimator of Stan and of Vehtari et al. 2021). Capped at `M N log10(M N)` as Stan does, for
//!   antithetic chains.
//!
//! Autocovariances are summed directly, lag by lag, until the pairs turn negative: `O(M N)` per
//! lag, and a chain that mixes in `L` lags costs `O(M N L)`.

use crate::posterior::metropolis::Samples;
use serde::{Deserialize, Serialize};

/// Split R-hat and effective sample size of each calibrated input (physical values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// Split R-hat per input.
    pub r_hat: Vec<f64>,
    /// Effective sample size of the pooled draws per input.
    pub ess: Vec<f64>,
}

/// The diagnostics of every input of `samples`.
pub fn diagnose(samples: &Samples) -> Diagnostics {
    let (mut r_hat, mut ess) = (Vec::new(), Vec::new());
    for i in 0..samples.dim {
        let traces: Vec<Vec<f64>> = (0..samples.chains.len()).map(|c| samples.trace(c, i)).collect();
        r_hat.push(split_r_hat(&traces));
        ess.push(effective_sample_size(&traces));
    }
    Diagnostics { r_hat, ess }
}

/// The halves of every chain, each `N = floor(n / 2)` long (chains may differ in length; the
/// shortest sets `N`).
fn split(chains: &[Vec<f64>]) -> Vec<&[f64]> {
    let n = chains.iter().map(Vec::len).min().unwrap_or(0);
    let half = n / 2;
    chains.iter().flat_map(|c| [&c[..half], &c[c.len() - half..]]).collect()
}

/// Means, variances (`N - 1`), `W`, `var+` of the sequences.
struct Moments {
    means: Vec<f64>,
    w: f64,
    var_plus: f64,
}

fn moments(seqs: &[&[f64]]) -> Moments {
    let n = seqs[0].len() as f64;
    let means: Vec<f64> = seqs.iter().map(|s| s.iter().sum::<f64>() / n).collect();
    let w = seqs
        .iter()
        .zip(&means)
        .map(|(s, m)| s.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0))
        .sum::<f64>()
        / seqs.len() as f64;
    let grand = means.iter().sum::<f64>() / means.len() as f64;
    let b_over_n = means.iter().map(|m| (m - grand) * (m - grand)).sum::<f64>() / (means.len() as f64 - 1.0);
    Moments { means, w, var_plus: (n - 1.0) / n * w + b_over_n }
}

/// Split R-hat of one quantity over `chains` (each at least 4 draws, else NaN). Constant
/// sequences give 1 when they agree and `+inf` when they do not.
pub fn split_r_hat(chains: &[Vec<f64>]) -> f64 {
    let seqs = split(chains);
    if seqs.is_empty() || seqs[0].len() < 2 {
        return f64::NAN;
    }
    let m = moments(&seqs);
    if m.w == 0.0 {
        return if m.var_plus == 0.0 { 1.0 } else { f64::INFINITY };
    }
    (m.var_plus / m.w).sqrt()
}

/// The effective sample size of the pooled draws of one quantity over `chains` (each at least
/// 4 draws, else NaN). Constant sequences that agree have no variance to estimate: their ESS is
/// reported as the number of draws.
pub fn effective_sample_size(chains: &[Vec<f64>]) -> f64 {
    let seqs = split(chains);
    if seqs.is_empty() || seqs[0].len() < 2 {
        return f64::NAN;
    }
    let n = seqs[0].len();
    let total = (seqs.len() * n) as f64;
    let m = moments(&seqs);
    if m.w == 0.0 {
        return if m.var_plus == 0.0 { total } else { 1.0 };
    }
    let rho = |lag: usize| -> f64 {
        let mean_acov = seqs
            .iter()
            .zip(&m.means)
            .map(|(s, mu)| {
                s[..n - lag].iter().zip(&s[lag..]).map(|(a, b)| (a - mu) * (b - mu)).sum::<f64>() / n as f64
            })
            .sum::<f64>()
            / seqs.len() as f64;
        1.0 - (m.w - mean_acov) / m.var_plus
    };
    // Geyer's initial monotone sequence: pairs (rho_2k, rho_2k+1) while their sum is positive,
    // each pair no larger than the one before; the last 3 lags are left out (as Stan does),
    // where the autocovariance rests on too few products to mean anything, except that the
    // first pair is always taken.
    let last_lag = if n > 4 { n - 4 } else { n - 1 };
    let mut sum_pairs = 0.0;
    let mut previous = f64::INFINITY;
    let mut k = 0;
    while 2 * k < last_lag {
        let even = if k == 0 { 1.0 } else { rho(2 * k) };
        let pair = even + rho(2 * k + 1);
        if pair <= 0.0 {
            break;
        }
        let pair = pair.min(previous);
        sum_pairs += pair;
        previous = pair;
        k += 1;
    }
    let tau = (-1.0 + 2.0 * sum_pairs).max(1.0 / total.log10());
    total / tau
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_constant_chains_are_converged() {
        let c = vec![vec![2.0; 10], vec![2.0; 10]];
        assert_eq!(split_r_hat(&c), 1.0);
        assert_eq!(effective_sample_size(&c), 20.0);
        let d = vec![vec![1.0; 10], vec![2.0; 10]];
        assert_eq!(split_r_hat(&d), f64::INFINITY);
        assert!(split_r_hat(&[vec![1.0, 2.0, 3.0]]).is_nan());
    }
}
