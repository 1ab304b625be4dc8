//! The final heap side-on, with the measured line and its angle written on it.
//!
//! The picture is built once as a list of [`Shape`]s in pixel coordinates, then rendered either
//! as SVG (through [`crate::plot::svg::Svg`]) or as PNG (through [`super::raster`]; the PNG has
//! no text, so its angle is in the caption the CLI prints).

use uq_scene::angle::{Disc, FitAngle, StudyAngle};
use uq_scene::geometry::WallShape;
use crate::plot::svg::{Anchor, Style, Svg};

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// One thing to draw, in pixels (y downwards).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Disc { c: [f64; 2], r: f64, fill: Rgb, stroke: Rgb },
    Line { a: [f64; 2], b: [f64; 2], width: f64, color: Rgb, dashed: bool },
    Text { at: [f64; 2], text: String, size: f64, color: Rgb },
}

/// What a heap picture shows.
pub struct HeapPicture<'a> {
    pub heap: &'a [Disc],
    pub walls: &'a [WallShape],
    pub study: Option<StudyAngle>,
    pub fit: Option<&'a FitAngle>,
    /// A line of text above the heap (scene, seed, status).
    pub caption: String,
    /// The part of the x-z plane to show: `[x_min, x_max, z_min, z_max]` in metres.
    pub view: [f64; 4],
}

const PARTICLE_FILL: Rgb = [0xc8, 0xd6, 0xe5];
const PARTICLE_EDGE: Rgb = [0x34, 0x49, 0x5e];
const WALL: Rgb = [0x22, 0x22, 0x22];
const STUDY_LINE: Rgb = [0xd6, 0x27, 0x28];
const FIT_LINE: Rgb = [0x1f, 0x77, 0xb4];

impl HeapPicture<'_> {
    /// The shapes for a picture `width` pixels wide (the height follows the view's aspect).
    pub fn shapes(&self, width: f64) -> (Vec<Shape>, f64) {
        let [x0, x1, z0, z1] = self.view;
        let margin = 40.0;
        let scale = (width - 2.0 * margin) / (x1 - x0);
        let height = (z1 - z0) * scale + 2.0 * margin;
        let px = |x: f64, z: f64| [margin + (x - x0) * scale, height - margin - (z - z0) * scale];
        let mut shapes = Vec::new();
        for d in self.heap {
            shapes.push(Shape::Disc { c: px(d.x, d.z), r: d.r * scale, fill: PARTICLE_FILL, stroke: PARTICLE_EDGE });
        }
        for w in self.walls {
            for (a, b) in w.side_on_segments() {
                shapes.push(Shape::Line { a: px(a[0], a[1]), b: px(b[0], b[1]), width: 2.0, color: WALL, dashed: false });
            }
        }
        if let Some(fit) = self.fit {
            let (xa, xb) = fit.points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[0]), b.max(p[0])));
            let z = |x: f64| fit.intercept + fit.slope * x;
            shapes.push(Shape::Line { a: px(xa, z(xa)), b: px(xb, z(xb)), width: 2.0, color: FIT_LINE, dashed: true });
            let mid = px(0.5 * (xa + xb), z(0.5 * (xa + xb)));
            shapes.push(Shape::Text {
                at: [mid[0] + 12.0, mid[1] - 12.0],
                text: format!("fit {:.1}°", fit.angle_deg),
                size: 14.0,
                color: FIT_LINE,
            });
        }
        if let Some(s) = self.study {
            let (a, b) = (px(s.top[0], s.top[1]), px(s.toe[0], s.toe[1]));
            shapes.push(Shape::Line { a, b, width: 2.0, color: STUDY_LINE, dashed: false });
            shapes.push(Shape::Text {
                at: [0.5 * (a[0] + b[0]) - 20.0, 0.5 * (a[1] + b[1]) - 10.0],
                text: format!("{:.1}°", s.angle_deg),
                size: 18.0,
                color: STUDY_LINE,
            });
        }
        shapes.push(Shape::Text { at: [margin, 24.0], text: self.caption.clone(), size: 13.0, color: WALL });
        (shapes, height)
    }

    pub fn svg(&self, width: f64) -> String {
        let (shapes, height) = self.shapes(width);
        let mut svg = Svg::new(width, height);
        for s in &shapes {
            match s {
                Shape::Disc { c, r, fill, stroke } => {
                    let (f, k) = (hex(*fill), hex(*stroke));
                    svg.circle(c[0], c[1], *r, Style { stroke: &k, stroke_width: 0.5, fill: &f, ..Style::default() });
                }
                Shape::Line { a, b, width, color, dashed } => {
                    let c = hex(*color);
                    let dash = dashed.then_some("8 5");
                    svg.line(a[0], a[1], b[0], b[1], Style { stroke: &c, stroke_width: *width, dash, ..Style::default() });
                }
                Shape::Text { at, text, size, .. } => svg.text(at[0], at[1], text, *size, Anchor::Start, 0.0),
            }
        }
        svg.finish()
    }

    /// The picture as PNG bytes (shapes only: the PNG carries no text).
    pub fn png(&self, width: f64) -> Vec<u8> {
        let (shapes, height) = self.shapes(width);
        super::raster::render_png(&shapes, width.round() as usize, height.round() as usize)
    }
}

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn picture(heap: &[Disc]) -> HeapPicture<'_> {
        HeapPicture {
            heap,
            walls: &[],
            study: uq_scene::angle::study_angle(heap),
            fit: None,
            caption: "test".into(),
            view: [0.0, 0.2, 0.0, 0.1],
        }
    }

    #[test]
    fn svg_has_every_particle_and_the_angle() {
        let heap = [Disc { x: 0.0, z: 0.1, r: 0.005 }, Disc { x: 0.095, z: 0.005, r: 0.005 }];
        let doc = picture(&heap).svg(800.0);
        assert_eq!(doc.matches("<circle").count(), 2);
        assert!(doc.contains("45.0°"), "{doc}");
    }

    #[test]
    fn pixels_follow_the_view() {
        let heap = [Disc { x: 0.1, z: 0.05, r: 0.01 }];
        let (shapes, h) = picture(&heap).shapes(440.0);
        // 360 px for 0.2 m: 1800 px/m; the heap's centre sits mid-width, mid-height.
        assert!((h - (0.1 * 1800.0 + 80.0)).abs() < 1e-9);
        match &shapes[0] {
            Shape::Disc { c, r, .. } => {
                assert!((c[0] - 220.0).abs() < 1e-9 && (c[1] - h / 2.0).abs() < 1e-9 && (r - 18.0).abs() < 1e-9)
            }
            s => panic!("{s:?}"),
        }
    }
}
