//! Curves that run on one another: the measures behind `line_assignment`, the avoided
//! curves of a cable request, and the shared-curve flags.

use super::*;

/// Half a diameter: two cables running side by side are a diameter apart and do not count;
/// a cable on another's line is on it.
pub const SHARED_TOLERANCE_D: f64 = 0.5;

/// Share of `points` within `tolerance` of the polyline `other`.
pub fn share_near(points: &[Point], other: &[Point], tolerance: f64) -> f64 {
    if points.is_empty() || other.is_empty() {
        return 0.0;
    }
    let index = SegmentIndex::new(other);
    let near = points.iter().filter(|&&p| index.within(p, tolerance)).count();
    near as f64 / points.len() as f64
}

/// Share of `points` beside the polyline `other`: within `near` of it but not within `on`
/// (`alongside`). One index answers both distances.
pub fn share_beside(points: &[Point], other: &[Point], on: f64, near: f64) -> f64 {
    if points.is_empty() || other.is_empty() {
        return 0.0;
    }
    let index = SegmentIndex::new(other);
    let n = points.len() as f64;
    let count = |tolerance: f64| points.iter().filter(|&&p| index.within(p, tolerance)).count() as f64;
    count(near) / n - count(on) / n
}

/// The longest stretch of `points` (arc length along it) whose points lie within `tolerance`
/// of the polyline `other`: how long one curve runs on another.
pub fn shared_run(points: &[Point], other: &[Point], tolerance: f64) -> f64 {
    if other.is_empty() {
        return 0.0;
    }
    let index = SegmentIndex::new(other);
    let on: Vec<bool> = points.iter().map(|&p| index.within(p, tolerance)).collect();
    let (mut best, mut current) = (0.0f64, 0.0);
    for (w, near) in points.windows(2).zip(on.windows(2)) {
        if near[0] && near[1] {
            current += w[0].dist(w[1]);
            best = best.max(current);
        } else {
            current = 0.0;
        }
    }
    best
}

/// Whether `points` follows one of `cable.avoid` (`line_assignment`).
pub(super) fn follows_avoided(points: &[Point], cable: &CableRequest, px_per_d: f64) -> bool {
    cable.avoid.iter().any(|a| {
        let other: Vec<Point> = a.iter().map(|q| Point::new(q[0], q[1])).collect();
        share_near(points, &other, SHARED_TOLERANCE_D * px_per_d) > SHARED_SHARE
    })
}
