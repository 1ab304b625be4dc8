//! A line plot of several series with markers on their points (e.g. error against run time on
//! log axes), with horizontal reference lines (e.g. the experiment's own scatter).

use super::chart::{colour, Axis, Chart, LegendMark, Marker, Series};
use super::svg::Style;

pub struct LinePlot<'a> {
    pub title: &'a str,
    /// The axes' scales and labels; their ranges are fitted to the data.
    pub x: (super::chart::Scale, &'a str),
    pub y: (super::chart::Scale, &'a str),
    pub series: Vec<Series>,
    pub hlines: Vec<Marker>,
}

impl LinePlot<'_> {
    pub fn render(&self) -> String {
        let x = Axis::fit(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)), self.x.0, self.x.1);
        let ys = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).chain(self.hlines.iter().map(|m| m.value));
        let y = Axis::fit(ys, self.y.0, self.y.1);
        let mut chart = Chart::new(self.title, x, y);
        chart.draw_axes();
        for (i, s) in self.series.iter().enumerate() {
            // A log axis cannot show zero or negative values: leave such points out, not clamp them.
            let shown: Vec<(f64, f64)> =
                s.points.iter().copied().filter(|&(a, b)| chart.panel.x.unit(a).is_finite() && chart.panel.y.unit(b).is_finite()).collect();
            let style = Style { stroke: colour(i), stroke_width: 1.8, ..Style::default() };
            chart.line(&shown, style);
            chart.dots(&shown, 3.0, Style { fill: colour(i), ..style });
            chart.legend_entry(&s.label, colour(i), LegendMark::Line);
        }
        for (j, m) in self.hlines.iter().enumerate() {
            let col = colour(self.series.len() + j);
            chart.hline(m.value, Style { stroke: col, stroke_width: 1.5, dash: Some("5 3"), ..Style::default() });
            chart.legend_entry(&m.label, col, LegendMark::Dashed);
        }
        chart.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::super::chart::Scale;
    use super::*;

    #[test]
    fn log_axes_skip_non_positive_points() {
        let p = LinePlot {
            title: "error vs cost",
            x: (Scale::Log10, "wall time [s]"),
            y: (Scale::Log10, "error"),
            series: vec![Series::new("dt/t_c", vec![(1.0, 0.1), (10.0, 0.01), (100.0, 0.0)])],
            hlines: vec![Marker { label: "experiment sd".into(), value: 0.05 }],
        };
        let svg = p.render();
        assert_eq!(svg.matches("<circle").count(), 2, "the zero error has no place on a log axis");
        assert!(svg.contains("stroke-dasharray"));
    }
}
