//! Free tails (issue 16, item 2; beyond the paper): a harness cable that leaves the y(x)
//! model past the fan-out (a loop, a U-turn) is continued by the free-cable tracker.
//!
//! Steps:
//! 1. Probes: from points of the harness curve on the returned iteration's mask, one every
//!    `PROBE_EVERY_D` from `TAIL_START_D` on (the start itself may lie under a clamp), the
//!    tracker (`propagation::tangent::track_once`) follows the cable along the curve's
//!    direction there. A probe is skipped on a stretch an earlier probe's tracking followed
//!    (within D/2) without passing a junction and without breaking (step 2):
//!    `one_tracking_per_stretch`, for speed.
//! 2. The model breaks where a tracked curve's direction, over `BREAK_SPAN_D`, turns more than
//!    `BREAK_TURN` from the axis leaving the connector: a y(x) curve cannot go there.
//! 3. A tracked curve that comes to the frame's border before its break left the photo there.
//!    The hand-over is its last point before the break within D/2 of the harness curve; up to
//!    there the tracked curve must agree with the harness curve (within D over all of it but
//!    `AGREE_SLACK`), else the two followed different cables. The first probe that
//!    breaks and agrees is taken; none: the harness curve stands.
//! 4. The tail must be a cable's loop or U-turn, not a hook: at least `MIN_TAIL_D` long and
//!    nowhere turning more than `MAX_TAIL_TURN` over `BREAK_SPAN_D`. It must also explain the
//!    mask better than the harness curve past the hand-over: either that remainder runs more
//!    than `SUPPORT_CHECK_SHARE` off its mask (or is shorter than `BREAK_SPAN_D` and not at
//!    the frame's border) and the tail less; or the tail, on its mask as well, goes round a
//!    loop that leaves the remainder and comes back to it within `LOOP_JOIN_D` of where it
//!    left, then on along `COVERED_SHARE` of it (the y(x) curve took the loop's shortcut
//!    through its crossing). Else the harness curve stands (a tracker that took another
//!    cable's loop at a crossing).
//! 5. The curve: the harness curve up to its point nearest the hand-over, then the tracked
//!    points from there, smoothed by arc length as free cables are (`fitting::parametric`).
//!    `ok` stays only when the tail passes the free-cable verdict.

use super::*;
use crate::fitting::parametric::smooth_by_arc_length;
use crate::propagation::tangent::{track_once, TangentConfig, Track};

/// Where along the harness curve the tracker starts, diameters from the start (past an
/// occluded start; our choice).
pub const TAIL_START_D: f64 = 2.0;
/// The turn from the connector's axis past which a curve has left y(x) (a y(x) curve never
/// heads across or back; the propagation's own steps stay within ±75°, `MAX_TURN`).
pub const BREAK_TURN: f64 = std::f64::consts::FRAC_PI_2;
/// The arc over which the direction is measured for the break (noise is shorter).
pub const BREAK_SPAN_D: f64 = 2.0;
/// The share of the tracked points before the break that may lie more than D off the harness
/// curve (a crossing's wobble).
pub const AGREE_SLACK: f64 = 0.05;

/// One probe every this many diameters of the harness curve (our choice: a loop is several
/// times longer).
pub const PROBE_EVERY_D: f64 = 8.0;

/// A tail found by a probe: the tracking, the index of its hand-over point, and the harness
/// curve's point nearest it.
struct Tail {
    track: Track,
    hand_over: usize,
    cut: usize,
}

/// The share of the harness curve past the hand-over that a tail going round a loop and on
/// must run along (within D).
pub const COVERED_SHARE: f64 = 0.9;

/// The shortest tail: a U-turn of the tightest radius a cable makes (3 D) is about 9 D long.
pub const MIN_TAIL_D: f64 = 8.0;
/// The largest turn of a tail over `BREAK_SPAN_D` of arc, rad: a bend of radius 2 D (our
/// choice: cables bend no tighter than about 3 D; curls tighter are the tracker's).
pub const MAX_TAIL_TURN: f64 = 1.0;

/// The largest turn of `curve` (direction at its points, by the chord to the next) between
/// points `span` px of arc apart.
fn tightest_turn(curve: &[Point], span: f64) -> f64 {
    let heading: Vec<(f64, f64)> = {
        let mut arc = 0.0;
        curve
            .windows(2)
            .map(|w| {
                let h = (w[1].y - w[0].y).atan2(w[1].x - w[0].x);
                let at = arc;
                arc += w[0].dist(w[1]);
                (at, h)
            })
            .collect()
    };
    let mut worst = 0.0f64;
    let mut j = 0;
    for i in 0..heading.len() {
        while j < heading.len() && heading[j].0 - heading[i].0 < span {
            j += 1;
        }
        if j < heading.len() {
            worst = worst.max(crate::geometry::angle_diff(heading[j].1, heading[i].1));
        }
    }
    worst
}

/// A loop of the cable's own leaves the y(x) curve and comes back to it where it left (at
/// its own crossing, which the y(x) curve ran straight through), within this many
/// diameters along it; another cable's U-turn, met at one crossing, comes back at another.
pub const LOOP_JOIN_D: f64 = 4.0;

/// The arc length along `curve` of its point nearest `p`.
fn arc_position(curve: &[Point], p: Point) -> f64 {
    let (mut best, mut at, mut arc) = (f64::INFINITY, 0.0, 0.0);
    for w in curve.windows(2) {
        let (dx, dy) = (w[1].x - w[0].x, w[1].y - w[0].y);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 { (((p.x - w[0].x) * dx + (p.y - w[0].y) * dy) / l2).clamp(0.0, 1.0) } else { 0.0 };
        let q = Point::new(w[0].x + t * dx, w[0].y + t * dy);
        if q.dist2(p) < best {
            (best, at) = (q.dist2(p), arc + t * l2.sqrt());
        }
        arc += l2.sqrt();
    }
    at
}

/// Whether `tail`, where it first leaves `remainder` (by more than D), comes back to it
/// (within D/2) no more than `LOOP_JOIN_D` along it from where it left.
fn loop_rejoins_where_it_left(tail: &[Point], remainder: &[Point], d: f64) -> bool {
    let index = SegmentIndex::new(remainder);
    let Some(out) = tail.iter().position(|p| !index.within(*p, d)) else { return true };
    let Some(back) = tail[out..].iter().position(|p| index.within(*p, d / 2.0)) else { return false };
    let left = arc_position(remainder, tail[out.saturating_sub(1)]);
    let rejoined = arc_position(remainder, tail[out + back]);
    (rejoined - left).abs() <= LOOP_JOIN_D * d
}

/// Whether a point `r` px from `p` (in eight directions) lies off the photo: outside the
/// working frame, or where the frame's rotation brought in border fill.
fn near_photo_border(frame: &Frame, p: Point, r: f64) -> bool {
    (0..8).any(|k| {
        let a = k as f64 * std::f64::consts::FRAC_PI_4;
        !frame.in_photo(Point::new(p.x + r * a.cos(), p.y + r * a.sin()))
    })
}

/// What a probe's tracking came to (steps 2–3).
enum Probe {
    Tail(Tail),
    /// It never left the y(x) model: the arc length along the harness curve up to which it
    /// followed it (within D/2) from its start.
    NoBreak(f64),
    /// It broke, but did not hand over from this cable or left the photo first.
    Rejected,
}

/// Steps 2–3 for one tracking from arc length `from` of the harness curve.
fn probe(t: Track, curve: &[Point], index: &SegmentIndex, d: f64, frame: &Frame, from: f64) -> Probe {
    if break_at(&t.points, d).is_none() {
        // A tracking that passed a junction (a crossing, a branch) vouches for nothing:
        // another, coming to it otherwise headed, may go another way there.
        if t.junctions > 0 {
            return Probe::NoBreak(from);
        }
        let followed = t.points.iter().take_while(|p| index.within(**p, d / 2.0)).last();
        return Probe::NoBreak(followed.map_or(from, |p| arc_position(curve, *p)));
    }
    tail_of(t, curve, index, d, frame).map_or(Probe::Rejected, Probe::Tail)
}

/// Step 2: the first tracked point at which the direction over `BREAK_SPAN_D` turns more
/// than `BREAK_TURN` from the connector's axis.
fn break_at(pts: &[Point], d: f64) -> Option<usize> {
    let mut lag = 0;
    for (i, p) in pts.iter().enumerate() {
        while lag < i && pts[lag].dist(*p) > BREAK_SPAN_D * d {
            lag += 1;
        }
        let q = pts[lag.saturating_sub(1)];
        if q.dist(*p) >= BREAK_SPAN_D * d && (p.y - q.y).atan2(p.x - q.x).abs() > BREAK_TURN {
            return Some(i);
        }
    }
    None
}

/// Steps 2–3 for one tracking, in a frame `size` px. A tracking that comes within
/// `BREAK_SPAN_D` of the frame's border before its break has followed its cable out of the
/// photo, and whatever it turned onto there is another cable.
fn tail_of(t: Track, curve: &[Point], index: &SegmentIndex, d: f64, frame: &Frame) -> Option<Tail> {
    let pts = &t.points;
    let near_border = |p: &Point| near_photo_border(frame, *p, BREAK_SPAN_D * d);
    let b = break_at(pts, d)?;
    if pts[..=b].iter().any(near_border) {
        return None;
    }
    let a = (0..b).rev().find(|&i| index.within(pts[i], d / 2.0))?;
    let off = pts[..a].iter().filter(|p| !index.within(**p, d)).count();
    if off as f64 > AGREE_SLACK * a as f64 {
        return None;
    }
    let cut = (0..curve.len()).min_by(|&i, &j| curve[i].dist2(pts[a]).total_cmp(&curve[j].dist2(pts[a])))?;
    Some(Tail { track: t, hand_over: a, cut })
}

/// Returns `e` continued along its free tail, or unchanged when it has none.
pub(super) fn continue_free_tail(
    e: CableEstimate,
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
) -> CableEstimate {
    let _stage = crate::profile::enter(crate::profile::Stage::SecondOpinions);
    let Some(it) = e.chosen_iteration else { return e };
    if !s.pipeline.second_opinions.free_tails || e.status == Status::Failed || e.polyline.len() < 2 {
        return e;
    }
    let d = s.px_per_d;
    let params = e.iterations[it].params;
    let mask = cache.mask(frame, cable.color, &params, s);
    let curve: Vec<Point> = e.polyline.iter().map(|p| Point::new(p[0], p[1])).collect();
    let index = SegmentIndex::new(&curve);
    // Steps 1–3: the probes, nearest the connector first.
    let mut arc = 0.0;
    let mut next_probe = TAIL_START_D * d;
    let mut found = None;
    // `one_tracking_per_stretch` (issue 17; ours): a probe on the stretch an earlier probe's
    // tracking followed along the curve, without a junction or a break, would follow it the
    // same way from there, and break no more.
    let mut followed_to = f64::NEG_INFINITY;
    for k in 1..curve.len() {
        arc += curve[k - 1].dist(curve[k]);
        if arc < next_probe || !mask.get(curve[k].x.round() as i64, curve[k].y.round() as i64) {
            continue;
        }
        next_probe = arc + PROBE_EVERY_D * d;
        if arc < followed_to {
            continue;
        }
        let back = curve[k.saturating_sub(2)];
        let (dx, dy) = (curve[k].x - back.x, curve[k].y - back.y);
        let l = (dx * dx + dy * dy).sqrt();
        if l < 1e-9 {
            continue;
        }
        let cfg = TangentConfig {
            d,
            depth: params.ws_depth * FREE_DEPTH_SHARE,
            half_height: params.ws_half_height,
            mpc_max: FREE_MPC_MAX,
            max_len: cable.length_px.map_or(f64::INFINITY, |m| (m - arc).max(0.0)),
        };
        // Without the tracker's own-loop insertion: step 4 judges loops against the harness
        // curve itself (with it: 27 tail cables right on the development scenes, 31 without).
        let t = track_once(&mask, curve[k], Point::new(dx / l, dy / l), &cfg);
        match probe(t, &curve, &index, d, frame, arc) {
            Probe::Tail(tail) => {
                found = Some(tail);
                break;
            }
            Probe::NoBreak(to) => followed_to = followed_to.max(to),
            Probe::Rejected => {}
        }
    }
    let Some(Tail { track: t, hand_over: a, cut }) = found else { return e };
    // Step 4.
    let tail = &t.points[a..];
    let weights: Vec<f64> = t.invented[a..].iter().map(|&m| if m { INVENTED_WEIGHT } else { 1.0 }).collect();
    let (smooth, _) = smooth_by_arc_length(tail, &weights, d, d / 2.0, cable.seed);
    let tail_off = critique::unsupported_share(&mask, &smooth);
    // A harness curve that ends at the hand-over, short of the frame's border, explains
    // nothing past it; one that ends at the border left the photo there.
    let remainder = &curve[cut..];
    let at_border = near_photo_border(frame, *curve.last().expect("a curve"), BREAK_SPAN_D * d);
    let remainder_off = if polyline_length(remainder) >= BREAK_SPAN_D * d {
        critique::unsupported_share(&mask, remainder)
    } else if at_border {
        0.0
    } else {
        1.0
    };
    // A tail is a cable's loop or U-turn, not a hook: it runs on for `MIN_TAIL_D` past the
    // hand-over and bends no tighter than a cable does.
    if polyline_length(&smooth) < MIN_TAIL_D * d || tightest_turn(&smooth, BREAK_SPAN_D * d) > MAX_TAIL_TURN {
        return e;
    }
    // A loop: the tail goes round it and on along the remainder, which it covers.
    let covered = share_near(remainder, &smooth, d);
    let explains_more = remainder_off > SUPPORT_CHECK_SHARE && tail_off < remainder_off;
    let goes_round = covered >= COVERED_SHARE
        && tail_off <= SUPPORT_CHECK_SHARE
        && loop_rejoins_where_it_left(&smooth, remainder, d);
    if !(explains_more || goes_round) {
        return e;
    }
    // Step 5.
    let mut polyline: Vec<Point> = curve[..cut].to_vec();
    polyline.extend(smooth);
    let status = if e.status == Status::Ok
        && (!s.pipeline.verdict.supported_ok || (tail_off <= FREE_OK_OFF_MASK && t.junctions <= FREE_OK_JUNCTIONS))
    {
        Status::Ok
    } else {
        Status::Uncertain
    };
    let from = t.points[a];
    CableEstimate {
        status,
        polyline: to_arr(&polyline),
        junctions: Some(t.junctions),
        end: Some(t.end),
        free_tail_from: Some([from.x, from.y]),
        ..e
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::propagation::tangent::TrackEnd;

    fn frame(w: usize, h: usize) -> Frame {
        Frame { width: w, height: h, rgb: vec![0; w * h * 3], edge_dist: vec![0.0; w * h], valid: None, x_min: 0 }
    }

    fn tracked(points: Vec<Point>) -> Track {
        let n = points.len();
        Track {
            points,
            invented: vec![false; n],
            end: TrackEnd::Lost,
            misses: 0,
            junctions: 0,
            ways_not_taken: Vec::new(),
        }
    }

    /// Along x from (10, 100) to x = 100, then half a turn of radius 20 back along y = 140.
    fn u_turn() -> Vec<Point> {
        let mut p: Vec<Point> = (0..=45).map(|i| Point::new(10.0 + 2.0 * i as f64, 100.0)).collect();
        p.extend((1..=30).map(|k| {
            let a = -std::f64::consts::FRAC_PI_2 + k as f64 / 30.0 * std::f64::consts::PI;
            Point::new(100.0 + 20.0 * a.cos(), 120.0 + 20.0 * a.sin())
        }));
        p.extend((1..=30).map(|i| Point::new(100.0 - 2.0 * i as f64, 140.0)));
        p
    }

    #[test]
    fn a_u_turn_is_handed_over_where_the_curve_leaves_the_y_of_x_model() {
        let d = 4.0;
        // The harness curve: the straight run, then on straight past the turn (y(x) cannot turn back).
        let curve: Vec<Point> = (0..=70).map(|i| Point::new(10.0 + 2.0 * i as f64, 100.0)).collect();
        let index = SegmentIndex::new(&curve);
        let tail = tail_of(tracked(u_turn()), &curve, &index, d, &frame(300, 300)).expect("a tail");
        let from = tail.track.points[tail.hand_over];
        // Handed over on the straight run, before the turn heads across the axis (x = 120).
        assert!(from.x <= 120.0 && (from.y - 100.0).abs() <= d / 2.0, "hand-over at {from:?}");
        assert!(curve[tail.cut].dist(from) <= d / 2.0);
    }

    #[test]
    fn no_tail_without_a_break_off_the_other_cable_or_at_the_photo_border() {
        let d = 4.0;
        let straight: Vec<Point> = (0..=70).map(|i| Point::new(10.0 + 2.0 * i as f64, 100.0)).collect();
        let index = SegmentIndex::new(&straight);
        // The tracker agreed all along: nothing to hand over.
        assert!(tail_of(tracked(straight.clone()), &straight, &index, d, &frame(300, 300)).is_none());
        // A tracking that turned back off another cable's path, never on this curve's.
        let other: Vec<Point> = u_turn().iter().map(|p| Point::new(p.x, p.y + 30.0)).collect();
        assert!(tail_of(tracked(other), &straight, &index, d, &frame(300, 300)).is_none());
        // The turn comes within two diameters of the photo's border (x = 124): the cable left
        // the photo there, and what the tracker turned onto is another cable.
        assert!(tail_of(tracked(u_turn()), &straight, &index, d, &frame(125, 300)).is_none());
    }

    #[test]
    fn a_probe_without_a_break_tells_how_far_it_followed_the_curve() {
        // What `one_tracking_per_stretch` skips the later probes by.
        let d = 4.0;
        let curve: Vec<Point> = (0..=70).map(|i| Point::new(10.0 + 2.0 * i as f64, 100.0)).collect();
        let index = SegmentIndex::new(&curve);
        // Along the curve from x = 30 to 90, then drifting off it without turning back: the
        // last point within D/2 is (94, 102), at arc length 84.
        let mut drifting: Vec<Point> = (0..=30).map(|i| Point::new(30.0 + 2.0 * i as f64, 100.0)).collect();
        drifting.extend((1..=10).map(|i| Point::new(90.0 + 2.0 * i as f64, 100.0 + i as f64)));
        match probe(tracked(drifting.clone()), &curve, &index, d, &frame(300, 300), 20.0) {
            Probe::NoBreak(to) => assert!((to - 84.0).abs() < 1e-9, "followed to {to}"),
            _ => panic!("no break expected"),
        }
        // Past a crossing it vouches for nothing beyond its own start.
        let crossed = Track { junctions: 1, ..tracked(drifting) };
        assert!(matches!(probe(crossed, &curve, &index, d, &frame(300, 300), 20.0), Probe::NoBreak(to) if to == 20.0));
        // A U-turn is a tail; one off another cable's path broke but is rejected.
        assert!(matches!(probe(tracked(u_turn()), &curve, &index, d, &frame(300, 300), 0.0), Probe::Tail(_)));
        let other: Vec<Point> = u_turn().iter().map(|p| Point::new(p.x, p.y + 30.0)).collect();
        assert!(matches!(probe(tracked(other), &curve, &index, d, &frame(300, 300), 0.0), Probe::Rejected));
    }
}
