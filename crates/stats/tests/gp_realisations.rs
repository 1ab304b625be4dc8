//! Posterior realisations against the exact posterior: exact joint draws and pathwise draws.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::Gp;

fn model() -> Gp {
    let (n, d) = (30, 2);
    let x = common::latin_hypercube(n, d, 61);
    let z = common::normals(n, 62);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (5.0 * r[0]).sin() + r[1] + 0.2 * e).collect();
    Gp::fit(&x, &y, d, &Default::default()).unwrap()
}

/// Largest deviation of the draws' mean and covariance from `mean` and `cov` (row-major),
/// relative to the largest posterior variance.
fn deviations(draws: &[Vec<f64>], mean: &[f64], cov: &[f64]) -> (f64, f64) {
    let m = mean.len();
    let count = draws.len() as f64;
    let avg: Vec<f64> = (0..m).map(|i| draws.iter().map(|d| d[i]).sum::<f64>() / count).collect();
    let scale = (0..m).map(|i| cov[i * m + i]).fold(0.0, f64::max);
    let mut dm = 0.0f64;
    let mut dc = 0.0f64;
    for i in 0..m {
        dm = dm.max((avg[i] - mean[i]).abs() / scale.sqrt());
        for j in 0..m {
            let c = draws.iter().map(|d| (d[i] - avg[i]) * (d[j] - avg[j])).sum::<f64>() / (count - 1.0);
            dc = dc.max((c - cov[i * m + j]).abs() / scale);
        }
    }
    (dm, dc)
}

#[test]
fn exact_and_pathwise_draws_have_the_posterior_law() {
    let gp = model();
    // five points: two in the data's range, one near a corner, one outside the runs' hull
    // (large posterior variance), one repeated to check the singular case factorises
    let pts = [0.2, 0.3, 0.7, 0.6, 0.02, 0.97, 1.2, -0.1, 0.2, 0.3];
    let post = gp.posterior(&pts);
    let p = gp.predict(&pts);
    for i in 0..5 {
        // the joint and the pointwise routes agree
        assert!((post.mean[i] - p.mean[i]).abs() < 1e-10);
        assert!((post.cov[i * 5 + i].sqrt() - p.sd[i]).abs() < 1e-8 * p.sd[i].max(1.0));
    }
    let exact = gp.sample_posterior(&pts, 4000, 1);
    // 4000 draws: a mean is off by ~1/63 sd and a covariance entry by ~sqrt(2/4000) = 0.022 of
    // the variance scale; 0.08 and 0.1 are ~4.5 sd of those
    let (dm, dc) = deviations(&exact, &post.mean, &post.cov);
    assert!(dm < 0.08 && dc < 0.1, "exact draws: mean {dm}, cov {dc}");
    // pathwise draws: 40 sets of frequencies, 100 draws each. Pathwise conditioning is linear
    // in the prior draw, so over random frequencies the law's covariance is exactly the
    // posterior's; the same sampling tolerances apply
    let paths: Vec<Vec<f64>> = (0..40).flat_map(|s| gp.sample_paths(&pts, 100, 500, 100 + s)).collect();
    let (dm, dc) = deviations(&paths, &post.mean, &post.cov);
    eprintln!("pathwise: mean {dm:.3}, cov {dc:.3}");
    assert!(dm < 0.08 && dc < 0.1, "pathwise draws: mean {dm}, cov {dc}");
    // one call, 4000 draws with only 10 frequencies each: every realisation draws its own, so
    // over the draws the prior covariance is the kernel's exactly and the same sampling
    // tolerance holds. Shared by all draws, 10 frequencies would put the prior covariance off by
    // ~sf2 / sqrt(10) = 0.3 of the variance scale at the point outside the runs' hull, where
    // conditioning does not remove it
    let one = gp.sample_paths(&pts, 4000, 10, 7);
    let (dm, dc) = deviations(&one, &post.mean, &post.cov);
    eprintln!("10 frequencies per draw: mean {dm:.3}, cov {dc:.3}");
    assert!(dm < 0.08 && dc < 0.1, "10 frequencies per draw: mean {dm}, cov {dc}");
}
