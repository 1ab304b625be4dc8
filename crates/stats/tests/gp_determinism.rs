//! Serde round trips and seeds: bit-for-bit reproducibility.

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{FitOptions, Gp, Kernel, Marginal, Mean, SobolOptions, sobol};

fn runs() -> (Vec<f64>, Vec<f64>) {
    let (n, d) = (80, 3);
    let x = common::latin_hypercube(n, d, 41);
    let z = common::normals(n, 42);
    let y = x.chunks(d).zip(&z).map(|(r, e)| common::ishigami(r) + 0.5 * e).collect();
    (x, y)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn json_round_trip_predicts_bit_for_bit() {
    let (x, y) = runs();
    let probe = common::latin_hypercube(50, 3, 43);
    for (kernel, mean) in [(Kernel::Matern52, Mean::Constant), (Kernel::SquaredExponential, Mean::Linear)] {
        let gp = Gp::fit(&x, &y, 3, &FitOptions { kernel, mean, ..Default::default() }).unwrap();
        let json = serde_json::to_string(&gp).unwrap();
        let back: Gp = serde_json::from_str(&json).unwrap();
        assert_eq!(back.data(), gp.data());
        let (a, b) = (gp.predict(&probe), back.predict(&probe));
        assert_eq!(bits(&a.mean), bits(&b.mean));
        assert_eq!(bits(&a.sd), bits(&b.sd));
        assert_eq!(bits(&gp.loo().mean), bits(&back.loo().mean));
        assert_eq!(gp.log_marginal_likelihood().to_bits(), back.log_marginal_likelihood().to_bits());
        // the stored form is plain numbers: no nalgebra matrix in it
        let value: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert!(value["x"].is_array() && value["length_scales"].is_array() && value["noise_sd"].is_f64());
    }
}

#[test]
fn same_seed_same_fit_and_indices() {
    let (x, y) = runs();
    let opts = FitOptions { seed: 7, ..Default::default() };
    let a = Gp::fit(&x, &y, 3, &opts).unwrap();
    let b = Gp::fit(&x, &y, 3, &opts).unwrap();
    assert_eq!(a.data(), b.data());
    let probe = common::latin_hypercube(20, 3, 44);
    assert_eq!(bits(&a.predict(&probe).mean), bits(&b.predict(&probe).mean));
    let id = |u: f64| u;
    let m: Vec<Marginal> = vec![&id; 3];
    let so = SobolOptions { base_samples: 1024, refits: 3, realisations: 10, seed: 9, ..Default::default() };
    assert_eq!(sobol(&a, &m, &so), sobol(&b, &m, &so));
    assert_eq!(bits(&a.sample_paths(&probe, 3, 50, 1).concat()), bits(&b.sample_paths(&probe, 3, 50, 1).concat()));
    // a different seed moves the intervals (the draws are used)
    let other = sobol(&a, &m, &SobolOptions { seed: 10, ..so });
    assert_ne!(other.s1[0].lo, sobol(&a, &m, &so).s1[0].lo);
}

#[test]
fn the_subset_path_is_deterministic_too() {
    // more runs than start_subset: starts on a seeded subset, then polishing on all runs
    let (n, d) = (120, 2);
    let x = common::latin_hypercube(n, d, 45);
    let z = common::normals(n, 46);
    let y: Vec<f64> = x.chunks(d).zip(&z).map(|(r, e)| (4.0 * r[0]).sin() + r[1] + 0.1 * e).collect();
    let opts = FitOptions { start_subset: 40, ..Default::default() };
    let (a, b) = (Gp::fit(&x, &y, d, &opts).unwrap(), Gp::fit(&x, &y, d, &opts).unwrap());
    assert_eq!(a.data(), b.data());
    // and it finds the optimum of the full fit: log likelihoods within 0.05 (the optimisers
    // stop at a relative decrease of 2e-9, so equal optima agree far closer; a different local
    // optimum differs by units)
    let full = Gp::fit(&x, &y, d, &FitOptions::default()).unwrap();
    assert!((a.log_marginal_likelihood() - full.log_marginal_likelihood()).abs() < 0.05);
}
