//! The kernel and mean chosen by restricted likelihood, on data drawn from known processes.

#[path = "gp_common/mod.rs"]
mod common;

use nalgebra::{DMatrix, DVector};
use uq_stats::gp::{FitOptions, Gp, Kernel, Likelihood, Mean, select_model};

/// `n` runs on a Latin hypercube of the unit cube `[0, 1]^d` drawn from a zero-mean process with
/// `kernel`, length scale `ls`, signal sd 1, plus `trend . x` and noise sd `noise`.
fn draw(kernel: Kernel, d: usize, ls: f64, trend: &[f64], noise: f64, n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let x = common::latin_hypercube(n, d, seed);
    let mut k = DMatrix::from_fn(n, n, |i, j| {
        let r2: f64 = (0..d).map(|c| ((x[i * d + c] - x[j * d + c]) / ls).powi(2)).sum();
        kernel.correlation(r2)
    });
    for i in 0..n {
        k[(i, i)] += 1e-8;
    }
    let l = k.cholesky().unwrap().l();
    let f = l * DVector::from_vec(common::normals(n, seed + 1));
    let e = common::normals(n, seed + 2);
    let y = (0..n)
        .map(|i| 10.0 + f[i] + trend.iter().enumerate().map(|(c, b)| b * x[i * d + c]).sum::<f64>() + noise * e[i])
        .collect();
    (x, y)
}

// One input, 60 runs, length scale 0.2, noise sd 0.02: the squared exponential's paths are
// analytic, Matérn 5/2's only twice differentiable, and 60 runs with little noise on one axis
// resolve the difference (in two inputs at 100 runs and noise 0.05 the Matérn draws were
// recognised in only 7 of 10, REML leads of -2.6 to 9). At least 8 of 10: a selection that
// ignored the kernel would win 5 of 10 on average, and 8 or more with probability 0.055 per
// kernel; one that gets the kernel right may still lose a seed whose draw looks smoother or
// rougher than its law.
#[test]
fn the_generating_kernel_wins() {
    for kernel in [Kernel::Matern52, Kernel::SquaredExponential] {
        let mut won = 0;
        let mut leads = vec![];
        for s in 0..10u64 {
            let (x, y) = draw(kernel, 1, 0.2, &[], 0.02, 60, 1000 + 10 * s);
            let sel = select_model(&x, &y, 1, &FitOptions { seed: s, ..Default::default() }).unwrap();
            assert_eq!(sel.candidates.len(), 4);
            let w = sel.winner();
            assert!(sel.candidates.iter().filter(|c| c.mean == w.mean).all(|c| c.log_reml <= w.log_reml));
            assert!(sel.kernel_margin >= 0.0 && sel.mean_margin >= 0.0);
            won += usize::from(sel.chosen.data().kernel == kernel);
            let reml = |k: Kernel| sel.candidates.iter().find(|c| c.kernel == k && c.mean == Mean::Constant).unwrap().log_reml;
            let other = if kernel == Kernel::Matern52 { Kernel::SquaredExponential } else { Kernel::Matern52 };
            leads.push(reml(kernel) - reml(other));
        }
        eprintln!("{kernel:?}: the generating kernel won {won} of 10; its REML lead (constant mean) {leads:.1?}");
        assert!(won >= 8, "{kernel:?} won {won} of 10");
    }
}

// A strong trend (5 x1 - 3 x2, against a process of sd 1 and length scale 0.3, 80 runs): the
// linear mean wins by the LOO-LPD in at least 9 of 10 (measured 10 of 10). Without a trend
// neither basis is wrong (the linear one's slopes are estimated near zero), so the check there
// is the one the rule exists for: the profile likelihood, which cannot prefer the smaller
// nested basis, and REML across bases (improper prior, module doc) both prefer the linear mean
// in at least 9 of 10 seeds (measured 10 of 10), while the LOO-LPD does not always (it picks the
// constant mean in at least 3 of 10: measured below).
#[test]
fn a_linear_trend_makes_the_linear_mean_win() {
    let (mut linear, mut constant_without, mut profile_linear, mut reml_linear) = (0, 0, 0, 0);
    for s in 0..10u64 {
        let (x, y) = draw(Kernel::Matern52, 2, 0.3, &[5.0, -3.0], 0.05, 80, 2000 + 10 * s);
        let sel = select_model(&x, &y, 2, &FitOptions { seed: s, ..Default::default() }).unwrap();
        linear += usize::from(sel.chosen.data().mean == Mean::Linear);
        let (x, y) = draw(Kernel::Matern52, 2, 0.3, &[], 0.05, 80, 3000 + 10 * s);
        let sel = select_model(&x, &y, 2, &FitOptions { seed: s, ..Default::default() }).unwrap();
        constant_without += usize::from(sel.chosen.data().mean == Mean::Constant);
        let reml = |m: Mean| sel.candidates.iter().find(|c| c.kernel == Kernel::Matern52 && c.mean == m).unwrap().log_reml;
        reml_linear += usize::from(reml(Mean::Linear) > reml(Mean::Constant));
        let profile = |mean| {
            Gp::fit(&x, &y, 2, &FitOptions { mean, seed: s, likelihood: Likelihood::Profile, ..Default::default() })
                .unwrap()
                .log_marginal_likelihood()
        };
        profile_linear += usize::from(profile(Mean::Linear) > profile(Mean::Constant));
    }
    eprintln!(
        "with a trend the linear mean won {linear} of 10; without, the constant mean won {constant_without} of 10, \
         the profile likelihood preferred linear {profile_linear} of 10 and REML {reml_linear} of 10"
    );
    assert!(linear >= 9, "linear mean won {linear} of 10 with a trend");
    assert!(profile_linear >= 9, "{profile_linear}");
    assert!(reml_linear >= 9, "{reml_linear}");
    assert!(constant_without >= 3, "constant mean won {constant_without} of 10 without a trend");
}

// The case: noisy Ishigami, 300 LHS runs, noise sd 0.7. Matérn 5/2 underestimates the
// noise on this rough response (it takes the unresolved x3^4 x1 structure as smooth signal
// less willingly than the squared exponential ...); the squared exponential reaches the higher
// evidence and a noise sd nearer the truth.
#[test]
fn noisy_ishigami_prefers_the_squared_exponential() {
    let (n, d, sd) = (300, 3, 0.7);
    let x = common::latin_hypercube(n, d, 77);
    let z = common::normals(n, 78);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| common::ishigami(r) + sd * e).collect();
    let sel = select_model(&x, &y, d, &FitOptions::default()).unwrap();
    for c in &sel.candidates {
        eprintln!("{:?} {:?}: ln p_R {:.2}, LOO-LPD {:.2}, noise sd {:.3}", c.kernel, c.mean, c.log_reml, c.loo_lpd, c.noise_sd);
    }
    eprintln!("kernel margin {:.2}, mean margin {:.2}", sel.kernel_margin, sel.mean_margin);
    let w = sel.winner();
    assert_eq!(w.kernel, Kernel::SquaredExponential);
    let matern = sel.candidates.iter().find(|c| c.kernel == Kernel::Matern52 && c.mean == w.mean).unwrap();
    assert!((w.noise_sd - sd).abs() < (matern.noise_sd - sd).abs(), "{} vs {}", w.noise_sd, matern.noise_sd);
}
