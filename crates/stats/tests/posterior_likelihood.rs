//! The likelihood building blocks against direct formulas and brute-force quadrature.

use uq_stats::posterior::*;

#[test]
fn mean_likelihood_is_the_normal_density_with_both_variances() {
    let t = MeanTarget { mean: 40.9, se: 0.4 };
    let (m, s) = (40.0, 0.3);
    // N(40.9 | 40, 0.4^2 + 0.3^2 = 0.25): sd 0.5, z = 1.8
    let want = -(0.5f64).ln() - 0.5 * (2.0 * std::f64::consts::PI).ln() - 0.5 * 1.8 * 1.8;
    assert!((mean_log_likelihood(&t, m, s) - want).abs() < 1e-14);
}

/// `int_a^b f` by the trapezoid rule with `n` intervals.
fn trapezoid(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (b - a) / n as f64;
    (0.5 * (f(a) + f(b)) + (1..n).map(|j| f(a + j as f64 * h)).sum::<f64>()) * h
}

#[test]
fn sd_likelihood_is_the_density_of_a_sample_sd() {
    // as a density of s_D it integrates to 1, for few and for many trials
    for trials in [2, 5, 20] {
        let mass = trapezoid(1e-9, 10.0, 200_000, |s| {
            sd_log_likelihood(&SdTarget { sd: s, trials }, 1.0, 0.0).exp()
        });
        assert!((mass - 1.0).abs() < 1e-8, "{trials}: {mass}");
    }
    // k = 2: P(s <= sigma) = P(chi2_2 <= 2) = 1 - e^-1
    let p =
        trapezoid(1e-12, 1.0, 200_000, |s| sd_log_likelihood(&SdTarget { sd: s, trials: 3 }, 1.0, 0.0).exp());
    assert!((p - (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{p}");
    // as a function of sigma it peaks at sigma = s_D
    let t = SdTarget { sd: 1.3, trials: 10 };
    let at = |sigma: f64| sd_log_likelihood(&t, sigma, 0.0);
    assert!(at(1.3) > at(1.3 - 1e-4) && at(1.3) > at(1.3 + 1e-4));
    assert_eq!(at(0.0), f64::NEG_INFINITY);
    assert!(sd_log_likelihood(&SdTarget { sd: 1.0, trials: 1 }, 1.0, 0.0).is_nan());
    assert!(sd_log_likelihood(&t, 1.0, -0.1).is_nan());
}

#[test]
fn the_marginal_over_the_emulators_sigma_matches_brute_force() {
    // (s_D, trials, hat sigma, s): a sharp emulator, one far from the data, few trials with a
    // loose emulator, two trials (heavy tail), a predicted sigma below zero, a very sharp one
    let cases = [
        (1.3, 20, 1.3, 0.1),
        (1.3, 20, 2.0, 0.05),
        (1.0, 5, 0.5, 0.5),
        (1.0, 2, 1.0, 2.0),
        (1.0, 10, -0.5, 0.3),
        (1.0, 10, 1.2, 1e-3),
    ];
    for (s, trials, mu, tau) in cases {
        let t = SdTarget { sd: s, trials };
        let got = sd_log_likelihood(&t, mu, tau);
        // Brute force in sigma itself: the exact density times the normal renormalised to
        // sigma > 0, trapezoid with 10^6 intervals over the normal's +/- 14 sd (outside it the
        // normal is below e^-98 of its peak), the renormalisation by the same rule.
        let a = (mu - 14.0 * tau).max(0.0);
        let b = mu + 14.0 * tau;
        let normal =
            |x: f64| (-0.5 * ((x - mu) / tau).powi(2)).exp() / (tau * (2.0 * std::f64::consts::PI).sqrt());
        let norm = trapezoid(a, b, 1_000_000, normal);
        let integral = trapezoid(a, b, 1_000_000, |x| {
            if x <= 0.0 { 0.0 } else { sd_log_likelihood(&t, x, 0.0).exp() * normal(x) }
        });
        let want = (integral / norm).ln();
        println!("s {s} n {trials} sigma {mu} +/- {tau}: quadrature {got:.12}, brute force {want:.12}");
        assert!(((got - want) / want.abs().max(1.0)).abs() < 1e-8, "{got} vs {want}");
    }
    // as the emulator's sd vanishes, the marginal tends to the exact likelihood at hat sigma
    let t = SdTarget { sd: 1.3, trials: 20 };
    let exact = sd_log_likelihood(&t, 1.5, 0.0);
    assert!((sd_log_likelihood(&t, 1.5, 1e-7) - exact).abs() < 1e-8);
}
