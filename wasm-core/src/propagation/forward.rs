//! Forward DLO propagation (FWP, Section 3.2): from a start point, evaluation windows
//! step along the cable, each choosing the segmented border pixel closest to the
//! direction point. BWP reuses it with `direction = -1` (the paper mirrors the image;
//! stepping towards −x is the same thing without the copy).

use crate::geometry::{angle_diff, round_i64, Point};
use crate::mask::Mask;
use crate::params::Refinements;
use serde::Serialize;

/// Why a propagation stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Reached the image border or the end of the analysed region.
    ImageEnd,
    /// Reached the requested arc length (`length_mm`).
    Length,
    /// More than `mpc_max` consecutive windows without a segmented pixel (Section 3.2).
    Misses,
    /// The chosen point did not advance (a loop); the authors' code stops here too.
    Stalled,
}

/// One evaluation window, for display: `[x0, y0, x1, y1]` in working-frame pixels.
pub type Window = [f64; 4];

#[derive(Debug, Clone)]
pub struct PropagationConfig {
    /// Window depth along the propagation direction, px.
    pub depth: f64,
    /// Window half-height across it, px.
    pub half_height: f64,
    pub mpc_max: u32,
    /// +1 propagates towards +x (FWP), −1 towards −x (BWP, Section 3.3).
    pub direction: f64,
    /// x at which the analysed region ends (image end or connector column).
    pub x_stop: f64,
    /// `x_stop` is the image border or the connector (not a length limit): invented points
    /// that reach it bridge an occlusion there and are kept.
    pub x_stop_is_border: bool,
    /// Maximum arc length to follow, px (`length_mm`).
    pub max_arc: f64,
    /// A turn larger than this between steps is replaced by the direction point (authors' code: 40°).
    pub max_turn_deg: f64,
    /// Cable diameter in px (px/D).
    pub cable_width: f64,
    pub refinements: Refinements,
}

#[derive(Debug, Clone, Default)]
pub struct Propagation {
    /// Skeleton points from the start outward.
    pub points: Vec<Point>,
    /// Per point: true when it was invented through an occlusion (Fig. 3(c)).
    pub invented: Vec<bool>,
    pub windows: Vec<Window>,
    /// Linear indices of the segmented pixels captured by the windows (unique: each step
    /// captures the columns after the previous point, and x strictly advances).
    pub captured: Vec<u32>,
    /// Total windows with no segmented pixel (mp).
    pub mp: u32,
    /// Longest run of consecutive windows with no segmented pixel (mpc).
    pub mpc: u32,
    pub stop: Option<StopReason>,
    /// Reached the end of the analysed region, or 70 % of its length (authors' code).
    pub success: bool,
}

/// FWP's initial point: the segmented pixel closest to the theoretical one, within
/// `radius` px (Section 3.2: "to correct misalignments").
pub fn locate_start(mask: &Mask, theoretical: Point, radius: f64) -> Option<Point> {
    let (cx, cy) = (theoretical.x.round() as i64, theoretical.y.round() as i64);
    let r = radius.ceil() as i64;
    let mut best: Option<(f64, Point)> = None;
    for y in cy - r..=cy + r {
        for x in cx - r..=cx + r {
            if !mask.get(x, y) {
                continue;
            }
            let p = Point::new(x as f64, y as f64);
            let d = p.dist2(theoretical);
            if d <= radius * radius && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, p));
            }
        }
    }
    best.map(|(_, p)| p)
}

/// Midpoints of the runs of consecutive segmented pixels along a line of pixels.
/// A run is one crossing of a cable, so its midpoint is a point on the cable's axis
/// (the paper takes single border pixels; runs are our refinement, used by default).
/// A run wider than 1.5 diameters is more than one cable (touching or crossing): its
/// pixels are all candidates, so the direction point decides.
fn run_midpoints(pixels: impl Iterator<Item = ((i64, i64), bool)>, max_run: f64, out: &mut Vec<Point>) {
    let emit = |a: (i64, i64), b: (i64, i64), out: &mut Vec<Point>| {
        let len = (b.0 - a.0).abs().max((b.1 - a.1).abs()) as f64 + 1.0;
        if len > max_run {
            let n = len as i64 - 1;
            let (sx, sy) = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
            out.extend((0..=n).map(|k| Point::new((a.0 + sx * k) as f64, (a.1 + sy * k) as f64)));
        } else {
            out.push(Point::new((a.0 + b.0) as f64 / 2.0, (a.1 + b.1) as f64 / 2.0));
        }
    };
    let mut run: Option<((i64, i64), (i64, i64))> = None;
    for (p, on) in pixels {
        match (on, run) {
            (true, None) => run = Some((p, p)),
            (true, Some((a, _))) => run = Some((a, p)),
            (false, Some((a, b))) => {
                emit(a, b, out);
                run = None;
            }
            (false, None) => {}
        }
    }
    if let Some((a, b)) = run {
        emit(a, b, out);
    }
}

/// Candidates on the window border: the far edge, and the side edges over the second
/// half of the depth (authors' code).
fn border_candidates(mask: &Mask, p: (i64, i64), depth: i64, hh: i64, dir: i64, max_run: f64, out: &mut Vec<Point>) {
    out.clear();
    let far = p.0 + dir * depth;
    run_midpoints((-hh..=hh).map(|dy| ((far, p.1 + dy), mask.get(far, p.1 + dy))), max_run, out);
    for y in [p.1 - hh, p.1 + hh] {
        // The far corner belongs to the far edge already.
        run_midpoints(((depth + 1) / 2..depth).map(|k| ((p.0 + dir * k, y), mask.get(p.0 + dir * k, y))), max_run, out);
    }
}

/// Fallback when the border is empty: candidates strictly inside the window, column by column.
fn inside_candidates(mask: &Mask, p: (i64, i64), depth: i64, hh: i64, dir: i64, max_run: f64, out: &mut Vec<Point>) {
    out.clear();
    for k in 1..depth {
        let x = p.0 + dir * k;
        run_midpoints((-(hh - 1)..hh).map(|dy| ((x, p.1 + dy), mask.get(x, p.1 + dy))), max_run, out);
    }
}

/// Segmented pixels of the window reachable from the current point (8-connected): per
/// window column (k = 0..=depth along the direction) a bit per row (dy + hh), or, for
/// windows taller than 128 rows, a flag per pixel.
enum WindowReach {
    Bits(Vec<u128>),
    Pixels { seen: Vec<bool>, width: i64 },
}

impl WindowReach {
    fn contains(&self, c: &Point, p: (i64, i64), hh: i64, dir: i64) -> bool {
        let k = dir * (round_i64(c.x) - p.0);
        let r = round_i64(c.y) - p.1 + hh;
        if k < 0 || !(0..=2 * hh).contains(&r) {
            return false;
        }
        match self {
            WindowReach::Bits(columns) => (k as usize) < columns.len() && (columns[k as usize] >> r) & 1 == 1,
            WindowReach::Pixels { seen, width } => k < *width && seen[(r * width + k) as usize],
        }
    }
}

/// The connected component of the seeds (the current point's column, |dy| ≤ 2) inside the
/// window, by sweeps over column bit masks until nothing changes: the same set as a
/// pixel-by-pixel flood fill, at a fraction of the cost.
fn connected_in_window(mask: &Mask, p: (i64, i64), depth: i64, hh: i64, dir: i64, reuse: WindowReach) -> WindowReach {
    let rows = 2 * hh + 1;
    if rows > 128 {
        return connected_in_window_by_pixels(mask, p, depth, hh, dir);
    }
    let width = (depth + 1) as usize;
    let column =
        |k: i64| (0..rows).fold(0u128, |bits, r| bits | (u128::from(mask.get(p.0 + dir * k, p.1 + r - hh)) << r));
    let cols: Vec<u128> = (0..width as i64).map(column).collect();
    let fill = |mut r: u128, col: u128| loop {
        let grown = (r | (r << 1) | (r >> 1)) & col;
        if grown == r {
            return r;
        }
        r = grown;
    };
    let seeds = (-2i64..=2).filter(|dy| dy.abs() <= hh).fold(0u128, |b, dy| b | 1 << (dy + hh));
    let mut reach = match reuse {
        WindowReach::Bits(v) => v,
        WindowReach::Pixels { .. } => Vec::new(),
    };
    reach.clear();
    reach.resize(width, 0);
    reach[0] = fill(cols[0] & seeds, cols[0]);
    loop {
        let mut changed = false;
        let mut spread = |reach: &mut Vec<u128>, from: usize, to: usize| {
            let f = reach[from];
            let n = fill(reach[to] | ((f | (f << 1) | (f >> 1)) & cols[to]), cols[to]);
            if n != reach[to] {
                reach[to] = n;
                changed = true;
            }
        };
        for k in 1..width {
            spread(&mut reach, k - 1, k);
        }
        for k in (0..width - 1).rev() {
            spread(&mut reach, k + 1, k);
        }
        if !changed {
            return WindowReach::Bits(reach);
        }
    }
}

/// The flood fill pixel by pixel: windows taller than 128 rows, and the tests' reference.
fn connected_in_window_by_pixels(mask: &Mask, p: (i64, i64), depth: i64, hh: i64, dir: i64) -> WindowReach {
    let width = depth + 1;
    let mut seen = vec![false; (width * (2 * hh + 1)) as usize];
    let mut stack: Vec<(i64, i64)> = Vec::new();
    for dy in [0i64, -1, 1, -2, 2] {
        if dy.abs() <= hh && mask.get(p.0, p.1 + dy) {
            stack.push((0, dy));
        }
    }
    while let Some((k, dy)) = stack.pop() {
        let i = ((dy + hh) * width + k) as usize;
        if seen[i] {
            continue;
        }
        seen[i] = true;
        for (a, b) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
            let (nk, ndy) = (k + a, dy + b);
            if nk >= 0
                && nk < width
                && ndy.abs() <= hh
                && !seen[((ndy + hh) * width + nk) as usize]
                && mask.get(p.0 + dir * nk, p.1 + ndy)
            {
                stack.push((nk, ndy));
            }
        }
    }
    WindowReach::Pixels { seen, width }
}

/// `Refinements::connected_turns`: the sharpest bend followed in one step.
pub const MAX_BEND_DEG: f64 = 100.0;

/// Pixels sampled on the straight segment from `a` to `b`.
fn segment_samples(a: Point, b: Point) -> usize {
    (b.x - a.x).abs().max((b.y - a.y).abs()).ceil().max(1.0) as usize
}

/// Segmented pixels on the straight segment from `a` to `b` (first-step score).
fn segment_support(mask: &Mask, a: Point, b: Point) -> usize {
    let n = segment_samples(a, b);
    (1..=n)
        .filter(|&i| {
            let t = i as f64 / n as f64;
            mask.get(round_i64(a.x + t * (b.x - a.x)), round_i64(a.y + t * (b.y - a.y)))
        })
        .count()
}

/// Whether the step `v` turns more than `max` radians from the direction `d`. The cosine
/// settles all but the cases within 1e-9 of the limit without two `atan2`s; those take the
/// angles, so the answer is exactly the angle comparison's.
fn sharp_turn(v: (f64, f64), d: (f64, f64), max: f64, cos_max: f64) -> bool {
    let norms = ((v.0 * v.0 + v.1 * v.1) * (d.0 * d.0 + d.1 * d.1)).sqrt();
    if norms > 0.0 {
        let cos = (v.0 * d.0 + v.1 * d.1) / norms;
        if cos > cos_max + 1e-9 {
            return false;
        }
        if cos < cos_max - 1e-9 {
            return true;
        }
    }
    angle_diff(v.1.atan2(v.0), d.1.atan2(d.0)) > max
}

/// Direction point: where the ray from `p` along `d` leaves the window (Section 3.2).
fn direction_point(p: Point, d: (f64, f64), depth: f64, hh: f64) -> Point {
    let tx = if d.0.abs() > 1e-9 { depth / d.0.abs() } else { f64::INFINITY };
    let ty = if d.1.abs() > 1e-9 { hh / d.1.abs() } else { f64::INFINITY };
    let t = tx.min(ty);
    Point::new(p.x + t * d.0, p.y + t * d.1)
}

/// Unit direction of travel from the last points. The paper (Section 3.2): the line
/// through the two previous points. `Refinements::smoothed_direction`: over up to three
/// steps, clamped to ±75° of the propagation axis (the model is y(x), so a cable cannot
/// turn back).
fn travel_direction(points: &[Point], dir: f64, smoothed: bool) -> (f64, f64) {
    let n = points.len();
    let last = points[n - 1];
    if !smoothed {
        let prev = points[n.saturating_sub(2)];
        let (dx, dy) = (last.x - prev.x, last.y - prev.y);
        // Every point lies ahead of the one before (windows open along the axis); where two
        // coincide the axis stands in.
        let len = dx.hypot(dy);
        return if dx * dir > 0.0 && len > 0.0 { (dx / len, dy / len) } else { (dir, 0.0) };
    }
    // Baseline over up to three steps: one step of a few pixels quantises the angle coarsely.
    let from = points[n.saturating_sub(4)];
    let (mut dx, mut dy) = (last.x - from.x, last.y - from.y);
    if dx * dir <= 0.0 && dy == 0.0 {
        dx = dir;
    }
    let max = 75f64.to_radians();
    let mut a = dy.atan2(dx * dir);
    a = a.clamp(-max, max);
    dx = dir * a.cos();
    dy = a.sin();
    (dx, dy)
}

/// Runs FWP from `start` (already a segmented pixel) on `mask`.
pub fn propagate(mask: &Mask, start: Point, cfg: &PropagationConfig) -> Propagation {
    let dir = cfg.direction.signum() as i64;
    let depth = cfg.depth.round().max(2.0) as i64;
    let hh = cfg.half_height.round().max(1.0) as i64;
    let mut out = Propagation { points: vec![start], invented: vec![false], ..Default::default() };
    let mut captured: Vec<u32> = Vec::new();
    let mut run = 0u32;
    let mut arc = 0.0;
    // Scratch buffers reused across steps.
    let mut reach = WindowReach::Bits(Vec::new());
    let mut cands: Vec<Point> = Vec::new();
    let max_turn = cfg.max_turn_deg.to_radians();
    let cos_max_turn = max_turn.cos();
    let max_bend = MAX_BEND_DEG.to_radians();
    let cos_max_bend = max_bend.cos();

    loop {
        let p = *out.points.last().expect("start point");
        let pi = (round_i64(p.x), round_i64(p.y));
        let ahead = cfg.direction * (cfg.x_stop - p.x);
        if ahead < 1.0 || pi.1 <= 0 || pi.1 >= mask.height as i64 - 1 {
            out.stop = Some(StopReason::ImageEnd);
            break;
        }
        if arc >= cfg.max_arc {
            out.stop = Some(StopReason::Length);
            break;
        }
        let first_step = out.points.len() == 1;
        // First step: direction unknown, so a window twice as deep and high is searched
        // and the candidate with most support on the straight segment wins (authors' code).
        let (step_depth, step_hh) = if first_step { (2 * depth, 2 * hh) } else { (depth, hh) };
        let d = if first_step {
            (cfg.direction, 0.0)
        } else {
            travel_direction(&out.points, cfg.direction, cfg.refinements.smoothed_direction)
        };
        let dp = direction_point(p, d, step_depth as f64, step_hh as f64);

        // Without the run refinement every run is split into its pixels (the paper's candidates).
        let max_run = if cfg.refinements.run_candidates { 1.5 * cfg.cable_width } else { 0.0 };
        border_candidates(mask, pi, step_depth, step_hh, dir, max_run, &mut cands);
        if cands.is_empty() {
            inside_candidates(mask, pi, step_depth, step_hh, dir, max_run, &mut cands);
        }
        // Whether the candidates left are connected to the current point, when computed.
        let mut connected: Option<bool> = None;
        if cfg.refinements.connected_candidates && cands.len() > 1 {
            reach = connected_in_window(mask, pi, step_depth, step_hh, dir, reach);
            let any = cands.iter().any(|c| reach.contains(c, pi, step_hh, dir));
            if any {
                cands.retain(|c| reach.contains(c, pi, step_hh, dir));
            }
            connected = Some(any);
        }
        let mut invented = false;
        let mut next = if cands.is_empty() {
            // Fig. 3(c): no segmented pixel, so the direction point stands in.
            out.mp += 1;
            run += 1;
            out.mpc = out.mpc.max(run);
            if run > cfg.mpc_max {
                out.stop = Some(StopReason::Misses);
                break;
            }
            invented = true;
            dp
        } else {
            run = 0;
            if first_step {
                // Most support, ties to the smaller offset, the last of equals (as `max_by`);
                // each candidate's support counted once, and not at all when its segment is
                // too short to beat the best (support ≤ its number of samples).
                let mut best = cands[0];
                let mut best_support = segment_support(mask, p, best);
                for &c in &cands[1..] {
                    if segment_samples(p, c) < best_support {
                        continue;
                    }
                    let support = segment_support(mask, p, c);
                    let order =
                        best_support.cmp(&support).then_with(|| (c.y - p.y).abs().total_cmp(&(best.y - p.y).abs()));
                    if order != std::cmp::Ordering::Greater {
                        (best, best_support) = (c, support);
                    }
                }
                best
            } else {
                // The first of the closest, as `min_by` would, without its comparator's cost.
                let mut best = cands[0];
                let mut best_d = best.dist2(dp);
                for c in &cands[1..] {
                    let d = c.dist2(dp);
                    if d < best_d {
                        (best, best_d) = (*c, d);
                    }
                }
                best
            }
        };
        if !first_step && !invented && sharp_turn((next.x - p.x, next.y - p.y), d, max_turn, cos_max_turn) {
            // Beyond the paper (`Refinements::connected_turns`): a tight bend, where the cable
            // visibly turns (the candidate is connected to the current point), is followed.
            // At a crossing the candidate straight ahead is the closest to the direction point.
            let mut bend = cfg.refinements.connected_turns
                && cfg.refinements.connected_candidates
                && !sharp_turn((next.x - p.x, next.y - p.y), d, max_bend, cos_max_bend);
            if bend {
                bend = connected.unwrap_or_else(|| {
                    reach = connected_in_window(
                        mask,
                        pi,
                        step_depth,
                        step_hh,
                        dir,
                        std::mem::replace(&mut reach, WindowReach::Bits(Vec::new())),
                    );
                    reach.contains(&next, pi, step_hh, dir)
                });
            }
            if !bend {
                next = dp; // Authors' code: a sharp turn is replaced by the direction point.
            }
        }
        if cfg.direction * (next.x - p.x) < 0.5 {
            out.stop = Some(StopReason::Stalled);
            break;
        }
        // Captured pixels: the window's columns between the two points.
        let (x_lo, x_hi) = if dir > 0 { (pi.0 + 1, round_i64(next.x)) } else { (round_i64(next.x), pi.0 - 1) };
        // Row by row over the part inside the image: contiguous memory (the order of the
        // captured pixels does not matter to anything that uses them).
        let (cx0, cx1) = (x_lo.max(0), x_hi.min(mask.width as i64 - 1));
        if cx0 <= cx1 {
            for y in (pi.1 - hh).max(0)..=(pi.1 + hh).min(mask.height as i64 - 1) {
                let row = y as usize * mask.width;
                for x in cx0 as usize..=cx1 as usize {
                    if mask.data[row + x] {
                        captured.push((row + x) as u32);
                    }
                }
            }
        }
        out.windows.push(window_rect(p, step_depth as f64, step_hh as f64, cfg.direction));
        arc += p.dist(next);
        out.points.push(next);
        out.invented.push(invented);
    }

    // Points invented after the last evidence are an extrapolation, not the cable, unless
    // they carried the propagation to the far end of the image (not its top or bottom, where
    // a lost propagation drifts to): then they bridge an occlusion there (Section 3.2 keeps
    // invented points through occlusions).
    let last = *out.points.last().expect("start point");
    let reached_end =
        cfg.x_stop_is_border && out.stop == Some(StopReason::ImageEnd) && cfg.direction * (cfg.x_stop - last.x) < 1.0;
    while !reached_end && out.points.len() > 1 && *out.invented.last().expect("non-empty") {
        out.points.pop();
        out.invented.pop();
        out.windows.pop();
    }
    out.captured = captured;
    let reached = cfg.direction * (out.points.last().expect("start").x - start.x);
    let analysed = cfg.direction * (cfg.x_stop - start.x);
    out.success = matches!(out.stop, Some(StopReason::ImageEnd | StopReason::Length)) || reached >= 0.7 * analysed;
    out
}

fn window_rect(p: Point, depth: f64, hh: f64, direction: f64) -> Window {
    let x1 = p.x + direction * depth;
    [p.x.min(x1), p.y - hh, p.x.max(x1), p.y + hh]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{cfg, draw, Lcg};

    fn max_err(points: &[Point], f: impl Fn(f64) -> f64) -> f64 {
        points.iter().map(|p| (p.y - f(p.x)).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn the_paper_travels_along_the_two_previous_points_and_the_smoothed_direction_over_three_steps() {
        // A path that bends up steeply at its last step.
        let pts = [Point::new(0.0, 0.0), Point::new(4.0, 0.0), Point::new(8.0, 0.0), Point::new(9.0, 4.0)];
        let (dx, dy) = travel_direction(&pts, 1.0, false);
        assert!((dx - 1.0 / 17f64.sqrt()).abs() < 1e-12 && (dy - 4.0 / 17f64.sqrt()).abs() < 1e-12);
        // Smoothed: from the first point (three steps back), 9 × 4, well within ±75°.
        let (dx, dy) = travel_direction(&pts, 1.0, true);
        assert!((dy.atan2(dx) - 4f64.atan2(9.0)).abs() < 1e-12);
        // Straight up is beyond ±75°: smoothed clamps, the paper follows it.
        let up = [Point::new(0.0, 0.0), Point::new(0.001, 5.0)];
        assert!(
            (travel_direction(&up, 1.0, true).1.atan2(travel_direction(&up, 1.0, true).0) - 75f64.to_radians()).abs()
                < 1e-9
        );
        assert!(travel_direction(&up, 1.0, false).1 > 0.999);
    }

    #[test]
    fn the_turn_check_agrees_with_the_angle_comparison() {
        let max = 40f64.to_radians();
        let mut lcg = Lcg(3);
        let mut next = || lcg.unit() * 2.0 - 1.0;
        let by_angles = |v: (f64, f64), d: (f64, f64)| angle_diff(v.1.atan2(v.0), d.1.atan2(d.0)) > max;
        for _ in 0..20_000 {
            let (v, d) = ((next() * 9.0, next() * 9.0), (next(), next()));
            assert_eq!(sharp_turn(v, d, max, max.cos()), by_angles(v, d), "{v:?} {d:?}");
        }
        // At the limit itself, both ways.
        for a in [max - 1e-12, max, max + 1e-12] {
            let v = (a.cos() * 8.0, a.sin() * 8.0);
            assert_eq!(sharp_turn(v, (1.0, 0.0), max, max.cos()), by_angles(v, (1.0, 0.0)));
        }
    }

    #[test]
    fn follows_a_straight_cable_to_the_image_end() {
        let mut m = Mask::new(200, 60);
        draw(&mut m, 0, 200, 4.0, |_| 30.0);
        let r = propagate(&m, Point::new(2.0, 30.0), &cfg(200));
        assert!(r.success);
        assert_eq!(r.stop, Some(StopReason::ImageEnd));
        assert!(r.points.last().unwrap().x >= 190.0);
        assert!(max_err(&r.points, |_| 30.0) <= 2.0);
        assert_eq!(r.mp, 0);
    }

    #[test]
    fn follows_a_curved_cable_within_a_pixel_or_two() {
        let f = |x: f64| 60.0 + 25.0 * (x / 40.0).sin();
        let mut m = Mask::new(300, 120);
        draw(&mut m, 0, 300, 4.0, f);
        let r = propagate(&m, Point::new(1.0, f(1.0).round()), &cfg(300));
        assert!(r.success);
        assert!(max_err(&r.points, f) <= 2.5, "err {}", max_err(&r.points, f));
    }

    #[test]
    fn invents_points_through_a_short_gap_and_counts_the_misses() {
        let mut m = Mask::new(200, 60);
        draw(&mut m, 0, 90, 4.0, |_| 30.0);
        draw(&mut m, 110, 200, 4.0, |_| 30.0);
        let r = propagate(&m, Point::new(2.0, 30.0), &cfg(200));
        assert!(r.success);
        assert!(r.mp >= 1 && r.mpc >= 1);
        assert!(r.invented.iter().any(|&v| v));
        assert!(max_err(&r.points, |_| 30.0) <= 2.0);
    }

    #[test]
    fn stops_after_too_many_consecutive_misses_and_drops_invented_tail() {
        let mut m = Mask::new(300, 60);
        draw(&mut m, 0, 100, 4.0, |_| 30.0);
        let r = propagate(&m, Point::new(2.0, 30.0), &cfg(300));
        assert_eq!(r.stop, Some(StopReason::Misses));
        assert!(!r.success);
        let last = r.points.last().unwrap();
        assert!(last.x <= 100.0 && last.x >= 90.0, "last {last:?}");
        assert!(!r.invented.last().unwrap());
    }

    #[test]
    fn window_connectivity_by_bits_equals_the_pixel_flood_fill() {
        // Random masks, windows in both directions: the same reachable set.
        let mut lcg = Lcg(12345);
        let mut rnd = move || lcg.u32();
        for trial in 0..300 {
            let mut m = Mask::new(60, 60);
            let density = 30 + trial % 50;
            for i in 0..m.data.len() {
                m.data[i] = rnd() % 100 < density;
            }
            let (depth, hh, dir) =
                (4 + (trial % 9) as i64, 2 + (trial % 7) as i64, if trial % 2 == 0 { 1 } else { -1 });
            let p = (30, 30);
            let bits = connected_in_window(&m, p, depth, hh, dir, WindowReach::Bits(Vec::new()));
            let pixels = connected_in_window_by_pixels(&m, p, depth, hh, dir);
            for k in 0..=depth {
                for r in 0..=2 * hh {
                    let c = Point::new((p.0 + dir * k) as f64, (p.1 + r - hh) as f64);
                    assert_eq!(
                        bits.contains(&c, p, hh, dir),
                        pixels.contains(&c, p, hh, dir),
                        "trial {trial} k {k} r {r}"
                    );
                }
            }
        }
    }

    #[test]
    fn keeps_the_invented_points_that_bridge_an_occlusion_at_the_image_end() {
        // The cable is hidden over its last 20 px, up to the image border.
        let mut m = Mask::new(200, 60);
        draw(&mut m, 0, 180, 4.0, |_| 30.0);
        let r = propagate(&m, Point::new(2.0, 30.0), &cfg(200));
        assert_eq!(r.stop, Some(StopReason::ImageEnd));
        assert!(*r.invented.last().unwrap());
        assert!(r.points.last().unwrap().x >= 198.0);
        // The same when x_stop is only a length limit: the tail is an extrapolation, dropped.
        let mut c = cfg(200);
        c.x_stop_is_border = false;
        let r = propagate(&m, Point::new(2.0, 30.0), &c);
        assert!(!r.invented.last().unwrap());
        assert!(r.points.last().unwrap().x <= 180.0);
    }

    #[test]
    fn stops_at_the_requested_length() {
        let mut m = Mask::new(300, 60);
        draw(&mut m, 0, 300, 4.0, |_| 30.0);
        let mut c = cfg(300);
        c.max_arc = 100.0;
        let r = propagate(&m, Point::new(2.0, 30.0), &c);
        assert_eq!(r.stop, Some(StopReason::Length));
        let x = r.points.last().unwrap().x;
        assert!((100.0..=120.0).contains(&x), "x {x}");
    }

    #[test]
    fn keeps_to_its_cable_when_another_runs_one_diameter_away() {
        // Two cables 4 px wide with centres 8 px apart (one diameter of gap), one converging.
        let mut m = Mask::new(240, 80);
        draw(&mut m, 0, 240, 4.0, |_| 30.0);
        draw(&mut m, 0, 240, 4.0, |x| 38.0 + 0.02 * x);
        let r = propagate(&m, Point::new(2.0, 30.0), &cfg(240));
        assert!(r.success);
        assert!(max_err(&r.points, |_| 30.0) <= 2.0);
    }

    #[test]
    fn connected_turns_follow_a_tight_bend_the_turn_limit_cuts() {
        // A V with arms at ±50°: its vertex turns 100°, more than the authors' 40° per step.
        let v = |x: f64| 20.0 + 1.2 * (x - 100.0).abs();
        let mut m = Mask::new(200, 150);
        draw(&mut m, 0, 200, 6.0, v);
        let run = |connected_turns: bool| {
            let mut c = cfg(200);
            c.refinements = Refinements { connected_candidates: true, connected_turns, ..Refinements::default() };
            propagate(&m, Point::new(2.0, v(2.0)), &c)
        };
        let plain = run(false);
        assert!(plain.points.last().unwrap().x < 120.0, "without it the propagation leaves at the vertex");
        let bent = run(true);
        assert!(bent.success);
        assert!(bent.points.last().unwrap().x > 190.0);
        assert!(max_err(&bent.points, v) <= 3.0, "err {}", max_err(&bent.points, v));
    }

    #[test]
    fn a_wider_turn_limit_follows_a_kink_across_a_gap() {
        // A cable that kinks by 45° where a gap hides it: the candidate past the gap turns
        // more than the authors' 40°, less than `pipeline::WIDER_TURN_DEG`.
        let kink = |x: f64| if x < 100.0 { 30.0 } else { 30.0 + (x - 100.0) };
        let mut m = Mask::new(200, 150);
        draw(&mut m, 0, 98, 5.0, kink);
        draw(&mut m, 101, 200, 7.0, kink);
        let run = |max_turn_deg: f64| {
            let mut c = cfg(200);
            c.max_turn_deg = max_turn_deg;
            propagate(&m, Point::new(2.0, 30.0), &c)
        };
        let strict = run(crate::pipeline::MAX_TURN_DEG);
        assert!(max_err(&strict.points, kink) > 6.0, "the 40° limit sends it straight on");
        let wider = run(crate::pipeline::WIDER_TURN_DEG);
        assert!(wider.points.last().unwrap().x > 190.0);
        assert!(max_err(&wider.points, kink) <= 4.0, "err {}", max_err(&wider.points, kink));
    }

    #[test]
    fn connected_turns_still_go_straight_through_a_crossing_of_one_colour() {
        // Ours runs straight; a cable of the same colour crosses it at 60°.
        let mut m = Mask::new(240, 140);
        draw(&mut m, 0, 240, 4.0, |_| 70.0);
        draw(&mut m, 80, 160, 6.0, |x| 70.0 + 1.7 * (x - 120.0));
        let mut c = cfg(240);
        c.refinements = Refinements { connected_candidates: true, connected_turns: true, ..Refinements::default() };
        let r = propagate(&m, Point::new(2.0, 70.0), &c);
        assert!(r.success);
        assert!(max_err(&r.points, |_| 70.0) <= 2.0, "err {}", max_err(&r.points, |_| 70.0));
    }

    #[test]
    fn goes_straight_through_a_crossing() {
        let mut m = Mask::new(240, 120);
        draw(&mut m, 0, 240, 4.0, |x| 30.0 + 0.25 * x); // ours, 14° down
        draw(&mut m, 0, 240, 4.0, |x| 90.0 - 0.25 * x); // crosses at x = 120
        let r = propagate(&m, Point::new(2.0, 30.0), &cfg(240));
        assert!(r.success);
        assert!(max_err(&r.points, |x| 30.0 + 0.25 * x) <= 3.0);
    }

    #[test]
    fn backward_propagation_runs_towards_minus_x() {
        let mut m = Mask::new(200, 60);
        draw(&mut m, 20, 200, 4.0, |_| 30.0);
        let mut c = cfg(200);
        c.direction = -1.0;
        c.x_stop = 20.0;
        let r = propagate(&m, Point::new(198.0, 30.0), &c);
        assert!(r.success);
        assert!(r.points.last().unwrap().x <= 30.0);
    }

    #[test]
    fn locate_start_snaps_to_the_nearest_segmented_pixel() {
        let mut m = Mask::new(50, 50);
        draw(&mut m, 10, 50, 4.0, |_| 20.0);
        let p = locate_start(&m, Point::new(8.0, 25.0), 8.0).unwrap();
        assert_eq!((p.x, p.y), (10.0, 22.0));
        assert!(locate_start(&m, Point::new(8.0, 45.0), 8.0).is_none());
    }
}
