//! Contact geometry: sphere-sphere, and sphere against a wall's faces, edges and corners.

use uq_dem::contact_geometry::{WallFeature, sphere_sphere, sphere_wall};
use uq_dem::{Vec3, Wall};

const R: f64 = 0.005;

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).norm() < 1e-12
}

#[test]
fn sphere_sphere_normal_and_overlap() {
    let d = Vec3::new(0.003, 0.004, 0.0); // |d| = 0.005
    let c = sphere_sphere(d, d.norm2(), 2.0 * R).unwrap();
    assert!(close(c.normal, Vec3::new(0.6, 0.8, 0.0)));
    assert!((c.overlap - 0.005).abs() < 1e-15);
    let far = Vec3::new(0.011, 0.0, 0.0);
    assert!(sphere_sphere(far, far.norm2(), 2.0 * R).is_none());
    // Touching counts, with zero overlap (the dashpot's onset is evaluated there).
    let touch = Vec3::new(2.0 * R, 0.0, 0.0);
    assert_eq!(sphere_sphere(touch, touch.norm2(), 2.0 * R).unwrap().overlap, 0.0);
}

/// The unit square `[0,1] x [0,1]` at `z = 0`.
fn square() -> Wall {
    Wall::rectangle(Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)).unwrap()
}

#[test]
fn rectangle_face_from_both_sides() {
    let w = square();
    let (c, f) = sphere_wall(&w, Vec3::new(0.3, 0.6, 0.004), R).unwrap();
    assert_eq!(f, WallFeature::Face);
    assert!(close(c.normal, Vec3::new(0.0, 0.0, -1.0)));
    assert!((c.overlap - 0.001).abs() < 1e-15);
    let (c, _) = sphere_wall(&w, Vec3::new(0.3, 0.6, -0.002), R).unwrap();
    assert!(close(c.normal, Vec3::new(0.0, 0.0, 1.0)));
    assert!((c.overlap - 0.003).abs() < 1e-15);
    assert!(sphere_wall(&w, Vec3::new(0.3, 0.6, 0.0051), R).is_none());
}

#[test]
fn rectangle_edge_and_corner() {
    let w = square();
    // Beyond the edge x = 1, level with the plane: the contact is with the edge, normal along -x.
    let (c, f) = sphere_wall(&w, Vec3::new(1.003, 0.5, 0.0), R).unwrap();
    assert_eq!(f, WallFeature::Edge);
    assert!(close(c.normal, Vec3::new(-1.0, 0.0, 0.0)));
    assert!((c.overlap - 0.002).abs() < 1e-15);
    // Diagonally beyond the edge: normal towards the edge line.
    let (c, f) = sphere_wall(&w, Vec3::new(1.003, 0.5, 0.004), R).unwrap();
    assert_eq!(f, WallFeature::Edge);
    assert!(close(c.normal, Vec3::new(-0.6, 0.0, -0.8)));
    assert!((c.overlap - 0.0).abs() < 1e-15);
    // Beyond the corner (1, 1, 0).
    let x = Vec3::new(1.002, 1.002, 0.001);
    let (c, f) = sphere_wall(&w, x, R).unwrap();
    assert_eq!(f, WallFeature::Corner);
    let d = Vec3::new(1.0, 1.0, 0.0) - x;
    assert!(close(c.normal, d / d.norm()));
    assert!((c.overlap - (R - d.norm())).abs() < 1e-15);
    // Just out of reach of the corner.
    assert!(sphere_wall(&w, Vec3::new(1.004, 1.004, 0.0), R).is_none());
}

#[test]
fn cuboid_has_one_contact_at_its_edge_and_pushes_out_from_inside() {
    // A lip: x in [0.200, 0.202], z in [0, 0.002], y in [0, 0.025].
    let lip = Wall::cuboid(Vec3::new(0.2, 0.0, 0.0), Vec3::new(0.002, 0.0, 0.0), Vec3::new(0.0, 0.025, 0.0), Vec3::new(0.0, 0.0, 0.002)).unwrap();
    // Sphere beyond the top-front edge (x = 0.202, z = 0.002).
    let x = Vec3::new(0.202 + 0.003, 0.01, 0.002 + 0.003);
    let (c, f) = sphere_wall(&lip, x, R).unwrap();
    assert_eq!(f, WallFeature::Edge);
    assert!(close(c.normal, Vec3::new(-1.0, 0.0, -1.0) / 2f64.sqrt()));
    assert!((c.overlap - (R - 0.003 * 2f64.sqrt())).abs() < 1e-15);
    // On top of the lip.
    let (c, f) = sphere_wall(&lip, Vec3::new(0.201, 0.01, 0.002 + 0.004), R).unwrap();
    assert_eq!(f, WallFeature::Face);
    assert!(close(c.normal, Vec3::new(0.0, 0.0, -1.0)));
    // Centre inside the block, nearest the top face.
    let (c, f) = sphere_wall(&lip, Vec3::new(0.201, 0.01, 0.0015), R).unwrap();
    assert_eq!(f, WallFeature::Inside);
    assert!(close(c.normal, Vec3::new(0.0, 0.0, -1.0)));
    assert!((c.overlap - (R + 0.0005)).abs() < 1e-15);
}

#[test]
fn infinite_plane_and_distance() {
    let p = Wall::plane(Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, 2.0)).unwrap();
    let (c, f) = sphere_wall(&p, Vec3::new(1e6, -1e6, 1.004), R).unwrap();
    assert_eq!(f, WallFeature::Face);
    assert!(close(c.normal, Vec3::new(0.0, 0.0, -1.0)));
    assert!((c.overlap - 0.001).abs() < 1e-9);
    let tilted = Wall::plane(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)).unwrap();
    assert!((tilted.distance(Vec3::new(1.0, 1.0, 5.0)) - 2f64.sqrt()).abs() < 1e-12);
    assert!((square().distance(Vec3::new(2.0, 0.5, 0.0)) - 1.0).abs() < 1e-15);
    assert_eq!(square().distance(Vec3::new(0.5, 0.5, 0.0)), 0.0);
}
