//! Box-constrained quasi-Newton minimisation: BFGS on the free variables with a projected
//! backtracking line search (Bertsekas 1982; Nocedal & Wright 2006, sections 6.1 and 16.7).
//!
//! At each iterate a variable is *active* when it sits on a bound and its gradient points out of
//! the box; the search direction is `-H g` restricted to the free variables (`H` the BFGS inverse
//! Hessian), the trial points `P(x + t d)` are projected onto the box, and `t` is backtracked
//! (quadratic interpolation, kept in `[0.1 t, 0.5 t]`) until the Armijo condition
//! `f(x_t) <= f(x) + 1e-4 g . (x_t - x)` holds. The BFGS update is skipped when the curvature
//! `s . y` is not positive, which keeps `H` positive definite without a Wolfe search. A variable
//! whose bounds are equal is held. Stops on a projected gradient below `PG_TOL` (infinity norm),
//! a relative decrease below `F_TOL`, or `max_iter` iterations.

/// Projected-gradient tolerance (the function is a negative log likelihood of order `n`).
const PG_TOL: f64 = 1e-5;
/// Relative decrease that counts as no progress (L-BFGS-B's default `factr = 1e7` times eps).
const F_TOL: f64 = 2.2e-9;
const ARMIJO: f64 = 1e-4;
const MAX_BACKTRACKS: usize = 40;

/// The end of a minimisation.
#[derive(Debug, Clone)]
pub struct Minimum {
    pub x: Vec<f64>,
    pub f: f64,
    /// Function evaluations used.
    pub evaluations: usize,
}

/// Minimises `f` (returning the value and gradient, or `None` where it is undefined, which the
/// line search treats as too far) over the box `[lower, upper]` from `x0`, with `h0` as the
/// initial inverse Hessian if given (else the identity, rescaled after the first step). `None`
/// if `f` is undefined at the projected start.
pub fn minimise(
    mut f: impl FnMut(&[f64]) -> Option<(f64, Vec<f64>)>,
    x0: &[f64],
    lower: &[f64],
    upper: &[f64],
    max_iter: usize,
    h0: Option<Vec<Vec<f64>>>,
) -> Option<Minimum> {
    let m = x0.len();
    let project = |x: &mut [f64]| {
        for ((v, lo), hi) in x.iter_mut().zip(lower).zip(upper) {
            *v = v.clamp(*lo, *hi);
        }
    };
    let mut x = x0.to_vec();
    project(&mut x);
    let (mut fx, mut g) = f(&x)?;
    let mut evaluations = 1;
    let mut first = h0.is_none();
    let mut h = h0.unwrap_or_else(|| identity(m));
    for _ in 0..max_iter {
        let active: Vec<bool> = (0..m)
            .map(|i| {
                lower[i] == upper[i] || (x[i] <= lower[i] && g[i] > 0.0) || (x[i] >= upper[i] && g[i] < 0.0)
            })
            .collect();
        let pg = (0..m).filter(|&i| !active[i]).map(|i| g[i].abs()).fold(0.0, f64::max);
        if pg < PG_TOL {
            break;
        }
        let gf: Vec<f64> = (0..m).map(|i| if active[i] { 0.0 } else { g[i] }).collect();
        let mut d: Vec<f64> = (0..m)
            .map(|i| if active[i] { 0.0 } else { -(0..m).map(|j| h[i][j] * gf[j]).sum::<f64>() })
            .collect();
        if dot(&d, &gf) >= 0.0 {
            h = identity(m);
            d = gf.iter().map(|v| -v).collect();
        }
        // the first direction is the raw gradient: cap the step at one unit of the largest move
        let mut t = if first { 1.0 / d.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1.0) } else { 1.0 };
        let mut accepted = None;
        for _ in 0..MAX_BACKTRACKS {
            let mut xt: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + t * b).collect();
            project(&mut xt);
            let step: Vec<f64> = xt.iter().zip(&x).map(|(a, b)| a - b).collect();
            let slope = dot(&g, &step);
            if step.iter().all(|v| *v == 0.0) {
                break;
            }
            evaluations += 1;
            match f(&xt) {
                Some((ft, gt)) if ft <= fx + ARMIJO * slope => {
                    accepted = Some((xt, ft, gt, step));
                    break;
                }
                Some((ft, _)) if ft.is_finite() && slope < 0.0 => {
                    // minimiser of the quadratic through f(x), its slope along the step and f(x_t)
                    let q = -slope * t / (2.0 * (ft - fx - slope));
                    t = q.clamp(0.1 * t, 0.5 * t);
                }
                _ => t *= 0.25,
            }
        }
        let Some((xt, ft, gt, s)) = accepted else { break };
        let y: Vec<f64> = gt.iter().zip(&g).map(|(a, b)| a - b).collect();
        let sy = dot(&s, &y);
        if sy > 1e-10 * norm(&s) * norm(&y) {
            if first {
                // scale the initial inverse Hessian (Nocedal & Wright eq. 6.20)
                let gamma = sy / dot(&y, &y);
                for (i, row) in h.iter_mut().enumerate() {
                    row[i] = gamma;
                }
            }
            bfgs_update(&mut h, &s, &y, sy);
            first = false;
        }
        let decrease = fx - ft;
        x = xt;
        fx = ft;
        g = gt;
        if decrease <= F_TOL * fx.abs().max(1.0) {
            break;
        }
    }
    Some(Minimum { x, f: fx, evaluations })
}

fn identity(m: usize) -> Vec<Vec<f64>> {
    (0..m).map(|i| (0..m).map(|j| if i == j { 1.0 } else { 0.0 }).collect()).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// `H <- (I - rho s y^T) H (I - rho y s^T) + rho s s^T`, `rho = 1 / s.y`.
fn bfgs_update(h: &mut [Vec<f64>], s: &[f64], y: &[f64], sy: f64) {
    let m = s.len();
    let rho = 1.0 / sy;
    let hy: Vec<f64> = (0..m).map(|i| dot(&h[i], y)).collect();
    let yhy = dot(y, &hy);
    for i in 0..m {
        for j in 0..m {
            h[i][j] += (1.0 + rho * yhy) * rho * s[i] * s[j] - rho * (hy[i] * s[j] + s[i] * hy[j]);
        }
    }
}
