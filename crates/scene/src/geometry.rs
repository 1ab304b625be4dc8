//! The repose box's walls as plain rectangles, stage by stage.
//!
//! The fill stage sees only what can touch the fill: floor, back, sides and the closed gate.
//! The lip sits behind the closed gate, so it is added when the gate opens; the lip's inputs
//! therefore do not affect the settled placement (and are not part of its cache key). The floor
//! spans the box interior; beyond it the lip's top is the floor, so the floor's edge is the
//! lip's front face (`SceneConfig::floor_end`).

use super::config::SceneConfig;

/// A wall as the engine takes it: the box `corner + s e0 + t e1 + u e2`, `s, t, u in [0, 1]`;
/// a rectangle has `e2 = 0`. The repose box's walls are axis-aligned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallShape {
    pub name: &'static str,
    pub corner: [f64; 3],
    pub edges: [[f64; 3]; 3],
    /// The wall's velocity (only the gate moves).
    pub velocity: [f64; 3],
}

fn add(p: [f64; 3], q: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|k| p[k] + q[k])
}

impl WallShape {
    pub fn rectangle(name: &'static str, corner: [f64; 3], a: [f64; 3], b: [f64; 3]) -> Self {
        WallShape { name, corner, edges: [a, b, [0.0; 3]], velocity: [0.0; 3] }
    }

    pub fn cuboid(name: &'static str, corner: [f64; 3], edges: [[f64; 3]; 3]) -> Self {
        WallShape { name, corner, edges, velocity: [0.0; 3] }
    }

    pub fn is_rectangle(&self) -> bool {
        self.edges[2] == [0.0; 3]
    }

    /// The faces as quadrilaterals (one for a rectangle, six for a box), corners in order.
    pub fn faces(&self) -> Vec<[[f64; 3]; 4]> {
        let quad = |o: [f64; 3], a: [f64; 3], b: [f64; 3]| [o, add(o, a), add(add(o, a), b), add(o, b)];
        let [e0, e1, e2] = self.edges;
        let c = self.corner;
        if self.is_rectangle() {
            return vec![quad(c, e0, e1)];
        }
        vec![
            quad(c, e0, e1),
            quad(add(c, e2), e0, e1),
            quad(c, e0, e2),
            quad(add(c, e1), e0, e2),
            quad(c, e1, e2),
            quad(add(c, e0), e1, e2),
        ]
    }

    /// The unit normal of a rectangle, `e0 x e1 / |e0 x e1|`.
    pub fn normal(&self) -> [f64; 3] {
        let [a, b, _] = self.edges;
        let n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        n.map(|c| c / len)
    }

    /// The wall seen side-on (projected onto x-z) as segments: a rectangle is a segment (none for
    /// walls facing the viewer, the side walls, which would cover the picture), a box its outline.
    pub fn side_on_segments(&self) -> Vec<([f64; 2], [f64; 2])> {
        let corners: Vec<[f64; 2]> = self.faces().iter().flatten().map(|p| [p[0], p[2]]).collect();
        if self.is_rectangle() {
            if self.normal()[1].abs() > 0.5 {
                return Vec::new();
            }
            let d2 = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            let mut best = (corners[0], corners[1]);
            for &p in &corners {
                for &q in &corners {
                    if d2(p, q) > d2(best.0, best.1) {
                        best = (p, q);
                    }
                }
            }
            return vec![best];
        }
        let (x0, x1, z0, z1) = corners.iter().fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |b, p| {
            (b.0.min(p[0]), b.1.max(p[0]), b.2.min(p[1]), b.3.max(p[1]))
        });
        vec![([x0, z0], [x1, z0]), ([x1, z0], [x1, z1]), ([x1, z1], [x0, z1]), ([x0, z1], [x0, z0])]
    }
}

/// The gate: the plane `x = length` from `z_bottom` up by the wall height, moving at `speed`.
pub fn gate(s: &SceneConfig, z_bottom: f64, speed: f64) -> WallShape {
    let b = &s.box_;
    let shape = WallShape::rectangle("gate", [b.length, 0.0, z_bottom], [0.0, b.width, 0.0], [0.0, 0.0, b.wall_height]);
    WallShape { velocity: [0.0, 0.0, speed], ..shape }
}

/// Floor, back and side walls (the walls of every stage).
pub fn box_walls(s: &SceneConfig) -> Vec<WallShape> {
    let b = &s.box_;
    let (l, w, h) = (b.length, b.width, b.wall_height);
    let still = WallShape::rectangle;
    vec![
        still("floor", [0.0, 0.0, 0.0], [l, 0.0, 0.0], [0.0, w, 0.0]),
        still("back", [0.0, 0.0, 0.0], [0.0, w, 0.0], [0.0, 0.0, h]),
        still("side_front", [0.0, 0.0, 0.0], [l, 0.0, 0.0], [0.0, 0.0, h]),
        still("side_rear", [0.0, w, 0.0], [l, 0.0, 0.0], [0.0, 0.0, h]),
    ]
}

/// The lip: a solid block `x in [length, length + t]`, `z in [0, h]` across the box; none when
/// the scene has no lip.
pub fn lip(s: &SceneConfig) -> Option<WallShape> {
    let b = &s.box_;
    (b.lip_height > 0.0).then(|| {
        let edges = [[b.lip_thickness, 0.0, 0.0], [0.0, b.width, 0.0], [0.0, 0.0, b.lip_height]];
        WallShape::cuboid("lip", [b.length, 0.0, 0.0], edges)
    })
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
        assert!(walls[2].side_on_segments().is_empty(), "side walls are not drawn side-on");
        let lip = lip(&s).unwrap();
        assert_eq!(lip.faces().len(), 6);
        let outline = lip.side_on_segments();
        assert_eq!(outline.len(), 4);
        assert!(outline.iter().any(|(a, b)| a[0] == s.floor_end() && b[0] == s.floor_end()), "front face at the floor's end");
        let mut flat = s.clone();
        flat.box_.lip_height = 0.0;
        assert!(super::lip(&flat).is_none());
        assert_eq!(gate(&s, 0.0, 0.5).side_on_segments(), vec![([0.2, 0.0], [0.2, 0.32])]);
    }
}
