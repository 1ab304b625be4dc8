//! The angle estimators on constructed heaps (no dynamics): particles placed on a known slope.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use uq_scene::angle::{Disc, fit_angle, study_angle};

const R: f64 = 0.005;

/// A heap falling towards +x at `deg`: a surface layer of discs whose centres lie on the line
/// `z = tan(deg) (x_end - x)` (jittered across it by up to `jitter` radii), resting on a
/// hexagonal packing whose centres stay two radii below that line. Like the repose box's heap,
/// it leans on a back wall at x = 0 and ends on the floor (centres at z >= r).
fn heap(deg: f64, x_end: f64, jitter: f64, seed: u64) -> Vec<Disc> {
    let (t, th) = (deg.to_radians().tan(), deg.to_radians());
    let line = |x: f64| t * (x_end - x);
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut discs = Vec::new();
    // Surface layer: spaced one diameter along the line, from a disc on the floor (centre z = r)
    // up to the back wall.
    let mut x = x_end - R / t;
    while x >= R {
        let off = jitter * R * (2.0 * rng.random::<f64>() - 1.0);
        discs.push(Disc { x: x + off * th.sin(), z: line(x) + off * th.cos(), r: R });
        x -= 2.0 * R * th.cos();
    }
    // Interior: hexagonal rows, kept where the centre is at least two diameters (perpendicular)
    // under the line so no interior disc pokes through the surface layer.
    let clearance = 4.0 * R / th.cos();
    for row in 0.. {
        let z = R + row as f64 * R * 3f64.sqrt();
        if z > line(R) {
            break;
        }
        let mut x = R + if row % 2 == 1 { R } else { 0.0 };
        while z <= line(x) - clearance {
            discs.push(Disc { x, z, r: R });
            x += 2.0 * R;
        }
    }
    discs
}

/// The study's estimator on a heap whose surface centres lie on the line: the top centre is on
/// the line, but the toe point (front-most x + r) sits short of where the centre line meets the
/// floor by r (1/tan - 1), a bias of the definition itself: about +0.7 degree at 25 degrees for
/// a 0.19 m heap of 5 mm particles, vanishing towards 45. 1 degree is the tolerance asked of the estimators;
/// it leaves margin for the jitter.
#[test]
fn both_estimators_recover_known_slopes_within_one_degree() {
    for (i, deg) in [25.0, 30.0, 35.0, 38.0, 40.0, 42.0, 45.0, 50.0].into_iter().enumerate() {
        let x_end = 0.20;
        for jitter in [0.0, 0.3] {
            let h = heap(deg, x_end, jitter, 11 + i as u64);
            let s = study_angle(&h).unwrap();
            let f = fit_angle(&h).unwrap();
            assert!((s.angle_deg - deg).abs() < 1.0, "study {deg}: {}", s.angle_deg);
            assert!((f.angle_deg - deg).abs() < 1.0, "fit {deg}: {}", f.angle_deg);
            assert!(f.points.len() >= 5, "the fit uses the slope, not a few points");
        }
    }
}

/// Without jitter the surface points are exactly on a line parallel to the centres' line, so the
/// fit recovers the slope to rounding error: the column selection and the least squares are exact.
#[test]
fn fit_is_exact_on_an_exact_surface() {
    for deg in [30.0, 40.0] {
        let f = fit_angle(&heap(deg, 0.2, 0.0, 1)).unwrap();
        assert!((f.angle_deg - deg).abs() < 1e-9, "{deg}: {}", f.angle_deg);
    }
}

/// One stray particle on top moves the study's estimate (its definition) but barely the fit.
#[test]
fn fit_resists_one_particle_that_the_study_method_follows() {
    let mut h = heap(40.0, 0.2, 0.0, 3);
    let before = (study_angle(&h).unwrap().angle_deg, fit_angle(&h).unwrap().angle_deg);
    let top = h.iter().copied().max_by(|a, b| a.z.total_cmp(&b.z)).unwrap();
    h.push(Disc { x: top.x + 2.0 * R, z: top.z + 1.2 * R, r: R });
    let after = (study_angle(&h).unwrap().angle_deg, fit_angle(&h).unwrap().angle_deg);
    assert!(after.0 - before.0 > 0.5, "the study method follows the new top: {before:?} -> {after:?}");
    assert!((after.1 - before.1).abs() < 0.2, "the fit barely moves: {before:?} -> {after:?}");
}

/// Hand-checked configurations of the study's definition.
#[test]
fn study_estimator_follows_its_definition() {
    let d = |x, z, r| Disc { x, z, r };
    // Top centre (0.01, 0.1); front-most particle at x = 0.105 with r = 0.005: run 0.1 -> 45 deg.
    let heap = [d(0.01, 0.1, 0.005), d(0.05, 0.04, 0.005), d(0.105, 0.005, 0.005)];
    let s = study_angle(&heap).unwrap();
    assert_eq!(s.top, [0.01, 0.1]);
    assert_eq!(s.toe, [0.11, 0.0]);
    assert!((s.angle_deg - 45.0).abs() < 1e-12);
    // The toe is the front-most x + r, not the front-most centre: a larger particle slightly
    // behind wins. Top (0, 0.1 sqrt 3), toe max(0.095 + 0.004, 0.09 + 0.01) = 0.1: 60 deg.
    let z_top = 0.1 * 3f64.sqrt();
    let heap = [d(0.0, z_top, 0.005), d(0.095, 0.005, 0.004), d(0.09, 0.01, 0.01)];
    let s = study_angle(&heap).unwrap();
    assert!((s.toe[0] - 0.1).abs() < 1e-15);
    assert!((s.angle_deg - 60.0).abs() < 1e-9, "{}", s.angle_deg);
    // Ties for the highest centre go to the one nearest the back: order does not matter.
    let a = [d(0.02, 0.05, 0.005), d(0.01, 0.05, 0.005), d(0.2, 0.005, 0.005)];
    let b = [a[2], a[0], a[1]];
    assert_eq!(study_angle(&a), study_angle(&b));
    assert_eq!(study_angle(&a).unwrap().top, [0.01, 0.05]);
    // One particle alone: its own top and toe, atan(z / r).
    let one = study_angle(&[d(0.1, 0.005, 0.005)]).unwrap();
    assert!((one.angle_deg - 45.0).abs() < 1e-12);
}

/// A flat layer (what frictionless particles leave) measures a low angle, never a crash.
#[test]
fn a_flat_layer_has_a_low_angle() {
    let layer: Vec<Disc> = (0..20).map(|i| Disc { x: R + 2.0 * R * i as f64, z: R, r: R }).collect();
    let s = study_angle(&layer).unwrap();
    assert!(s.angle_deg < 2.0, "{}", s.angle_deg);
    assert!(fit_angle(&layer).is_none_or(|f| f.angle_deg.abs() < 2.0));
}
