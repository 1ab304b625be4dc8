//! A chart: a plot area inside an SVG with two axes (linear or log), nice ticks, a title and a
//! legend. Every figure kind (histogram, CDF, scatter, tornado, line plot) draws into one.

use super::svg::{Anchor, Style, Svg};

/// Colours for successive series (the matplotlib "tab10" order, so figures read familiar).
pub const PALETTE: [&str; 6] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];

/// The colour of the `i`-th series.
pub fn colour(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log10,
}

/// One axis: its data range, scale and label.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
    pub label: String,
}

impl Axis {
    pub fn new(lo: f64, hi: f64, scale: Scale, label: &str) -> Axis {
        let (lo, hi) = widen_if_empty(lo, hi, scale);
        Axis { lo, hi, scale, label: label.to_string() }
    }

    /// An axis spanning the finite (and, on a log axis, positive) `values`, with a margin of 5 %
    /// of the range each side so no mark sits on the frame.
    pub fn fit(values: impl IntoIterator<Item = f64>, scale: Scale, label: &str) -> Axis {
        let usable = |v: &f64| v.is_finite() && (scale == Scale::Linear || *v > 0.0);
        let (lo, hi) = values
            .into_iter()
            .filter(usable)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if lo > hi {
            return Axis::new(0.0, 1.0, scale, label);
        }
        let (lo, hi) = widen_if_empty(lo, hi, scale);
        match scale {
            Scale::Linear => {
                let pad = 0.05 * (hi - lo);
                Axis::new(lo - pad, hi + pad, scale, label)
            }
            Scale::Log10 => {
                let pad = 0.05 * (hi / lo).log10();
                Axis::new(lo / 10f64.powf(pad), hi * 10f64.powf(pad), scale, label)
            }
        }
    }

    /// Where `v` sits between the axis ends: 0 at `lo`, 1 at `hi`.
    pub fn unit(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log10 => (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10()),
        }
    }

    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v >= self.lo && v <= self.hi
    }

    /// Tick positions inside the axis, with their labels.
    pub fn ticks(&self) -> Vec<(f64, String)> {
        match self.scale {
            Scale::Linear => {
                let (ticks, step) = nice_ticks(self.lo, self.hi, 6);
                ticks.into_iter().map(|t| (t, format_tick(t, step))).collect()
            }
            Scale::Log10 => log_ticks(self.lo, self.hi).into_iter().map(|t| (t, format_log_tick(t))).collect(),
        }
    }
}

fn widen_if_empty(lo: f64, hi: f64, scale: Scale) -> (f64, f64) {
    if hi > lo {
        return (lo, hi);
    }
    match scale {
        Scale::Linear => {
            let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo - half, hi + half)
        }
        Scale::Log10 => (lo / 2.0, hi * 2.0),
    }
}

/// Ticks on a 1-2-5 grid, about `target` of them within `[lo, hi]`, and the step between them.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    // Integer multiples of the step, so ticks are exact decimals and never accumulate rounding.
    let ticks = (first..=last).map(|i| i as f64 * step).collect();
    (ticks, step)
}

/// Ticks on a log axis: every power of ten, and 2 and 5 times them when the axis spans less than
/// three decades (so a short axis still has labels).
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mantissas: &[f64] = if b - a < 3 { &[1.0, 2.0, 5.0] } else { &[1.0] };
    (a..=b)
        .flat_map(|e| mantissas.iter().map(move |m| m * 10f64.powi(e)))
        .filter(|t| *t >= lo * (1.0 - 1e-12) && *t <= hi * (1.0 + 1e-12))
        .collect()
}

/// A tick label with as many decimals as the step needs, no more.
pub fn format_tick(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10()).ceil() as usize };
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { "0".to_string() } else { s }
}

fn format_log_tick(v: f64) -> String {
    let e = v.log10();
    if (0.001..10000.0).contains(&v) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else if (e - e.round()).abs() < 1e-9 {
        format!("1e{}", e.round() as i32)
    } else {
        format!("{v:.0e}")
    }
}

/// A named set of points (a line, a curve, a cloud).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    pub fn new(label: &str, points: Vec<(f64, f64)>) -> Series {
        Series { label: label.to_string(), points }
    }
}

/// A vertical or horizontal reference line at a data value (an experiment's mean, a tolerance).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub label: String,
    pub value: f64,
}

/// Pixel layout of a chart: the SVG size and the margins around the plot area.
pub const MARGIN_LEFT: f64 = 64.0;
const MARGIN_RIGHT: f64 = 16.0;
const MARGIN_TOP: f64 = 32.0;
const MARGIN_BOTTOM: f64 = 46.0;
pub const WIDTH: f64 = 560.0;
pub const HEIGHT: f64 = 360.0;

/// A plot area at a place in an SVG, with its two axes; data are placed with [`Panel::px`] and
/// [`Panel::py`]. A page of small multiples holds several panels.
#[derive(Debug, Clone)]
pub struct Panel {
    pub x: Axis,
    pub y: Axis,
    left: f64,
    top: f64,
    w: f64,
    h: f64,
}

impl Panel {
    /// A panel filling the box `(x0, y0, width, height)` of a page, axes and labels included.
    pub fn in_box(x0: f64, y0: f64, width: f64, height: f64, left_margin: f64, x: Axis, y: Axis) -> Panel {
        Panel {
            x,
            y,
            left: x0 + left_margin,
            top: y0 + MARGIN_TOP,
            w: width - left_margin - MARGIN_RIGHT,
            h: height - MARGIN_TOP - MARGIN_BOTTOM,
        }
    }

    /// The pixel column of data value `x` (clamped to the plot area).
    pub fn px(&self, x: f64) -> f64 {
        self.left + self.w * self.x.unit(x).clamp(0.0, 1.0)
    }

    /// The pixel row of data value `y` (clamped to the plot area; SVG's y grows downwards).
    pub fn py(&self, y: f64) -> f64 {
        self.top + self.h * (1.0 - self.y.unit(y).clamp(0.0, 1.0))
    }

    /// The plot area as `(left, top, width, height)` in pixels.
    pub fn area(&self) -> (f64, f64, f64, f64) {
        (self.left, self.top, self.w, self.h)
    }

    /// Draws the frame, grid, ticks and labels of both axes.
    pub fn draw_axes(&self, svg: &mut Svg) {
        self.draw_x_axis(svg);
        for (v, label) in self.y.ticks() {
            let py = self.py(v);
            svg.line(self.left, py, self.left + self.w, py, GRID);
            svg.line(self.left - 4.0, py, self.left, py, Style::default());
            svg.text(self.left - 6.0, py + 4.0, &label, 11.0, Anchor::End, 0.0);
        }
        svg.text(self.left - 50.0, self.top + self.h / 2.0, &self.y.label, 12.0, Anchor::Middle, -90.0);
    }

    /// Draws the frame and the x axis only (for charts whose y axis is categories).
    pub fn draw_x_axis(&self, svg: &mut Svg) {
        let (l, t, w, h) = self.area();
        for (v, label) in self.x.ticks() {
            let px = self.px(v);
            svg.line(px, t, px, t + h, GRID);
            svg.line(px, t + h, px, t + h + 4.0, Style::default());
            svg.text(px, t + h + 16.0, &label, 11.0, Anchor::Middle, 0.0);
        }
        svg.rect(l, t, w, h, Style::default());
        svg.text(l + w / 2.0, t + h + 36.0, &self.x.label, 12.0, Anchor::Middle, 0.0);
    }

    /// A polyline through the finite points, in data coordinates.
    pub fn line(&self, svg: &mut Svg, points: &[(f64, f64)], style: Style) {
        let px: Vec<(f64, f64)> = points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|&(x, y)| (self.px(x), self.py(y)))
            .collect();
        if px.len() >= 2 {
            svg.polyline(&px, style);
        }
    }

    /// The area between `lo(x)` and `hi(x)` over the points `(x, lo, hi)`, skipping non-finite ones.
    pub fn band(&self, svg: &mut Svg, points: &[(f64, f64, f64)], style: Style) {
        let ok: Vec<&(f64, f64, f64)> = points.iter().filter(|(x, a, b)| x.is_finite() && a.is_finite() && b.is_finite()).collect();
        if ok.len() < 2 {
            return;
        }
        let upper = ok.iter().map(|&&(x, _, hi)| (self.px(x), self.py(hi)));
        let lower = ok.iter().rev().map(|&&(x, lo, _)| (self.px(x), self.py(lo)));
        svg.polygon(&upper.chain(lower).collect::<Vec<_>>(), style);
    }

    /// A dot of radius `r` px at each finite point.
    pub fn dots(&self, svg: &mut Svg, points: &[(f64, f64)], r: f64, style: Style) {
        for &(x, y) in points.iter().filter(|(x, y)| x.is_finite() && y.is_finite()) {
            svg.circle(self.px(x), self.py(y), r, style);
        }
    }

    /// A vertical line at data value `x` across the plot area.
    pub fn vline(&self, svg: &mut Svg, x: f64, style: Style) {
        if self.x.contains(x) {
            svg.line(self.px(x), self.top, self.px(x), self.top + self.h, style);
        }
    }

    /// A horizontal line at data value `y` across the plot area.
    pub fn hline(&self, svg: &mut Svg, y: f64, style: Style) {
        if self.y.contains(y) {
            svg.line(self.left, self.py(y), self.left + self.w, self.py(y), style);
        }
    }
}

/// A page of small multiples: `n` panels of one size in rows of at most three, under a title,
/// all read against one y axis.
pub struct SmallMultiples {
    pub page: Svg,
    cols: usize,
}

const GRID_COLUMNS: usize = 3;
const GRID_PANEL_W: f64 = 300.0;
const GRID_PANEL_H: f64 = 230.0;
const GRID_TITLE_H: f64 = 16.0;

impl SmallMultiples {
    pub fn new(title: &str, n: usize) -> SmallMultiples {
        let cols = GRID_COLUMNS.min(n).max(1);
        let rows = n.div_ceil(cols).max(1);
        let width = GRID_PANEL_W * cols as f64;
        let mut page = Svg::new(width, GRID_PANEL_H * rows as f64 + GRID_TITLE_H);
        page.text(width / 2.0, 20.0, title, 14.0, Anchor::Middle, 0.0);
        SmallMultiples { page, cols }
    }

    /// Panel `k` (row-major) with its axes drawn.
    pub fn panel(&mut self, k: usize, x: Axis, y: Axis) -> Panel {
        let (col, row) = ((k % self.cols) as f64, (k / self.cols) as f64);
        let panel = Panel::in_box(GRID_PANEL_W * col, GRID_TITLE_H + GRID_PANEL_H * row, GRID_PANEL_W, GRID_PANEL_H, MARGIN_LEFT, x, y);
        panel.draw_axes(&mut self.page);
        panel
    }

    pub fn finish(self) -> String {
        self.page.finish()
    }
}

const GRID: Style<'static> = Style { stroke: "#dddddd", stroke_width: 1.0, fill: "none", opacity: 1.0, dash: None };

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendMark {
    Line,
    Dashed,
    Box,
    Dot,
}

/// Where a chart's legend sits: inside a corner of the plot area where the data leave room,
/// or in a row below the x axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendAt {
    TopRight,
    BottomRight,
    Below,
}

/// Height a legend below the plot needs.
pub const LEGEND_ROW: f64 = 18.0;

/// One figure: a page with a title, one panel and a legend.
pub struct Chart {
    pub svg: Svg,
    pub panel: Panel,
    pub legend_at: LegendAt,
    legend: Vec<(String, String, LegendMark)>,
}

impl Chart {
    pub fn new(title: &str, x: Axis, y: Axis) -> Chart {
        Chart::with_left_margin(WIDTH, HEIGHT, MARGIN_LEFT, title, x, y)
    }

    /// A chart whose left margin is `left` px (a tornado's category labels need more room).
    pub fn with_left_margin(width: f64, height: f64, left: f64, title: &str, x: Axis, y: Axis) -> Chart {
        let mut svg = Svg::new(width, height);
        svg.text(width / 2.0, 20.0, title, 14.0, Anchor::Middle, 0.0);
        Chart { svg, panel: Panel::in_box(0.0, 0.0, width, height, left, x, y), legend_at: LegendAt::TopRight, legend: Vec::new() }
    }

    /// Puts the legend in a row below the x axis, taking that row from the plot area.
    pub fn legend_below(&mut self) {
        self.legend_at = LegendAt::Below;
        self.panel.h -= LEGEND_ROW;
    }

    pub fn px(&self, x: f64) -> f64 {
        self.panel.px(x)
    }

    pub fn py(&self, y: f64) -> f64 {
        self.panel.py(y)
    }

    pub fn draw_axes(&mut self) {
        self.panel.draw_axes(&mut self.svg);
    }

    pub fn line(&mut self, points: &[(f64, f64)], style: Style) {
        self.panel.line(&mut self.svg, points, style);
    }

    pub fn dots(&mut self, points: &[(f64, f64)], r: f64, style: Style) {
        self.panel.dots(&mut self.svg, points, r, style);
    }

    pub fn vline(&mut self, x: f64, style: Style) {
        self.panel.vline(&mut self.svg, x, style);
    }

    pub fn hline(&mut self, y: f64, style: Style) {
        self.panel.hline(&mut self.svg, y, style);
    }

    /// Adds an entry to the legend, drawn by [`Chart::finish`] in the top-right corner.
    pub fn legend_entry(&mut self, label: &str, colour: &str, mark: LegendMark) {
        self.legend.push((label.to_string(), colour.to_string(), mark));
    }

    pub fn finish(mut self) -> String {
        let entries = std::mem::take(&mut self.legend);
        let (l, t, w, h) = self.panel.area();
        let width_of = |label: &str| 30.0 + 6.2 * label.chars().count() as f64;
        // Each entry's top-left corner.
        let places: Vec<(f64, f64)> = match self.legend_at {
            LegendAt::Below => {
                let mut x = l;
                entries
                    .iter()
                    .map(|e| {
                        let p = (x, t + h + 44.0);
                        x += width_of(&e.0) + 12.0;
                        p
                    })
                    .collect()
            }
            corner => {
                let widest = entries.iter().map(|e| width_of(&e.0)).fold(0.0, f64::max);
                let box_h = 16.0 * entries.len() as f64 + 6.0;
                let (x0, y0) = match corner {
                    LegendAt::BottomRight => (l + w - widest - 8.0, t + h - box_h - 4.0),
                    _ => (l + w - widest - 8.0, t + 4.0),
                };
                if !entries.is_empty() {
                    let panel = Style { stroke: "#bbbbbb", fill: "white", opacity: 0.9, ..Style::default() };
                    self.svg.rect(x0 - 4.0, y0, widest + 8.0, box_h, panel);
                }
                (0..entries.len()).map(|i| (x0, y0 + 3.0 + 16.0 * i as f64)).collect()
            }
        };
        for ((label, colour, mark), (sx, top)) in entries.into_iter().zip(places) {
            let y = top + 13.0;
            let style = Style { stroke: &colour, stroke_width: 2.0, ..Style::default() };
            match mark {
                LegendMark::Line => self.svg.line(sx, y - 4.0, sx + 18.0, y - 4.0, style),
                LegendMark::Dashed => self.svg.line(sx, y - 4.0, sx + 18.0, y - 4.0, Style { dash: Some("5 3"), ..style }),
                LegendMark::Box => self.svg.rect(sx + 3.0, y - 10.0, 12.0, 10.0, Style { fill: &colour, opacity: 0.75, ..style }),
                LegendMark::Dot => self.svg.circle(sx + 9.0, y - 4.0, 3.0, Style { fill: &colour, ..style }),
            }
            self.svg.text(sx + 24.0, y, &label, 11.0, Anchor::Start, 0.0);
        }
        self.svg.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_are_round_and_inside() {
        let (t, step) = nice_ticks(35.3, 46.9, 6);
        assert_eq!(step, 2.0);
        assert_eq!(t, vec![36.0, 38.0, 40.0, 42.0, 44.0, 46.0]);
        let (t, step) = nice_ticks(-0.013, 0.071, 5);
        assert_eq!(step, 0.02);
        assert_eq!(t.len(), 4);
        assert_eq!(format_tick(t[0], step), "0");
        assert_eq!(format_tick(t[3], step), "0.06");
    }

    #[test]
    fn log_ticks_are_powers_of_ten_on_long_axes() {
        assert_eq!(log_ticks(0.5, 2000.0), vec![1.0, 10.0, 100.0, 1000.0]);
        assert_eq!(log_ticks(1.5, 60.0), vec![2.0, 5.0, 10.0, 20.0, 50.0]);
        assert_eq!(format_log_tick(1e-6), "1e-6");
        assert_eq!(format_log_tick(20.0), "20");
    }

    #[test]
    fn axis_maps_ends_to_unit_interval() {
        let a = Axis::new(1.0, 1000.0, Scale::Log10, "x");
        assert!((a.unit(1.0)).abs() < 1e-12 && (a.unit(1000.0) - 1.0).abs() < 1e-12);
        assert!((a.unit(10f64.powf(1.5)) - 0.5).abs() < 1e-12);
        let f = Axis::fit([2.0, 4.0, f64::NAN], Scale::Linear, "x");
        assert!((f.lo - 1.9).abs() < 1e-12 && (f.hi - 4.1).abs() < 1e-12);
        // A single value still gives an axis with extent.
        let one = Axis::fit([3.0], Scale::Linear, "x");
        assert!(one.hi > one.lo);
    }
}
