//! Normal-theory intervals for a standard deviation and for a ratio of two variances.
//!
//! For `df (s / sigma)^2 ~ chi^2_df` (a sample variance of normal data with `df` degrees of
//! freedom, or the pooled within-group variance of groups with their own means) the interval
//! of `sigma` at level `1 - a` is `s sqrt(df / chi^2_{df, 1 - a/2})` to `s sqrt(df / chi^2_{df,
//! a/2})`. For two independent such variances, `(s_a^2 / s_b^2) / (sigma_a^2 / sigma_b^2) ~
//! F(df_a, df_b)` gives the ratio's interval; with `df_b` infinite (`s_b` taken as known) that is
//! the chi-square interval again. Both are exact for normal data and not robust to heavy tails
//! (the sample variance's spread grows with the kurtosis): the reports that use them say so.

use crate::bootstrap::Estimate;
use statrs::distribution::{ChiSquared, ContinuousCDF, FisherSnedecor};

/// The pooled within-group sd `sqrt(sum_g sum_r (y_gr - m_g)^2 / (N - G))` of `groups` (groups
/// with fewer than two values add no degrees of freedom), with its degrees of freedom `N - G`.
pub fn pooled_within_sd(groups: &[Vec<f64>]) -> (f64, f64) {
    let (mut ss, mut df) = (0.0, 0.0);
    for g in groups.iter().filter(|g| g.len() >= 2) {
        let m = g.iter().sum::<f64>() / g.len() as f64;
        ss += g.iter().map(|y| (y - m) * (y - m)).sum::<f64>();
        df += (g.len() - 1) as f64;
    }
    ((ss / df).sqrt(), df)
}

/// The sd `s` with `df` degrees of freedom and its chi-square interval at `level` (NaN ends
/// when `df` < 1).
pub fn sd_interval(s: f64, df: f64, level: f64) -> Estimate {
    let Ok(chi) = ChiSquared::new(df) else {
        return Estimate { value: s, lo: f64::NAN, hi: f64::NAN };
    };
    let a = 1.0 - level;
    Estimate { value: s, lo: s * (df / chi.inverse_cdf(1.0 - a / 2.0)).sqrt(), hi: s * (df / chi.inverse_cdf(a / 2.0)).sqrt() }
}

/// The ratio `s_a^2 / s_b^2` with its interval for `sigma_a^2 / sigma_b^2` at `level` (F with
/// `(df_a, df_b)`; chi-square in `df_a` when `df_b` is infinite).
pub fn variance_ratio_interval(s_a: f64, df_a: f64, s_b: f64, df_b: f64, level: f64) -> Estimate {
    let r = s_a * s_a / (s_b * s_b);
    if df_b.is_infinite() {
        let e = sd_interval(1.0, df_a, level);
        return Estimate { value: r, lo: r * e.lo * e.lo, hi: r * e.hi * e.hi };
    }
    let Ok(f) = FisherSnedecor::new(df_a, df_b) else {
        return Estimate { value: r, lo: f64::NAN, hi: f64::NAN };
    };
    let a = 1.0 - level;
    Estimate { value: r, lo: r / f.inverse_cdf(1.0 - a / 2.0), hi: r / f.inverse_cdf(a / 2.0) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::{rng, standard_normal};

    #[test]
    fn ends_agree_with_scipy() {
        // scipy.stats 1.x: s sqrt(df / chi2.ppf(0.975, df)) etc. for s = 1.3, df = 39, and
        // (1.3 / 1.65)^2 / f.ppf(0.975 | 0.025, 39, 499)
        let e = sd_interval(1.3, 39.0, 0.95);
        assert!((e.lo - 1.0649093245729042).abs() < 1e-9 && (e.hi - 1.669246138005452).abs() < 1e-9, "{e:?}");
        let r = variance_ratio_interval(1.3, 39.0, 1.65, 499.0, 0.95);
        assert!((r.lo - 0.4079332803381117).abs() < 1e-7 && (r.hi - 1.036940589948243).abs() < 1e-7, "{r:?}");
        let k = variance_ratio_interval(1.3, 39.0, 1.65, f64::INFINITY, 0.95);
        let ratio = (1.3f64 / 1.65).powi(2);
        assert!((k.lo - ratio * (1.0649093245729042f64 / 1.3).powi(2)).abs() < 1e-9, "{k:?}");
    }

    fn normal(r: &mut impl rand::Rng, mean: f64, sd: f64) -> f64 {
        mean + sd * standard_normal(r)
    }

    #[test]
    fn the_pooled_sd_interval_covers_at_its_level() {
        // 10 groups of 5 with their own means (a nested design's shape), true within-sd 1.5;
        // 4000 repeats: coverage 0.95 has binomial sd 0.0034, so [0.938, 0.962] is 3.5 sd
        let (repeats, mut covered_sd, mut covered_ratio) = (4000, 0, 0);
        let mut r = rng(7);
        for _ in 0..repeats {
            let groups: Vec<Vec<f64>> = (0..10)
                .map(|g| {
                    let mean = 30.0 + 2.0 * g as f64;
                    (0..5).map(|_| normal(&mut r, mean, 1.5)).collect()
                })
                .collect();
            let (s, df) = pooled_within_sd(&groups);
            assert_eq!(df, 40.0);
            covered_sd += sd_interval(s, df, 0.95).contains(1.5) as usize;
            // against an "experiment" of 100 trials with sd 2
            let exp: Vec<f64> = (0..100).map(|_| normal(&mut r, 40.0, 2.0)).collect();
            let (s_b, df_b) = pooled_within_sd(&[exp]);
            covered_ratio += variance_ratio_interval(s, df, s_b, df_b, 0.95).contains(1.5f64.powi(2) / 4.0) as usize;
        }
        for (what, c) in [("sd", covered_sd), ("ratio", covered_ratio)] {
            let rate = c as f64 / repeats as f64;
            assert!((0.938..=0.962).contains(&rate), "{what}: {rate}");
        }
    }
}
