//! A minimal SVG document: shapes in pixel coordinates, y downwards as SVG has it.

use crate::xml::escape;
use std::fmt::Write;

pub struct Svg {
    pub width: f64,
    pub height: f64,
    body: String,
}

/// Stroke and fill of a shape; colours are any SVG colour (`"#1f77b4"`, `"none"`).
#[derive(Debug, Clone, Copy)]
pub struct Style<'a> {
    pub stroke: &'a str,
    pub stroke_width: f64,
    pub fill: &'a str,
    pub opacity: f64,
    /// `Some("4 3")` for a dashed line.
    pub dash: Option<&'a str>,
}

impl Default for Style<'_> {
    fn default() -> Self {
        Style { stroke: "black", stroke_width: 1.0, fill: "none", opacity: 1.0, dash: None }
    }
}

impl Style<'_> {
    fn attrs(&self) -> String {
        let mut s = format!(
            r#"stroke="{}" stroke-width="{}" fill="{}""#,
            self.stroke,
            num(self.stroke_width),
            self.fill
        );
        if self.opacity < 1.0 {
            let _ = write!(s, r#" opacity="{}""#, num(self.opacity));
        }
        if let Some(d) = self.dash {
            let _ = write!(s, r#" stroke-dasharray="{d}""#);
        }
        s
    }
}

/// Where text sits relative to its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

impl Svg {
    pub fn new(width: f64, height: f64) -> Self {
        Svg { width, height, body: String::new() }
    }

    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, style: Style) {
        let _ = writeln!(
            self.body,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" {}/>"#,
            num(x1),
            num(y1),
            num(x2),
            num(y2),
            style.attrs()
        );
    }

    pub fn polyline(&mut self, points: &[(f64, f64)], style: Style) {
        let pts: Vec<String> = points.iter().map(|(x, y)| format!("{},{}", num(*x), num(*y))).collect();
        let _ = writeln!(self.body, r#"<polyline points="{}" {}/>"#, pts.join(" "), style.attrs());
    }

    /// A closed polygon (a filled band).
    pub fn polygon(&mut self, points: &[(f64, f64)], style: Style) {
        let pts: Vec<String> = points.iter().map(|(x, y)| format!("{},{}", num(*x), num(*y))).collect();
        let _ = writeln!(self.body, r#"<polygon points="{}" {}/>"#, pts.join(" "), style.attrs());
    }

    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, style: Style) {
        let _ = writeln!(
            self.body,
            r#"<rect x="{}" y="{}" width="{}" height="{}" {}/>"#,
            num(x),
            num(y),
            num(w.max(0.0)),
            num(h.max(0.0)),
            style.attrs()
        );
    }

    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, style: Style) {
        let _ = writeln!(
            self.body,
            r#"<circle cx="{}" cy="{}" r="{}" {}/>"#,
            num(cx),
            num(cy),
            num(r),
            style.attrs()
        );
    }

    /// Text of `size` px; `rotate` in degrees (e.g. -90 for a y-axis label).
    pub fn text(&mut self, x: f64, y: f64, text: &str, size: f64, anchor: Anchor, rotate: f64) {
        let a = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let transform = if rotate != 0.0 {
            format!(r#" transform="rotate({} {} {})""#, num(rotate), num(x), num(y))
        } else {
            String::new()
        };
        let _ = writeln!(
            self.body,
            r#"<text x="{}" y="{}" font-size="{}" font-family="sans-serif" text-anchor="{a}"{transform}>{}</text>"#,
            num(x),
            num(y),
            num(size),
            escape(text)
        );
    }

    /// The document, with a white background.
    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{}</svg>\n",
            self.body,
            w = num(self.width),
            h = num(self.height)
        )
    }
}

/// Short, stable number formatting (two decimals are finer than any screen pixel).
fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}


#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn document_is_well_formed_and_escaped() {
        let mut s = Svg::new(100.0, 50.0);
        s.line(0.0, 0.0, 10.5, 20.25, Style::default());
        s.text(5.0, 5.0, "a<b & c", 10.0, Anchor::Middle, 0.0);
        let doc = s.finish();
        assert!(doc.starts_with("<svg"));
        assert!(doc.trim_end().ends_with("</svg>"));
        assert!(doc.contains(r#"x2="10.5" y2="20.25""#));
        assert!(doc.contains("a&lt;b &amp; c"));
        assert_eq!(num(-0.001), "0");
    }
}
