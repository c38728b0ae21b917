//! Line joining (Section 3.3, Algorithm 2 `JOINLINES`): segments of one DLO cut apart
//! by occlusions are chained when one ends before the next starts, the gap is at most
//! 50 mm and their directions differ by less than 35°.

use crate::geometry::{angle, angle_diff, Point};

pub const MAX_GAP_MM: f64 = 50.0; // Section 3.3: "smaller than 50 mm"
pub const MAX_ANGLE_DEG: f64 = 35.0; // Section 3.3: "smaller than 35 degrees"

/// An independent line in forward order (connector → outward).
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub points: Vec<Point>,
    pub invented: Vec<bool>,
    /// Captured segmented pixels (linear indices).
    pub captured: Vec<u32>,
}

/// A chain of joined lines (ML in Algorithm 2).
#[derive(Debug, Clone, PartialEq)]
pub struct MergedLine {
    pub points: Vec<Point>,
    pub invented: Vec<bool>,
    /// Total captured pixels of its members (cpl).
    pub captured_count: usize,
    /// Indices of its member lines, in order.
    pub members: Vec<usize>,
}

/// Direction over the last (or first) few points: a single step is too coarse.
fn end_direction(points: &[Point]) -> f64 {
    let n = points.len();
    angle(points[n.saturating_sub(4)], points[n - 1])
}

fn start_direction(points: &[Point]) -> f64 {
    angle(points[0], points[3.min(points.len() - 1)])
}

/// Chains `lines`; `px_per_mm` converts the 50 mm gap to working pixels.
/// Each line takes the closest admissible successor; when two lines claim the same
/// successor the closer claim wins (the paper does not say; this keeps chains disjoint).
pub fn join_lines(lines: &[Line], px_per_mm: f64) -> Vec<MergedLine> {
    let max_gap = MAX_GAP_MM * px_per_mm;
    let n = lines.len();
    let mut succ: Vec<Option<(usize, f64)>> = vec![None; n];
    for (i, a) in lines.iter().enumerate() {
        if a.points.len() < 2 {
            continue;
        }
        let end = *a.points.last().expect("non-empty");
        for (j, b) in lines.iter().enumerate() {
            if i == j || b.points.len() < 2 {
                continue;
            }
            let start = b.points[0];
            let gap = end.dist(start);
            // Algorithm 2, lines 27–28.
            if end.x < start.x
                && gap <= max_gap
                && angle_diff(end_direction(&a.points), start_direction(&b.points)) < MAX_ANGLE_DEG.to_radians()
                && succ[i].is_none_or(|(_, g)| gap < g)
            {
                succ[i] = Some((j, gap));
            }
        }
    }
    // One predecessor per line: the closest claim.
    let mut pred: Vec<Option<(usize, f64)>> = vec![None; n];
    for (i, s) in succ.iter().enumerate() {
        if let Some((j, gap)) = *s {
            if pred[j].is_none_or(|(_, g)| gap < g) {
                pred[j] = Some((i, gap));
            }
        }
    }
    let next = |i: usize| succ[i].and_then(|(j, _)| (pred[j].map(|(p, _)| p) == Some(i)).then_some(j));
    let mut used = vec![false; n];
    let mut out = Vec::new();
    for start in 0..n {
        if used[start] || pred[start].is_some_and(|(p, _)| next(p) == Some(start)) {
            continue;
        }
        let mut m = MergedLine { points: vec![], invented: vec![], captured_count: 0, members: vec![] };
        let mut cur = Some(start);
        while let Some(i) = cur {
            if used[i] {
                break;
            }
            used[i] = true;
            m.points.extend_from_slice(&lines[i].points);
            m.invented.extend_from_slice(&lines[i].invented);
            m.captured_count += lines[i].captured.len();
            m.members.push(i);
            cur = next(i);
        }
        out.push(m);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(x0: f64, x1: f64, f: impl Fn(f64) -> f64, cp: usize) -> Line {
        let points: Vec<Point> =
            (0..=((x1 - x0) / 8.0) as usize).map(|i| x0 + 8.0 * i as f64).map(|x| Point::new(x, f(x))).collect();
        Line { invented: vec![false; points.len()], points, captured: (0..cp as u32).collect() }
    }

    #[test]
    fn joins_three_segments_of_one_cable_in_order() {
        let f = |x: f64| 50.0 + 0.1 * x;
        let lines = vec![line(200.0, 300.0, f, 30), line(0.0, 80.0, f, 40), line(100.0, 180.0, f, 20)];
        let merged = join_lines(&lines, 3.0);
        assert_eq!(merged.len(), 1);
        assert_eq!(merged[0].members, vec![1, 2, 0]);
        assert_eq!(merged[0].captured_count, 90);
        assert!(merged[0].points.windows(2).all(|w| w[0].x < w[1].x));
    }

    #[test]
    fn refuses_a_sharp_turn_and_a_long_gap() {
        let lines = vec![line(0.0, 80.0, |_| 50.0, 10), line(100.0, 180.0, |x| 50.0 + (x - 100.0), 10)];
        assert_eq!(join_lines(&lines, 3.0).len(), 2); // 45° apart
        let lines = vec![line(0.0, 80.0, |_| 50.0, 10), line(240.0, 300.0, |_| 50.0, 10)];
        assert_eq!(join_lines(&lines, 3.0).len(), 2); // 160 px > 50 mm at 3 px/mm
        assert_eq!(join_lines(&lines, 4.0).len(), 1); // 160 px ≤ 200 px
    }

    #[test]
    fn takes_the_closest_candidate() {
        let lines =
            vec![line(0.0, 80.0, |_| 50.0, 10), line(150.0, 200.0, |_| 50.0, 10), line(100.0, 140.0, |_| 52.0, 10)];
        let merged = join_lines(&lines, 3.0);
        let first = merged.iter().find(|m| m.members[0] == 0).unwrap();
        assert_eq!(first.members, vec![0, 2, 1]);
    }
}
