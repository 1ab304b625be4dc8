//! Priors: closed-form moments against quadrature, a normalised density, the quantile as the
//! CDF's inverse, checks.

use uq_stats::posterior::random::rng;
use uq_stats::posterior::*;

/// `int_lo^hi f(x) dx` by composite Simpson with `n` (even) intervals.
fn simpson(lo: f64, hi: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = (hi - lo) / n as f64;
    let inner: f64 = (1..n).map(|j| if j % 2 == 1 { 4.0 } else { 2.0 } * f(lo + j as f64 * h)).sum();
    (f(lo) + f(hi) + inner) * h / 3.0
}

#[test]
fn moments_and_density_agree_with_quadrature() {
    let priors = [
        Prior::Uniform { lo: 0.02, hi: 0.3 },
        // truncated well inside on one side, at the mean on the other
        Prior::TruncatedNormal { mean: 0.01, sd: 0.02, lo: 0.0, hi: 0.1 },
        // the mean outside the range: the upper tail of the parent
        Prior::TruncatedNormal { mean: -3.0, sd: 1.0, lo: 2.0, hi: 4.0 },
        // truncation 8 sd away: the parent's moments
        Prior::TruncatedNormal { mean: 0.5, sd: 0.1, lo: -0.3, hi: 1.3 },
    ];
    for p in priors {
        p.check().unwrap();
        let (lo, hi) = p.bounds();
        let f = |x: f64| p.log_density(x).exp();
        // Simpson with 20 000 intervals on a smooth density: error far below 1e-10
        let mass = simpson(lo, hi, 20_000, f);
        let mean = simpson(lo, hi, 20_000, |x| x * f(x));
        let var = simpson(lo, hi, 20_000, |x| (x - mean).powi(2) * f(x));
        println!(
            "{p:?}: mass {mass:.12}, mean {:.9} vs {mean:.9}, sd {:.9} vs {:.9}",
            p.mean(),
            p.sd(),
            var.sqrt()
        );
        assert!((mass - 1.0).abs() < 1e-9);
        assert!((p.mean() - mean).abs() < 1e-9 * p.width());
        assert!((p.sd() / var.sqrt() - 1.0).abs() < 1e-7);
        for u in [1e-9, 0.05, 0.5, 0.95, 1.0 - 1e-9] {
            let x = p.quantile(u);
            assert!(lo <= x && x <= hi);
            assert!((p.cdf(x) - u).abs() < 1e-9, "{p:?} u {u}: cdf {}", p.cdf(x));
        }
        assert_eq!(p.log_density(lo - 1e-9), f64::NEG_INFINITY);
        assert_eq!(p.width(), hi - lo);
        // 100 000 draws: the sample mean within 5 MC sd, the sample sd within 2 %
        let mut r = rng(1);
        let x: Vec<f64> = (0..100_000).map(|_| p.sample(&mut r)).collect();
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let s = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt();
        assert!((m - p.mean()).abs() < 5.0 * p.sd() / 100_000f64.sqrt(), "{p:?}: {m}");
        assert!((s / p.sd() - 1.0).abs() < 0.02, "{p:?}: {s}");
        assert!(x.iter().all(|&v| lo <= v && v <= hi));
    }
    // closed forms: the uniform's sd, and the 8-sd truncation keeps the parent's moments
    assert!((priors[0].sd() - 0.28 / 12f64.sqrt()).abs() < 1e-15);
    assert!((priors[3].mean() - 0.5).abs() < 1e-14 && (priors[3].sd() - 0.1).abs() < 1e-12);
}

#[test]
fn invalid_priors_are_refused() {
    for p in [
        Prior::Uniform { lo: 1.0, hi: 1.0 },
        Prior::Uniform { lo: 0.0, hi: f64::INFINITY },
        Prior::Uniform { lo: f64::NAN, hi: 1.0 },
        Prior::TruncatedNormal { mean: 0.0, sd: 0.0, lo: 0.0, hi: 1.0 },
        Prior::TruncatedNormal { mean: f64::NAN, sd: 1.0, lo: 0.0, hi: 1.0 },
        // all the parent's mass lies 100 sd away
        Prior::TruncatedNormal { mean: 100.0, sd: 1.0, lo: -1.0, hi: 0.0 },
    ] {
        assert!(p.check().is_err(), "{p:?}");
        let e = sample_posterior(
            &[Prior::Uniform { lo: 0.0, hi: 1.0 }, p],
            |_: &[f64]| 0.0,
            &SamplerOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, PosteriorError::Prior { input: 1, .. }), "{e}");
    }
}

#[test]
fn sampler_options_and_starts_are_checked() {
    let p = [Prior::Uniform { lo: 0.0, hi: 1.0 }];
    let flat = |_: &[f64]| 0.0;
    let bad = |o: SamplerOptions| sample_posterior(&p, flat, &o).unwrap_err();
    let d = SamplerOptions::default();
    assert!(matches!(
        bad(SamplerOptions { chains: 0, ..d.clone() }),
        PosteriorError::Option { name: "chains", .. }
    ));
    assert!(matches!(
        bad(SamplerOptions { thin: 0, ..d.clone() }),
        PosteriorError::Option { name: "thin", .. }
    ));
    assert!(matches!(
        bad(SamplerOptions { steps: 30, thin: 10, ..d.clone() }),
        PosteriorError::Option { name: "steps", .. }
    ));
    assert!(matches!(
        bad(SamplerOptions { start: Start::At(vec![vec![1.0]]), ..d.clone() }),
        PosteriorError::Start { chain: 0, .. }
    ));
    assert!(matches!(
        bad(SamplerOptions { start: Start::At(vec![vec![0.5, 0.5]]), ..d.clone() }),
        PosteriorError::Start { .. }
    ));
    assert!(matches!(sample_posterior(&[], flat, &d).unwrap_err(), PosteriorError::NoInputs));
    // a likelihood that is -inf (or NaN) everywhere has no start
    let e = sample_posterior(&p, |_: &[f64]| f64::NAN, &d).unwrap_err();
    assert!(matches!(e, PosteriorError::NoFiniteStart { chain: 0, tries: 1000 }), "{e}");
    // -inf on half the range: the chains start and stay on the other half
    let post =
        sample_posterior(&p, |t: &[f64]| if t[0] < 0.5 { f64::NEG_INFINITY } else { 0.0 }, &d).unwrap();
    assert!(post.samples.pooled().all(|t| t[0] >= 0.5));
}
