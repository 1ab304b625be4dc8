//! Coverage of the Sobol intervals from both sides.
//!
//! The intervals are the posterior's (module doc of `gp::sobol`): they say how far the indices
//! of the latent function can be from the point value *given the surrogate's prior*. They are
//! calibrated where the truth is a draw of that prior, and only there can a two-sided check hold
//! them to their stated rate; at a truth smoother than the prior's draws they are wider than the
//! point's error, by an amount these tests measure and bound.
//!
//! **Well specified.** In each of 200 repeats the truth is a fresh draw of a squared-exponential
//! process (300 random Fourier features, length scales 0.35 and 0.6, signal sd 2, mean 35), run
//! at 100 Latin-hypercube points with noise sd 0.4; the surrogate is chosen by evidence as a
//! summary chooses it. The truth's indices are exact: a sum of cosines over the unit square has
//! closed-form conditional expectations (`closed_variance`, checked against a pick-freeze
//! estimate). Each of `S1_1`, `S1_2`, `ST_1`, `ST_2` and the noise share must be covered in
//! 179-198 of 200 repeats, the two-sided 99.9 % binomial band around 190 (an interval half as
//! wide as it should be covers about 135, one twice as wide about 200), and the mean width must
//! be within 20 % of `2 z` times the root mean square error of the point value over the
//! repeats, the width that covers at the stated rate. 200 repeats know that error to about 5 %
//! (1 se); the other 15 % is what the parametric-bootstrap refits overstate the hyperparameters'
//! part by at 100 runs (measured: 1.03-1.17 with them, 0.77-0.90 without). The symmetric rule
//! (1.16-1.28) and an interval twice too wide fail it.
//!
//! **Smoother than the prior.** A plane plus noise: the point is nearly exact and the intervals
//! still carry the process's allowance for structure the runs cannot rule out (a residual of
//! sd ~0.1 at length 0.1 is indistinguishable from noise at 100 runs): measured 1.4-1.5 times
//! the width that covers at the stated rate for the indices (covered 58-59 of 60), 1.9 for the
//! noise share (57 of 60).

#[path = "gp_common/mod.rs"]
mod common;

use uq_stats::gp::{Estimate, Marginal, SobolOptions, select_model, sobol};

const Z2: f64 = 2.0 * 1.959_964;

/// `sum_j Re(A_j exp(i omega_j . x))` with complex amplitudes `A_j`, over the unit square.
struct Cosines {
    omega: Vec<[f64; 2]>,
    amp: Vec<(f64, f64)>,
    mean: f64,
}

type C = (f64, f64);
fn mul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}
fn conj(a: C) -> C {
    (a.0, -a.1)
}
/// `E[exp(i w x)]` for `x` uniform on (0, 1).
fn char_uniform(w: f64) -> C {
    if w.abs() < 1e-12 { (1.0, 0.0) } else { (w.sin() / w, (1.0 - w.cos()) / w) }
}

impl Cosines {
    /// A draw of a zero-mean squared-exponential process of signal sd `sf` and length scales
    /// `ls` with `features` frequencies: `sqrt(sf^2 / F) sum (a_j cos + b_j sin)`, `a, b ~ N(0,1)`.
    fn draw(ls: [f64; 2], sf: f64, mean: f64, features: usize, seed: u64) -> Self {
        let z = common::normals(4 * features, seed);
        let s = sf / (features as f64).sqrt();
        let omega = (0..features).map(|j| [z[4 * j] / ls[0], z[4 * j + 1] / ls[1]]).collect();
        // a cos t + b sin t = Re((a - i b) exp(i t))
        let amp = (0..features).map(|j| (s * z[4 * j + 2], -s * z[4 * j + 3])).collect();
        Cosines { omega, amp, mean }
    }

    fn at(&self, x: &[f64]) -> f64 {
        self.mean
            + self.omega.iter().zip(&self.amp).map(|(w, a)| {
                let t = w[0] * x[0] + w[1] * x[1];
                a.0 * t.cos() - a.1 * t.sin()
            }).sum::<f64>()
    }

    /// `Var E[f | x_u]` for the inputs `u` (`keep[k]`), in closed form: with
    /// `g(x_u) = sum_j B_j prod_{k in u} exp(i w_jk x_k)`, `B_j = A_j prod_{k not in u} c(w_jk)`,
    /// `E[(Re g)^2] = (Re E[g^2] + E[|g|^2]) / 2`, each a double sum of products of `c`.
    fn closed_variance(&self, keep: [bool; 2]) -> f64 {
        let f = self.omega.len();
        let b: Vec<C> = (0..f)
            .map(|j| (0..2).filter(|&k| !keep[k]).fold(self.amp[j], |acc, k| mul(acc, char_uniform(self.omega[j][k]))))
            .collect();
        let all: Vec<C> = (0..f)
            .map(|j| (0..2).filter(|&k| keep[k]).fold(b[j], |acc, k| mul(acc, char_uniform(self.omega[j][k]))))
            .collect();
        let m: f64 = all.iter().map(|c| c.0).sum();
        let (mut sq, mut abs) = (0.0, 0.0);
        for j in 0..f {
            for l in 0..f {
                let (mut p, mut q) = (mul(b[j], b[l]), mul(b[j], conj(b[l])));
                for k in (0..2).filter(|&k| keep[k]) {
                    p = mul(p, char_uniform(self.omega[j][k] + self.omega[l][k]));
                    q = mul(q, char_uniform(self.omega[j][k] - self.omega[l][k]));
                }
                sq += p.0;
                abs += q.0;
            }
        }
        (sq + abs) / 2.0 - m * m
    }

    /// `S1_1, S1_2, ST_1, ST_2` and the variance.
    fn indices(&self) -> ([f64; 4], f64) {
        let v = self.closed_variance([true, true]);
        let (v1, v2) = (self.closed_variance([true, false]), self.closed_variance([false, true]));
        ([v1 / v, v2 / v, 1.0 - v2 / v, 1.0 - v1 / v], v)
    }
}

#[test]
fn closed_form_indices_agree_with_a_pick_freeze_estimate() {
    // the second method: Saltelli/Jansen on 2^17 base samples of one draw (Monte Carlo sd of the
    // indices ~0.003 here, so 0.015 is 5 sd), and the variance against the sample variance
    let f = Cosines::draw([0.35, 0.6], 2.0, 35.0, 300, 77);
    let (exact, v) = f.indices();
    let n = 1 << 17;
    let u = common::normals(4 * n, 78).iter().map(|z| 0.5 * (1.0 + libm::erf(z / 2f64.sqrt()))).collect::<Vec<_>>();
    let (mut fa, mut fb, mut fab) = (vec![0.0; n], vec![0.0; n], [vec![0.0; n], vec![0.0; n]]);
    for j in 0..n {
        let (a, b) = ([u[4 * j], u[4 * j + 1]], [u[4 * j + 2], u[4 * j + 3]]);
        fa[j] = f.at(&a);
        fb[j] = f.at(&b);
        fab[0][j] = f.at(&[b[0], a[1]]);
        fab[1][j] = f.at(&[a[0], b[1]]);
    }
    let mean = (fa.iter().sum::<f64>() + fb.iter().sum::<f64>()) / (2 * n) as f64;
    let var = (fa.iter().chain(&fb).map(|y| (y - mean).powi(2)).sum::<f64>()) / (2 * n - 1) as f64;
    assert!((var / v - 1.0).abs() < 0.02, "variance {var} against closed form {v}");
    for i in 0..2 {
        let s1 = (0..n).map(|j| (fb[j] - mean) * (fab[i][j] - fa[j])).sum::<f64>() / (n as f64 * var);
        let st = (0..n).map(|j| (fa[j] - fab[i][j]).powi(2)).sum::<f64>() / (2.0 * n as f64 * var);
        eprintln!("x{}: S1 {s1:.4} (closed {:.4}), ST {st:.4} (closed {:.4})", i + 1, exact[i], exact[2 + i]);
        assert!((s1 - exact[i]).abs() < 0.015 && (st - exact[2 + i]).abs() < 0.015);
    }
}

struct Tally {
    covered: [usize; 5],
    width: [f64; 5],
    sq: [f64; 5],
    reps: usize,
}

/// Runs `repeats` data sets, split over two threads (the numbers do not depend on the split).
fn tally(repeats: u64, one: impl Fn(u64) -> ([Estimate; 5], [f64; 5]) + Sync) -> Tally {
    let results: Vec<_> = std::thread::scope(|s| {
        let one = &one;
        let halves: Vec<_> = (0..2u64).map(|t| s.spawn(move || (0..repeats).filter(|r| r % 2 == t).map(one).collect::<Vec<_>>())).collect();
        halves.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    let mut t = Tally { covered: [0; 5], width: [0.0; 5], sq: [0.0; 5], reps: results.len() };
    for (est, exact) in &results {
        for j in 0..5 {
            t.covered[j] += usize::from(est[j].contains(exact[j]));
            t.width[j] += (est[j].hi - est[j].lo) / t.reps as f64;
            t.sq[j] += (est[j].value - exact[j]).powi(2) / t.reps as f64;
        }
    }
    t
}

const NAMES: [&str; 5] = ["S1_1", "S1_2", "ST_1", "ST_2", "noise share"];

impl Tally {
    fn ratio(&self, j: usize) -> f64 {
        self.width[j] / (Z2 * self.sq[j].sqrt())
    }
    fn print(&self, what: &str) {
        for j in 0..5 {
            eprintln!(
                "{what}: {}: covered {}/{}, mean width {:.4}, {:.2} of 2 z rmse ({:.4})",
                NAMES[j], self.covered[j], self.reps, self.width[j], self.ratio(j), self.sq[j].sqrt()
            );
        }
    }
}

fn estimates(x: &[f64], y: &[f64], seed: u64) -> [Estimate; 5] {
    let id = |u: f64| u;
    let marginals: Vec<Marginal> = vec![&id; 2];
    let gp = select_model(x, y, 2, &Default::default()).unwrap().chosen;
    let s = sobol(&gp, &marginals, &SobolOptions { base_samples: 8192, seed, ..Default::default() });
    [s.s1[0], s.s1[1], s.st[0], s.st[1], s.noise_share]
}

#[test]
#[ignore = "200 repeats of a selection and its Sobol intervals, about 12 CPU min: .ci/run runs it"]
fn sobol_intervals_cover_prior_draws_from_both_sides() {
    let (n, sd) = (100, 0.4);
    let t = tally(200, |r| {
        let f = Cosines::draw([0.35, 0.6], 2.0, 35.0, 300, 10_000 + r);
        let (idx, v) = f.indices();
        let x = common::latin_hypercube(n, 2, 20_000 + r);
        let z = common::normals(n, 30_000 + r);
        let y: Vec<f64> = x.chunks(2).zip(&z).map(|(p, e)| f.at(p) + sd * e).collect();
        (estimates(&x, &y, r), [idx[0], idx[1], idx[2], idx[3], sd * sd / (sd * sd + v)])
    });
    t.print("prior draws");
    for j in 0..5 {
        assert!((179..=198).contains(&t.covered[j]), "{}: covered {}/200", NAMES[j], t.covered[j]);
        assert!((t.ratio(j) - 1.0).abs() <= 0.20, "{}: width {:.2} of 2 z rmse", NAMES[j], t.ratio(j));
    }
}

#[test]
#[ignore = "60 repeats of a selection and its Sobol intervals, about 4 CPU min: .ci/run runs it"]
fn sobol_intervals_on_a_plane_are_conservative_by_a_bounded_factor() {
    // y = 35 + 2 x1 + x2 + N(0, 0.3^2) on 100 runs: S1 = ST = 0.8, 0.2, noise share
    // 0.09 / (0.09 + 5/12). Covered at least at the stated rate (at least 54 of 60: a 95 %
    // interval falls below with probability 4 %), and at most 2.5 times the width that covers at
    // that rate (measured in the module doc); the bound is what a plane costs, not a target.
    let (n, sd) = (100, 0.3);
    let exact = [0.8, 0.2, 0.8, 0.2, sd * sd / (sd * sd + 5.0 / 12.0)];
    let t = tally(60, |r| {
        let x = common::latin_hypercube(n, 2, 1000 + r);
        let z = common::normals(n, 2000 + r);
        let y: Vec<f64> = x.chunks(2).zip(&z).map(|(p, e)| 35.0 + 2.0 * p[0] + p[1] + sd * e).collect();
        (estimates(&x, &y, r), exact)
    });
    t.print("plane");
    for j in 0..5 {
        assert!(t.covered[j] >= 54, "{}: covered {}/60", NAMES[j], t.covered[j]);
        assert!(t.ratio(j) <= 2.5, "{}: width {:.2} of 2 z rmse", NAMES[j], t.ratio(j));
    }
}
