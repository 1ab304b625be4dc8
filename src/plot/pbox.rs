//! A p-box: the family of inner empirical CDFs (one per outer sample), the band their pointwise
//! quantiles bound, and a reference CDF (the experiment's) against it.

use super::cdf::ecdf_steps;
use super::chart::{Axis, Chart, LegendAt, LegendMark, Scale, Series, colour};
use super::svg::Style;

pub struct PBoxPlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    /// The inner values of each outer sample.
    pub inner: &'a [Vec<f64>],
    /// The bounds as steps: on `[x[i], x[i + 1])` they are `cdf_lo[i]`, `cdf_hi[i]`.
    pub x: &'a [f64],
    pub cdf_lo: &'a [f64],
    pub cdf_hi: &'a [f64],
    pub band_label: String,
    pub reference: Option<Series>,
}

/// The staircase `(x, lo, hi)` of step bounds, from `left` (both 0) to `right` (the last
/// piece's values held).
pub fn band_steps(x: &[f64], lo: &[f64], hi: &[f64], left: f64, right: f64) -> Vec<(f64, f64, f64)> {
    let mut pts = vec![(left.min(x[0]), 0.0, 0.0)];
    let (mut prev_lo, mut prev_hi) = (0.0, 0.0);
    for i in 0..x.len() {
        pts.push((x[i], prev_lo, prev_hi));
        pts.push((x[i], lo[i], hi[i]));
        (prev_lo, prev_hi) = (lo[i], hi[i]);
    }
    pts.push((right.max(x[x.len() - 1]), prev_lo, prev_hi));
    pts
}

impl PBoxPlot<'_> {
    pub fn render(&self) -> String {
        let xs = self
            .inner
            .iter()
            .flatten()
            .copied()
            .chain(self.reference.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
        let x_axis = Axis::fit(xs, Scale::Linear, self.x_label);
        let y_axis = Axis::new(0.0, 1.0, Scale::Linear, "cumulative probability");
        let mut chart = Chart::new(self.title, x_axis, y_axis);
        chart.legend_at = LegendAt::BottomRight;
        chart.draw_axes();
        let (left, right) = (chart.panel.x.lo, chart.panel.x.hi);
        let band = band_steps(self.x, self.cdf_lo, self.cdf_hi, left, right);
        let fill = Style { stroke: "none", fill: colour(0), opacity: 0.22, ..Style::default() };
        chart.panel.band(&mut chart.svg, &band, fill);
        chart.legend_entry(&self.band_label, colour(0), LegendMark::Box);
        let thin = Style { stroke: "#777777", stroke_width: 0.8, opacity: 0.8, ..Style::default() };
        for values in self.inner {
            let mut pts = ecdf_steps(values);
            if let (Some(first), Some(last)) = (pts.first().copied(), pts.last().copied()) {
                pts.insert(0, (left.min(first.0), 0.0));
                pts.push((right.max(last.0), 1.0));
            }
            chart.line(&pts, thin);
        }
        chart.legend_entry("inner CDF, one per outer sample", "#777777", LegendMark::Line);
        let edge = Style { stroke: colour(0), stroke_width: 1.8, ..Style::default() };
        chart.line(&band.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>(), edge);
        chart.line(&band.iter().map(|p| (p.0, p.2)).collect::<Vec<_>>(), edge);
        if let Some(r) = &self.reference {
            let col = colour(1);
            chart.line(&r.points, Style { stroke: col, stroke_width: 2.0, dash: Some("6 3"), ..Style::default() });
            chart.legend_entry(&r.label, col, LegendMark::Dashed);
        }
        chart.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_is_a_staircase_through_every_knot() {
        let pts = band_steps(&[1.0, 2.0, 4.0], &[0.0, 0.2, 1.0], &[0.5, 0.9, 1.0], 0.0, 5.0);
        assert_eq!(
            pts,
            vec![
                (0.0, 0.0, 0.0),
                (1.0, 0.0, 0.0),
                (1.0, 0.0, 0.5),
                (2.0, 0.0, 0.5),
                (2.0, 0.2, 0.9),
                (4.0, 0.2, 0.9),
                (4.0, 1.0, 1.0),
                (5.0, 1.0, 1.0)
            ]
        );
    }

    #[test]
    fn one_band_one_line_per_inner_cdf_and_the_reference() {
        let inner = vec![vec![1.0, 2.0], vec![1.5, 3.0], vec![2.5, 2.6]];
        let svg = PBoxPlot {
            title: "p-box",
            x_label: "y",
            inner: &inner,
            x: &[1.0, 2.0, 3.0],
            cdf_lo: &[0.0, 0.5, 1.0],
            cdf_hi: &[0.5, 1.0, 1.0],
            band_label: "90 % band".into(),
            reference: Some(Series::new("experiment", vec![(0.0, 0.0), (4.0, 1.0)])),
        }
        .render();
        assert_eq!(svg.matches("<polygon").count(), 1);
        assert_eq!(svg.matches("stroke-width=\"0.8\"").count(), 3);
        assert!(svg.contains("90 % band") && svg.contains(">experiment</text>"));
    }
}
