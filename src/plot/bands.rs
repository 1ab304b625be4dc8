//! Small multiples of curves with bands: one panel per input, sharing the y axis (the main
//! effects `E[y | x_i]` of a surrogate, with their pointwise intervals).

use super::chart::{Axis, MARGIN_LEFT, Panel, Scale, colour};
use super::svg::{Anchor, Style, Svg};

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

const COLUMNS: usize = 3;
const PANEL_W: f64 = 300.0;
const PANEL_H: f64 = 230.0;
const TITLE_H: f64 = 16.0;

impl BandGrid<'_> {
    pub fn render(&self) -> String {
        let cols = COLUMNS.min(self.panels.len()).max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let width = PANEL_W * cols as f64;
        let mut page = Svg::new(width, PANEL_H * rows as f64 + TITLE_H);
        page.text(width / 2.0, 20.0, self.title, 14.0, Anchor::Middle, 0.0);
        // One y axis for every panel: the inputs' effects are read against each other.
        let all = self.panels.iter().flat_map(|c| c.lo.iter().chain(&c.hi).chain(&c.y).copied());
        let y_axis = Axis::fit(all, Scale::Linear, self.y_label);
        let band = Style { stroke: "none", fill: colour(0), opacity: 0.25, ..Style::default() };
        let line = Style { stroke: colour(0), stroke_width: 1.8, ..Style::default() };
        for (k, c) in self.panels.iter().enumerate() {
            let x = Axis::fit(c.x.iter().copied(), Scale::Linear, &c.label);
            let (col, row) = ((k % cols) as f64, (k / cols) as f64);
            let panel = Panel::in_box(PANEL_W * col, TITLE_H + PANEL_H * row, PANEL_W, PANEL_H, MARGIN_LEFT, x, y_axis.clone());
            panel.draw_axes(&mut page);
            let pts: Vec<(f64, f64, f64)> = c.x.iter().zip(&c.lo).zip(&c.hi).map(|((&x, &lo), &hi)| (x, lo, hi)).collect();
            panel.band(&mut page, &pts, band);
            let mean: Vec<(f64, f64)> = c.x.iter().copied().zip(c.y.iter().copied()).collect();
            panel.line(&mut page, &mean, line);
        }
        page.finish()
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
