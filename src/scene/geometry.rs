//! The repose box's walls as plain rectangles, stage by stage.
//!
//! The fill stage sees only what can touch the fill: floor, back, sides and the closed gate.
//! The lip sits behind the closed gate, so it is added when the gate opens; the lip's inputs
//! therefore do not affect the settled placement (and are not part of its cache key).

use super::config::SceneConfig;

/// A finite rectangle `corner + s a + t b`, `s, t in [0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallQuad {
    pub name: &'static str,
    pub corner: [f64; 3],
    pub a: [f64; 3],
    pub b: [f64; 3],
    /// The wall's velocity (only the gate moves).
    pub velocity: [f64; 3],
}

impl WallQuad {
    pub fn corners(&self) -> [[f64; 3]; 4] {
        let add = |p: [f64; 3], q: [f64; 3]| std::array::from_fn(|k| p[k] + q[k]);
        [self.corner, add(self.corner, self.a), add(add(self.corner, self.a), self.b), add(self.corner, self.b)]
    }

    /// The unit normal `a x b / |a x b|`.
    pub fn normal(&self) -> [f64; 3] {
        let (a, b) = (self.a, self.b);
        let n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        n.map(|c| c / len)
    }

    /// The wall seen side-on (projected onto x-z) as a segment; `None` for walls facing the
    /// viewer (the side walls), which would cover the picture.
    pub fn side_on_segment(&self) -> Option<([f64; 2], [f64; 2])> {
        if self.normal()[1].abs() > 0.5 {
            return None;
        }
        let c = self.corners().map(|p| [p[0], p[2]]);
        let d2 = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
        let mut best = (c[0], c[1]);
        for i in 0..4 {
            for j in i + 1..4 {
                if d2(c[i], c[j]) > d2(best.0, best.1) {
                    best = (c[i], c[j]);
                }
            }
        }
        Some(best)
    }
}

/// The gate: the plane `x = length` from `z_bottom` up by the wall height, moving at `speed`.
pub fn gate(s: &SceneConfig, z_bottom: f64, speed: f64) -> WallQuad {
    let b = &s.box_;
    WallQuad {
        name: "gate",
        corner: [b.length, 0.0, z_bottom],
        a: [0.0, b.width, 0.0],
        b: [0.0, 0.0, b.wall_height],
        velocity: [0.0, 0.0, speed],
    }
}

/// Floor, back and side walls (the walls of every stage).
pub fn box_walls(s: &SceneConfig) -> Vec<WallQuad> {
    let b = &s.box_;
    let (l, w, h) = (b.length, b.width, b.wall_height);
    let still = |name, corner, a, b| WallQuad { name, corner, a, b, velocity: [0.0; 3] };
    vec![
        still("floor", [0.0, 0.0, 0.0], [l, 0.0, 0.0], [0.0, w, 0.0]),
        still("back", [0.0, 0.0, 0.0], [0.0, w, 0.0], [0.0, 0.0, h]),
        still("side_front", [0.0, 0.0, 0.0], [l, 0.0, 0.0], [0.0, 0.0, h]),
        still("side_rear", [0.0, w, 0.0], [l, 0.0, 0.0], [0.0, 0.0, h]),
    ]
}

/// The lip's three faces (back, top, front); none when the scene has no lip.
pub fn lip(s: &SceneConfig) -> Vec<WallQuad> {
    let b = &s.box_;
    if b.lip_height <= 0.0 {
        return Vec::new();
    }
    let (l, w, h, t) = (b.length, b.width, b.lip_height, b.lip_thickness);
    let still = |name, corner, a, b| WallQuad { name, corner, a, b, velocity: [0.0; 3] };
    vec![
        still("lip_back", [l, 0.0, 0.0], [0.0, w, 0.0], [0.0, 0.0, h]),
        still("lip_top", [l, 0.0, h], [t, 0.0, 0.0], [0.0, w, 0.0]),
        still("lip_front", [l + t, 0.0, 0.0], [0.0, w, 0.0], [0.0, 0.0, h]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_walls_enclose_the_box() {
        let s = SceneConfig::default_scene();
        let walls = box_walls(&s);
        assert_eq!(walls[0].normal(), [0.0, 0.0, 1.0], "floor faces up");
        assert_eq!(walls[1].normal(), [1.0, 0.0, 0.0], "back faces the box");
        assert!(walls[2].side_on_segment().is_none(), "side walls are not drawn side-on");
        let lip = lip(&s);
        assert_eq!(lip.len(), 3);
        assert_eq!(lip[2].corner[0], s.floor_end());
        let mut flat = s.clone();
        flat.box_.lip_height = 0.0;
        assert!(super::lip(&flat).is_empty());
        let (a, b) = gate(&s, 0.0, 0.5).side_on_segment().unwrap();
        assert_eq!((a, b), ([0.2, 0.0], [0.2, 0.32]));
    }
}
