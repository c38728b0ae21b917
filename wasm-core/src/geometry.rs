//! Points in the working frame: x along the cables (away from the connector), y across.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

impl Point {
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    pub fn dist(self, other: Point) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    pub fn dist2(self, other: Point) -> f64 {
        let (dx, dy) = (self.x - other.x, self.y - other.y);
        dx * dx + dy * dy
    }
}

/// Arc length of a polyline.
pub fn polyline_length(points: &[Point]) -> f64 {
    points.windows(2).map(|w| w[0].dist(w[1])).sum()
}

/// Direction angle (radians) of the chord from `a` to `b`.
/// Unit normal of the polyline at point `i`, from the points `span` either side of it
/// (clamped at the ends); None where they coincide.
pub fn polyline_normal(pts: &[Point], i: usize, span: usize) -> Option<(f64, f64)> {
    let (a, b) = (pts[i.saturating_sub(span)], pts[(i + span).min(pts.len() - 1)]);
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len = dx.hypot(dy);
    (len > 0.0).then(|| (-dy / len, dx / len))
}

pub fn angle(a: Point, b: Point) -> f64 {
    (b.y - a.y).atan2(b.x - a.x)
}

/// Smallest absolute difference between two angles, in radians, in [0, π].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// The turn from angle `from` to angle `to`, in radians, in (−π, π] (positive is
/// counter-clockwise in x-right, y-down pixels, i.e. turning towards +y from +x).
pub fn signed_angle_diff(to: f64, from: f64) -> f64 {
    let d = (to - from).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

/// Squared distance from `p` to the segment from `a` to `b`.
pub fn segment_dist2(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p.x - a.x) * dx + (p.y - a.y) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.dist2(Point::new(a.x + t * dx, a.y + t * dy))
}

/// A polyline's segments sorted by their smallest x, to ask quickly whether a point lies
/// within some distance of the polyline (only segments whose x range can reach it are tested).
pub struct SegmentIndex {
    /// (smallest x, a, b) per segment, by smallest x.
    segments: Vec<(f64, Point, Point)>,
    /// The largest x extent of a segment.
    max_width: f64,
}

impl SegmentIndex {
    pub fn new(polyline: &[Point]) -> Self {
        let mut segments: Vec<(f64, Point, Point)> = match polyline {
            [p] => vec![(p.x, *p, *p)],
            _ => polyline.windows(2).map(|w| (w[0].x.min(w[1].x), w[0], w[1])).collect(),
        };
        segments.sort_by(|a, b| a.0.total_cmp(&b.0));
        let max_width = segments.iter().map(|(_, a, b)| (a.x - b.x).abs()).fold(0.0, f64::max);
        Self { segments, max_width }
    }

    /// Whether `p` lies within `tolerance` of the polyline.
    pub fn within(&self, p: Point, tolerance: f64) -> bool {
        let from = self.segments.partition_point(|s| s.0 < p.x - tolerance - self.max_width);
        let t2 = tolerance * tolerance;
        self.segments[from..]
            .iter()
            .take_while(|s| s.0 <= p.x + tolerance)
            .any(|&(_, a, b)| segment_dist2(p, a, b) <= t2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_index_answers_as_the_distance_to_every_segment_does() {
        // A wave that also runs backwards in x for a while, and points all around it.
        let pl: Vec<Point> = (0..80)
            .map(|i| i as f64 * 0.2)
            .map(|t| Point::new(10.0 * t - 30.0 * (t * 0.5).sin(), 20.0 * t.cos()))
            .collect();
        let index = SegmentIndex::new(&pl);
        let brute = |p: Point, tol: f64| {
            pl.windows(2).any(|w| {
                let (a, b) = (w[0], w[1]);
                let (dx, dy) = (b.x - a.x, b.y - a.y);
                let t = (((p.x - a.x) * dx + (p.y - a.y) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                p.dist(Point::new(a.x + t * dx, a.y + t * dy)) <= tol
            })
        };
        for i in 0..60 {
            for j in 0..30 {
                let p = Point::new(-40.0 + i as f64 * 3.0, -30.0 + j as f64 * 2.0);
                for tol in [0.5, 2.0, 6.0] {
                    assert_eq!(index.within(p, tol), brute(p, tol), "{p:?} {tol}");
                }
            }
        }
    }

    #[test]
    fn angle_diff_wraps_around() {
        assert!((angle_diff(3.1, -3.1) - (std::f64::consts::TAU - 6.2)).abs() < 1e-9);
        assert!((angle_diff(0.5, 0.2) - 0.3).abs() < 1e-9);
    }

    #[test]
    fn length_of_a_right_angle() {
        let p = [Point::new(0.0, 0.0), Point::new(3.0, 0.0), Point::new(3.0, 4.0)];
        assert!((polyline_length(&p) - 7.0).abs() < 1e-12);
    }
}

/// `x.round() as i64` without the libm call `f64::round` becomes in WASM (which has no
/// round-half-away-from-zero instruction): the same value for every finite x.
#[inline]
pub fn round_i64(x: f64) -> i64 {
    let t = x.trunc();
    (if (x - t).abs() >= 0.5 { t + x.signum() } else { t }) as i64
}

#[cfg(test)]
mod round_tests {
    use super::round_i64;

    #[test]
    fn round_i64_matches_f64_round() {
        for x in [
            -3.5,
            -2.5,
            -2.4999,
            -0.5,
            -0.49999999999999994,
            0.0,
            0.49999999999999994,
            0.5,
            1.5,
            2.5,
            1e15 + 0.5,
            123.456,
        ] {
            assert_eq!(round_i64(x), x.round() as i64, "{x}");
        }
        let mut v = 0.123_f64;
        for _ in 0..10_000 {
            v = (v * 7.31).rem_euclid(2000.0) - 1000.0;
            assert_eq!(round_i64(v), v.round() as i64, "{v}");
        }
    }
}
