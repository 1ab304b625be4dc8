//! Error against cost for the binary collision (docs/numerics.md): the restitution error of a
//! head-on sphere-sphere (e = 0.809) and sphere-wall (e = 0.79) collision on a constant-ratio
//! ladder `dt = t_c / n_c`, `n_c` = 5 ... 160, each beside its wall time per collision, with the observed order
//! and Richardson's extrapolation / Roache's GCI of the three finest steps
//! ([`uq_stats::convergence`]).
//!
//! Two error measures per step, over [`PHASES`] onset phases (where in a step contact begins):
//! the *worst* phase (what a user can rely on, as [`super::collision`] reports it) and the
//! *phase mean*, a smooth function of `dt` (the worst phase jumps from one phase to another as
//! `dt` changes), which is what Richardson extrapolation needs. The GCI case checks the estimate
//! against the exact answer: the extrapolated restitution must match the requested one and the
//! fine-step GCI must cover the fine step's true error (it is meant as a 95 % bound).

use super::collision::{PHASES, measure_pp, measure_pw};
use super::{Record, relative_error};
use uq_stats::convergence::{Behaviour, gci};
use std::time::Instant;

/// `t_c / dt`: a refinement by 2 at every level, from below the coarsest sweep level to 8x the default.
pub const LADDER: [f64; 6] = [5.0, 10.0, 20.0, 40.0, 80.0, 160.0];

/// Worst-phase error allowed at `n_c >= 20` (as [`super::collision::COARSE_TOLERANCE`]).
const TOLERANCE: f64 = 1e-2;
/// Below `n_c = 20`: the collision must stay stable and within 10 %; only its error and cost
/// are reported (second order predicts 16 x 3e-3 = 5 % at `n_c = 5`).
const COARSE_TOLERANCE: f64 = 0.1;
/// The extrapolated restitution against the requested one: the finest step's phase-mean error
/// is a few 1e-5; Richardson must remove most of it.
const EXTRAPOLATION_TOLERANCE: f64 = 1e-5;

/// One step of the ladder.
#[derive(Clone, Copy, Debug)]
pub struct Rung {
    pub n_c: f64,
    pub worst: f64,
    pub mean: f64,
    /// Wall seconds of one collision at this step.
    pub wall_s: f64,
}

/// Measures every step of [`LADDER`].
pub fn rungs(e: f64, measure: fn(f64, f64, f64) -> f64) -> Vec<Rung> {
    LADDER
        .iter()
        .map(|&n_c| {
            let once = || (0..PHASES).map(|k| measure(e, n_c, k as f64 / PHASES as f64)).collect::<Vec<f64>>();
            let t = Instant::now();
            let values = once();
            // A collision takes microseconds: repeat to 20 ms so the time per collision is a
            // measurement, not the clock's resolution (the repeats are bitwise the same).
            let mut repeats = 1;
            while t.elapsed().as_secs_f64() < 0.02 {
                once();
                repeats += 1;
            }
            let wall_s = t.elapsed().as_secs_f64() / (repeats * PHASES) as f64;
            let worst = values.iter().copied().max_by(|a, b| (a - e).abs().total_cmp(&(b - e).abs())).unwrap();
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            Rung { n_c, worst, mean, wall_s }
        })
        .collect()
}

fn records(label: &str, e: f64, measure: fn(f64, f64, f64) -> f64) -> Vec<Record> {
    let t_all = Instant::now();
    let rungs = rungs(e, measure);
    let mut out: Vec<Record> = rungs
        .iter()
        .map(|r| {
            let tolerance = if r.n_c >= 20.0 { TOLERANCE } else { COARSE_TOLERANCE };
            let rel_error = relative_error(e, r.worst);
            Record {
                name: format!("cost {label} e={e} dt=t_c/{}", r.n_c),
                expected: e,
                measured: r.worst,
                rel_error,
                tolerance,
                passed: rel_error <= tolerance,
                wall_s: r.wall_s,
                detail: format!(
                    "worst of {PHASES} phases; phase-mean error {:.3e}; {:.0} steps, {:.2e} wall s per collision",
                    relative_error(e, r.mean),
                    r.n_c,
                    r.wall_s
                ),
            }
        })
        .collect();
    // The three finest: spacing h = 1 / n_c.
    let fine: Vec<&Rung> = rungs.iter().rev().take(3).collect();
    let g = gci([(1.0 / fine[0].n_c, fine[0].mean), (1.0 / fine[1].n_c, fine[1].mean), (1.0 / fine[2].n_c, fine[2].mean)]);
    let true_error = (fine[0].mean - e).abs();
    let rel_error = relative_error(e, g.extrapolated);
    let covered = g.gci >= true_error;
    out.push(Record {
        name: format!("cost {label} e={e} Richardson / GCI (t_c/{}..{})", fine[2].n_c, fine[0].n_c),
        expected: e,
        measured: g.extrapolated,
        rel_error,
        tolerance: EXTRAPOLATION_TOLERANCE,
        passed: g.behaviour == Behaviour::Monotone && rel_error <= EXTRAPOLATION_TOLERANCE && covered,
        wall_s: t_all.elapsed().as_secs_f64(),
        detail: format!(
            "phase means; {}, observed order {:.3}, GCI_fine {:.3e} ({:.3e} relative) covers the true error {:.3e} of t_c/{}: {covered}",
            g.behaviour.as_str(),
            g.p,
            g.gci,
            g.gci_relative,
            true_error,
            fine[0].n_c
        ),
    });
    out
}

/// The sphere-sphere and sphere-wall ladders (`uq verify --only convergence`).
pub fn all() -> Vec<Record> {
    let mut out = records("sphere-sphere", 0.809, measure_pp);
    out.extend(records("sphere-wall", super::collision::PW_RESTITUTION, measure_pw));
    out
}
