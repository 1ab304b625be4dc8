//! Distributions: normal tails, validation messages, truncated-normal moments.

use uq_stats::design::{latin_hypercube, monte_carlo};
use uq_stats::normal;
use uq_stats::{Distribution, Normal, TruncatedNormal, Uniform};

#[test]
fn normal_cdf_and_quantile_match_tabulated_values() {
    // Phi(-1.96) = 0.024997895148220435, Phi(1) = 0.8413447460685429, Phi^-1(0.975) = 1.959963984540054
    assert!((normal::cdf(-1.96) - 0.024_997_895_148_220_435).abs() < 1e-15);
    assert!((normal::cdf(1.0) - 0.841_344_746_068_542_9).abs() < 1e-15);
    assert!((normal::quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-12);
    assert!((normal::quantile(0.5)).abs() < 1e-15);
}

#[test]
fn normal_tails_keep_relative_precision() {
    // Q(10) = 7.6198530241605e-24 (13 digits); 1 - cdf(10) is exactly 0 in f64
    let q = normal::sf(10.0);
    assert!(((q - 7.619_853_024_160_5e-24) / q).abs() < 1e-12, "{q}");
    assert_eq!(1.0 - normal::cdf(10.0), 0.0);
    // round trips deep in both tails, relative 1e-10 in z
    for z in [-30.0, -8.5, -3.0, 3.0, 8.5, 30.0] {
        let back = if z < 0.0 { normal::quantile(normal::cdf(z)) } else { normal::isf(normal::sf(z)) };
        assert!(((back - z) / z).abs() < 1e-10, "{z} -> {back}");
    }
}

#[test]
fn invalid_parameters_are_input_errors_naming_the_field() {
    let e = Normal::new("inputs.pp.restitution", 0.8, -0.1).unwrap_err();
    assert_eq!(e.field, "inputs.pp.restitution.sd");
    assert!(e.message.contains("-0.1") && e.message.contains("(0, inf)"), "{}", e.message);

    let e = TruncatedNormal::new("x", 0.8, 0.1, 0.0, (0.0, 1.0)).unwrap_err();
    assert_eq!(e.field, "x.k");
    assert!(e.message.contains("(0, inf]"), "{}", e.message);

    let e = Uniform::new("u", 2.0, 1.0).unwrap_err();
    assert_eq!(e.field, "u.high");

    // mean +/- 3 sd = [1.7, 2.3] misses the physical range [0, 1]
    let e = TruncatedNormal::new("inputs.pp.restitution", 2.0, 0.1, 3.0, (0.0, 1.0)).unwrap_err();
    assert_eq!(e.field, "inputs.pp.restitution");
    assert!(e.message.starts_with("empty truncation") && e.message.contains("[0, 1]"), "{}", e.message);
    // the window [40, 41] sd overlaps but holds no probability in floating point
    let e = TruncatedNormal::new("e", 0.0, 1.0, 50.0, (40.0, 41.0)).unwrap_err();
    assert!(e.message.starts_with("empty truncation"), "{}", e.message);
    let e = TruncatedNormal::new("e", 0.5, 0.1, 3.0, (0.7, 0.6)).unwrap_err();
    assert!(e.message.contains("physical range [0.7, 0.6] is empty"), "{}", e.message);
}

#[test]
fn truncation_intersects_k_sd_with_the_physical_range() {
    // table 1, particle-wall dynamic friction: 16.5 +/- 3 x 7.35 = [-5.55, 38.55] -> [0, 38.55]
    let d = TruncatedNormal::new("pw.dynamic_friction_deg", 16.5, 7.35, 3.0, (0.0, 90.0)).unwrap();
    assert_eq!(d.lower(), 0.0);
    assert!((d.upper() - 38.55).abs() < 1e-12);
    let d = Distribution::from(d);
    assert_eq!(d.quantile(0.0), 0.0);
    assert!((d.quantile(1.0) - 38.55).abs() < 1e-9);
    // the quantile inverts the cdf
    for u in [1e-9, 0.1, 0.5, 0.9, 1.0 - 1e-9] {
        assert!((d.cdf(d.quantile(u)) - u).abs() < 1e-12, "{u}");
    }
}

/// Symmetric truncation at +/- 1 sd: mean = mu, var = sd^2 (1 - 2 phi(1) / (2 Phi(1) - 1)).
#[test]
fn truncated_moments_match_the_closed_form_for_a_symmetric_cut() {
    let d = Distribution::from(
        TruncatedNormal::new("x", 3.0, 2.0, 1.0, (f64::NEG_INFINITY, f64::INFINITY)).unwrap(),
    );
    let var = 4.0 * (1.0 - 2.0 * normal::pdf(1.0) / (2.0 * normal::cdf(1.0) - 1.0));
    assert!((d.mean() - 3.0).abs() < 1e-14);
    assert!((d.sd() - var.sqrt()).abs() < 1e-14);
    // 0.2911 sd^2: the textbook value (Johnson, Kotz & Balakrishnan) for the +/- 1 sd cut
    assert!((var / 4.0 - 0.291_1).abs() < 1e-4);
}

/// Sample moments of `n` draws against the analytic truncated moments, within z = 4 standard
/// errors (a false failure has probability ~6e-5 per check). The standard error of the sample
/// variance is `sqrt((m4 - s^4) / n)`, with `m4` the sample fourth central moment.
#[test]
fn truncated_normal_sample_moments_match_analytic_moments() {
    let cases = [
        // (mean, sd, k, physical range): table 1's particle-particle restitution (cut by the
        // 3 sd rule only), a strongly one-sided cut (the physical bound 1 sits at +1 sd), and
        // table 1's particle-wall dynamic friction (cut at 0 by the physical range).
        (0.809, 0.0115, 3.0, (0.0, 1.0)),
        (0.9, 0.1, 3.0, (0.0, 1.0)),
        (16.5, 7.35, 3.0, (0.0, 90.0)),
    ];
    let n = 200_000;
    let z = 4.0;
    for (seed, (m, s, k, range)) in cases.into_iter().enumerate() {
        let d = Distribution::from(TruncatedNormal::new("x", m, s, k, range).unwrap());
        let u = monte_carlo(n, 1, seed as u64);
        let x: Vec<f64> = u.as_slice().iter().map(|&u| d.quantile(u)).collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let m4 = x.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n as f64;
        let se_mean = (var / n as f64).sqrt();
        let se_var = ((m4 - var * var) / n as f64).sqrt();
        assert!((mean - d.mean()).abs() < z * se_mean, "case {seed}: mean {mean} vs {}", d.mean());
        assert!((var - d.sd().powi(2)).abs() < z * se_var, "case {seed}: var {var} vs {}", d.sd().powi(2));
        assert!(x.iter().all(|&v| v >= d.support().0 && v <= d.support().1));
    }
}

#[test]
fn inverse_cdf_keeps_a_latin_hypercube_stratified() {
    // each of the n strata of the uniform maps to one quantile interval of the distribution
    let d = Distribution::from(Normal::new("x", 10.0, 2.0).unwrap());
    let n = 1000;
    let u = latin_hypercube(n, 1, 3);
    let mut seen = vec![false; n];
    for &x in u.as_slice() {
        let k = (d.cdf(d.quantile(x)) * n as f64).floor() as usize;
        assert!(!seen[k]);
        seen[k] = true;
    }
}

#[test]
fn cdf_integral_is_the_antiderivative_of_the_cdf() {
    // C(b) - C(a) against a midpoint-rule integral of the cdf, for every kind
    let ds = [
        Distribution::from(Uniform::new("u", -1.0, 3.0).unwrap()),
        Distribution::from(Normal::new("n", 1.0, 2.0).unwrap()),
        Distribution::from(TruncatedNormal::new("t", 0.9, 0.1, 3.0, (0.0, 1.0)).unwrap()),
        // one-sided: no lower bound at all
        Distribution::from(TruncatedNormal::new("t", 0.9, 0.1, f64::INFINITY, (f64::NEG_INFINITY, 1.0)).unwrap()),
    ];
    for d in ds {
        let (a, b) = (d.mean() - 5.0 * d.sd(), d.mean() + 5.0 * d.sd());
        let m = 200_000;
        let h = (b - a) / m as f64;
        let numeric: f64 = (0..m).map(|i| d.cdf(a + (i as f64 + 0.5) * h) * h).sum();
        let exact = d.cdf_integral(b) - d.cdf_integral(a);
        assert!((numeric - exact).abs() < 1e-6 * (b - a), "{}: {numeric} vs {exact}", d.kind());
    }
}
