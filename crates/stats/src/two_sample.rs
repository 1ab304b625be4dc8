//! The two-sample Kolmogorov-Smirnov test: do two samples (the angle from uq and from another
//! code, say) come from one distribution?
//!
//! `D = sup_x |F_1(x) - F_2(x)|` over the two empirical CDFs. The p-value `P(D >= d)` under the
//! null is exact for small samples (lattice paths, Hodges 1958: the fraction of the
//! `C(m+n, m)` equally likely orderings of the pooled sample whose CDF difference stays below `d`)
//! and asymptotic for large ones (Kolmogorov's `Q(lambda)` with Stephens' 1970 small-sample
//! correction `lambda = (sqrt(n_e) + 0.12 + 0.11/sqrt(n_e)) d`, `n_e = m n / (m + n)`). The exact
//! null assumes no ties; with ties (rounded data) the p-value is conservative.

/// The test's statistic and p-value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KsTest {
    /// `sup |F_1 - F_2|`, in `[0, 1]`.
    pub d: f64,
    /// `P(D >= d)` under the null that both samples come from one continuous distribution.
    pub p_value: f64,
    /// Whether `p_value` is exact (lattice paths) or asymptotic.
    pub exact: bool,
    pub n1: usize,
    pub n2: usize,
}

/// Above this `m n`, the asymptotic p-value is used (the exact one costs `O(m n)` and its path
/// counts would overflow `f64` beyond `m + n ~ 1000`).
pub const EXACT_LIMIT: usize = 10_000;

/// The two-sample KS test of `a` against `b`; NaNs are dropped. `None` if either sample is empty.
pub fn ks_two_sample(a: &[f64], b: &[f64]) -> Option<KsTest> {
    let mut a: Vec<f64> = a.iter().copied().filter(|x| !x.is_nan()).collect();
    let mut b: Vec<f64> = b.iter().copied().filter(|x| !x.is_nan()).collect();
    if a.is_empty() || b.is_empty() {
        return None;
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let d = ks_statistic_sorted(&a, &b);
    let (m, n) = (a.len(), b.len());
    let exact = m * n <= EXACT_LIMIT;
    let p_value = if exact { ks_exact_p(m, n, d) } else { ks_asymptotic_p(m, n, d) };
    Some(KsTest { d, p_value, exact, n1: m, n2: n })
}

/// `sup |F_a - F_b|` of two sorted samples, evaluated after each distinct value (ties handled).
pub fn ks_statistic_sorted(a: &[f64], b: &[f64]) -> f64 {
    let (m, n) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / m - j as f64 / n).abs());
    }
    d
}

/// Exact `P(D >= d)` for sample sizes `m`, `n`: one minus the fraction of monotone lattice paths
/// from `(0, 0)` to `(m, n)` with `|i/m - j/n| < d` at every point.
pub fn ks_exact_p(m: usize, n: usize, d: f64) -> f64 {
    if d <= 0.0 {
        return 1.0;
    }
    // Points within 1e-9 of d count as reaching it: i/m - j/n is exact only up to rounding.
    let inside = |i: usize, j: usize| ((i as f64 / m as f64) - (j as f64 / n as f64)).abs() < d - 1e-9;
    // u[j]: paths to (i, j) that stayed inside, each divided by C(i + j, i) as we go, so the
    // numbers stay near 1 (a path count over all paths is a probability).
    let mut u = vec![0.0f64; n + 1];
    for j in 0..=n {
        u[j] = if j == 0 || (u[j - 1] > 0.0 && inside(0, j)) { 1.0 } else { 0.0 };
    }
    for i in 1..=m {
        u[0] = if inside(i, 0) { u[0] } else { 0.0 }; // C(i, 0) = 1: still a plain count
        for j in 1..=n {
            if inside(i, j) {
                // count(i,j) = count(i-1,j) + count(i,j-1); in normalised form with
                // C(i+j,j) = C(i+j-1,j) (i+j)/i = C(i+j-1,j-1) (i+j)/j:
                u[j] = u[j] * (i as f64) / ((i + j) as f64) + u[j - 1] * (j as f64) / ((i + j) as f64);
            } else {
                u[j] = 0.0;
            }
        }
    }
    (1.0 - u[n]).clamp(0.0, 1.0)
}

/// Asymptotic `P(D >= d)`: Kolmogorov's `Q(lambda)` with Stephens' correction.
pub fn ks_asymptotic_p(m: usize, n: usize, d: f64) -> f64 {
    let ne = (m * n) as f64 / (m + n) as f64;
    let s = ne.sqrt();
    kolmogorov_q((s + 0.12 + 0.11 / s) * d)
}

/// `Q(lambda) = 2 sum_{k>=1} (-1)^(k-1) exp(-2 k^2 lambda^2)`, the Kolmogorov distribution's tail.
pub fn kolmogorov_q(lambda: f64) -> f64 {
    if lambda < 0.2 {
        return 1.0; // the series converges too slowly here, and Q = 1 to 1e-15 anyway
    }
    let mut sum = 0.0;
    for k in 1..=100 {
        let k = k as f64;
        let term = (-2.0 * k * k * lambda * lambda).exp();
        sum += if k as u64 % 2 == 1 { term } else { -term };
        if term < 1e-17 {
            break;
        }
    }
    (2.0 * sum).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kolmogorov_tail_matches_the_tabulated_critical_values() {
        // Critical values of the Kolmogorov distribution (Smirnov 1948 tables): Q = 0.10, 0.05, 0.01.
        for (lambda, q) in [(1.2238, 0.10), (1.3581, 0.05), (1.6276, 0.01)] {
            // The tables give lambda to 4 digits: +-5e-5 in lambda moves Q by at most 3e-5 here.
            assert!((kolmogorov_q(lambda) - q).abs() < 5e-5, "Q({lambda}) = {}", kolmogorov_q(lambda));
        }
    }

    #[test]
    fn exact_p_counts_orderings_by_hand() {
        // m = n = 3, fully separated: only the orderings aaabbb and bbbaaa reach D = 1, of C(6,3) = 20.
        let t = ks_two_sample(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
        assert_eq!(t.d, 1.0);
        assert!((t.p_value - 0.1).abs() < 1e-12, "{}", t.p_value);
        // m = n = 2: D = 1 for aabb and bbaa, 2 of 6.
        assert!((ks_exact_p(2, 2, 1.0) - 2.0 / 6.0).abs() < 1e-12);
        // m = n = 2, D >= 1/2: every ordering has it (the first value alone gives 1/2).
        assert!((ks_exact_p(2, 2, 0.5) - 1.0).abs() < 1e-12);
        // m = 1, n = 2, D = 1: a first or a last, 2 of 3 orderings (abb, bba); bab has D = 1/2.
        assert!((ks_exact_p(1, 2, 1.0) - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn statistic_handles_ties_and_interleaving() {
        // F_a - F_b after 1: 1/2 - 0; after 2: 1 - 1/2 (tie of a=2 and b=2); after 3: 1 - 1.
        assert_eq!(ks_statistic_sorted(&[1.0, 2.0], &[2.0, 3.0]), 0.5);
        assert_eq!(ks_statistic_sorted(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 0.0);
    }

    #[test]
    fn exact_p_matches_brute_force_enumeration() {
        // A second method: every one of the C(9, 4) = 126 orderings of 4 a's and 5 b's, each
        // equally likely under the null; its D from the statistic itself.
        let (m, n) = (4usize, 5usize);
        let mut ds = Vec::new();
        for mask in 0u32..(1 << (m + n)) {
            if mask.count_ones() as usize != m {
                continue;
            }
            let (a, b): (Vec<f64>, Vec<f64>) = {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                for k in 0..m + n {
                    if mask >> k & 1 == 1 { a.push(k as f64) } else { b.push(k as f64) }
                }
                (a, b)
            };
            ds.push(ks_statistic_sorted(&a, &b));
        }
        assert_eq!(ds.len(), 126);
        for &d in &ds {
            let brute = ds.iter().filter(|&&x| x >= d - 1e-12).count() as f64 / ds.len() as f64;
            assert!((ks_exact_p(m, n, d) - brute).abs() < 1e-12, "d = {d}");
        }
    }

    #[test]
    fn asymptotic_brackets_the_exact_tail_for_large_samples() {
        // At m = n = 100, D lives on a 1/100 lattice, so P(D >= d) = P(D > d - 1/100): the
        // continuous (corrected) tail at d and at d - 1/100 must bracket the exact value.
        for d in [0.12, 0.15, 0.19, 0.23] {
            let e = ks_exact_p(100, 100, d);
            let (lo, hi) = (ks_asymptotic_p(100, 100, d), ks_asymptotic_p(100, 100, d - 0.01));
            assert!(lo <= e && e <= hi, "d = {d}: exact {e} outside [{lo}, {hi}]");
        }
        // Above the exact limit the test switches to the asymptotic tail.
        let a: Vec<f64> = (0..200).map(|i| i as f64).collect();
        let b: Vec<f64> = (0..200).map(|i| i as f64 + 20.5).collect();
        let t = ks_two_sample(&a, &b).unwrap();
        assert!(!t.exact && (t.d - 0.105).abs() < 1e-12);
    }
}
