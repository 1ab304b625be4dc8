//! Empirical CDFs as steps, beside reference CDFs as curves (the experiment's assumed
//! distribution): the area between them is the area metric.

use super::chart::{colour, Axis, Chart, LegendAt, LegendMark, Scale, Series};
use super::svg::Style;

pub struct CdfPlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    /// Samples drawn as empirical CDF steps: (label, values).
    pub samples: Vec<(String, Vec<f64>)>,
    /// Reference CDFs drawn as curves.
    pub curves: Vec<Series>,
}

/// The points of the empirical CDF's staircase of the finite `values`.
pub fn ecdf_steps(values: &[f64]) -> Vec<(f64, f64)> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let mut pts = Vec::with_capacity(2 * v.len());
    for (i, x) in v.iter().enumerate() {
        pts.push((*x, i as f64 / n));
        pts.push((*x, (i + 1) as f64 / n));
    }
    pts
}

impl CdfPlot<'_> {
    pub fn render(&self) -> String {
        let steps: Vec<Vec<(f64, f64)>> = self.samples.iter().map(|(_, v)| ecdf_steps(v)).collect();
        let xs = steps
            .iter()
            .flatten()
            .map(|p| p.0)
            .chain(self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
        let x = Axis::fit(xs, Scale::Linear, self.x_label);
        let y = Axis::new(0.0, 1.0, Scale::Linear, "cumulative probability");
        let mut chart = Chart::new(self.title, x, y);
        // A CDF is near 1 on the right: the bottom-right corner is free.
        chart.legend_at = LegendAt::BottomRight;
        chart.draw_axes();
        for (i, c) in self.curves.iter().enumerate() {
            let col = colour(self.samples.len() + i);
            chart.line(&c.points, Style { stroke: col, stroke_width: 2.0, dash: Some("6 3"), ..Style::default() });
            chart.legend_entry(&c.label, col, LegendMark::Dashed);
        }
        for (i, ((label, _), s)) in self.samples.iter().zip(&steps).enumerate() {
            // Extend the staircase to the axis ends so it reads as a CDF, not a fragment.
            let mut pts = s.clone();
            if let (Some(first), Some(last)) = (s.first(), s.last()) {
                pts.insert(0, (chart.panel.x.lo.min(first.0), 0.0));
                pts.push((chart.panel.x.hi.max(last.0), 1.0));
            }
            chart.line(&pts, Style { stroke: colour(i), stroke_width: 1.8, ..Style::default() });
            chart.legend_entry(label, colour(i), LegendMark::Line);
        }
        chart.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecdf_rises_by_one_over_n_at_each_value() {
        let s = ecdf_steps(&[3.0, 1.0, f64::NAN, 2.0]);
        assert_eq!(s, vec![(1.0, 0.0), (1.0, 1.0 / 3.0), (2.0, 1.0 / 3.0), (2.0, 2.0 / 3.0), (3.0, 2.0 / 3.0), (3.0, 1.0)]);
    }
}
