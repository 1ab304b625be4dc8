//! The diagnostics on sequences whose answers are known.

use uq_stats::posterior::random::{rng, standard_normal};
use uq_stats::posterior::*;

/// `chains` AR(1) sequences `x_t = phi x_t-1 + sqrt(1 - phi^2) e_t` (unit variance), started in
/// stationarity, each offset by `shift[c]`.
fn ar1(phi: f64, chains: usize, n: usize, shift: &[f64], seed: u64) -> Vec<Vec<f64>> {
    let mut r = rng(seed);
    (0..chains)
        .map(|c| {
            let mut x = standard_normal(&mut r);
            (0..n)
                .map(|_| {
                    x = phi * x + (1.0 - phi * phi).sqrt() * standard_normal(&mut r);
                    x + shift[c]
                })
                .collect()
        })
        .collect()
}

#[test]
fn ess_of_ar1_chains_matches_the_integrated_autocorrelation() {
    // tau = (1 + phi) / (1 - phi): 1 for white noise, 3 for phi = 0.5, 19 for phi = 0.9.
    // The estimate of tau has a relative sd of about sqrt(2 (2 L + 1) / N) for a window of L
    // lags (Sokal 1997): with N = 80 000 and L about 1, 10 and 60, 0.9 %, 2.3 % and 5.5 %;
    // allow 3 of them.
    for (phi, tol) in [(0.0, 0.03), (0.5, 0.07), (0.9, 0.17)] {
        let x = ar1(phi, 4, 20_000, &[0.0; 4], 1);
        let tau = (1.0 + phi) / (1.0 - phi);
        let ess = effective_sample_size(&x);
        println!("phi {phi}: ESS {ess:.0}, expected {:.0}; R-hat {:.4}", 80_000.0 / tau, split_r_hat(&x));
        assert!((ess * tau / 80_000.0 - 1.0).abs() < tol, "phi {phi}: {ess}");
        assert!(split_r_hat(&x) < 1.01);
    }
}

#[test]
fn r_hat_sees_a_chain_that_sits_elsewhere_and_a_chain_that_drifts() {
    // one of four chains offset by 2 sd: 2 of the 8 halves sit at 2, the variance of the
    // halves' means is 6/7, R-hat about sqrt(1 + 6/7) = 1.36
    let x = ar1(0.5, 4, 2000, &[0.0, 0.0, 0.0, 2.0], 2);
    let r = split_r_hat(&x);
    println!("offset chain: R-hat {r:.3}");
    assert!(r > 1.2, "{r}");
    // a chain whose second half sits 2 sd above its first: only the split form sees it
    // (halves' means 0 and 2, their variance 2, R-hat about sqrt(3) = 1.73)
    let mut y = ar1(0.5, 1, 4000, &[0.0], 3);
    for v in &mut y[0][2000..] {
        *v += 2.0;
    }
    let r = split_r_hat(&y);
    println!("drifting single chain: split R-hat {r:.3}");
    assert!(r > 1.2, "{r}");
}
