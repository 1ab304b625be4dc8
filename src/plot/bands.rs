//! Small multiples of curves with bands: one panel per input, sharing the y axis (the main
//! effects `E[y | x_i]` of a surrogate, with their pointwise intervals).

use super::chart::{Axis, Scale, SmallMultiples, colour};
use super::svg::Style;

/// One panel's curve: `x`, the curve `y` and its band `[lo, hi]` at each `x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

pub struct BandGrid<'a> {
    pub title: &'a str,
    pub y_label: &'a str,
    pub panels: Vec<Curve>,
}

impl BandGrid<'_> {
    pub fn render(&self) -> String {
        let mut grid = SmallMultiples::new(self.title, self.panels.len());
        // One y axis for every panel: the inputs' effects are read against each other.
        let all = self.panels.iter().flat_map(|c| c.lo.iter().chain(&c.hi).chain(&c.y).copied());
        let y_axis = Axis::fit(all, Scale::Linear, self.y_label);
        let band = Style { stroke: "none", fill: colour(0), opacity: 0.25, ..Style::default() };
        let line = Style { stroke: colour(0), stroke_width: 1.8, ..Style::default() };
        for (k, c) in self.panels.iter().enumerate() {
            let x = Axis::fit(c.x.iter().copied(), Scale::Linear, &c.label);
            let panel = grid.panel(k, x, y_axis.clone());
            let pts: Vec<(f64, f64, f64)> = c.x.iter().zip(&c.lo).zip(&c.hi).map(|((&x, &lo), &hi)| (x, lo, hi)).collect();
            panel.band(&mut grid.page, &pts, band);
            let mean: Vec<(f64, f64)> = c.x.iter().copied().zip(c.y.iter().copied()).collect();
            panel.line(&mut grid.page, &mean, line);
        }
        grid.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_band_and_one_curve_per_panel() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let curve = |label: &str, slope: f64| Curve {
            label: label.into(),
            x: x.clone(),
            y: x.iter().map(|v| slope * v).collect(),
            lo: x.iter().map(|v| slope * v - 1.0).collect(),
            hi: x.iter().map(|v| slope * v + 1.0).collect(),
        };
        let svg = BandGrid { title: "main effects", y_label: "y", panels: vec![curve("a", 1.0), curve("b", -1.0)] }.render();
        assert_eq!(svg.matches("<polygon").count(), 2);
        // each panel's curve, beside the frame's and grid's lines
        assert_eq!(svg.matches("stroke-width=\"1.8\"").count(), 2);
        assert!(svg.contains(">a</text>") && svg.contains(">b</text>"));
    }
}
