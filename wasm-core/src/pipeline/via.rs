//! `via_px` (contract): points the operator says the cable passes through, in the order it
//! passes them. Beyond the paper (ours, `through_via_points`): an estimate that already passes
//! within D/2 of every point is kept as it is; otherwise the cable is followed again piece by
//! piece between the points with the window propagation of Section 3.2, forward from each
//! point and backward from the next, and of the two the piece landing nearer its far point
//! is kept. Each piece is bent onto its two points, so the curve passes through every one.

use super::*;

/// The contract: "the estimate goes through each within D/2".
pub const VIA_TOLERANCE_D: f64 = 0.5;
/// A clicked point is looked up on the mask within this many diameters (a click beside a thin
/// cable still lands on it; our choice).
const VIA_SEARCH_D: f64 = 1.0;
/// A piece that lands this close to its far point was followed, not guessed: the cable can
/// stay `ok` (our choice; one diameter is the scoring tolerance).
const VIA_LANDED_D: f64 = 1.0;
/// After the last point the curve is bent back onto the propagated tail over this length.
const VIA_BLEND_D: f64 = 3.0;
/// A tail that runs this long on the corrected estimate has rejoined it; and where the estimate
/// passes near the last click, it is mended up to this far ahead of it (our choice).
const VIA_REJOIN_D: f64 = 4.0;
/// An estimate within this distance of the last click erred locally (our choice).
const VIA_LOCAL_D: f64 = 3.0;

fn pt(p: [f64; 2]) -> Point {
    Point::new(p[0], p[1])
}

/// Distance from `p` to the polyline `pl` (infinite for an empty one).
fn distance_to(pl: &[Point], p: Point) -> f64 {
    nearest_segment(pl, p).map_or(f64::INFINITY, |(_, d)| d)
}

/// Whether `polyline` passes within `VIA_TOLERANCE_D` of every point of `via`.
pub fn passes_through(polyline: &[[f64; 2]], via: &[[f64; 2]], px_per_d: f64) -> bool {
    let pl: Vec<Point> = polyline.iter().map(|&p| pt(p)).collect();
    via.iter().all(|&v| distance_to(&pl, pt(v)) <= VIA_TOLERANCE_D * px_per_d + 1e-9)
}

/// The window propagation from `from` (moved onto the mask when a segmented pixel is near)
/// towards `x_stop`, forward (`direction` +1) or backward (−1); points in increasing x. Going
/// forward, `before` (the curve so far) sets the first step's direction.
#[allow(clippy::too_many_arguments)]
fn follow(
    mask: &Mask,
    before: &[Point],
    from: Point,
    x_stop: f64,
    direction: f64,
    max_arc: f64,
    p: &Params,
    s: &EngineSettings,
) -> Vec<Point> {
    let start = locate_start(mask, from, VIA_SEARCH_D * s.px_per_d).unwrap_or(from);
    let cfg = PropagationConfig {
        depth: p.ws_depth,
        half_height: p.ws_half_height,
        mpc_max: p.mpc_max,
        direction,
        x_stop,
        x_stop_is_border: false,
        max_arc,
        max_turn_deg: max_turn_deg(&s.pipeline.propagation),
        cable_width: s.px_per_d,
        options: s.pipeline.propagation,
    };
    // The curve's last two diameters before the point, which the first step continues.
    let mut prior: Vec<Point> =
        before.iter().rev().take_while(|q| q.x < start.x && start.x - q.x <= 2.0 * s.px_per_d).copied().collect();
    prior.reverse();
    prior.push(start);
    let mut points = propagate_after(mask, &prior, &cfg).points;
    if direction < 0.0 {
        points.reverse();
    }
    points
}

/// y at `x` on the polyline `pts` (increasing x), held level beyond its ends.
fn interpolate(pts: &[Point], x: f64) -> Option<f64> {
    let (first, last) = (pts.first()?, pts.last()?);
    if x <= first.x {
        return Some(first.y);
    }
    if x >= last.x {
        return Some(last.y);
    }
    let i = pts.partition_point(|q| q.x <= x).clamp(1, pts.len() - 1);
    let (a, b) = (pts[i - 1], pts[i]);
    let t = if b.x > a.x { (x - a.x) / (b.x - a.x) } else { 0.0 };
    Some(a.y + (b.y - a.y) * t)
}

/// The curve through `points` sampled from `x0` to `x1` (the cross-validated polynomial, or the
/// points themselves when they are too few to fit), then shifted so that it starts at `y0` and
/// ends at `y1` (None leaves that end where the curve puts it); with no points at all, the
/// straight segment between the two ends.
fn bent_piece(
    points: &[Point],
    (x0, y0): (f64, Option<f64>),
    (x1, y1): (f64, Option<f64>),
    step: f64,
    seed: u64,
) -> Vec<Point> {
    let mut inside: Vec<Point> = points.iter().copied().filter(|q| q.x >= x0 - 1e-9 && q.x <= x1 + 1e-9).collect();
    inside.sort_by(|a, b| a.x.total_cmp(&b.x));
    let fit = fit_cross_validated(&inside, seed);
    let straight = |x: f64| {
        let (a, b) = (y0.or(y1)?, y1.or(y0)?);
        Some(a + (b - a) * ((x - x0) / (x1 - x0).max(1e-9)))
    };
    let base = |x: f64| fit.as_ref().map(|f| f.eval(x)).or_else(|| interpolate(&inside, x)).or_else(|| straight(x));
    let n = ((x1 - x0) / step).ceil().max(1.0) as usize;
    let (Some(f0), Some(f1)) = (base(x0), base(x1)) else { return vec![] };
    let (e0, e1) = (y0.map_or(0.0, |y| y - f0), y1.map_or(0.0, |y| y - f1));
    (0..=n)
        .map(|i| {
            let t = i as f64 / n as f64;
            let x = x0 + (x1 - x0) * t;
            Point::new(x, base(x).unwrap_or(f0) + e0 * (1.0 - t) + e1 * t)
        })
        .collect()
}

/// Where `tail` meets the estimate it corrects (`base`) and runs on it for `VIA_REJOIN_D`
/// diameters: from there the estimate stands (the click mended the curve before that point).
fn rejoin(tail: &[Point], base: &[Point], px_per_d: f64) -> Option<usize> {
    let near = |q: &Point| distance_to(base, *q) <= VIA_TOLERANCE_D * px_per_d;
    let from = tail.first()?.x + px_per_d;
    (0..tail.len()).find(|&j| {
        tail[j].x >= from
            && near(&tail[j])
            && tail[j..].iter().take_while(|q| q.x <= tail[j].x + VIA_REJOIN_D * px_per_d).all(near)
            && tail.last().is_some_and(|l| l.x >= tail[j].x + VIA_REJOIN_D * px_per_d)
    })
}

/// The curve on from the last click, with the skeleton it came from.
struct Tail {
    curve: Vec<Point>,
    skeleton: Vec<Point>,
    landed: bool,
}

/// Sum of squared turns between consecutive one-diameter steps of `curve` within `reach` px
/// (in x) of `around`: how sharply the curve bends there (the bending energy of mBEST).
fn bending_energy(curve: &[Point], around: Point, reach: f64) -> f64 {
    let near: Vec<Point> = curve.iter().copied().filter(|q| (q.x - around.x).abs() <= reach).collect();
    let step = reach / 4.0;
    let mut resampled: Vec<Point> = Vec::new();
    for q in near {
        if resampled.last().is_none_or(|r: &Point| r.dist(q) >= step) {
            resampled.push(q);
        }
    }
    resampled
        .windows(3)
        .map(|w| {
            let (a, b) = ((w[1].y - w[0].y).atan2(w[1].x - w[0].x), (w[2].y - w[1].y).atan2(w[2].x - w[1].x));
            crate::geometry::angle_diff(a, b).powi(2)
        })
        .sum()
}

/// The cable from `a` to `b`: followed forward from `a` (continuing `before`) and backward from
/// `b`, the one landing nearer its far point, with how far from it it landed.
fn best_piece(mask: &Mask, before: &[Point], a: Point, b: Point, p: &Params, s: &EngineSettings) -> (Vec<Point>, f64) {
    let forward = follow(mask, before, a, b.x, 1.0, f64::INFINITY, p, s);
    let backward = follow(mask, &[], b, a.x, -1.0, f64::INFINITY, p, s);
    let (miss_f, miss_b) = (distance_to(&forward, b), distance_to(&backward, a));
    if miss_f <= miss_b {
        (forward, miss_f)
    } else {
        (backward, miss_b)
    }
}

/// `estimate` made to pass through `cable.via`. Unchanged when it already does; otherwise
/// the pieces between the points replace it, `ok` when every piece landed on its point (the
/// harness pass may still demote it, `supported_ok`).
pub(super) fn through_via_points(
    estimate: CableEstimate,
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
) -> CableEstimate {
    let _stage = crate::profile::enter(crate::profile::Stage::SecondOpinions);
    if cable.via.is_empty() || passes_through(&estimate.polyline, &cable.via, s.px_per_d) {
        return estimate;
    }
    let params = estimate
        .chosen_iteration
        .map(|it| estimate.iterations[it].params)
        .or(s.initial)
        .unwrap_or_else(|| Params::initial(s.px_per_d));
    let mask = cache.mask(frame, cable.color, &params, s);
    let d = s.px_per_d;
    let step = 0.5 * d;
    let start = pt(cable.start);
    let anchors: Vec<Point> = std::iter::once(start).chain(cable.via.iter().map(|&v| pt(v))).collect();
    let mut curve: Vec<Point> = Vec::new();
    let mut skeleton: Vec<Point> = Vec::new();
    let mut landed = true;
    for (i, w) in anchors.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let (piece, miss) = best_piece(&mask, &curve, a, b, &params, s);
        landed &= miss <= VIA_LANDED_D * d;
        // The first piece starts where the fit puts it, as the estimate does, unless the start
        // is anchored (`anchor_start`); every via point is passed exactly.
        let y0 = (i > 0 || s.pipeline.output_curve.anchor_start).then_some(a.y);
        let bent = bent_piece(&piece, (a.x, y0), (b.x, Some(b.y)), step, cable.seed);
        if !curve.is_empty() {
            curve.pop(); // the shared point
        }
        curve.extend(bent);
        skeleton.extend(piece);
    }
    let last = *anchors.last().expect("start and via points");
    let travelled = polyline_length(&curve);
    let left = cable.length_px.map_or(f64::INFINITY, |l| l - travelled);
    let base: Vec<Point> = estimate.polyline.iter().map(|&p| pt(p)).collect();
    // Beyond the last click, two readings: the estimate erred only locally (it passes near the
    // click), so it is mended up to a point ahead and stands beyond; or the cable is followed on
    // from the click until it rejoins the estimate. Of the two, the one that bends least
    // through the click (mBEST's minimum bending energy) goes on.
    let mended = (distance_to(&base, last) <= VIA_LOCAL_D * d)
        .then(|| base.iter().copied().find(|q| q.x >= last.x + VIA_REJOIN_D * d))
        .flatten()
        .map(|q| {
            let (piece, miss) = best_piece(&mask, &curve, last, q, &params, s);
            let mut ext = bent_piece(&piece, (last.x, Some(last.y)), (q.x, Some(q.y)), step, cable.seed);
            ext.extend(base.iter().copied().filter(|r| r.x > q.x));
            Tail { curve: ext, skeleton: piece, landed: miss <= VIA_LANDED_D * d }
        });
    let followed = (left > step).then(|| {
        let tail = follow(&mask, &curve, last, (frame.width - 1) as f64, 1.0, left, &params, s);
        // Where the tail meets the estimate and runs on it, the estimate stands beyond.
        let (own, rest): (&[Point], Vec<Point>) = match rejoin(&tail, &base, d) {
            Some(j) => (&tail[..=j], base.iter().copied().filter(|r| r.x > tail[j].x).collect()),
            None => (&tail[..], vec![]),
        };
        let mut ext = vec![];
        if own.len() >= 2 {
            let x1 = own.iter().map(|q| q.x).fold(last.x, f64::max);
            ext = bent_piece(own, (last.x, None), (x1, None), step, cable.seed);
            // Onto the via point, then smoothly back onto the tail's own curve.
            if let Some(first) = ext.first().copied() {
                let offset = last.y - first.y;
                let x_blend = last.x + VIA_BLEND_D * d;
                for q in ext.iter_mut().filter(|q| q.x < x_blend) {
                    let t = ((q.x - last.x) / (x_blend - last.x)).clamp(0.0, 1.0);
                    q.y += offset * (1.0 - t * t * (3.0 - 2.0 * t));
                }
            }
            ext.extend(rest);
        }
        Tail { curve: ext, skeleton: tail, landed: true }
    });
    let bending = |t: &Tail| {
        let mut joined = curve.clone();
        joined.pop();
        joined.extend(t.curve.iter().copied());
        bending_energy(&joined, last, VIA_REJOIN_D * d)
    };
    let tail = match (mended, followed) {
        (Some(m), Some(f)) if f.curve.len() >= 2 => Some(if bending(&f) < bending(&m) { f } else { m }),
        (m, f) => m.or(f),
    };
    if let Some(t) = tail.filter(|t| t.curve.len() >= 2) {
        curve.pop();
        curve.extend(t.curve);
        skeleton.extend(t.skeleton);
        landed &= t.landed;
    }
    if let Some(limit) = cable.length_px {
        cut_at_length(&mut curve, limit);
    }
    CableEstimate {
        status: if curve.len() < 2 {
            Status::Failed
        } else if landed {
            Status::Ok
        } else {
            Status::Uncertain
        },
        polyline: to_arr(&curve),
        skeleton: to_arr(&skeleton),
        // Piecewise: no single polynomial describes the curve.
        model: None,
        // The operator's points, not a propagation, decide the curve.
        agreement: None,
        junctions: None,
        end: None,
        ..estimate
    }
}
