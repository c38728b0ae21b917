//! Forward DLO propagation (FWP, Section 3.2): from a start point, evaluation windows
//! step along the cable, each choosing the segmented border pixel closest to the
//! direction point. BWP reuses it with `direction = -1` (the paper mirrors the image;
//! stepping towards −x is the same thing without the copy).

use crate::geometry::{angle_diff, round_i64, Point};
use crate::mask::Mask;
use crate::options::{
    Candidates, Connectivity, PropagationOptions, TravelDirection, LANE_MAX_WIDTH_CHANGE, LANE_SEAM_GAP, MAX_BEND_DEG,
    RIBBON_MAX_CABLES, RIBBON_MIN_AXIS_COS, RIBBON_MIN_CABLES, RUN_MAX_D,
};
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
    pub options: PropagationOptions,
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
    let _stage = crate::profile::enter(crate::profile::Stage::Propagation);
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

/// How a run of consecutive segmented pixels along a line of pixels becomes candidates.
#[derive(Debug, Clone, Copy)]
struct RunRule {
    /// A run longer than this (px) is more than one cable; 0 splits every run into its pixels
    /// (the paper's candidates).
    max_run: f64,
    /// `ribbon_axes`: one cable's run length down a column of the window; a longer run is
    /// split into as many cables side by side, one candidate on each axis.
    ribbon: Option<f64>,
}

/// The runs of consecutive segmented pixels along a line of pixels, as (first, last).
fn runs(pixels: impl Iterator<Item = ((i64, i64), bool)>, mut each: impl FnMut((i64, i64), (i64, i64))) {
    let mut run: Option<((i64, i64), (i64, i64))> = None;
    for (p, on) in pixels {
        match (on, run) {
            (true, None) => run = Some((p, p)),
            (true, Some((a, _))) => run = Some((a, p)),
            (false, Some((a, b))) => {
                each(a, b);
                run = None;
            }
            (false, None) => {}
        }
    }
    if let Some((a, b)) = run {
        each(a, b);
    }
}

/// Midpoints of the runs of consecutive segmented pixels along a line of pixels.
/// A run is one crossing of a cable, so its midpoint is a point on the cable's axis
/// (the paper takes single border pixels; runs are our refinement, used by default).
/// A run wider than `RUN_MAX_D` diameters is more than one cable (touching or crossing):
/// its pixels are all candidates, so the direction point decides.
fn run_midpoints(pixels: impl Iterator<Item = ((i64, i64), bool)>, max_run: f64, out: &mut Vec<Point>) {
    runs(pixels, |a, b| {
        let len = (b.0 - a.0).abs().max((b.1 - a.1).abs()) as f64 + 1.0;
        if len > max_run {
            let n = len as i64 - 1;
            let (sx, sy) = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
            out.extend((0..=n).map(|k| Point::new((a.0 + sx * k) as f64, (a.1 + sy * k) as f64)));
        } else {
            out.push(Point::new((a.0 + b.0) as f64 / 2.0, (a.1 + b.1) as f64 / 2.0));
        }
    });
}

/// The candidates of column `x` of a window, rows `y0..=y1`.
/// `ribbon_axes`: a run wider than one cable is measured to its true ends (beyond the
/// window when it reaches the window's edge) and holds k = length / one cable's run cables
/// side by side; the axes of those inside the window are its candidates.
fn column_candidates(mask: &Mask, x: i64, (y0, y1): (i64, i64), rule: RunRule, out: &mut Vec<Point>) {
    let pixels = (y0..=y1).map(|y| ((x, y), mask.get(x, y)));
    let Some(one) = rule.ribbon else {
        return run_midpoints(pixels, rule.max_run, out);
    };
    // A ribbon is measured over at most this many cables beyond the window.
    let reach = (RIBBON_MAX_CABLES * one).ceil() as i64;
    runs(pixels, |(_, a), (_, b)| {
        let (mut lo, mut hi) = (a, b);
        while a == y0 && a - lo < reach && mask.get(x, lo - 1) {
            lo -= 1;
        }
        while b == y1 && hi - b < reach && mask.get(x, hi + 1) {
            hi += 1;
        }
        let len = (hi - lo + 1) as f64;
        let k = (len / one).round();
        if (b - a + 1) as f64 <= rule.max_run && k <= 1.0 {
            out.push(Point::new(x as f64, (a + b) as f64 / 2.0));
            return;
        }
        // k cables side by side: the centre of each k-th of the run.
        let k = k.max(1.0);
        let step = len / k;
        let before = out.len();
        out.extend(
            (0..k as usize)
                .map(|j| lo as f64 + (j as f64 + 0.5) * step - 0.5)
                .filter(|&y| y >= a as f64 - 0.5 && y <= b as f64 + 0.5)
                .map(|y| Point::new(x as f64, y)),
        );
        if out.len() == before {
            out.push(Point::new(x as f64, (a + b) as f64 / 2.0));
        }
    });
}

/// `ribbon_lanes`: where a point lies across the run of column `x` through it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Lane {
    /// The column run's low end (smaller y) and its length (px).
    lo: f64,
    len: f64,
    /// The point's place across the run, 0 at its low end and 1 at its high end.
    place: f64,
    /// The band's width across its own direction (px), whatever its slope: a straight band
    /// w wide at angle θ runs w / cos θ down a column and w / sin θ along a row, so
    /// 1 / w² = 1 / column² + 1 / row².
    width: f64,
}

impl Lane {
    /// The point at `place` across this run.
    fn at(&self, place: f64) -> f64 {
        self.lo + place * self.len - 0.5
    }
}

/// The segmented run through `(x, y)` along `(sx, sy)`, across gaps of up to `gap` pixels:
/// how far it reaches on each side, at most `reach`.
fn run_through(mask: &Mask, (x, y): (i64, i64), (sx, sy): (i64, i64), reach: i64, gap: i64) -> (i64, i64) {
    let side = |s: i64| {
        let (mut end, mut k) = (0, 1);
        while k <= reach && k - end <= gap + 1 {
            if mask.get(x + s * sx * k, y + s * sy * k) {
                end = k;
            }
            k += 1;
        }
        end
    };
    (side(-1), side(1))
}

/// The lane of `(x, y)`, for cables `d` px wide, the band measured across gaps of up to `gap`
/// pixels. None off the mask, or in a run longer than `RIBBON_MAX_CABLES` cables down the
/// column at the steepest slope travel allows (a blob of background, not a ribbon).
fn lane_at(mask: &Mask, x: i64, y: f64, d: f64, gap: i64) -> Option<Lane> {
    let yi = round_i64(y);
    if !mask.get(x, yi) {
        return None;
    }
    let reach = (RIBBON_MAX_CABLES * d / RIBBON_MIN_AXIS_COS).ceil() as i64;
    let (up, down) = run_through(mask, (x, yi), (0, 1), reach, gap);
    if up >= reach || down >= reach {
        return None;
    }
    let len = (up + down + 1) as f64;
    let lo = (yi - up) as f64;
    // The width is under the column run, so a column run no ribbon long needs no row (most
    // steps: a single cable); it stands in as the width, which is then only compared with that.
    let width = if len <= RIBBON_MIN_CABLES * d {
        len
    } else {
        let (left, right) = run_through(mask, (x, yi), (1, 0), reach, gap);
        let row = (left + right + 1) as f64;
        1.0 / (1.0 / (len * len) + 1.0 / (row * row)).sqrt()
    };
    Some(Lane { lo, len, place: ((y + 0.5 - lo) / len).clamp(0.0, 1.0), width })
}

/// Candidates on the window border: the far edge, and the side edges over the second
/// half of the depth (authors' code). Runs along the side edges lie along the cables, so
/// ribbons are not split there.
fn border_candidates(mask: &Mask, p: (i64, i64), depth: i64, hh: i64, dir: i64, rule: RunRule, out: &mut Vec<Point>) {
    out.clear();
    column_candidates(mask, p.0 + dir * depth, (p.1 - hh, p.1 + hh), rule, out);
    for y in [p.1 - hh, p.1 + hh] {
        // The far corner belongs to the far edge already.
        let side = ((depth + 1) / 2..depth).map(|k| ((p.0 + dir * k, y), mask.get(p.0 + dir * k, y)));
        run_midpoints(side, rule.max_run, out);
    }
}

/// Fallback when the border is empty: candidates strictly inside the window, column by column.
fn inside_candidates(mask: &Mask, p: (i64, i64), depth: i64, hh: i64, dir: i64, rule: RunRule, out: &mut Vec<Point>) {
    out.clear();
    for k in 1..depth {
        column_candidates(mask, p.0 + dir * k, (p.1 - (hh - 1), p.1 + hh - 1), rule, out);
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
/// through the two previous points. `smoothed_direction`: over up to three
/// steps, clamped to ±75° of the propagation axis (the model is y(x), so a cable cannot
/// turn back).
fn travel_direction(points: &[Point], dir: f64, how: TravelDirection) -> (f64, f64) {
    let n = points.len();
    let last = points[n - 1];
    if how == TravelDirection::TwoPoints {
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
    let _stage = crate::profile::enter(crate::profile::Stage::Propagation);
    propagate_after(mask, &[start], cfg)
}

/// The propagation continuing a curve whose last points are `prior` (in the direction of
/// travel; the last is where it goes on from). With two or more, the first step follows their
/// direction instead of searching a double window (ours, for `via_px`: a clicked point has
/// the curve before it). The result starts at the last prior point.
pub fn propagate_after(mask: &Mask, prior: &[Point], cfg: &PropagationConfig) -> Propagation {
    let _stage = crate::profile::enter(crate::profile::Stage::Propagation);
    let start = *prior.last().expect("a point to start from");
    let kept = prior.len();
    let dir = cfg.direction.signum() as i64;
    let depth = cfg.depth.round().max(2.0) as i64;
    let hh = cfg.half_height.round().max(1.0) as i64;
    let mut out = Propagation { points: prior.to_vec(), invented: vec![false; kept], ..Default::default() };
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
    let lanes = cfg.options.candidates == Candidates::RibbonLanes;
    // `ribbon_lanes`: the lane of the last point taken from the mask (held over invented ones).
    let mut lane = if lanes { lane_at(mask, round_i64(start.x), start.y, cfg.cable_width, 0) } else { None };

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
            travel_direction(&out.points, cfg.direction, cfg.options.direction)
        };
        let dp = direction_point(p, d, step_depth as f64, step_hh as f64);

        // Without the run refinement every run is split into its pixels (the paper's candidates).
        let max_run = if cfg.options.candidates == Candidates::Pixels { 0.0 } else { RUN_MAX_D * cfg.cable_width };
        // A cable travelling along d crosses a column of the window over D / |d.x| pixels.
        let ribbon = matches!(cfg.options.candidates, Candidates::RunsAndRibbons | Candidates::RibbonLanes)
            .then(|| cfg.cable_width / d.0.abs().max(RIBBON_MIN_AXIS_COS));
        let rule = RunRule { max_run, ribbon };
        border_candidates(mask, pi, step_depth, step_hh, dir, rule, &mut cands);
        if cands.is_empty() {
            inside_candidates(mask, pi, step_depth, step_hh, dir, rule, &mut cands);
        }
        // Whether the candidates left are connected to the current point, when computed.
        let mut connected: Option<bool> = None;
        if cfg.options.connectivity != Connectivity::Off && cands.len() > 1 {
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
        if lanes && !invented {
            let d = cfg.cable_width;
            let is_ribbon = |l: &Lane| l.width > RIBBON_MIN_CABLES * d;
            let held_ribbon = lane.filter(is_ribbon);
            // Inside a ribbon its seams may open: gaps that narrow are bridged there, and only
            // there (elsewhere they part cables of one colour that merely run close).
            let gap = if held_ribbon.is_some() { (LANE_SEAM_GAP * d).round() as i64 } else { 0 };
            let mut here = lane_at(mask, round_i64(next.x), next.y, d, gap);
            if let (Some(held), Some(l)) = (held_ribbon, here.as_mut().filter(|l| is_ribbon(l))) {
                // Inside a ribbon whose width changed by less than a cable since the last step
                // (no cable joined or left it), the same place across it.
                if (l.width - held.width).abs() < LANE_MAX_WIDTH_CHANGE * d {
                    let y = l.at(held.place);
                    if (y - p.y).abs() <= step_hh as f64 {
                        next = Point::new(next.x, y);
                        l.place = held.place;
                    }
                }
            }
            lane = here;
        }
        if !first_step && !invented && sharp_turn((next.x - p.x, next.y - p.y), d, max_turn, cos_max_turn) {
            // Beyond the paper (`connected_turns`): a tight bend, where the cable
            // visibly turns (the candidate is connected to the current point), is followed.
            // At a crossing the candidate straight ahead is the closest to the direction point.
            let mut bend = cfg.options.connectivity == Connectivity::PreferAndFollowBends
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
    while !reached_end && out.points.len() > kept && *out.invented.last().expect("non-empty") {
        out.points.pop();
        out.invented.pop();
        out.windows.pop();
    }
    out.points.drain(..kept - 1);
    out.invented.drain(..kept - 1);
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
mod tests;
