//! Propagation along the cable's own tangent (issue 16; beyond the paper): FWP's windows
//! (Section 3.2), each a cross-section of the segmented mask ahead of the last point, but
//! oriented by the cable's current direction and bent by its current curvature instead of
//! the image's x axis, so the curve can turn through any angle, loop and come back on
//! itself. At a crossing the branch that continues the curve best (its direction and its
//! curvature) is taken, as mBEST pairs branches by the least bending; where the mask has a
//! gap (another cable lying over this one) the curve is carried on, as Algorithm 2's
//! invented windows are, until `mpc_max` misses in a row end it.
//!
//! Steps:
//! 1. The start direction: given, or the direction from the start along which the mask
//!    runs farthest ([`start_direction`]).
//! 2. Each step: a window `depth` ahead along the predicted chord (the tangent turned by
//!    half the curvature's turn over the step), `half_height` either side across it; the
//!    runs of segmented pixels across it are the candidates (one at a run's middle, or,
//!    for a run wider than one cable, the point of it closest to the prediction).
//! 3. The candidate closest to the prediction is the next point; with none, windows turned
//!    by ±`TURN_SEARCH` are tried, then the point is invented on the prediction.
//! 4. The curve ends at the photo's border, at `max_len`, after `mpc_max` invented points
//!    in a row (dropped again, then the tip found along the last direction), or where it
//!    starts to run back along itself.
//! 5. Loops whose crossing the curve took as a shortcut are put back ([`insert_own_loops`]).

use crate::geometry::{signed_angle_diff, Point};
use crate::mask::Mask;

/// What one tracking needs, in working pixels.
#[derive(Debug, Clone, Copy)]
pub struct TangentConfig {
    /// One cable diameter.
    pub d: f64,
    /// How far ahead each window lies (the paper's window depth, Section 3.2).
    pub depth: f64,
    /// How far the window reaches either side of the prediction (the window's half-height).
    pub half_height: f64,
    /// Invented points in a row that end the cable (Section 3.2, mpc_max).
    pub mpc_max: u32,
    /// Arc length at which to stop (the spec's `length_mm`), or the tracking's own limit.
    pub max_len: f64,
}

/// Why a tracking ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackEnd {
    /// It left the photo.
    Border,
    /// It reached `max_len`.
    Length,
    /// `mpc_max` windows in a row found nothing: the cable's visible end.
    Lost,
    /// It began to run back along its own path.
    Retraced,
}

/// A tracked cable: its points from the start, which of them were invented, and why it ended.
#[derive(Debug, Clone)]
pub struct Track {
    pub points: Vec<Point>,
    pub invented: Vec<bool>,
    pub end: TrackEnd,
    /// Invented points kept (bridging gaps), over the whole run.
    pub misses: u32,
    /// Windows that held a crossing or a branch (more than one way on).
    pub junctions: u32,
    /// At each junction, the index of the point it was passed from and the ways on not
    /// taken that this curve had not travelled (for `insert_own_loops`).
    pub ways_not_taken: Vec<(usize, Point)>,
}

/// Tightest turn searched for when the window ahead finds nothing: about the turn of a
/// loop of radius 3 D over one step of 2 D, the tightest the cables make (our choice).
pub const TURN_SEARCH: [f64; 2] = [0.45, 0.9];
/// A run across the window wider than this many diameters is more than one cable (two
/// crossing, or a loop over itself): its point nearest the prediction is taken, not its middle.
pub const WIDE_RUN_D: f64 = 1.5;
/// The largest curvature carried into the prediction, per diameter (a loop of radius 1.7 D,
/// a little tighter than loose cables bend).
pub const MAX_CURVATURE_PER_D: f64 = 0.4;
/// A run across the window narrower than this many diameters is noise, not a cable (a cable
/// seen across is about one diameter wide; where another lies over it, at least a third).
pub const NARROWEST_RUN_D: f64 = 1.0 / 3.0;
/// How much the turn past a candidate counts against the turn into it in a junction's
/// bending (the peek is less sure than the window).
pub const TURN_ON_WEIGHT: f64 = 0.5;
/// Windows looked ahead past a candidate at a junction to measure its bending.
pub const PEEK_STEPS: usize = 2;
/// Steps in a row on its own earlier path (within D/2, away from the last 4 D) after which
/// a tracking is running back along itself.
pub const RETRACE_STEPS: usize = 3;

/// Whether the mask is set at `p` or a pixel either side across `n` (a cross-section line
/// sampled this way does not slip between the pixels of a thin diagonal run).
fn on(mask: &Mask, p: Point) -> bool {
    mask.get(p.x.round() as i64, p.y.round() as i64)
}

fn unit(a: f64) -> Point {
    Point::new(a.cos(), a.sin())
}

/// The runs of segmented pixels across a window centred at `c`, across direction `n`,
/// sampled every half pixel over ±`hh` (and on the two lines a pixel before and after it, so
/// a run is not missed between rows): (first offset, last offset).
fn cross_runs(mask: &Mask, c: Point, along: Point, n: Point, hh: f64) -> Vec<(f64, f64)> {
    let mut runs = Vec::new();
    let mut open: Option<(f64, f64)> = None;
    let steps = (2.0 * hh / 0.5).round() as i64;
    for k in 0..=steps {
        let o = -hh + k as f64 * 0.5;
        let hit = [-1.0, 0.0, 1.0]
            .iter()
            .any(|&a| on(mask, Point::new(c.x + o * n.x + a * along.x, c.y + o * n.y + a * along.y)));
        match (hit, open) {
            (true, None) => open = Some((o, o)),
            (true, Some((a, _))) => open = Some((a, o)),
            (false, Some(r)) => {
                runs.push(r);
                open = None;
            }
            (false, None) => {}
        }
    }
    if let Some(r) = open {
        runs.push(r);
    }
    runs
}

/// The candidate offset of each run at least `NARROWEST_RUN_D` wide (and, in a turned
/// window, at most `WIDE_RUN_D`): its middle, or for a run wider than one cable the offset in
/// it (half a diameter inside its ends) closest to `predicted`.
fn candidates(runs: &[(f64, f64)], predicted: f64, d: f64, turned: bool) -> Vec<f64> {
    runs.iter()
        .filter(|&&(a, b)| b - a + 0.5 >= NARROWEST_RUN_D * d && !(turned && b - a > WIDE_RUN_D * d))
        .map(|&(a, b)| {
            if b - a <= WIDE_RUN_D * d {
                (a + b) / 2.0
            } else {
                let (lo, hi) = (a + d / 2.0, b - d / 2.0);
                predicted.clamp(lo.min(hi), hi.max(lo))
            }
        })
        .collect()
}

/// Step 1: the direction, from `start`, along which the mask runs farthest without a break
/// (within a quarter diameter across, over at most 3 D), tried every 5°; of the directions
/// that run at least 90 % as far, the middle of the arc around the best. With `inward`,
/// only directions within 78° of it. None when the mask is empty around the start.
pub fn start_direction(mask: &Mask, start: Point, d: f64, inward: Option<Point>) -> Option<Point> {
    const N: usize = 72;
    let steps = (3.0 * d / 0.5) as usize;
    let reach: Vec<usize> = (0..N)
        .map(|k| {
            let u = unit(k as f64 * std::f64::consts::TAU / N as f64);
            if inward.is_some_and(|i| u.x * i.x + u.y * i.y < 0.2) {
                return 0;
            }
            let n = Point::new(-u.y, u.x);
            (1..=steps)
                .take_while(|&j| {
                    let r = j as f64 * 0.5;
                    [-0.25, 0.0, 0.25].iter().any(|&o| {
                        on(mask, Point::new(start.x + r * u.x + o * d * n.x, start.y + r * u.y + o * d * n.y))
                    })
                })
                .count()
        })
        .collect();
    let (best, &most) = reach.iter().enumerate().max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))?;
    if most == 0 {
        return None;
    }
    let good = |k: usize| reach[k % N] * 10 >= most * 9;
    let (mut lo, mut hi) = (0usize, 0usize);
    while lo + 1 < N && good(best + N - lo - 1) {
        lo += 1;
    }
    while hi + 1 < N && good(best + hi + 1) {
        hi += 1;
    }
    let middle = best as f64 + (hi as f64 - lo as f64) / 2.0;
    Some(unit(middle * std::f64::consts::TAU / N as f64))
}

/// The bending energy (squared turns, rad²) of going from `p` to candidate `q` when the
/// prediction was `predicted` (the chord the curvature carries the curve along), and on for
/// `PEEK_STEPS` windows past `q` (straight-ahead windows, the nearest candidate each) beyond
/// the turn the curvature carries it through: mBEST's criterion for pairing branches at a
/// crossing. A candidate with nothing past it is a dead end, a right angle's turn.
fn bending(mask: &Mask, p: Point, q: Point, predicted: f64, curvature: f64, cfg: &TangentConfig) -> f64 {
    let first = (q.y - p.y).atan2(q.x - p.x);
    let mut at = q;
    let mut heading = first;
    let mut went = 0;
    for _ in 0..PEEK_STEPS {
        let (u, n) = (unit(heading), unit(heading + std::f64::consts::FRAC_PI_2));
        let c = Point::new(at.x + cfg.depth * u.x, at.y + cfg.depth * u.y);
        let runs = cross_runs(mask, c, u, n, cfg.half_height);
        let Some(o) = candidates(&runs, 0.0, cfg.d, false).into_iter().min_by(|x, y| x.abs().total_cmp(&y.abs()))
        else {
            break;
        };
        let next = Point::new(c.x + o * n.x, c.y + o * n.y);
        heading = (next.y - at.y).atan2(next.x - at.x);
        at = next;
        went += 1;
    }
    let turn_in = signed_angle_diff(first, predicted);
    let turn_on = if went == 0 {
        std::f64::consts::FRAC_PI_2
    } else {
        signed_angle_diff((at.y - q.y).atan2(at.x - q.x), first + curvature * at.dist(q) / 2.0)
    };
    turn_in * turn_in + TURN_ON_WEIGHT * turn_on * turn_on
}

/// The points a tracking has passed, by grid cell of one diameter, to tell whether a point
/// lies on the curve's own earlier path.
struct OwnPath {
    d: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<(usize, f64)>>,
}

impl OwnPath {
    fn new(d: f64) -> Self {
        OwnPath { d, cells: std::collections::HashMap::new() }
    }

    fn cell(&self, p: Point) -> (i64, i64) {
        ((p.x / self.d).floor() as i64, (p.y / self.d).floor() as i64)
    }

    /// Point `index` of the curve, at arc length `arc`.
    fn add(&mut self, index: usize, p: Point, arc: f64) {
        let k = self.cell(p);
        self.cells.entry(k).or_default().push((index, arc));
    }

    /// Whether `q` lies within D/2 of a point passed more than 4 D of arc before `length`.
    fn near(&self, points: &[Point], q: Point, length: f64) -> bool {
        let (cx, cy) = self.cell(q);
        (cx - 1..=cx + 1).flat_map(|x| (cy - 1..=cy + 1).map(move |y| (x, y))).any(|k| {
            self.cells.get(&k).is_some_and(|v| {
                v.iter().any(|&(i, arc)| length - arc > 4.0 * self.d && points[i].dist(q) < self.d / 2.0)
            })
        })
    }
}

/// Steps 2–5: follows the cable from `start` in direction `dir` (unit) over `mask`.
pub fn track(mask: &Mask, start: Point, dir: Point, cfg: &TangentConfig) -> Track {
    let _stage = crate::profile::enter(crate::profile::Stage::TangentTracking);
    insert_own_loops(mask, track_once(mask, start, dir, cfg), cfg)
}

/// The longest loop looked for, diameters of arc (a loop of radius 7.5 D is 47 D round).
pub const LOOP_MAX_D: f64 = 60.0;
/// The shortest: a loop of radius 3 D, the tightest a cable makes, is about 19 D round.
pub const LOOP_MIN_D: f64 = 12.0;
/// A way not taken that comes back onto the curve (within D) no farther than a window and
/// this many diameters past where it left is a loop.
pub const LOOP_RETURN_D: f64 = 1.5;
/// A loop turns by at least this much, one way round (an α turns a full turn less 17–70°).
pub const LOOP_MIN_TURN: f64 = 1.5 * std::f64::consts::PI;
/// Past its return, the way must run on along the curve for this long (diameters, within D).
pub const LOOP_RUNS_ON_D: f64 = 3.0;

/// Step 5 (ours, "own loops"): where the curve took an α-loop's crossing as a shortcut (the
/// straighter way at the crossing is the arm leaving the loop), the way not taken there
/// goes round the loop and comes back to the crossing, then on along the curve: a way not
/// taken that returns onto the curve at the crossing (`LOOP_RETURN_D`), after `LOOP_MIN_D` to
/// `LOOP_MAX_D` of arc, turning one way by `LOOP_MIN_TURN` on its mask all along, and runs on
/// along the curve for `LOOP_RUNS_ON_D`, is the cable's own loop and is put into the curve
/// there. Another cable met at a crossing does not come back
/// to it.
fn insert_own_loops(mask: &Mask, mut t: Track, cfg: &TangentConfig) -> Track {
    let ways = std::mem::take(&mut t.ways_not_taken);
    let d = cfg.d;
    let loop_cfg = TangentConfig { max_len: LOOP_MAX_D * d, ..*cfg };
    // From the last junction back, so that the indices before each insertion hold.
    for &(i, q) in ways.iter().rev() {
        if i + 1 >= t.points.len() {
            continue;
        }
        let p = t.points[i];
        let on_curve = t.points.windows(2).any(|w| crate::geometry::segment_dist2(q, w[0], w[1]) < (d / 2.0).powi(2));
        if on_curve {
            continue;
        }
        let l = p.dist(q).max(1e-9);
        let way = track_once(mask, q, Point::new((q.x - p.x) / l, (q.y - p.y) / l), &loop_cfg);
        // The curve's stretch from the junction to `LOOP_RETURN_D` past its window: a shallow
        // crossing lies up to a window or two ahead of where it was seen.
        let mut near_end = i + 1;
        let mut along = 0.0;
        while near_end + 1 < t.points.len() && along < LOOP_RETURN_D * d + cfg.depth {
            along += t.points[near_end].dist(t.points[near_end + 1]);
            near_end += 1;
        }
        let crossing = &t.points[i..=near_end];
        let mut arc = p.dist(q);
        let mut back = None;
        for k in 1..way.points.len() {
            arc += way.points[k - 1].dist(way.points[k]);
            let returned =
                crossing.windows(2).any(|s| crate::geometry::segment_dist2(way.points[k], s[0], s[1]) <= d * d);
            if arc >= LOOP_MIN_D * d && returned {
                back = Some(k);
                break;
            }
        }
        let Some(k) = back else { continue };
        // A loop turns one way round, by most of a full turn, on its own mask all along.
        let mut turn = 0.0;
        for w in way.points[..=k].windows(3) {
            turn +=
                signed_angle_diff((w[2].y - w[1].y).atan2(w[2].x - w[1].x), (w[1].y - w[0].y).atan2(w[1].x - w[0].x));
        }
        if turn.abs() < LOOP_MIN_TURN || way.invented[..k].iter().any(|&m| m) {
            continue;
        }
        // Past its return the way runs on along the curve after the crossing.
        let after = &t.points[i..];
        let mut run = 0.0;
        let mut runs_on = false;
        for w in way.points[k..].windows(2) {
            let near = after.windows(2).any(|s| crate::geometry::segment_dist2(w[1], s[0], s[1]) <= d * d);
            if !near {
                break;
            }
            run += w[0].dist(w[1]);
            if run >= LOOP_RUNS_ON_D * d {
                runs_on = true;
                break;
            }
        }
        if !runs_on {
            continue;
        }
        let mut points = t.points[..=i].to_vec();
        let mut invented = t.invented[..=i].to_vec();
        points.extend_from_slice(&way.points[..k]);
        invented.extend_from_slice(&way.invented[..k]);
        points.extend_from_slice(&t.points[i + 1..]);
        invented.extend_from_slice(&t.invented[i + 1..]);
        t.junctions += way.junctions;
        t.points = points;
        t.invented = invented;
    }
    t.misses = t.invented.iter().filter(|&&m| m).count() as u32;
    t
}

/// Steps 2–4, without step 5.
pub fn track_once(mask: &Mask, start: Point, dir: Point, cfg: &TangentConfig) -> Track {
    let _stage = crate::profile::enter(crate::profile::Stage::TangentTracking);
    let (w, h) = (mask.width as f64, mask.height as f64);
    let inside = |p: Point| p.x >= 0.0 && p.y >= 0.0 && p.x <= w - 1.0 && p.y <= h - 1.0;
    let mut points = vec![start];
    let mut invented = vec![false];
    let mut heading = dir.y.atan2(dir.x);
    let mut curvature = 0.0f64;
    let mut length = 0.0;
    let mut in_a_row = 0u32;
    let mut on_itself = 0usize;
    let mut junctions = 0u32;
    let mut ways_not_taken = Vec::new();
    let kmax = MAX_CURVATURE_PER_D / cfg.d;
    let mut own = OwnPath::new(cfg.d);
    let end = loop {
        let p = *points.last().expect("a start");
        // Step 2: the chord ahead turns by half the curvature's turn over it.
        let chord = heading + curvature * cfg.depth / 2.0;
        let mut found: Option<Point> = None;
        // Step 3: the window on the prediction first, at the full depth and at half of it (a
        // tight turn), then turned ones at half depth, the side the curvature turns to first.
        let side = if curvature >= 0.0 { 1.0 } else { -1.0 };
        let half = cfg.depth / 2.0;
        let tries = [
            (0.0, cfg.depth),
            (0.0, half),
            (side * TURN_SEARCH[0], half),
            (-side * TURN_SEARCH[0], half),
            (side * TURN_SEARCH[1], half),
            (-side * TURN_SEARCH[1], half),
        ];
        for (turn, depth) in tries {
            let a = heading + curvature * depth / 2.0 + turn;
            let (u, n) = (unit(a), unit(a + std::f64::consts::FRAC_PI_2));
            let c = Point::new(p.x + depth * u.x, p.y + depth * u.y);
            let runs = cross_runs(mask, c, u, n, cfg.half_height);
            let offsets = candidates(&runs, 0.0, cfg.d, turn != 0.0);
            let junction = turn == 0.0 && (offsets.len() > 1 || runs.iter().any(|&(a, b)| b - a > WIDE_RUN_D * cfg.d));
            if junction {
                junctions += 1;
                // A crossing or a branch: a branch not yet travelled before one on the curve's
                // own path, then the one whose continuation bends least.
                let mut options = offsets.clone();
                for &(lo, hi) in runs.iter().filter(|&&(a, b)| b - a > WIDE_RUN_D * cfg.d) {
                    options.extend([lo + cfg.d / 2.0, hi - cfg.d / 2.0]);
                }
                let ranked: Vec<((bool, f64), Point)> = options
                    .iter()
                    .map(|&o| {
                        let q = Point::new(c.x + o * n.x, c.y + o * n.y);
                        let travelled = own.near(&points, q, length);
                        ((travelled, bending(mask, p, q, a, curvature, cfg)), q)
                    })
                    .collect();
                found =
                    ranked.iter().min_by(|x, y| x.0 .0.cmp(&y.0 .0).then(x.0 .1.total_cmp(&y.0 .1))).map(|&(_, q)| q);
                let taken = found.expect("a junction has ways on");
                ways_not_taken.extend(
                    ranked.iter().filter(|(k, q)| !k.0 && q.dist(taken) >= cfg.d).map(|&(_, q)| (points.len() - 1, q)),
                );
                break;
            }
            if let Some(o) = offsets.into_iter().min_by(|x, y| x.abs().total_cmp(&y.abs())) {
                found = Some(Point::new(c.x + o * n.x, c.y + o * n.y));
                break;
            }
        }
        let (q, made_up) = match found {
            Some(q) => (q, false),
            None => {
                // Invented on the prediction, straightening: a gap is bridged straight on.
                curvature *= 0.5;
                (Point::new(p.x + cfg.depth * chord.cos(), p.y + cfg.depth * chord.sin()), true)
            }
        };
        in_a_row = if made_up { in_a_row + 1 } else { 0 };
        if in_a_row > cfg.mpc_max {
            break TrackEnd::Lost;
        }
        let step = p.dist(q);
        if step < 1e-6 {
            break TrackEnd::Lost;
        }
        // Step 4: the border.
        if !inside(q) {
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..30 {
                let t = (lo + hi) / 2.0;
                if inside(Point::new(p.x + t * (q.x - p.x), p.y + t * (q.y - p.y))) {
                    lo = t;
                } else {
                    hi = t;
                }
            }
            if lo > 1e-3 {
                points.push(Point::new(p.x + lo * (q.x - p.x), p.y + lo * (q.y - p.y)));
                invented.push(made_up);
            }
            break TrackEnd::Border;
        }
        if length + step >= cfg.max_len {
            let t = ((cfg.max_len - length) / step).clamp(0.0, 1.0);
            points.push(Point::new(p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)));
            invented.push(made_up);
            break TrackEnd::Length;
        }
        // Running back along itself: on an earlier point (not of the last 4 D) for
        // `RETRACE_STEPS` steps in a row.
        let near_earlier = own.near(&points, q, length);
        on_itself = if near_earlier && !made_up { on_itself + 1 } else { 0 };
        if on_itself >= RETRACE_STEPS {
            let keep = points.len() - (RETRACE_STEPS - 1);
            points.truncate(keep);
            invented.truncate(keep);
            break TrackEnd::Retraced;
        }
        // The new chord's turn from the last one measures the curvature.
        let new_chord = (q.y - p.y).atan2(q.x - p.x);
        if !made_up {
            let measured = (signed_angle_diff(new_chord, heading) * 2.0 / step).clamp(-kmax, kmax);
            curvature = (0.5 * curvature + 0.5 * measured).clamp(-kmax, kmax);
            // The tangent at q: the chord turned by half the step's turn.
            heading = new_chord + curvature * step / 2.0;
        } else {
            heading = new_chord + curvature * step / 2.0;
        }
        own.add(points.len() - 1, p, length);
        length += step;
        points.push(q);
        invented.push(made_up);
    };
    // A cable that reached the border on invented points ended before it (the border is not
    // evidence); as a lost one, its invented points at its end go, and its tip is sought
    // along the last real direction (the mask may run on for up to a window past the last
    // point found).
    let mut end = if end == TrackEnd::Border && invented.last() == Some(&true) { TrackEnd::Lost } else { end };
    if end == TrackEnd::Lost {
        while points.len() > 1 && *invented.last().expect("points") {
            points.pop();
            invented.pop();
        }
        if points.len() >= 2 {
            let (a, b) = (points[points.len() - 2], points[points.len() - 1]);
            let l = a.dist(b).max(1e-9);
            let u = Point::new((b.x - a.x) / l, (b.y - a.y) / l);
            let mut tip = b;
            let mut r = 0.5;
            while r <= cfg.depth + cfg.half_height {
                let q = Point::new(b.x + r * u.x, b.y + r * u.y);
                if !inside(q) || !on(mask, q) {
                    break;
                }
                tip = q;
                r += 0.5;
            }
            if tip.dist(b) >= 1.0 {
                points.push(tip);
                invented.push(false);
            }
        }
        // A tip on the border: the cable leaves the photo there.
        let last = *points.last().expect("points");
        if last.x.min(last.y).min(w - 1.0 - last.x).min(h - 1.0 - last.y) < 1.5 {
            end = TrackEnd::Border;
        }
    }
    let misses = invented.iter().filter(|&&m| m).count() as u32;
    Track { points, invented, end, misses, junctions, ways_not_taken }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mask of a tube of diameter `d` along `pts`.
    fn tube(w: usize, h: usize, pts: &[Point], d: f64) -> Mask {
        let mut m = Mask::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let p = Point::new(x as f64, y as f64);
                let near = pts.windows(2).any(|s| crate::geometry::segment_dist2(p, s[0], s[1]) <= (d / 2.0).powi(2));
                m.set(x, y, near);
            }
        }
        m
    }

    fn config(d: f64) -> TangentConfig {
        TangentConfig { d, depth: 2.0 * d, half_height: 1.5 * d, mpc_max: 5, max_len: 1e6 }
    }

    /// The largest distance from any of `points` to the polyline `truth`.
    fn worst(points: &[Point], truth: &[Point]) -> f64 {
        points
            .iter()
            .map(|&p| {
                truth.windows(2).map(|s| crate::geometry::segment_dist2(p, s[0], s[1])).fold(f64::MAX, f64::min).sqrt()
            })
            .fold(0.0, f64::max)
    }

    /// A loop: in from the left along y = 60, once round a prolate trochoid (radius 4 D,
    /// crossing itself near its bottom), out to the right.
    fn looped(d: f64) -> Vec<Point> {
        let (r, a, y0) = (4.0 * d, 1.2 * d, 60.0);
        let mut pts: Vec<Point> = (0..40).map(|i| Point::new(i as f64, y0)).collect();
        pts.extend((0..=200).map(|k| {
            let f = k as f64 / 200.0 * std::f64::consts::TAU;
            Point::new(40.0 + a * f + r * f.sin(), y0 - r + r * f.cos())
        }));
        let last = *pts.last().unwrap();
        pts.extend((1..=90).map(|i| Point::new(last.x + i as f64, y0)));
        pts
    }

    #[test]
    fn follows_a_loop_through_its_own_crossing_to_the_border() {
        let d = 4.0;
        let path = looped(d);
        let mask = tube(150, 80, &path, d);
        let t = track(&mask, path[0], Point::new(1.0, 0.0), &config(d));
        assert_eq!(t.end, TrackEnd::Border, "{:?} {:?}", t.end, t.points);
        assert!(worst(&t.points, &path) < d / 2.0, "off the tube by {}: {:?}", worst(&t.points, &path), t.points);
        // It went round: some point lies near the loop's far side (its top).
        assert!(t.points.iter().any(|p| p.y < 60.0 - 6.0 * d), "never went round the loop: {:?}", t.points);
    }

    /// An α: in along y = 100, a loop of radius `r` turning a full turn less `beta` (so its
    /// arms cross at `beta`), out straight.
    fn alpha(r: f64, beta: f64) -> Vec<Point> {
        let (mut p, mut h) = (Point::new(5.0, 100.0), 0.0f64);
        let mut pts = vec![p];
        for (arc, kappa) in [(60.0, 0.0), ((std::f64::consts::TAU - beta) * r, -1.0 / r), (80.0, 0.0)] {
            for _ in 0..(arc / 0.5) as usize {
                h += kappa * 0.5;
                p = Point::new(p.x + 0.5 * h.cos(), p.y + 0.5 * h.sin());
                pts.push(p);
            }
        }
        pts
    }

    #[test]
    fn follows_alpha_loops_whatever_their_crossing_angle() {
        let d = 4.0;
        for beta in [0.4, 0.5, 0.6, 0.8, 1.0] {
            let path = alpha(4.0 * d, beta);
            let mask = tube(200, 200, &path, d);
            let t = track(&mask, path[0], Point::new(1.0, 0.0), &config(d));
            assert!(
                t.points.iter().any(|p| p.y < 100.0 - 6.0 * d),
                "β {beta}: never went round the loop: {:?}",
                t.points
            );
            assert!(worst(&t.points, &path) < d, "β {beta}: off the tube by {}", worst(&t.points, &path));
        }
    }

    #[test]
    fn puts_back_a_loop_whose_crossing_was_taken_as_a_shortcut() {
        let d = 4.0;
        let (r, beta) = (4.0 * d, 0.5);
        let path = alpha(r, beta);
        let mask = tube(200, 200, &path, d);
        // The shortcut: in along y = 100 to where the arm leaving the loop crosses it, then out
        // along that arm; the way not taken at the last point before the crossing is the loop's.
        let exit = path.len() - 1 - (80.0 / 0.5) as usize;
        let (e, h) = (path[exit], beta);
        let cross_x = e.x + (100.0 - e.y) / h.tan();
        let points = cut_points(cross_x, h);
        let i = points.iter().filter(|p| p.y == 100.0 && p.x < cross_x).count() - 1;
        let entry = path[((60.0 + 0.3 * r) / 0.5) as usize];
        let n = points.len();
        let cut = Track {
            points,
            invented: vec![false; n],
            end: TrackEnd::Border,
            misses: 0,
            junctions: 1,
            ways_not_taken: vec![(i, entry)],
        };
        let t = insert_own_loops(&mask, cut, &config(d));
        assert!(t.points.iter().any(|p| p.y < 100.0 - 6.0 * d), "the loop was not put back: {:?}", t.points);
        assert!(worst(&t.points, &path) < d, "off the tube by {}", worst(&t.points, &path));
        // Another cable's branch there, which does not come back, is left alone.
        let shortcut = cut_points(cross_x, beta);
        let other: Vec<Point> =
            (0..=120).map(|k| Point::new(cross_x + k as f64 * 0.6, 100.0 - k as f64 * 0.8)).collect();
        let mut mask = tube(200, 200, &shortcut, d);
        let crossing = tube(200, 200, &other, d);
        for y in 0..200 {
            for x in 0..200 {
                if crossing.get(x as i64, y as i64) {
                    mask.set(x, y, true);
                }
            }
        }
        let n = shortcut.len();
        let cut = Track {
            points: shortcut.clone(),
            invented: vec![false; n],
            end: TrackEnd::Border,
            misses: 0,
            junctions: 1,
            ways_not_taken: vec![(i, other[20])],
        };
        assert_eq!(insert_own_loops(&mask, cut, &config(d)).points, shortcut);
    }

    /// The shortcut of `alpha`'s loop: in along y = 100 to `cross_x`, then out at `beta`.
    fn cut_points(cross_x: f64, beta: f64) -> Vec<Point> {
        let mut points: Vec<Point> =
            (0..).map(|k| Point::new(5.0 + 8.0 * k as f64, 100.0)).take_while(|p| p.x < cross_x).collect();
        points.extend(
            (0..10).map(|k| Point::new(cross_x + 8.0 * k as f64 * beta.cos(), 100.0 + 8.0 * k as f64 * beta.sin())),
        );
        points
    }

    #[test]
    fn bridges_a_gap_where_another_cable_lies_over_it_and_stops_at_its_tip() {
        let d = 4.0;
        let path: Vec<Point> = (0..=100).map(|i| Point::new(10.0 + i as f64, 30.0)).collect();
        let mut mask = tube(200, 60, &path, d);
        // Another cable across it: a gap of 1.2 D.
        for y in 0..60 {
            for x in 50..55 {
                mask.set(x, y, false);
            }
        }
        let t = track(&mask, path[0], Point::new(1.0, 0.0), &config(d));
        assert_eq!(t.end, TrackEnd::Lost, "{:?}", t.points);
        let tip = *t.points.last().unwrap();
        assert!((tip.x - 110.0).abs() <= d / 2.0 + 0.5 && (tip.y - 30.0).abs() < 1.0, "tip at {tip:?}");
    }

    #[test]
    fn the_start_direction_is_where_the_mask_runs() {
        let d = 4.0;
        let path: Vec<Point> = (0..=60).map(|i| Point::new(30.0 - i as f64 * 0.3, 10.0 + i as f64)).collect();
        let mask = tube(60, 80, &path, d);
        let u = start_direction(&mask, path[0], d, None).unwrap();
        let truth = (path[1].y - path[0].y).atan2(path[1].x - path[0].x);
        assert!(crate::geometry::angle_diff(u.y.atan2(u.x), truth) < 0.15);
    }
}
