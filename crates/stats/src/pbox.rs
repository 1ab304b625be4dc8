//! The probability box of a nested design, and the area metric against it (Ferson, Kreinovich,
//! Ginzburg, Myers & Sentz 2003; Ferson, Oberkampf & Ginzburg 2008; Oberkampf & Roy 2010, ch. 13).
//!
//! An outer sample draws what is fixed but unknown in the experiment (the material's parameters,
//! the apparatus); its inner runs vary what varies from trial to trial (the placement, the
//! discharge's chaos). Each outer sample `g` then has an inner empirical CDF `F_g`, a
//! prediction of the experiment's trial-to-trial distribution were the unknowns at that sample.
//! The family's pointwise quantiles bound the prediction: at every `x` the p-box runs from the
//! `(1 - c)/2` to the `(1 + c)/2` type-7 quantile of `{F_g(x)}`. A min/max envelope (`c = 1`)
//! widens with every outer sample and, given enough of them, holds any data; the central
//! quantiles converge instead to a band that holds a fraction `c` of the unknowns' predictions.
//!
//! The area metric of a reference CDF `G` against the p-box is the area of `G` outside it,
//! `d = int max(0, G - F_hi) + max(0, F_lo - G) dx`: zero when `G` lies inside, and, for a p-box
//! of one CDF, the area metric of [`crate::area_metric`].
//!
//! The bounds are step functions: between consecutive knots (every distinct inner value) each
//! `F_g` is constant, so are their quantiles, and the area is integrated exactly piece by piece
//! with `G`'s antiderivative, as [`crate::area_metric`] does.

use crate::Distribution;
use crate::describe::quantile_sorted;

/// The p-box of a family of empirical CDFs.
#[derive(Debug, Clone, PartialEq)]
pub struct PBox {
    /// The central fraction of the family the bounds hold, pointwise.
    pub coverage: f64,
    /// Outer samples (inner CDFs).
    pub groups: usize,
    /// The knots, ascending: every distinct inner value.
    pub x: Vec<f64>,
    /// On `[x[i], x[i + 1])` (the last piece to `+inf`) the lower CDF bound; 0 left of `x[0]`.
    pub cdf_lo: Vec<f64>,
    /// The upper CDF bound on the same pieces.
    pub cdf_hi: Vec<f64>,
}

impl PBox {
    /// The p-box holding the central `coverage` of the inner CDFs of `groups` (each the inner
    /// values of one outer sample; empty groups and non-finite values are left out). `None`
    /// when fewer than two groups have values.
    pub fn new(groups: &[Vec<f64>], coverage: f64) -> Option<PBox> {
        let sorted: Vec<Vec<f64>> = groups
            .iter()
            .map(|g| {
                let mut v: Vec<f64> = g.iter().copied().filter(|x| x.is_finite()).collect();
                v.sort_unstable_by(f64::total_cmp);
                v
            })
            .filter(|v| !v.is_empty())
            .collect();
        if sorted.len() < 2 {
            return None;
        }
        let mut x: Vec<f64> = sorted.iter().flatten().copied().collect();
        x.sort_unstable_by(f64::total_cmp);
        x.dedup();
        let (p_lo, p_hi) = ((1.0 - coverage) / 2.0, (1.0 + coverage) / 2.0);
        let mut next = vec![0usize; sorted.len()];
        let mut at = vec![0.0; sorted.len()];
        let (mut cdf_lo, mut cdf_hi) = (Vec::with_capacity(x.len()), Vec::with_capacity(x.len()));
        for &knot in &x {
            for ((g, i), f) in sorted.iter().zip(next.iter_mut()).zip(at.iter_mut()) {
                while *i < g.len() && g[*i] <= knot {
                    *i += 1;
                }
                *f = *i as f64 / g.len() as f64;
            }
            let mut values = at.clone();
            values.sort_unstable_by(f64::total_cmp);
            cdf_lo.push(quantile_sorted(&values, p_lo));
            cdf_hi.push(quantile_sorted(&values, p_hi));
        }
        Some(PBox { coverage, groups: sorted.len(), x, cdf_lo, cdf_hi })
    }

    /// The bounds `(F_lo(t), F_hi(t))` at `t` (right-continuous).
    pub fn bounds_at(&self, t: f64) -> (f64, f64) {
        match self.x.partition_point(|&k| k <= t) {
            0 => (0.0, 0.0),
            i => (self.cdf_lo[i - 1], self.cdf_hi[i - 1]),
        }
    }

    /// The area of `reference`'s CDF outside the p-box.
    pub fn area_outside(&self, reference: &Distribution) -> f64 {
        let n = self.x.len();
        // left of the first knot both bounds are 0: G's excess is int G = C(x_0); right of the
        // last both are 1: nothing exceeds them, and nothing falls below unless G < 1, by
        // int_x^inf (1 - G) = mean - x + C(x)
        let c_first = reference.cdf_integral(self.x[0]);
        let last = self.x[n - 1];
        let mut area = c_first + (reference.mean() - last + reference.cdf_integral(last));
        for k in 0..n - 1 {
            let (x1, x2) = (self.x[k], self.x[k + 1]);
            area += excess(reference, self.cdf_hi[k], x1, x2) + deficit(reference, self.cdf_lo[k], x1, x2);
        }
        area
    }
}

/// `int_{x1}^{x2} max(0, G - level) dx` for the increasing `G` of `d`.
fn excess(d: &Distribution, level: f64, x1: f64, x2: f64) -> f64 {
    if d.cdf(x2) <= level {
        return 0.0;
    }
    let from = if d.cdf(x1) >= level { x1 } else { d.quantile(level).clamp(x1, x2) };
    (d.cdf_integral(x2) - d.cdf_integral(from) - level * (x2 - from)).max(0.0)
}

/// `int_{x1}^{x2} max(0, level - G) dx`.
fn deficit(d: &Distribution, level: f64, x1: f64, x2: f64) -> f64 {
    if d.cdf(x1) >= level {
        return 0.0;
    }
    let to = if d.cdf(x2) <= level { x2 } else { d.quantile(level).clamp(x1, x2) };
    (level * (to - x1) - (d.cdf_integral(to) - d.cdf_integral(x1))).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Normal, area_metric};

    fn normal(mean: f64, sd: f64) -> Distribution {
        Distribution::Normal(Normal::new("reference", mean, sd).unwrap())
    }

    /// `n` points at the normal quantiles `(i + 0.5) / n` of `N(mean, 1)`: their empirical
    /// CDF's mean is `mean` exactly, by symmetry.
    fn grid(mean: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| mean + crate::normal::quantile((i as f64 + 0.5) / n as f64)).collect()
    }

    /// The area of `G` outside the bounds by the midpoint rule, piece by piece between the
    /// knots (so no cell straddles a jump of the bounds) and over `[lo, x_0]`, `[x_last, hi]`: a
    /// second method, sharing nothing with the piecewise integration but `bounds_at`.
    fn area_by_quadrature(b: &PBox, d: &Distribution, lo: f64, hi: f64) -> f64 {
        let mut edges = vec![lo];
        edges.extend(&b.x);
        edges.push(hi);
        let m = 20_000;
        edges
            .windows(2)
            .map(|w| {
                let h = (w[1] - w[0]) / m as f64;
                (0..m)
                    .map(|i| {
                        let t = w[0] + (i as f64 + 0.5) * h;
                        let (f_lo, f_hi) = b.bounds_at(t);
                        let g = d.cdf(t);
                        ((g - f_hi).max(0.0) + (f_lo - g).max(0.0)) * h
                    })
                    .sum::<f64>()
            })
            .sum()
    }

    #[test]
    fn identical_groups_give_the_area_metric_of_their_sample() {
        let x = vec![1.0, 2.5, 3.0, 4.2, 7.0];
        let b = PBox::new(&[x.clone(), x.clone(), x.clone()], 0.9).unwrap();
        assert_eq!(b.cdf_lo, b.cdf_hi);
        let d = normal(3.5, 1.2);
        let (a, m) = (b.area_outside(&d), area_metric(&x, &d));
        assert!((a - m).abs() < 1e-12, "{a} against {m}");
    }

    #[test]
    fn a_reference_inside_the_box_has_no_area_outside_it() {
        // groups N(-3, 1) ... N(3, 1): the min/max envelope holds N(0, 1) but for the tails
        // beyond the grids' ends, where the bounds are 0 or 1
        let groups: Vec<Vec<f64>> = (-3..=3).map(|m| grid(m as f64, 4000)).collect();
        let b = PBox::new(&groups, 1.0).unwrap();
        let a = b.area_outside(&normal(0.0, 1.0));
        assert!(a < 1e-3, "{a}");
    }

    #[test]
    fn outside_the_box_the_area_is_the_distance_to_the_nearest_quantile_bound() {
        // 10 groups N(mu_g, 1), mu_g = 0, 0.1, ..., 0.9; reference N(3, 1), right of them all,
        // so its CDF lies below every F_g and below F_lo. At each x the F_g are ordered by mu_g
        // (the largest mu the smallest F), so the type-7 5 % quantile of 10 values,
        // h = 9 * 0.05 = 0.45, is 0.55 F_(mu 0.9) + 0.45 F_(mu 0.8): the CDF of a mixture with
        // mean 0.855. The area between two CDFs one of which lies below the other is the
        // difference of their means, 3 - 0.855. Tolerance 2e-4: the grids' ends (3.7 sd from
        // the means) leave G's lower tail uncovered, about 1e-4 of area.
        let groups: Vec<Vec<f64>> = (0..10).map(|g| grid(0.1 * g as f64, 4000)).collect();
        let b = PBox::new(&groups, 0.9).unwrap();
        let d = normal(3.0, 1.0);
        let a = b.area_outside(&d);
        assert!((a - (3.0 - 0.855)).abs() < 2e-4, "{a}");
        // on the left the upper bound's 95 % quantile, h = 8.55: 0.45 F_(mu 0.1) + 0.55 F_(mu 0)
        let a = b.area_outside(&normal(-2.0, 1.0));
        assert!((a - (0.045 + 2.0)).abs() < 2e-4, "{a}");
    }

    #[test]
    fn the_piecewise_area_agrees_with_quadrature_where_the_reference_crosses_the_bounds() {
        // few, scattered inner values and a reference wider than the family: it leaves the box
        // in both tails and crosses each bound inside pieces
        let groups = vec![
            vec![34.1, 35.0, 36.2, 36.9, 38.4],
            vec![31.7, 33.3, 33.9, 35.2],
            vec![36.5, 37.0, 39.8, 40.2, 41.0],
            vec![33.0, 35.5, 35.6, 37.7, 38.0],
        ];
        let d = normal(36.0, 3.0);
        for coverage in [1.0, 0.9, 0.5] {
            let b = PBox::new(&groups, coverage).unwrap();
            let (a, q) = (b.area_outside(&d), area_by_quadrature(&b, &d, 16.0, 56.0));
            // the midpoint rule's error where G crosses a bound inside a piece (a kink) is O(h^2),
            // h <= 2e-4 here, and on the smooth rest O(h^2 G'); the tails past 6.7 sd add 1e-11
            assert!((a - q).abs() < 1e-6, "coverage {coverage}: {a} against {q}");
            assert!(a > 0.1, "coverage {coverage}: {a}");
        }
        // a narrower band leaves no less outside it: the same at 0.9 as at 1 (the reference
        // leaves the box only in the tails, where every inner CDF is 0 or 1), more at 0.5
        let area = |c| PBox::new(&groups, c).unwrap().area_outside(&d);
        assert!(area(1.0) <= area(0.9) && area(0.9) < area(0.5), "{} {} {}", area(1.0), area(0.9), area(0.5));
    }

    #[test]
    fn one_group_is_no_box() {
        assert!(PBox::new(&[vec![1.0, 2.0]], 0.9).is_none());
        assert!(PBox::new(&[vec![1.0, 2.0], vec![]], 0.9).is_none());
    }
}
