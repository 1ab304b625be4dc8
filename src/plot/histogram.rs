//! A histogram as a density (so a probability density can be drawn over it), with reference
//! curves and vertical markers (e.g. the experiment's normal density and mean).

use super::chart::{colour, Axis, Chart, LegendMark, Marker, Scale, Series};
use super::svg::Style;

pub struct Histogram<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    /// The sample; non-finite values are left out.
    pub values: &'a [f64],
    pub label: &'a str,
    /// Densities to draw over the bars (points in data coordinates).
    pub curves: Vec<Series>,
    pub markers: Vec<Marker>,
}

/// Bin edges for `values`: the Freedman-Diaconis width (robust to outliers), between 5 and 60 bins.
pub fn bin_edges(values: &[f64]) -> Vec<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return vec![0.0, 1.0];
    }
    let (lo, hi) = (v[0], v[v.len() - 1]);
    if hi <= lo {
        return vec![lo - 0.5, hi + 0.5];
    }
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    let iqr = q(0.75) - q(0.25);
    let fd = 2.0 * iqr / (v.len() as f64).cbrt();
    let bins = if fd > 0.0 { ((hi - lo) / fd).ceil() as usize } else { (v.len() as f64).sqrt().ceil() as usize };
    let bins = bins.clamp(5, 60);
    let w = (hi - lo) / bins as f64;
    (0..=bins).map(|i| lo + w * i as f64).collect()
}

/// Counts per bin of `edges`; the last bin includes its right edge.
pub fn bin_counts(values: &[f64], edges: &[f64]) -> Vec<usize> {
    let bins = edges.len() - 1;
    let (lo, hi) = (edges[0], edges[bins]);
    let mut counts = vec![0usize; bins];
    for &x in values.iter().filter(|x| x.is_finite() && **x >= lo && **x <= hi) {
        let i = (((x - lo) / (hi - lo)) * bins as f64) as usize;
        counts[i.min(bins - 1)] += 1;
    }
    counts
}

impl Histogram<'_> {
    pub fn render(&self) -> String {
        let edges = bin_edges(self.values);
        let counts = bin_counts(self.values, &edges);
        let n: usize = counts.iter().sum();
        let width = edges[1] - edges[0];
        let density: Vec<f64> = counts.iter().map(|&c| c as f64 / (n.max(1) as f64 * width)).collect();

        let xs = edges
            .iter()
            .copied()
            .chain(self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)))
            .chain(self.markers.iter().map(|m| m.value));
        let x = Axis::fit(xs, Scale::Linear, self.x_label);
        let y_max = density
            .iter()
            .copied()
            .chain(self.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)))
            .fold(0.0, f64::max);
        // Headroom above the tallest bar for the legend in the top corner.
        let entries = 1 + self.curves.len() + self.markers.len();
        let y = Axis::new(0.0, (1.08 + 0.09 * entries as f64) * y_max.max(f64::MIN_POSITIVE), Scale::Linear, "density");
        let mut chart = Chart::new(self.title, x, y);
        chart.draw_axes();

        let bar = Style { stroke: "white", fill: colour(0), opacity: 0.75, ..Style::default() };
        for (i, d) in density.iter().enumerate() {
            let (x0, x1) = (chart.px(edges[i]), chart.px(edges[i + 1]));
            let (y0, y1) = (chart.py(*d), chart.py(0.0));
            chart.svg.rect(x0, y0, x1 - x0, y1 - y0, bar);
        }
        chart.legend_entry(&format!("{} (n = {n})", self.label), colour(0), LegendMark::Box);
        for (i, c) in self.curves.iter().enumerate() {
            let col = colour(i + 1);
            chart.line(&c.points, Style { stroke: col, stroke_width: 2.0, ..Style::default() });
            chart.legend_entry(&c.label, col, LegendMark::Line);
        }
        for (i, m) in self.markers.iter().enumerate() {
            let col = colour(i + 1 + self.curves.len());
            chart.vline(m.value, Style { stroke: col, stroke_width: 1.5, dash: Some("5 3"), ..Style::default() });
            chart.legend_entry(&m.label, col, LegendMark::Dashed);
        }
        chart.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_the_sample_and_count_every_value() {
        let v: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.618_034).fract() * 10.0).collect();
        let edges = bin_edges(&v);
        assert!(edges[0] <= 0.0 && *edges.last().unwrap() >= v.iter().copied().fold(0.0, f64::max));
        let counts = bin_counts(&v, &edges);
        assert_eq!(counts.iter().sum::<usize>(), 1000);
        // A uniform sample fills its bins evenly, within a few counts.
        let mean = 1000.0 / counts.len() as f64;
        assert!(counts.iter().all(|&c| (c as f64 - mean).abs() < 0.2 * mean), "{counts:?}");
    }

    #[test]
    fn renders_one_bar_per_bin() {
        let v = [1.0, 2.0, 2.5, 3.0, 3.1, 4.0, 5.0];
        let h = Histogram { title: "t", x_label: "x", values: &v, label: "uq", curves: vec![], markers: vec![] };
        let svg = h.render();
        let bars = svg.matches("<rect").count() - 3; // background, frame, legend panel
        // Bars plus one legend box.
        assert_eq!(bars, bin_edges(&v).len() - 1 + 1);
    }
}
