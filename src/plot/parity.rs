//! Predicted against observed, with each prediction's interval and the line `y = x`: how well a
//! surrogate's leave-one-out predictions match the runs they left out.

use super::chart::{Axis, Chart, Scale, colour};
use super::svg::Style;

pub struct Parity<'a> {
    pub title: &'a str,
    pub label: &'a str,
    /// `(observed, predicted, lo, hi)` per point.
    pub points: Vec<(f64, f64, f64, f64)>,
}

impl Parity<'_> {
    pub fn render(&self) -> String {
        let finite = self.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
        let span = || finite.clone().flat_map(|p| [p.0, p.1, p.2, p.3]);
        // The same range on both axes, so the diagonal is the diagonal.
        let x = Axis::fit(span(), Scale::Linear, &format!("observed {}", self.label));
        let y = Axis::fit(span(), Scale::Linear, &format!("predicted {}", self.label));
        let mut chart = Chart::new(self.title, x.clone(), y);
        chart.draw_axes();
        chart.line(&[(x.lo, x.lo), (x.hi, x.hi)], Style { stroke: "#777777", dash: Some("4 3"), ..Style::default() });
        let bar = Style { stroke: colour(0), stroke_width: 1.1, opacity: 0.6, ..Style::default() };
        for p in finite.clone().filter(|p| p.2.is_finite() && p.3.is_finite()) {
            let px = chart.px(p.0);
            chart.svg.line(px, chart.py(p.2), px, chart.py(p.3), bar);
        }
        let dots: Vec<(f64, f64)> = finite.map(|p| (p.0, p.1)).collect();
        chart.dots(&dots, 2.5, Style { stroke: "none", fill: colour(0), ..Style::default() });
        chart.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dot_and_a_bar_per_point_and_the_diagonal() {
        let points = (0..5).map(|i| (i as f64, i as f64 + 0.1, i as f64 - 1.0, i as f64 + 1.0)).collect();
        let svg = Parity { title: "loo", label: "y", points }.render();
        assert_eq!(svg.matches("<circle").count(), 5);
        assert_eq!(svg.matches("stroke-width=\"1.1\"").count(), 5, "one bar per point");
        assert!(svg.contains("stroke-dasharray=\"4 3\""), "the diagonal");
    }
}
