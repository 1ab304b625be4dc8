//! A small rasteriser for [`Shape`]s and a PNG encoder (8-bit RGB, zlib via flate2).
//! Enough for a heap picture: filled discs with an edge, lines (solid or dashed). Text is skipped.

use super::picture::{Rgb, Shape};
use std::io::Write;

/// An RGB image, row-major, white to start with.
pub struct Raster {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<Rgb>,
}

impl Raster {
    pub fn new(width: usize, height: usize) -> Self {
        Raster { width, height, pixels: vec![[255; 3]; width * height] }
    }

    pub fn get(&self, x: usize, y: usize) -> Rgb {
        self.pixels[y * self.width + x]
    }

    /// Sets every pixel whose centre passes `inside`, within the box `[x0, x1] x [y0, y1]`.
    fn fill(&mut self, bbox: [f64; 4], color: Rgb, inside: impl Fn(f64, f64) -> bool) {
        let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n);
        let (xa, xb) = (clamp(bbox[0].floor(), self.width), clamp(bbox[1].ceil() + 1.0, self.width));
        let (ya, yb) = (clamp(bbox[2].floor(), self.height), clamp(bbox[3].ceil() + 1.0, self.height));
        for y in ya..yb {
            for x in xa..xb {
                if inside(x as f64 + 0.5, y as f64 + 0.5) {
                    self.pixels[y * self.width + x] = color;
                }
            }
        }
    }

    pub fn draw(&mut self, shape: &Shape) {
        match shape {
            Shape::Disc { c, r, fill, stroke } => {
                let bbox = [c[0] - r, c[0] + r, c[1] - r, c[1] + r];
                let d2 = |x: f64, y: f64| (x - c[0]).powi(2) + (y - c[1]).powi(2);
                self.fill(bbox, *stroke, |x, y| d2(x, y) <= r * r);
                let inner = (r - 1.0).max(0.0);
                self.fill(bbox, *fill, |x, y| d2(x, y) <= inner * inner);
            }
            Shape::Line { a, b, width, color, dashed } => {
                let half = 0.5 * width.max(1.0);
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let len2 = (dx * dx + dy * dy).max(1e-12);
                let len = len2.sqrt();
                let bbox = [a[0].min(b[0]) - half, a[0].max(b[0]) + half, a[1].min(b[1]) - half, a[1].max(b[1]) + half];
                self.fill(bbox, *color, |x, y| {
                    let t = (((x - a[0]) * dx + (y - a[1]) * dy) / len2).clamp(0.0, 1.0);
                    let dist2 = (x - a[0] - t * dx).powi(2) + (y - a[1] - t * dy).powi(2);
                    // Dashes of 8 px with 5 px gaps, as in the SVG.
                    dist2 <= half * half && (!dashed || (t * len) % 13.0 < 8.0)
                });
            }
            Shape::Text { .. } => {}
        }
    }

    /// The image as a PNG file's bytes.
    pub fn png(&self) -> Vec<u8> {
        let mut raw = Vec::with_capacity(self.height * (1 + 3 * self.width));
        for row in self.pixels.chunks(self.width) {
            raw.push(0); // filter type: none
            raw.extend(row.iter().flatten());
        }
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&raw).expect("writing to memory");
        let idat = z.finish().expect("writing to memory");
        let mut ihdr = Vec::with_capacity(13);
        ihdr.extend((self.width as u32).to_be_bytes());
        ihdr.extend((self.height as u32).to_be_bytes());
        ihdr.extend([8, 2, 0, 0, 0]); // 8-bit, truecolour, deflate, adaptive filtering, no interlace
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        for (kind, data) in [(b"IHDR", &ihdr), (b"IDAT", &idat), (b"IEND", &Vec::new())] {
            out.extend((data.len() as u32).to_be_bytes());
            let start = out.len();
            out.extend(kind);
            out.extend(data);
            let crc = crc32fast::hash(&out[start..]);
            out.extend(crc.to_be_bytes());
        }
        out
    }
}

pub fn render_png(shapes: &[Shape], width: usize, height: usize) -> Vec<u8> {
    let mut r = Raster::new(width, height);
    for s in shapes {
        r.draw(s);
    }
    r.png()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    #[test]
    fn disc_and_line_cover_the_right_pixels() {
        let mut r = Raster::new(40, 20);
        r.draw(&Shape::Disc { c: [10.0, 10.0], r: 5.0, fill: [1, 2, 3], stroke: [9, 9, 9] });
        r.draw(&Shape::Line { a: [25.0, 2.0], b: [25.0, 18.0], width: 2.0, color: [7, 7, 7], dashed: false });
        assert_eq!(r.get(10, 10), [1, 2, 3]);
        assert_eq!(r.get(14, 10), [9, 9, 9], "the edge is one pixel");
        assert_eq!(r.get(16, 10), [255; 3]);
        assert_eq!(r.get(24, 10), [7, 7, 7]);
        assert_eq!(r.get(27, 10), [255; 3]);
    }

    #[test]
    fn png_round_trips_its_pixels() {
        let mut r = Raster::new(3, 2);
        r.pixels[4] = [10, 20, 30];
        let png = r.png();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 3);
        let idat_len = u32::from_be_bytes(png[33..37].try_into().unwrap()) as usize;
        assert_eq!(&png[37..41], b"IDAT");
        let mut raw = Vec::new();
        flate2::read::ZlibDecoder::new(&png[41..41 + idat_len]).read_to_end(&mut raw).unwrap();
        // Row 1, pixel 1: after row 0 (1 + 9 bytes) and row 1's filter byte and pixel 0.
        assert_eq!(&raw[10 + 1 + 3..10 + 1 + 6], &[10, 20, 30]);
        assert_eq!(crc32fast::hash(&png[12..29]), u32::from_be_bytes(png[29..33].try_into().unwrap()));
    }
}
