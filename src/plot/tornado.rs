//! A tornado: one row per input, horizontal bars from zero (one bar per measure, e.g. Spearman,
//! PRCC and SRC, or S1 and ST), with interval whiskers, rows sorted by the largest magnitude.

use super::chart::{colour, Axis, Chart, LegendMark, Scale, LEGEND_ROW};
use super::svg::{Anchor, Style};

/// One measure across the inputs; `lo`/`hi` are its interval ends (NaN when there is none).
#[derive(Debug, Clone, PartialEq)]
pub struct BarSeries {
    pub label: String,
    pub values: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

pub struct Tornado<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub inputs: Vec<String>,
    pub series: Vec<BarSeries>,
}

const ROW_H: f64 = 34.0;

/// Row order: the inputs by decreasing largest |value| over the series (ties keep input order).
pub fn order(inputs: usize, series: &[BarSeries]) -> Vec<usize> {
    let key = |i: usize| series.iter().map(|s| s.values[i].abs()).filter(|v| v.is_finite()).fold(0.0, f64::max);
    let mut idx: Vec<usize> = (0..inputs).collect();
    idx.sort_by(|&a, &b| key(b).total_cmp(&key(a)));
    idx
}

impl Tornado<'_> {
    pub fn render(&self) -> String {
        let rows = order(self.inputs.len(), &self.series);
        let ends = self
            .series
            .iter()
            .flat_map(|s| s.values.iter().chain(&s.lo).chain(&s.hi).copied())
            .chain([0.0]);
        let x = Axis::fit(ends, Scale::Linear, self.x_label);
        let y = Axis::new(0.0, rows.len().max(1) as f64, Scale::Linear, "");
        let widest = self.inputs.iter().map(|s| s.chars().count()).max().unwrap_or(4) as f64;
        let left = (6.5 * widest + 16.0).max(64.0);
        let height = ROW_H * rows.len() as f64 + 32.0 + 46.0 + LEGEND_ROW;
        let mut chart = Chart::with_left_margin(560.0, height, left, self.title, x, y);
        chart.legend_below();
        chart.panel.draw_x_axis(&mut chart.svg);
        chart.vline(0.0, Style { stroke_width: 1.2, ..Style::default() });

        let k = self.series.len().max(1) as f64;
        let bar_h = 0.7 / k;
        for (row, &i) in rows.iter().enumerate() {
            // Row 0 at the top: data y runs from rows.len() (top) down to 0.
            let top = (rows.len() - row) as f64;
            let (l, _, _, _) = chart.panel.area();
            let yc = chart.py(top - 0.5);
            chart.svg.text(l - 8.0, yc + 4.0, &self.inputs[i], 12.0, Anchor::End, 0.0);
            for (j, s) in self.series.iter().enumerate() {
                let y0 = top - 0.15 - bar_h * j as f64;
                let (py0, py1) = (chart.py(y0), chart.py(y0 - bar_h));
                let v = s.values[i];
                if v.is_finite() {
                    let (a, b) = (chart.px(v.min(0.0)), chart.px(v.max(0.0)));
                    chart.svg.rect(a, py0, b - a, py1 - py0, Style { stroke: "none", fill: colour(j), opacity: 0.8, ..Style::default() });
                }
                let (lo, hi) = (s.lo[i], s.hi[i]);
                if lo.is_finite() && hi.is_finite() {
                    let ym = (py0 + py1) / 2.0;
                    let whisker = Style { stroke: "#333333", stroke_width: 1.2, ..Style::default() };
                    chart.svg.line(chart.px(lo), ym, chart.px(hi), ym, whisker);
                    for e in [lo, hi] {
                        chart.svg.line(chart.px(e), ym - 3.0, chart.px(e), ym + 3.0, whisker);
                    }
                }
            }
        }
        for (j, s) in self.series.iter().enumerate() {
            chart.legend_entry(&s.label, colour(j), LegendMark::Box);
        }
        chart.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_sorted_by_largest_magnitude() {
        let s = vec![
            BarSeries { label: "a".into(), values: vec![0.1, -0.8, 0.3], lo: vec![f64::NAN; 3], hi: vec![f64::NAN; 3] },
            BarSeries { label: "b".into(), values: vec![0.05, 0.2, 0.5], lo: vec![f64::NAN; 3], hi: vec![f64::NAN; 3] },
        ];
        assert_eq!(order(3, &s), vec![1, 2, 0]);
        let t = Tornado { title: "t", x_label: "x", inputs: vec!["x1".into(), "x2".into(), "x3".into()], series: s };
        let svg = t.render();
        // Six bars, two legend boxes (below the plot, no legend panel), background and frame.
        assert_eq!(svg.matches("<rect").count(), 6 + 2 + 2);
    }
}
