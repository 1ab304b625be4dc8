//! Richardson extrapolation and Roache's grid convergence index (GCI) from three levels of a
//! refinement (a time step, a grid spacing), following the procedure of Celik et al. (2008),
//! "Procedure for estimation and reporting of uncertainty due to discretization in CFD
//! applications", J. Fluids Eng. 130, 078001, which reduces to Roache's (1994) formulas when the
//! refinement ratio is constant.
//!
//! With spacings `h1 < h2 < h3` (fine to coarse), values `f1, f2, f3`, `r21 = h2/h1`,
//! `r32 = h3/h2`, `e21 = f2 - f1`, `e32 = f3 - f2`:
//! - the convergence ratio `R = e21 / e32` says how the series behaves: `0 < R < 1` monotone
//!   convergence (the only case where Richardson extrapolation applies), `R < 0` oscillatory,
//!   `R >= 1` divergent;
//! - the observed order `p` solves `p ln r21 = |ln|e32/e21| + q(p)|`,
//!   `q(p) = ln((r21^p - s)/(r32^p - s))`, `s = sign(e32/e21)`, by fixed-point iteration
//!   (`q = 0` and `p = ln(e32/e21)/ln r` for a constant ratio);
//! - the extrapolated value `f_ext = (r21^p f1 - f2)/(r21^p - 1)`;
//! - the fine-level GCI `Fs |e21| / (r21^p - 1)` with the safety factor `Fs = 1.25` for three or
//!   more levels, given here in the output's units and relative to `|f1|`.

/// Roache's safety factor for a study of three or more levels.
pub const SAFETY_FACTOR: f64 = 1.25;

/// How three levels of a refinement behave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Behaviour {
    /// `0 < R < 1`: the changes shrink with the spacing; Richardson extrapolation applies.
    Monotone,
    /// `R < 0`: the changes alternate in sign; no order can be observed.
    Oscillatory,
    /// `R >= 1` (or `e32 = 0 != e21`): the changes do not shrink with the spacing.
    Divergent,
    /// `e21 = e32 = 0`: the three values agree exactly; the error is below what they resolve.
    Unchanged,
}

impl Behaviour {
    pub fn as_str(self) -> &'static str {
        match self {
            Behaviour::Monotone => "monotone",
            Behaviour::Oscillatory => "oscillatory",
            Behaviour::Divergent => "divergent",
            Behaviour::Unchanged => "unchanged",
        }
    }
}

/// The three-level estimate. Every number but the inputs is NaN unless `behaviour` is monotone
/// (`gci` is 0 for unchanged values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gci {
    /// Spacings, fine to coarse.
    pub h: [f64; 3],
    /// Values at those spacings.
    pub f: [f64; 3],
    pub r21: f64,
    pub r32: f64,
    /// `R = e21 / e32`.
    pub ratio: f64,
    pub behaviour: Behaviour,
    /// The observed order.
    pub p: f64,
    /// Richardson's extrapolation to zero spacing.
    pub extrapolated: f64,
    /// `Fs |e21| / (r21^p - 1)`, in the output's units.
    pub gci: f64,
    /// `gci / |f1|`.
    pub gci_relative: f64,
}

/// The GCI of three levels `(h, f)` given in any order; the spacings must be positive and distinct.
pub fn gci(levels: [(f64, f64); 3]) -> Gci {
    let mut l = levels;
    l.sort_by(|a, b| a.0.total_cmp(&b.0));
    let ([h1, h2, h3], [f1, f2, f3]) = ([l[0].0, l[1].0, l[2].0], [l[0].1, l[1].1, l[2].1]);
    assert!(h1 > 0.0 && h1 < h2 && h2 < h3, "spacings must be positive and distinct: {h1}, {h2}, {h3}");
    let (r21, r32) = (h2 / h1, h3 / h2);
    let (e21, e32) = (f2 - f1, f3 - f2);
    let ratio = e21 / e32;
    let nan = f64::NAN;
    let mut out = Gci { h: [h1, h2, h3], f: [f1, f2, f3], r21, r32, ratio, behaviour: Behaviour::Monotone, p: nan, extrapolated: nan, gci: nan, gci_relative: nan };
    out.behaviour = if e21 == 0.0 && e32 == 0.0 {
        Behaviour::Unchanged
    } else if e32 == 0.0 || ratio >= 1.0 {
        Behaviour::Divergent
    } else if ratio < 0.0 {
        Behaviour::Oscillatory
    } else if ratio == 0.0 {
        // e21 = 0 != e32: the two finest agree exactly, an infinite order; f1 is the estimate.
        out.p = f64::INFINITY;
        out.extrapolated = f1;
        out.gci = 0.0;
        out.gci_relative = 0.0;
        return out;
    } else {
        Behaviour::Monotone
    };
    match out.behaviour {
        Behaviour::Unchanged => {
            out.extrapolated = f1;
            out.gci = 0.0;
            out.gci_relative = 0.0;
        }
        Behaviour::Monotone => {
            let p = observed_order(r21, r32, e21, e32);
            let rp = r21.powf(p);
            out.p = p;
            out.extrapolated = (rp * f1 - f2) / (rp - 1.0);
            out.gci = SAFETY_FACTOR * e21.abs() / (rp - 1.0);
            out.gci_relative = out.gci / f1.abs();
        }
        Behaviour::Oscillatory | Behaviour::Divergent => {}
    }
    out
}

/// Celik et al.'s fixed-point iteration for the order of a monotone series (`e32/e21 > 1`).
fn observed_order(r21: f64, r32: f64, e21: f64, e32: f64) -> f64 {
    let log_ratio = (e32 / e21).abs().ln();
    let s = (e32 / e21).signum();
    let step = |p: f64| (log_ratio + ((r21.powf(p) - s) / (r32.powf(p) - s)).ln()).abs() / r21.ln();
    let mut p = log_ratio / r21.ln();
    for _ in 0..200 {
        let next = step(p);
        if (next - p).abs() <= 1e-14 * next.abs().max(1.0) {
            return next;
        }
        p = next;
    }
    p
}

/// The GCI of every three consecutive levels of a series `(h, f)` (any order), finest first: the
/// first is the estimate for the finest level, the others show whether the order holds over the
/// series (the asymptotic range). Empty for fewer than three levels.
pub fn gci_series(levels: &[(f64, f64)]) -> Vec<Gci> {
    let mut l = levels.to_vec();
    l.sort_by(|a, b| a.0.total_cmp(&b.0));
    l.windows(3).map(|w| gci([w[0], w[1], w[2]])).collect()
}

/// Whether the spacings `h` (ascending) form a constant-ratio refinement within relative `tol`.
pub fn constant_ratio(h: &[f64], tol: f64) -> bool {
    let r: Vec<f64> = h.windows(2).map(|w| w[1] / w[0]).collect();
    r.iter().all(|x| (x / r[0] - 1.0).abs() <= tol)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructed_second_order_series_is_exact() {
        // f = 3 + 0.5 h^2 at h = 0.1, 0.2, 0.4: p = 2, f_ext = 3, GCI = 1.25 |e21| / 3.
        let f = |h: f64| 3.0 + 0.5 * h * h;
        let g = gci([(0.4, f(0.4)), (0.1, f(0.1)), (0.2, f(0.2))]);
        assert_eq!(g.behaviour, Behaviour::Monotone);
        assert!((g.p - 2.0).abs() < 1e-10, "{}", g.p);
        assert!((g.extrapolated - 3.0).abs() < 1e-12, "{}", g.extrapolated);
        assert!((g.gci - 1.25 * (f(0.2) - f(0.1)) / 3.0).abs() < 1e-14);
    }

    #[test]
    fn non_constant_ratio_recovers_the_order() {
        // f = 1 - 2 h^1.5 at h = 1, 1.5, 2 (r21 = 1.5, r32 = 4/3): the iteration finds p = 1.5.
        let f = |h: f64| 1.0 - 2.0 * h.powf(1.5);
        let g = gci([(1.0, f(1.0)), (1.5, f(1.5)), (2.0, f(2.0))]);
        assert!((g.p - 1.5).abs() < 1e-9, "{}", g.p);
        assert!((g.extrapolated - 1.0).abs() < 1e-9, "{}", g.extrapolated);
    }

    #[test]
    fn nparc_worked_example() {
        // NASA NPARC's example of Roache's method (r = 2): f = 0.970500, 0.968540, 0.961780 give
        // p = 1.786170, f_ext = 0.971300, GCI_12 = 0.103 % (to the digits the example prints).
        let g = gci([(1.0, 0.970500), (2.0, 0.968540), (4.0, 0.961780)]);
        assert!((g.p - 1.786170).abs() < 5e-7, "{}", g.p);
        assert!((g.extrapolated - 0.971300).abs() < 5e-7, "{}", g.extrapolated);
        assert!((g.gci_relative - 0.001031).abs() < 5e-7, "{}", g.gci_relative);
    }

    #[test]
    fn celik_table_1_example() {
        // Celik et al. (2008), table 1, first column: N = 18000, 8000, 4500 cells in 2-D
        // (h ~ N^-1/2), phi = 6.063, 5.972, 5.863; printed p = 1.53, phi_ext = 6.1685,
        // GCI_fine = 2.2 %.
        let h = |n: f64| n.powf(-0.5);
        let g = gci([(h(18000.0), 6.063), (h(8000.0), 5.972), (h(4500.0), 5.863)]);
        assert!((g.r21 - 1.5).abs() < 1e-12 && (g.r32 - 4.0 / 3.0).abs() < 1e-12);
        assert!((g.p - 1.53).abs() < 0.005, "{}", g.p);
        assert!((g.extrapolated - 6.1685).abs() < 0.00005, "{}", g.extrapolated);
        assert!((100.0 * g.gci_relative - 2.2).abs() < 0.05, "{}", g.gci_relative);
    }

    #[test]
    fn behaviour_is_named_when_richardson_does_not_apply() {
        assert_eq!(gci([(1.0, 1.0), (2.0, 1.2), (4.0, 1.1)]).behaviour, Behaviour::Oscillatory);
        assert_eq!(gci([(1.0, 1.0), (2.0, 1.2), (4.0, 1.3)]).behaviour, Behaviour::Divergent);
        assert_eq!(gci([(1.0, 1.0), (2.0, 1.0), (4.0, 1.0)]).behaviour, Behaviour::Unchanged);
        assert!(gci([(1.0, 1.0), (2.0, 1.2), (4.0, 1.1)]).gci.is_nan());
        let series = gci_series(&[(8.0, 5.0), (1.0, 1.0), (2.0, 2.0), (4.0, 3.0)]);
        assert_eq!(series.len(), 2);
        assert_eq!(series[0].h, [1.0, 2.0, 4.0]);
        assert!(constant_ratio(&[1.0, 2.0, 4.0, 8.0], 1e-9) && !constant_ratio(&[1.0, 2.0, 3.0], 0.01));
    }
}
