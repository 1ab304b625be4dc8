//! ParaView snapshots as text: VTK XML PolyData (`.vtp`) for particles and walls, and a `.pvd`
//! collection that makes a folder of snapshots one time series. The CLI writes the files.

use uq_scene::frame::ParticleFrame;
use uq_scene::geometry::WallShape;
use std::fmt::Write;

/// Particles as vertices with `radius`, `velocity` and `id` (ParaView: Glyph by `radius`).
pub fn particles_vtp(p: &ParticleFrame) -> String {
    let n = p.position.len();
    let mut s = header(n, 0, n);
    s.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    array(&mut s, "radius", 1, p.radius.iter().map(|r| format!("{r:e}")));
    array(&mut s, "velocity", 3, p.velocity.iter().map(|v| format!("{:e} {:e} {:e}", v[0], v[1], v[2])));
    let _ = writeln!(s, "<DataArray type=\"UInt64\" Name=\"id\" format=\"ascii\">");
    for id in &p.id {
        let _ = writeln!(s, "{id}");
    }
    s.push_str("</DataArray>\n</PointData>\n");
    points(&mut s, &p.position);
    cells(&mut s, "Verts", (0..n).map(|i| vec![i]));
    s.push_str(FOOTER);
    s
}

/// Walls as quadrilaterals (a box as its six faces), with the wall's index as cell data.
pub fn walls_vtp(walls: &[WallShape]) -> String {
    let faces: Vec<(usize, [[f64; 3]; 4])> =
        walls.iter().enumerate().flat_map(|(i, w)| w.faces().into_iter().map(move |f| (i, f))).collect();
    let pts: Vec<[f64; 3]> = faces.iter().flat_map(|(_, f)| *f).collect();
    let mut s = header(pts.len(), faces.len(), 0);
    s.push_str("<CellData Scalars=\"wall\">\n<DataArray type=\"Int32\" Name=\"wall\" format=\"ascii\">\n");
    for (i, _) in &faces {
        let _ = writeln!(s, "{i}");
    }
    s.push_str("</DataArray>\n</CellData>\n");
    points(&mut s, &pts);
    cells(&mut s, "Polys", (0..faces.len()).map(|f| (4 * f..4 * f + 4).collect()));
    s.push_str(FOOTER);
    s
}

/// A `.pvd` collection: `(time, file name relative to the .pvd)` in time order.
pub fn collection(entries: &[(f64, String)]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
    for (t, file) in entries {
        let _ = writeln!(s, "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{}\"/>", crate::xml::escape(file));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

const FOOTER: &str = "</Piece>\n</PolyData>\n</VTKFile>\n";

fn header(points: usize, polys: usize, verts: usize) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n\
         <Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{polys}\">\n"
    )
}

fn array(s: &mut String, name: &str, components: usize, values: impl Iterator<Item = String>) {
    let _ = writeln!(s, "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"ascii\">");
    for v in values {
        let _ = writeln!(s, "{v}");
    }
    s.push_str("</DataArray>\n");
}

fn points(s: &mut String, pts: &[[f64; 3]]) {
    s.push_str("<Points>\n");
    array(s, "Points", 3, pts.iter().map(|p| format!("{:e} {:e} {:e}", p[0], p[1], p[2])));
    s.push_str("</Points>\n");
}

fn cells(s: &mut String, kind: &str, cells: impl Iterator<Item = Vec<usize>>) {
    let (mut conn, mut offsets, mut end) = (String::new(), String::new(), 0);
    for c in cells {
        end += c.len();
        let _ = writeln!(conn, "{}", c.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" "));
        let _ = writeln!(offsets, "{end}");
    }
    let _ = write!(
        s,
        "<{kind}>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n{conn}</DataArray>\n\
         <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n{offsets}</DataArray>\n</{kind}>\n"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn particle_file_declares_what_it_holds() {
        let f = ParticleFrame {
            id: vec![3, 9],
            position: vec![[0.0, 0.0, 0.5], [1.0, 0.0, 0.5]],
            velocity: vec![[0.0; 3], [0.0, 0.0, -1.0]],
            radius: vec![0.005, 0.005],
        };
        let s = particles_vtp(&f);
        assert!(s.contains("NumberOfPoints=\"2\" NumberOfVerts=\"2\""));
        assert!(s.contains("Name=\"radius\"") && s.contains("Name=\"velocity\"") && s.contains("Name=\"id\""));
        assert!(s.contains("\n9\n"), "ids are written");
        assert_eq!(s.matches("<DataArray").count(), s.matches("</DataArray>").count());
    }

    #[test]
    fn walls_are_quads_and_collections_list_times() {
        let s = walls_vtp(&uq_scene::geometry::box_walls(&uq_scene::SceneConfig::default_scene()));
        assert!(s.contains("NumberOfPoints=\"16\"") && s.contains("NumberOfPolys=\"4\""));
        assert!(s.contains("\n4\n8\n12\n16\n"), "offsets of four quads");
        let c = collection(&[(0.0, "p_0.vtp".into()), (0.5, "p_1.vtp".into())]);
        assert!(c.contains("timestep=\"5e-1\" part=\"0\" file=\"p_1.vtp\""));
    }
}
