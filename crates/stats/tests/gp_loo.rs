//! Closed-form leave-one-point-out against dropping each point's runs with the hyperparameters
//! held, and the accuracy of a noise-free fit measured by it.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{FitOptions, Gp, GpData, Mean, Noise};

#[test]
fn closed_form_loo_equals_dropping_each_run() {
    let (n, d) = (40, 2);
    let x = common::latin_hypercube(n, d, 11);
    let z = common::normals(n, 12);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (5.0 * r[0]).cos() + 2.0 * r[1] * r[0] + 0.1 * e).collect();
    for mean in [Mean::Constant, Mean::Linear] {
        let gp = Gp::fit(&x, &y, d, &FitOptions { mean, ..Default::default() }).unwrap();
        let loo = gp.loo();
        for i in 0..n {
            let keep: Vec<usize> = (0..n).filter(|&j| j != i).collect();
            let data = GpData {
                x: keep.iter().flat_map(|&j| x[j * d..(j + 1) * d].to_vec()).collect(),
                y: keep.iter().map(|&j| y[j]).collect(),
                ..gp.data().clone()
            };
            let dropped = Gp::from_data(data).unwrap();
            let p = dropped.predict(&x[i * d..(i + 1) * d]);
            let sd = (p.sd[0].powi(2) + gp.noise_sd().powi(2)).sqrt();
            // two algebraically equal routes in double precision on a well-conditioned K
            // (noise ~ 0.1 of the signal): agreement to 1e-8 of y's scale (~1) is far below
            // any modelling difference (a missing GLS term moves them by ~1e-2)
            assert!((p.mean[0] - loo.mean[i]).abs() < 1e-8, "{mean:?} run {i}: mean {} vs {}", p.mean[0], loo.mean[i]);
            assert!((sd - loo.sd[i]).abs() < 1e-8, "{mean:?} run {i}: sd {sd} vs {}", loo.sd[i]);
        }
        // Q2 from the same residuals, recomputed here
        let ybar = y.iter().sum::<f64>() / n as f64;
        let press: f64 = y.iter().zip(&loo.mean).map(|(a, b)| (a - b).powi(2)).sum();
        let ss: f64 = y.iter().map(|a| (a - ybar).powi(2)).sum();
        assert!((loo.q2 - (1.0 - press / ss)).abs() < 1e-12);
    }
}

#[test]
fn closed_form_loo_holds_out_every_replicate_of_a_point() {
    // 12 points with 1, 2 or 3 placements each (24 runs): a run's replicates go out with it
    let (points, d) = (12, 2);
    let centres = common::latin_hypercube(points, d, 13);
    let copies: Vec<usize> = (0..points).flat_map(|k| std::iter::repeat_n(k, 1 + k % 3)).collect();
    let x: Vec<f64> = copies.iter().flat_map(|&k| centres[k * d..(k + 1) * d].to_vec()).collect();
    let n = copies.len();
    let z = common::normals(n, 14);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (4.0 * r[0]).sin() + r[1] * r[1] + 0.3 * e).collect();
    for mean in [Mean::Constant, Mean::Linear] {
        let gp = Gp::fit(&x, &y, d, &FitOptions { mean, ..Default::default() }).unwrap();
        let loo = gp.loo();
        assert_eq!(loo.points, points);
        for k in 0..points {
            let keep: Vec<usize> = (0..n).filter(|&j| copies[j] != k).collect();
            let data = GpData {
                x: keep.iter().flat_map(|&j| x[j * d..(j + 1) * d].to_vec()).collect(),
                y: keep.iter().map(|&j| y[j]).collect(),
                ..gp.data().clone()
            };
            let p = Gp::from_data(data).unwrap().predict(&centres[k * d..(k + 1) * d]);
            let sd = (p.sd[0].powi(2) + gp.noise_sd().powi(2)).sqrt();
            // the same tolerance as above: two exact routes, one through a block solve
            for i in (0..n).filter(|&j| copies[j] == k) {
                assert!((p.mean[0] - loo.mean[i]).abs() < 1e-8, "{mean:?} point {k} run {i}: mean {} vs {}", p.mean[0], loo.mean[i]);
                assert!((sd - loo.sd[i]).abs() < 1e-8, "{mean:?} point {k} run {i}: sd {sd} vs {}", loo.sd[i]);
            }
        }
    }
}

#[test]
fn noise_free_ishigami_q2_above_099_at_400_runs() {
    let (n, d) = (400, 3);
    let x = common::latin_hypercube(n, d, 21);
    let y = common::eval(&x, d, common::ishigami);
    // both the default (noise estimated, which goes to its floor) and an interpolating fit
    for noise in [Noise::Estimate, Noise::Fixed(0.0)] {
        let gp = Gp::fit(&x, &y, d, &FitOptions { noise, ..Default::default() }).unwrap();
        let loo = gp.loo();
        eprintln!("{noise:?}: Q2 = {:.5}, LOO coverage = {:.3}, noise sd = {:.2e}", loo.q2, loo.coverage_95, gp.noise_sd());
        assert!(loo.q2 > 0.99, "{noise:?}: Q2 = {}", loo.q2);
    }
}

#[test]
fn loo_coverage_is_near_nominal_on_noisy_runs() {
    // with noise sd 0.3 on a smooth function the predictive law is nearly right: the share of
    // standardised LOO residuals within 1.96 over 200 runs has sd ~0.015 around 0.95; 0.90 is
    // more than 3 sd below it
    let (n, d) = (200, 2);
    let x = common::latin_hypercube(n, d, 31);
    let z = common::normals(n, 32);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (3.0 * r[0]).sin() * r[1] + r[1] + 0.3 * e).collect();
    let gp = Gp::fit(&x, &y, d, &Default::default()).unwrap();
    let loo = gp.loo();
    eprintln!("coverage {:.3}, q2 {:.3}", loo.coverage_95, loo.q2);
    assert!((0.90..=0.99).contains(&loo.coverage_95), "coverage {}", loo.coverage_95);
}
