//! Small multiples: each input against one output, one panel per input, sharing the y axis.

use super::chart::{Axis, Scale, SmallMultiples, colour};
use super::svg::Style;

pub struct ScatterGrid<'a> {
    pub title: &'a str,
    pub y_label: &'a str,
    /// One panel per input: (input name, its values), aligned with `y`.
    pub panels: Vec<(String, Vec<f64>)>,
    pub y: &'a [f64],
}

/// At most this many points per panel: a figure of 10^5 dots says no more than one of 4000
/// and weighs megabytes. The thinning takes every k-th point, so it is deterministic.
pub const MAX_POINTS: usize = 4000;

impl ScatterGrid<'_> {
    pub fn render(&self) -> String {
        let mut grid = SmallMultiples::new(self.title, self.panels.len());
        let step = self.y.len().div_ceil(MAX_POINTS).max(1);
        let y_axis = Axis::fit(self.y.iter().copied().step_by(step), Scale::Linear, self.y_label);
        let r = if self.y.len() / step > 500 { 1.2 } else { 2.2 };
        let dot = Style { stroke: "none", fill: colour(0), opacity: 0.6, ..Style::default() };
        for (k, (name, xs)) in self.panels.iter().enumerate() {
            let pts: Vec<(f64, f64)> = xs.iter().copied().zip(self.y.iter().copied()).step_by(step).collect();
            let x = Axis::fit(pts.iter().map(|p| p.0), Scale::Linear, name);
            let panel = grid.panel(k, x, y_axis.clone());
            panel.dots(&mut grid.page, &pts, r, dot);
        }
        grid.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_panel_per_input_and_thinned_dots() {
        let y: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        let g = ScatterGrid {
            title: "t",
            y_label: "y",
            panels: vec![("a".into(), y.clone()), ("b".into(), y.iter().map(|v| -v).collect())],
            y: &y,
        };
        let svg = g.render();
        assert_eq!(svg.matches(">a</text>").count() + svg.matches(">b</text>").count(), 2);
        let dots = svg.matches("<circle").count();
        assert!((MAX_POINTS..=2 * MAX_POINTS).contains(&dots), "{dots}");
    }
}
