//! Saltelli `S1` and Jansen `ST` on an output far from zero with noise drawn independently for
//! every row, against their closed forms `V_i / (V + sigma^2)` and
//! `(V_Ti + sigma^2) / (V + sigma^2)` (module doc of `sobol_indices`).

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::design::saltelli;
use uq_stats::{Bootstrap, SaltelliOutputs, sobol_bootstrap, sobol_indices};

const OFFSET: f64 = 35.0;
const COEF: [f64; 3] = [1.0, 2.0, 3.0];
const NOISE_SD: f64 = 0.5;
const N: usize = 1024;
const REPEATS: u64 = 20;

/// `35 + x1 + 2 x2 + 3 x3` on `U(-1, 1)^3` (the design's unit cube mapped) plus a noise of
/// its own for every row.
fn model(u: &[f64], e: f64) -> f64 {
    OFFSET + COEF.iter().zip(u).map(|(c, u)| c * (2.0 * u - 1.0)).sum::<f64>() + NOISE_SD * e
}

fn outputs(seed: u64) -> SaltelliOutputs {
    let design = saltelli(N, 3, seed).unwrap();
    let rows: Vec<&[f64]> = design.points.rows().collect();
    let z = common::normals(rows.len(), 9000 + seed);
    let y: Vec<f64> = rows
        .iter()
        .zip(&z)
        .map(|(u, e)| model(u, *e))
        .collect();
    SaltelliOutputs::from_rows(&design.labels, &y, 3)
}

/// The noisy output's indices: `V_i = c_i^2 / 3`; an additive model has `V_Ti = V_i`.
fn exact() -> ([f64; 3], [f64; 3]) {
    let vi = COEF.map(|c| c * c / 3.0);
    let total = vi.iter().sum::<f64>() + NOISE_SD * NOISE_SD;
    (vi.map(|v| v / total), vi.map(|v| (v + NOISE_SD * NOISE_SD) / total))
}

// Tolerance 0.05: with `V = V_g + sigma^2 = 4.92`, the centred S1's error has sd
// `sqrt((2 sigma^2 V_Ti + 2 sigma^2 V + 2 sigma^4) / N) / V`, the noise's share of the products
// `(f_B - f0)(f_ABi - f_A)` (the scrambled Sobol base makes the model's own part much smaller):
// 0.011 for x1 up to 0.015 for x3. 0.05 is 3.3 sd or more, so at least 19 of 20 repeats hold for
// a correct estimator. The uncentred form adds `f0 mean_j(f_ABi - f_A) / V`, sd
// `f0 sqrt(2 (V_Ti + sigma^2) / N) / V` = 0.24 (x1) to 0.57 (x3): it is within 0.05 in few.
#[test]
fn centred_s1_and_jansen_st_estimate_the_noisy_outputs_indices() {
    let (s1, st) = exact();
    let mut s1_ok = [0; 3];
    let mut st_ok = [0; 3];
    let mut uncentred_ok = [0; 3];
    for seed in 0..REPEATS {
        let out = outputs(seed);
        let s = sobol_indices(&out);
        for i in 0..3 {
            s1_ok[i] += usize::from((s.s1[i] - s1[i]).abs() < 0.05);
            st_ok[i] += usize::from((s.st[i] - st[i]).abs() < 0.05);
        }
        // the same indices with the uncentred numerator mean_j[f_B (f_ABi - f_A)], from the
        // centred one by adding back f0 mean_j(f_ABi - f_A): f0 is the pooled mean of f_A, f_B
        let design = saltelli(N, 3, seed).unwrap();
        let z = common::normals(design.points.n(), 9000 + seed);
        let y: Vec<f64> = design
            .points
            .rows()
            .zip(&z)
            .map(|(u, e)| model(u, *e))
            .collect();
        let (mut fa, mut fb, mut fab) = (vec![0.0; N], vec![0.0; N], vec![[0.0; 3]; N]);
        for (l, v) in design.labels.iter().zip(&y) {
            match l.block {
                uq_stats::Block::A => fa[l.sample] = *v,
                uq_stats::Block::B => fb[l.sample] = *v,
                uq_stats::Block::AB(i) => fab[l.sample][i] = *v,
            }
        }
        for i in 0..3 {
            let raw = (0..N).map(|j| fb[j] * (fab[j][i] - fa[j])).sum::<f64>() / N as f64 / s.variance;
            uncentred_ok[i] += usize::from((raw - s1[i]).abs() < 0.05);
        }
    }
    eprintln!("within 0.05 of 20: S1 {s1_ok:?}, ST {st_ok:?}, uncentred S1 {uncentred_ok:?}");
    for i in 0..3 {
        assert!(s1_ok[i] >= 19, "S1[{i}] within 0.05 in {} of 20", s1_ok[i]);
        assert!(st_ok[i] >= 19, "ST[{i}] within 0.05 in {} of 20", st_ok[i]);
        // the demonstration that the test can fail: the uncentred estimator misses most times
        assert!(uncentred_ok[i] <= 10, "uncentred S1[{i}] within 0.05 in {} of 20", uncentred_ok[i]);
    }
}

// Each replicate centres on its own pooled mean, so the intervals are those of the centred
// estimator: their half-width is ~2 sd (~0.03 for S1), where intervals of the uncentred one would
// be 1-2 wide. Coverage of the exact index in at least 16 of 20 repeats: P(Binomial(20, 0.95) <
// 16) = 0.003.
#[test]
fn bootstrap_intervals_follow_the_centred_estimator() {
    let (s1, st) = exact();
    let mut covered = [0; 6];
    for seed in 0..REPEATS {
        let est = sobol_bootstrap(&outputs(seed), &Bootstrap { resamples: 400, level: 0.95, seed });
        for i in 0..3 {
            let (a, b) = (est[i].s1, est[i].st);
            assert!(a.hi - a.lo < 0.15, "S1[{i}] interval {a:?}");
            covered[i] += usize::from(a.lo <= s1[i] && s1[i] <= a.hi);
            covered[3 + i] += usize::from(b.lo <= st[i] && st[i] <= b.hi);
        }
    }
    eprintln!("bootstrap coverage of 20 (S1 then ST): {covered:?}");
    assert!(covered.iter().all(|&c| c >= 16), "{covered:?}");
}
