//! Coverage of the Wald interval for the noise sd.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::Gp;

#[test]
fn wald_interval_for_the_noise_sd_covers_at_about_95_percent() {
    // 60 seeded data sets of 100 runs of a smooth two-input function with noise sd 0.3. If the
    // true coverage is 0.95 the count is Binomial(60, 0.95): mean 57, sd 1.7, and
    // P(count < 52) = 0.004; an interval that ignored the other hyperparameters' uncertainty or
    // used the wrong curvature (a factor 2 in the variance) covers ~83 % or ~99.9 %
    let (n, d, sd) = (100, 2, 0.3);
    let mut covered = 0;
    let mut widths = 0.0;
    for s in 0..60u64 {
        let x = common::latin_hypercube(n, d, 300 + s);
        let z = common::normals(n, 400 + s);
        let y: Vec<f64> =
            x.chunks(d).zip(&z).map(|(r, e)| (3.0 * r[0]).sin() + r[0] * r[1] + sd * e).collect();
        let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
        let (lo, hi) = gp.noise_sd_interval(0.95);
        assert!(lo < gp.noise_sd() && gp.noise_sd() < hi);
        widths += hi - lo;
        if lo <= sd && sd <= hi {
            covered += 1;
        }
    }
    eprintln!("Wald 95 % interval for the noise sd covered {covered}/60; mean width {:.3}", widths / 60.0);
    assert!((52..=60).contains(&covered), "covered {covered}/60");
}
