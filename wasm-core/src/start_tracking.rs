//! Following free cables' start points in live mode (issue 17; ours, beyond the paper,
//! which estimates one photo from the points the operator clicked): `start_tracking`.
//!
//! A loose cable moved on the bench takes its end with it, and a start point left where it
//! was annotated is then off the cable, or in its middle. For each free cable, on each frame
//! after the first (the driver's `engine/start-track.ts` chooses the template and applies the
//! result to the spec):
//! 1. The template is the head of the last frame's curve, [`START_HEAD_D`] diameters from its
//!    start, sampled every D/2, when the critique called that curve `ok`; otherwise the last
//!    template, moved with the cable. For a tip (not a border start) [`START_BEYOND_D`] points
//!    past the tip along the head's direction are where the cable must not be.
//! 2. The head is turned about its start (within ±[`START_TURN_DEG`]) and shifted (within the
//!    reach a cable moves between two frames) over the new frame, coarse to fine; each place
//!    scores the mean likeness along the head (nearer the cable's colour than the bench's
//!    beside it), less that just past its edges and past the tip. The edges centre the head
//!    on the cable; the tip pins its slide along the cable.
//! 3. The best place moves the start and turns its direction; a border start is only looked
//!    for along its side of the photo (the cable comes in there). A head that finds less than
//!    [`START_MIN_LIKENESS`] of its colour is not the cable: the last start stays.
//!
//! All coordinates are the photo's pixels.

use crate::geometry::{round_i64, Point};
use serde::{Deserialize, Serialize};

/// The head of the last curve matched, in diameters from its start.
pub const START_HEAD_D: f64 = 8.0;
/// Points past the tip that must not show the cable's colour, diameters (a cable's round end
/// reaches D/2 past its centreline's end).
pub const START_BEYOND_D: [f64; 3] = [0.5, 1.0, 1.5];
/// The farthest a cable's end turns between two frames, and the step tried, degrees.
pub const START_TURN_DEG: f64 = 8.0;
pub const START_TURN_STEP_DEG: f64 = 2.0;
/// Where the bench beside the head is sampled, diameters from its centreline: past the
/// cable's edge (D/2) and its shadow.
pub const START_SIDE_D: f64 = 1.5;
/// The edges sampled to centre the head, diameters from it: just past the cable's D/2.
pub const START_EDGE_D: f64 = 0.75;
/// What a place's score loses per diameter it lies from the last frame's: among places that
/// fit alike the nearest wins (at a reach of 3 D, about two head points' worth of likeness;
/// 0.02–0.2 measured alike on the development videos, within their noise).
pub const START_MOTION_COST: f64 = 0.05;
/// The least mean likeness along the head that is the cable (−1 to 1, see [`likeness`]).
pub const START_MIN_LIKENESS: f64 = 0.3;
/// The fewest head points a template needs.
pub const START_MIN_HEAD_POINTS: usize = 5;

/// An RGB photo, row by row.
#[derive(Debug, Clone, Copy)]
pub struct Rgb<'a> {
    pub width: usize,
    pub height: usize,
    pub data: &'a [u8],
}

/// One free cable to follow on a new frame.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartRequest {
    pub id: String,
    pub color: [u8; 3],
    /// The cable's diameter in the photo's pixels.
    pub diameter_px: f64,
    /// The last frame's start.
    pub start: [f64; 2],
    /// The cable enters the photo at its start (`start_on_border`).
    #[serde(default)]
    pub on_border: bool,
    /// The last frame's curve, from its start, and whether the critique called it `ok`.
    #[serde(default)]
    pub curve: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    pub curve_ok: bool,
    /// The last template (step 1), moved with the cable; empty before the first match.
    #[serde(default)]
    pub head: Vec<[f64; 2]>,
}

/// Where a cable's start was followed to.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FollowedStart {
    pub id: String,
    pub start: [f64; 2],
    /// The direction the cable leaves its start, turned with it.
    pub dir: Option<[f64; 2]>,
    /// Whether this frame found the cable's end (else the last start was kept).
    pub found: bool,
    /// The template where this frame found it (or as it was, when not found).
    pub head: Vec<[f64; 2]>,
}

/// `polyline` resampled every `step` px of arc from its start, up to `length` px.
pub fn head(polyline: &[Point], step: f64, length: f64) -> Vec<Point> {
    let mut out: Vec<Point> = polyline.first().copied().into_iter().collect();
    let (mut arc, mut next) = (0.0, step);
    for w in polyline.windows(2) {
        if next > length {
            break;
        }
        let (a, b) = (w[0], w[1]);
        let l = (b.x - a.x).hypot(b.y - a.y);
        while next <= arc + l && next <= length {
            let t = (next - arc) / l;
            out.push(Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)));
            next += step;
        }
        arc += l;
    }
    out
}

/// A side of the photo: x = `at` (`vertical`) or y = `at`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    pub vertical: bool,
    pub at: f64,
}

/// The side of the photo nearest `p` (the first of equals in the order left, right, top,
/// bottom).
pub fn border_side(width: usize, height: usize, p: Point) -> Side {
    let (w, h) = (width as f64 - 1.0, height as f64 - 1.0);
    let gaps = [p.x, w - p.x, p.y, h - p.y];
    let k = (0..4).fold(0, |best, k| if gaps[k] < gaps[best] { k } else { best });
    Side { vertical: k < 2, at: [0.0, w, 0.0, h][k] }
}

/// Steps 1–3 for one cable; `reach_d` diameters is how far a cable moves between two frames.
pub fn follow_start(frame: Rgb, cable: &StartRequest, reach_d: f64) -> FollowedStart {
    let d = cable.diameter_px;
    let to_points = |v: &[[f64; 2]]| v.iter().map(|p| Point::new(p[0], p[1])).collect::<Vec<_>>();
    let before = to_points(&cable.head);
    // Step 1. The template: the last curve's head where the critique vouched for it (or where
    // there is no template yet), else the last template, moved with the cable. A wrong curve's
    // head would lead the start off the cable, frame after frame.
    let fresh = match &cable.curve {
        Some(c) if cable.curve_ok || before.is_empty() => head(&to_points(c), d / 2.0, START_HEAD_D * d),
        _ => Vec::new(),
    };
    let points = if fresh.len() >= START_MIN_HEAD_POINTS { fresh } else { before };
    let last = Point::new(cable.start[0], cable.start[1]);
    let side = cable.on_border.then(|| border_side(frame.width, frame.height, last));
    let arr = |v: &[Point]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let matched = if d > 0.0 && points.len() >= START_MIN_HEAD_POINTS {
        match_head(frame, &points, cable.color, d, reach_d, side)
    } else {
        None
    };
    match matched {
        Some(m) => FollowedStart {
            id: cable.id.clone(),
            start: [m.start.x, m.start.y],
            dir: Some([m.dir.x, m.dir.y]),
            found: true,
            head: arr(&m.head),
        },
        None => FollowedStart { id: cable.id.clone(), start: cable.start, dir: None, found: false, head: arr(&points) },
    }
}

/// The best place of a head (step 2).
#[derive(Debug, Clone, PartialEq)]
pub struct HeadMatch {
    pub start: Point,
    pub dir: Point,
    pub head: Vec<Point>,
}

/// A pixel's likeness to the cable against the bench beside it: +1 the cable's colour, −1
/// the bench's, 0 as far from both (so a white cable on a light grey bench is as clear as a
/// red one on it).
pub fn likeness(px: [u8; 3], cable: [u8; 3], bench: [u8; 3]) -> f64 {
    let dist = |c: [u8; 3]| {
        let [r, g, b] = [0, 1, 2].map(|k| px[k] as f64 - c[k] as f64);
        (r * r + g * g + b * b).sqrt()
    };
    let (on, off) = (dist(cable), dist(bench));
    (off - on) / (off + on + 1e-9)
}

/// One turn of the template in whole pixels: the points along the head, past its edges and
/// past its tip.
struct TurnedPixels {
    sets: [Vec<(i64, i64)>; 3],
    dir: Point,
    angle: f64,
}

/// One turn of the template, its points in the likeness box's coordinates, and as offsets
/// into it (row by row) for the places where every point falls inside it.
struct Turned {
    on: Vec<(i64, i64)>,
    edges: Vec<(i64, i64)>,
    beyond: Vec<(i64, i64)>,
    offsets: [Vec<i64>; 3],
    /// The smallest and largest x and y of all its points.
    bounds: [i64; 4],
    dir: Point,
    angle: f64,
}

/// Step 2: the best turn (about `points[0]`) and shift of `points` over `frame`. None when
/// no place is like enough to the cable.
pub fn match_head(
    frame: Rgb,
    points: &[Point],
    colour: [u8; 3],
    d: f64,
    reach_d: f64,
    side: Option<Side>,
) -> Option<HeadMatch> {
    let tip = side.is_none();
    let (w, h) = (frame.width as i64, frame.height as i64);
    let pixel = |x: f64, y: f64| -> Option<[u8; 3]> {
        let (xi, yi) = (round_i64(x), round_i64(y));
        if xi < 0 || yi < 0 || xi >= w || yi >= h {
            return None;
        }
        let k = 3 * (yi * w + xi) as usize;
        Some([frame.data[k], frame.data[k + 1], frame.data[k + 2]])
    };
    let bench = local_background(points, d, pixel);
    let o = points[0];
    let far = points[(points.len() - 1).min(4)];
    let l = (far.x - o.x).hypot(far.y - o.y);
    let l = if l == 0.0 { 1.0 } else { l };
    let dir = Point::new((far.x - o.x) / l, (far.y - o.y) / l);
    let beyond: Vec<Point> = if tip {
        START_BEYOND_D.iter().map(|&b| Point::new(o.x - b * d * dir.x, o.y - b * d * dir.y)).collect()
    } else {
        Vec::new()
    };
    // A tip's own pixel is half cable, half bench: left out, so that neither side pulls. The
    // head then fits slid out by up to D/2 (the nearest such place wins, `moving`): a tip is
    // found to within half a diameter.
    let inside = if tip { &points[1..] } else { points };
    // Just past either edge of the head: off the cable, so that the head is centred on it (on
    // it alone, a cable's pixels are all alike and the head may sit on a flank).
    let mut edges = Vec::new();
    for s in points.windows(2) {
        let (a, b) = (s[0], s[1]);
        let n = (b.x - a.x).hypot(b.y - a.y);
        let n = if n == 0.0 { 1.0 } else { n };
        for sign in [-1.0, 1.0] {
            edges.push(Point::new(
                a.x - (sign * START_EDGE_D * d * (b.y - a.y)) / n,
                a.y + (sign * START_EDGE_D * d * (b.x - a.x)) / n,
            ));
        }
    }
    // Every place is a whole-pixel shift of the template from where it was: the likeness of
    // each pixel of the box the places reach is measured once, a place's points are offsets
    // into it.
    let reach = (reach_d * d).ceil() as i64;
    let coarse = round_i64(d / 3.0).max(1);
    // The template turned by each angle about its start, in whole pixels.
    let mut turned_px: Vec<TurnedPixels> = Vec::new();
    let mut a = -START_TURN_DEG;
    while a <= START_TURN_DEG + 1e-9 {
        let (s, c) = ((a * std::f64::consts::PI / 180.0).sin(), (a * std::f64::consts::PI / 180.0).cos());
        let at = |ps: &[Point]| -> Vec<(i64, i64)> {
            ps.iter()
                .map(|p| {
                    (
                        round_i64(o.x + c * (p.x - o.x) - s * (p.y - o.y)),
                        round_i64(o.y + s * (p.x - o.x) + c * (p.y - o.y)),
                    )
                })
                .collect()
        };
        turned_px.push(TurnedPixels {
            sets: [at(inside), at(&edges), at(&beyond)],
            dir: Point::new(c * dir.x - s * dir.y, s * dir.x + c * dir.y),
            angle: a * std::f64::consts::PI / 180.0,
        });
        a += START_TURN_STEP_DEG;
    }
    // The box every place reaches: the turned templates' points, shifted up to the reach.
    let all = turned_px.iter().flat_map(|t| t.sets.iter().flatten());
    let (mut lo, mut hi) = ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN));
    for &(x, y) in all {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    // The box ends at the photo's border: a place's point past it is neither cable nor bench
    // (0), and a spec's widest cable does not make the box many photos large.
    let margin = reach + coarse + 1;
    let (x0, y0) = ((lo.0 - margin).max(0), (lo.1 - margin).max(0));
    let (x1, y1) = ((hi.0 + margin).min(w - 1), (hi.1 + margin).min(h - 1));
    let (bw, bh) = ((x1 - x0 + 1).max(0), (y1 - y0 + 1).max(0));
    let mut map = vec![0f32; (bw * bh) as usize];
    for y in y0..=y1 {
        for x in x0..=x1 {
            let k = 3 * (y * w + x) as usize;
            let px = [frame.data[k], frame.data[k + 1], frame.data[k + 2]];
            map[((y - y0) * bw + (x - x0)) as usize] = likeness(px, colour, bench) as f32;
        }
    }
    let local = |ps: &[(i64, i64)]| ps.iter().map(|&(x, y)| (x - x0, y - y0)).collect::<Vec<_>>();
    let turns: Vec<Turned> = turned_px
        .iter()
        .map(|t| {
            let [on, edges, beyond] = [local(&t.sets[0]), local(&t.sets[1]), local(&t.sets[2])];
            let all = || on.iter().chain(&edges).chain(&beyond);
            let bounds = [
                all().map(|p| p.0).min().unwrap_or(0),
                all().map(|p| p.1).min().unwrap_or(0),
                all().map(|p| p.0).max().unwrap_or(0),
                all().map(|p| p.1).max().unwrap_or(0),
            ];
            let offsets = [&on, &edges, &beyond].map(|ps| ps.iter().map(|&(x, y)| y * bw + x).collect());
            Turned { on, edges, beyond, offsets, bounds, dir: t.dir, angle: t.angle }
        })
        .collect();
    // The mean likeness of `points` shifted by (dx, dy): by offset where the whole turned
    // template lies in the box, else point by point.
    let mean = |t: &Turned, set: usize, dx: i64, dy: i64| -> f64 {
        let points = [&t.on, &t.edges, &t.beyond][set];
        if points.is_empty() {
            return 0.0;
        }
        let [lx, ly, hx, hy] = t.bounds;
        let sum: f64 = if lx + dx >= 0 && ly + dy >= 0 && hx + dx < bw && hy + dy < bh {
            let shift = dy * bw + dx;
            t.offsets[set].iter().map(|&i| map[(i + shift) as usize] as f64).sum()
        } else {
            let at = |&(x, y): &(i64, i64)| {
                let (x, y) = (x + dx, y + dy);
                if x < 0 || y < 0 || x >= bw || y >= bh {
                    0.0
                } else {
                    map[(y * bw + x) as usize] as f64
                }
            };
            points.iter().map(at).sum()
        };
        sum / points.len() as f64
    };
    // The cable along the head, the bench at its edges and past its tip, weighed alike.
    let score = |t: &Turned, dx: i64, dy: i64| -> f64 {
        mean(t, 0, dx, dy) - if tip { (mean(t, 1, dx, dy) + mean(t, 2, dx, dy)) / 2.0 } else { mean(t, 1, dx, dy) }
    };
    // Of places that fit alike, the nearest wins: a cable's round end fits the head slid out
    // by up to D/2, and so does a straight stretch slid along itself.
    let moving = |dx: i64, dy: i64| (START_MOTION_COST * ((dx * dx + dy * dy) as f64).sqrt()) / d;
    // A border start only slides along its side.
    let (rx, ry) = match side {
        None => (reach, reach),
        Some(s) if s.vertical => (0, reach),
        Some(_) => (reach, 0),
    };
    // Coarse over the whole reach and every turn, then every pixel and the neighbouring turns
    // around the best coarse place.
    let mut best = (f64::NEG_INFINITY, 0usize, 0i64, 0i64);
    for (k, t) in turns.iter().enumerate() {
        let mut dy = -ry;
        while dy <= ry {
            let mut dx = -rx;
            while dx <= rx {
                let s = score(t, dx, dy) - moving(dx, dy);
                if s > best.0 {
                    best = (s, k, dx, dy);
                }
                dx += coarse;
            }
            dy += coarse;
        }
    }
    let around = best;
    let (cx, cy) = (coarse.min(rx), coarse.min(ry));
    let nearby = around.1.saturating_sub(1)..=(around.1 + 1).min(turns.len() - 1);
    for (k, t) in turns.iter().enumerate().take(*nearby.end() + 1).skip(*nearby.start()) {
        for dy in around.3 - cy..=around.3 + cy {
            for dx in around.2 - cx..=around.2 + cx {
                let s = score(t, dx, dy) - moving(dx, dy);
                if s > best.0 {
                    best = (s, k, dx, dy);
                }
            }
        }
    }
    let (_, k, dx, dy) = best;
    let found = &turns[k];
    if mean(found, 0, dx, dy) < START_MIN_LIKENESS {
        return None;
    }
    let (s, c) = (found.angle.sin(), found.angle.cos());
    let (dx, dy) = (dx as f64, dy as f64);
    let head = points
        .iter()
        .map(|p| Point::new(o.x + dx + c * (p.x - o.x) - s * (p.y - o.y), o.y + dy + s * (p.x - o.x) + c * (p.y - o.y)))
        .collect();
    let mut start = Point::new(o.x + dx, o.y + dy);
    match side {
        Some(Side { vertical: true, at }) => start.x = at,
        Some(Side { vertical: false, at }) => start.y = at,
        None => {}
    }
    Some(HeadMatch { start, dir: found.dir, head })
}

/// The bench's colour around the head where it was (the per-channel median of the pixels
/// `START_SIDE_D` either side of it): what the cable is told from.
fn local_background(points: &[Point], d: f64, pixel: impl Fn(f64, f64) -> Option<[u8; 3]>) -> [u8; 3] {
    let mut samples: Vec<[u8; 3]> = Vec::new();
    for s in points.windows(2) {
        let (a, b) = (s[0], s[1]);
        let l = (b.x - a.x).hypot(b.y - a.y);
        let l = if l == 0.0 { 1.0 } else { l };
        let n = Point::new(-(b.y - a.y) / l, (b.x - a.x) / l);
        for side in [-1.0, 1.0] {
            if let Some(p) = pixel(a.x + side * START_SIDE_D * d * n.x, a.y + side * START_SIDE_D * d * n.y) {
                samples.push(p);
            }
        }
    }
    [0, 1, 2].map(|k| {
        let mut v: Vec<u8> = samples.iter().map(|p| p[k]).collect();
        v.sort_unstable();
        v.get(v.len() / 2).copied().unwrap_or(0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const D: f64 = 8.0;
    const BENCH: [u8; 3] = [180, 178, 170];
    const RED: [u8; 3] = [200, 40, 40];

    /// A 200×140 bench with one cable of diameter D along `line`, its start cut square.
    fn frame_with(line: &[Point]) -> (usize, usize, Vec<u8>) {
        let (w, h) = (200, 140);
        let mut rgb = vec![0u8; w * h * 3];
        for y in 0..h {
            for x in 0..w {
                let p = Point::new(x as f64, y as f64);
                let cut =
                    (p.x - line[0].x) * (line[1].x - line[0].x) + (p.y - line[0].y) * (line[1].y - line[0].y) < 0.0;
                let near =
                    !cut && line.windows(2).any(|s| crate::geometry::segment_dist2(p, s[0], s[1]) <= (D / 2.0).powi(2));
                rgb[3 * (y * w + x)..3 * (y * w + x) + 3].copy_from_slice(if near { &RED } else { &BENCH });
            }
        }
        (w, h, rgb)
    }

    /// A gently bent cable from `start`, heading `angle` (radians), 110 px long, every 2 px.
    fn cable(start: Point, angle: f64) -> Vec<Point> {
        (0..56)
            .map(|i| {
                let a = angle + 0.004 * i as f64;
                Point::new(start.x + 2.0 * i as f64 * a.cos(), start.y + 2.0 * i as f64 * a.sin())
            })
            .collect()
    }

    fn request(start: Point, curve: &[Point], on_border: bool) -> StartRequest {
        StartRequest {
            id: "c1".into(),
            color: RED,
            diameter_px: D,
            start: [start.x, start.y],
            on_border,
            curve: Some(curve.iter().map(|p| [p.x, p.y]).collect()),
            curve_ok: true,
            head: Vec::new(),
        }
    }

    #[test]
    fn finds_a_tip_that_slid_and_turned() {
        let before = cable(Point::new(40.0, 60.0), 0.0);
        let after = cable(Point::new(49.0, 54.0), 5f64.to_radians());
        let (w, h, rgb) = frame_with(&after);
        let f = follow_start(Rgb { width: w, height: h, data: &rgb }, &request(before[0], &before, false), 3.0);
        assert!(f.found);
        let err = Point::new(f.start[0], f.start[1]).dist(after[0]);
        assert!(err <= 0.6 * D, "start {:?} is {err:.1} px from the tip", f.start);
        let dir = f.dir.unwrap();
        assert!((dir[1].atan2(dir[0]) - 5f64.to_radians()).abs() < 3f64.to_radians(), "dir {dir:?}");
    }

    #[test]
    fn a_border_start_slides_along_its_side_only() {
        let before = cable(Point::new(0.0, 60.0), 0.0);
        let after = cable(Point::new(0.0, 70.0), 0.0);
        let (w, h, rgb) = frame_with(&after);
        let f = follow_start(Rgb { width: w, height: h, data: &rgb }, &request(before[0], &before, true), 3.0);
        assert!(f.found);
        assert_eq!(f.start[0], 0.0);
        assert!((f.start[1] - 70.0).abs() <= 1.0, "start {:?}", f.start);
    }

    #[test]
    fn a_frame_without_the_cable_keeps_the_last_start() {
        let before = cable(Point::new(40.0, 60.0), 0.0);
        let (w, h) = (200, 140);
        let rgb: Vec<u8> = (0..w * h).flat_map(|_| BENCH).collect();
        let f = follow_start(Rgb { width: w, height: h, data: &rgb }, &request(before[0], &before, false), 3.0);
        assert!(!f.found);
        assert_eq!(f.start, [40.0, 60.0]);
        assert_eq!(f.dir, None);
        assert!(f.head.len() >= START_MIN_HEAD_POINTS, "the template is kept for the next frame");
    }

    #[test]
    fn a_curve_not_ok_does_not_renew_the_template() {
        let before = cable(Point::new(40.0, 60.0), 0.0);
        let template: Vec<[f64; 2]> = head(&before, D / 2.0, START_HEAD_D * D).iter().map(|p| [p.x, p.y]).collect();
        // The last curve went astray (along the bench, below the cable): not ok, so the
        // template stays the cable's head.
        let astray = cable(Point::new(40.0, 100.0), 0.0);
        let (w, h, rgb) = frame_with(&before);
        let mut r = request(before[0], &astray, false);
        r.curve_ok = false;
        r.head = template;
        let f = follow_start(Rgb { width: w, height: h, data: &rgb }, &r, 3.0);
        assert!(f.found);
        assert!(Point::new(f.start[0], f.start[1]).dist(before[0]) <= 0.6 * D, "start {:?}", f.start);
    }

    #[test]
    fn likeness_is_one_on_the_cable_and_minus_one_on_the_bench() {
        assert!((likeness(RED, RED, BENCH) - 1.0).abs() < 1e-9);
        assert!((likeness(BENCH, RED, BENCH) + 1.0).abs() < 1e-9);
        assert!(likeness([190, 109, 105], RED, BENCH).abs() < 0.05);
    }

    #[test]
    fn a_hostile_request_is_refused_naming_the_field() {
        let parse = |j: &str| crate::requests::parse_start_requests(j, 200, 140).map(|_| ()).unwrap_err();
        let cable = |extra: &str| {
            format!(
                r#"{{"reach_d":3,"cables":[{{"id":"c1","color":[1,2,3],"diameter_px":8,"start":[10,10]{extra}}}]}}"#
            )
        };
        assert!(parse(&cable(r#","head":[[1e300,0]]"#)).contains("cable c1: point ("));
        assert!(parse(&cable(r#","diameter_px":8"#)).contains("duplicate field `diameter_px`"));
        assert!(parse(
            &r#"{"reach_d":3,"cables":[{"id":"c1","color":[1,2,3],"diameter_px":900,"start":[10,10]}]}"#
                .replace("900", "1e9")
        )
        .contains("diameter_px must be positive"));
        assert!(parse(r#"{"reach_d":-1,"cables":[]}"#).contains("reach_d"));
        assert!(parse(&cable(r#","shape":"x""#)).contains("unknown field `shape`"));
    }
}
