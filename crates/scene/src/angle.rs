//! The angle of repose of a heap seen side-on (x along the box, z up), two ways:
//! - [`study_angle`], the study's method: from the centre of the highest particle, `P_top`, to the
//!   front-most point of the slope on the floor, `P_toe` = (front-most particle's `x + r`, 0):
//!   `angle = atan(z_top / (x_toe - x_top))`;
//! - [`fit_angle`], a straight line fitted to the heap's free surface, which no single particle
//!   can move much.
//!
//! The heap is assumed to fall towards +x (the gate side), as the repose box's does.

/// A particle seen side-on: its centre's `x` and `z` and its radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    pub x: f64,
    pub z: f64,
    pub r: f64,
}

/// The study's estimate and the two points that define it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyAngle {
    pub angle_deg: f64,
    /// Centre of the highest particle.
    pub top: [f64; 2],
    /// Front-most point of the slope, on the floor (`z = 0`).
    pub toe: [f64; 2],
}

/// The study's angle; `None` for an empty heap. Ties for the highest particle go to the one
/// nearest the back (smallest `x`), so the result does not depend on the particles' order.
pub fn study_angle(heap: &[Disc]) -> Option<StudyAngle> {
    let top = heap.iter().copied().reduce(|a, b| if b.z > a.z || (b.z == a.z && b.x < a.x) { b } else { a })?;
    let x_toe = heap.iter().map(|d| d.x + d.r).fold(f64::NEG_INFINITY, f64::max);
    // x_toe >= top.x + top.r > top.x, so the run is positive for any non-empty heap.
    let angle = top.z.atan2(x_toe - top.x).to_degrees();
    Some(StudyAngle { angle_deg: angle, top: [top.x, top.z], toe: [x_toe, 0.0] })
}

/// The fitted estimate: the line and the surface points it was fitted to.
#[derive(Debug, Clone, PartialEq)]
pub struct FitAngle {
    pub angle_deg: f64,
    /// The line `z = intercept + slope * x` through the surface points (tops of particles).
    pub slope: f64,
    pub intercept: f64,
    pub points: Vec<[f64; 2]>,
}

/// The band of the heap's height whose surface is fitted: the toe (rounded by the floor and the
/// lip) and the crest (rounded, or the untouched fill's plateau) are left out.
pub const FIT_BAND: (f64, f64) = (0.15, 0.85);

/// A least-squares line through the free surface: the box is cut into columns one mean diameter
/// wide, each column's surface point is the top (`x`, `z + r`) of its highest particle, and the
/// points downstream of the highest column whose height is within [`FIT_BAND`] of the heap's
/// height are fitted. `None` when fewer than three points qualify.
pub fn fit_angle(heap: &[Disc]) -> Option<FitAngle> {
    if heap.is_empty() {
        return None;
    }
    let width = 2.0 * heap.iter().map(|d| d.r).sum::<f64>() / heap.len() as f64;
    let x0 = heap.iter().map(|d| d.x).fold(f64::INFINITY, f64::min);
    let mut columns: Vec<Option<[f64; 2]>> = Vec::new();
    for d in heap {
        let k = ((d.x - x0) / width) as usize;
        if columns.len() <= k {
            columns.resize(k + 1, None);
        }
        let top = [d.x, d.z + d.r];
        if columns[k].is_none_or(|c| top[1] > c[1]) {
            columns[k] = Some(top);
        }
    }
    let surface: Vec<[f64; 2]> = columns.into_iter().flatten().collect();
    let (crest, height) = surface.iter().enumerate().fold((0, f64::NEG_INFINITY), |best, (i, p)| {
        if p[1] > best.1 { (i, p[1]) } else { best }
    });
    let (lo, hi) = (FIT_BAND.0 * height, FIT_BAND.1 * height);
    let points: Vec<[f64; 2]> = surface[crest..].iter().copied().filter(|p| p[1] >= lo && p[1] <= hi).collect();
    if points.len() < 3 {
        return None;
    }
    let (slope, intercept) = least_squares(&points);
    Some(FitAngle { angle_deg: (-slope).atan().to_degrees(), slope, intercept, points })
}

fn least_squares(points: &[[f64; 2]]) -> (f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let mz = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p[0] - mx).powi(2)).sum();
    let sxz: f64 = points.iter().map(|p| (p[0] - mx) * (p[1] - mz)).sum();
    let slope = sxz / sxx;
    (slope, mz - slope * mx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_recovers_an_exact_line() {
        let pts: Vec<[f64; 2]> = (0..5).map(|i| [i as f64, 3.0 - 0.5 * i as f64]).collect();
        let (b, a) = least_squares(&pts);
        assert!((b + 0.5).abs() < 1e-14 && (a - 3.0).abs() < 1e-14);
    }

    #[test]
    fn empty_heap_has_no_angle() {
        assert!(study_angle(&[]).is_none());
        assert!(fit_angle(&[]).is_none());
    }
}
