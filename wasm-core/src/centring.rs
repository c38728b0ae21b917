//! Beyond the paper (`centre_snap`): the returned curve, a fit of the skeleton
//! points, is moved across itself onto the centre of its own mask where the mask shows one
//! cable there, so a fit that cuts a bend or rides one rim of the cable follows its axis.

use crate::geometry::{polyline_normal, Point};
use crate::mask::Mask;
use crate::options::{SNAP_MAX_RUN_D, SNAP_REACH_D, SNAP_SMOOTH_D};

/// The centre offset, along `n` from `p`, of the mask run nearest to `p` within `reach` px,
/// when that run is at most `max_run` px wide.
fn run_centre(mask: &Mask, p: Point, n: (f64, f64), reach: i64, max_run: f64) -> Option<f64> {
    let pixel = |t: i64| ((p.x + n.0 * t as f64).round(), (p.y + n.1 * t as f64).round());
    let on = |t: i64| {
        let (x, y) = pixel(t);
        mask.get(x as i64, y as i64)
    };
    // Pixel centres, not the sample positions, so rounding does not shift the centre.
    let across = |t: i64| {
        let (x, y) = pixel(t);
        (x - p.x) * n.0 + (y - p.y) * n.1
    };
    let hit = (0..=reach).flat_map(|t| [t, -t]).find(|&t| on(t))?;
    let limit = (2.0 * max_run).ceil() as i64;
    let (mut lo, mut hi) = (hit, hit);
    while hi - hit < limit && on(hi + 1) {
        hi += 1;
    }
    while hit - lo < limit && on(lo - 1) {
        lo -= 1;
    }
    ((hi - lo + 1) as f64 <= max_run).then(|| (across(lo) + across(hi)) / 2.0)
}

/// Moves each point of `pts` across the curve onto the centre of `mask`'s run there (none
/// found, or one too wide: offset 0), the offsets averaged over `SNAP_SMOOTH_D` each side.
pub fn snap_to_mask_centre(pts: &[Point], mask: &Mask, px_per_d: f64) -> Vec<Point> {
    let _stage = crate::profile::enter(crate::profile::Stage::OutputCurve);
    if pts.len() < 2 {
        return pts.to_vec();
    }
    let reach = (SNAP_REACH_D * px_per_d).round() as i64;
    let max_run = SNAP_MAX_RUN_D * px_per_d;
    let normals: Vec<Option<(f64, f64)>> = (0..pts.len()).map(|i| polyline_normal(pts, i, 1)).collect();
    let offsets: Vec<f64> = pts
        .iter()
        .zip(&normals)
        .map(|(&p, n)| n.and_then(|n| run_centre(mask, p, n, reach, max_run)).unwrap_or(0.0))
        .collect();
    let mut arc = vec![0.0; pts.len()];
    for i in 1..pts.len() {
        arc[i] = arc[i - 1] + pts[i].dist(pts[i - 1]);
    }
    let half = SNAP_SMOOTH_D * px_per_d;
    let mut lo = 0;
    let mut hi = 0;
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(pts.len());
    for i in 0..pts.len() {
        // Sliding window of the points within `half` of point i along the curve.
        while hi < pts.len() && arc[hi] <= arc[i] + half {
            sum += offsets[hi];
            hi += 1;
        }
        while arc[lo] < arc[i] - half {
            sum -= offsets[lo];
            lo += 1;
        }
        let shift = sum / (hi - lo) as f64;
        out.push(match normals[i] {
            Some(n) => Point::new(pts[i].x + n.0 * shift, pts[i].y + n.1 * shift),
            None => pts[i],
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::draw;

    fn line(y: f64) -> Vec<Point> {
        (0..=50).map(|i| Point::new(10.0 + 2.0 * i as f64, y)).collect()
    }

    #[test]
    fn moves_a_curve_riding_one_rim_onto_the_cable_axis() {
        let mut m = Mask::new(130, 60);
        draw(&mut m, 0, 130, 4.0, |_| 30.0);
        // 1.5 px off the axis of a 4 px cable (px/D 4).
        let snapped = snap_to_mask_centre(&line(31.5), &m, 4.0);
        assert!(snapped[5..45].iter().all(|p| (p.y - 30.0).abs() <= 0.3), "{:?}", snapped[20]);
    }

    #[test]
    fn leaves_the_curve_where_the_mask_is_beyond_reach_or_more_than_one_cable() {
        let mut m = Mask::new(130, 60);
        draw(&mut m, 0, 130, 4.0, |_| 20.0); // 10 px away: beyond 0.75 D
        let far = snap_to_mask_centre(&line(30.0), &m, 4.0);
        assert!(far.iter().all(|p| (p.y - 30.0).abs() < 1e-9));
        let mut wide = Mask::new(130, 60);
        draw(&mut wide, 0, 130, 10.0, |_| 32.0); // a blob 2.5 D wide
        let kept = snap_to_mask_centre(&line(30.0), &wide, 4.0);
        assert!(kept.iter().all(|p| (p.y - 30.0).abs() < 1e-9));
    }
}
