//! Free cables (issue 16; the contract's "Free cables"): each cable followed from its own
//! start by propagation along its tangent (`propagation::tangent`), its curve smoothed as
//! x(s), y(s) (`fitting::parametric`), with the self-critique of Section 3.4 where Table 3's
//! conditions carry over to a cable with no connector:
//! - P2 (segmentation too restrictive: no mask at the start, or more than mp_max invented
//!   windows) and P3 (an occlusion: the cable lost before the spec's `length_mm`, few
//!   misses) are Table 3's; without `length_mm` a cable lost in the open has reached its
//!   visible end, which is success.
//! - P1 (too permissive) keeps Table 3's rule, with the line likelihood measured across the
//!   curve's own normal instead of along image columns (`line_likelihood_across`).
//!
//! Actions are Table 3's, in its order; the returned iteration is the first the critique
//! accepts, else the one whose curve found the most cable (`best_iteration`).

use super::*;
use crate::fitting::parametric::smooth_by_arc_length;
use crate::propagation::tangent::{start_direction, track, TangentConfig, Track, TrackEnd};

/// A free cable to estimate, in the working frame.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeCableRequest {
    pub id: String,
    pub color: [u8; 3],
    /// One end of the cable (`start_px`).
    pub start: [f64; 2],
    /// `start_dir`, a unit vector; None: the engine finds it.
    #[serde(default)]
    pub start_dir: Option<[f64; 2]>,
    /// `start_on_border`: the start is where the cable enters the photo.
    #[serde(default)]
    pub start_on_border: bool,
    /// `length_mm` in working px.
    #[serde(default)]
    pub length_px: Option<f64>,
    /// Seed for the cross-validation's folds.
    #[serde(default)]
    pub seed: u64,
}

/// How far from `start` the segmented pixel taken as the start may lie: the click is on the
/// cable's end, within a diameter (Section 3.2's correction of misalignments).
pub const FREE_START_RADIUS_D: f64 = 1.0;
/// A free cable's windows lie this share of the paper's window depth ahead (one diameter
/// instead of two): loose cables loop as tightly as two diameters, where a step of two turns
/// by over 60° (our measurement on the development free scenes).
pub const FREE_DEPTH_SHARE: f64 = 1.0;
/// A free cable's initial mpc_max (the paper's is 5): a loose cable's tip is its end, and
/// five windows of two diameters reach the next cable or piece of clutter past it, while the
/// gap where another cable lies over it takes one or two (development free scenes 100–119:
/// 234 of 384 cables right with 5, 245 with 3, 248 with 2, 250 with 1; the critique's A3.2
/// still raises it).
pub const FREE_MPC_MAX: u32 = 2;
/// The verdict for free cables (`supported_ok`; ours): `ok` only for a curve at most this
/// share off its own mask that chose its way at no more than `FREE_OK_JUNCTIONS` crossings or
/// branches. On the development free scenes 100–119 the critique's acceptance alone was
/// right 67.9 % of the time (352 cables ok); with these limits 89.5 % (124 of 384 ok).
pub const FREE_OK_OFF_MASK: f64 = 0.05;
pub const FREE_OK_JUNCTIONS: u32 = 1;
/// Weight of an invented point in the curve's fit (it is a guess across a gap).
pub const INVENTED_WEIGHT: f64 = 0.3;
/// Longest tracking without `length_mm`, in photo perimeters (a loop of one colour must end).
pub const MAX_TRACK_PERIMETERS: f64 = 3.0;

/// Section 3.4's line likelihood, made parametric: the segmented pixels within D/2 of the
/// curve across its own normal over those within D, sampled every pixel along it.
pub fn line_likelihood_across(mask: &Mask, curve: &[Point], d: f64) -> f64 {
    let _stage = crate::profile::enter(crate::profile::Stage::Critique);
    let (mut inner, mut outer) = (0usize, 0usize);
    for w in curve.windows(2) {
        let l = w[0].dist(w[1]);
        if l < 1e-9 {
            continue;
        }
        let n = Point::new(-(w[1].y - w[0].y) / l, (w[1].x - w[0].x) / l);
        for k in 0..l.ceil() as usize {
            let t = k as f64 / l.ceil();
            let c = Point::new(w[0].x + t * (w[1].x - w[0].x), w[0].y + t * (w[1].y - w[0].y));
            let steps = d.ceil() as i64;
            for o in -steps..=steps {
                if mask.get((c.x + o as f64 * n.x).round() as i64, (c.y + o as f64 * n.y).round() as i64) {
                    outer += 1;
                    if (o as f64).abs() <= d / 2.0 {
                        inner += 1;
                    }
                }
            }
        }
    }
    if outer == 0 {
        0.0
    } else {
        inner as f64 / outer as f64
    }
}

/// The distinct segmented pixels within D/2 of the curve (Table 3's cp).
fn captured(mask: &Mask, curve: &[Point], d: f64) -> usize {
    let mut seen = std::collections::HashSet::new();
    let r = (d / 2.0).ceil() as i64;
    for p in curve {
        let (cx, cy) = (p.x.round() as i64, p.y.round() as i64);
        for y in cy - r..=cy + r {
            for x in cx - r..=cx + r {
                if mask.get(x, y) && ((x - cx).pow(2) + (y - cy).pow(2)) as f64 <= (d / 2.0).powi(2) {
                    seen.insert((x, y));
                }
            }
        }
    }
    seen.len()
}

/// One iteration: the mask for `params`, the start and its direction, the tracking.
fn follow(
    frame: &Frame,
    cable: &FreeCableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    params: &Params,
) -> (Rc<Mask>, Option<Track>) {
    let mask = cache.mask(frame, cable.color, params, s);
    let d = s.px_per_d;
    let given = Point::new(cable.start[0], cable.start[1]);
    let Some(start) = locate_start(&mask, given, FREE_START_RADIUS_D * d) else { return (mask, None) };
    // Inwards from the nearest side, for a start on the border.
    let inward = cable.start_on_border.then(|| {
        let (w, h) = ((frame.width - 1) as f64, (frame.height - 1) as f64);
        let sides = [
            (given.x, Point::new(1.0, 0.0)),
            (w - given.x, Point::new(-1.0, 0.0)),
            (given.y, Point::new(0.0, 1.0)),
            (h - given.y, Point::new(0.0, -1.0)),
        ];
        sides.iter().min_by(|a, b| a.0.total_cmp(&b.0)).expect("four sides").1
    });
    let dir = match cable.start_dir {
        Some([x, y]) => Some(Point::new(x, y)),
        None => start_direction(&mask, start, d, inward),
    };
    let Some(dir) = dir else { return (mask, None) };
    let perimeter = 2.0 * (frame.width + frame.height) as f64;
    let cfg = TangentConfig {
        d,
        depth: params.ws_depth * FREE_DEPTH_SHARE,
        half_height: params.ws_half_height,
        mpc_max: params.mpc_max,
        max_len: cable.length_px.unwrap_or(MAX_TRACK_PERIMETERS * perimeter),
    };
    // The clicked start stays the curve's first point when the mask's pixel is close to it.
    let mut t = track(&mask, start, dir, &cfg);
    if let Some(first) = t.points.first_mut() {
        if first.dist(given) <= FREE_START_RADIUS_D * d {
            *first = given;
        }
    }
    (mask, Some(t))
}

/// How far past a lost curve's last point another colour's pixels mean it may run on under
/// that cable (diameters; a window's depth).
pub const ENDS_AT_OTHER_D: f64 = 2.0;

/// Whether another colour of the spec lies across the way on from the curve's last point,
/// within `ENDS_AT_OTHER_D` ahead and D/2 either side: the curve may have been lost where
/// the cable passes under another, not at its tip, so it cannot be vouched for.
fn ends_at_another_colour(
    frame: &Frame,
    cable: &FreeCableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    params: &Params,
    skeleton: &[Point],
) -> bool {
    let [.., a, b] = skeleton else { return false };
    let l = a.dist(*b).max(1e-9);
    let (u, n) = (Point::new((b.x - a.x) / l, (b.y - a.y) / l), Point::new(-(b.y - a.y) / l, (b.x - a.x) / l));
    let d = s.px_per_d;
    let mut colours: Vec<[u8; 3]> = s.all_colors.iter().copied().filter(|&c| c != cable.color).collect();
    colours.sort_unstable();
    colours.dedup();
    colours.into_iter().any(|c| {
        let m = cache.mask(frame, c, params, s);
        (1..=(2.0 * ENDS_AT_OTHER_D) as usize).any(|k| {
            let r = k as f64 * d / 2.0;
            [-0.5, 0.0, 0.5].iter().any(|&o| {
                let q = Point::new(b.x + r * u.x + o * d * n.x, b.y + r * u.y + o * d * n.y);
                m.get(q.x.round() as i64, q.y.round() as i64)
            })
        })
    })
}

/// One critique iteration's outcome.
struct FreeAttempt {
    curve: Vec<Point>,
    /// The tracked points.
    skeleton: Vec<Point>,
    /// Arc length found on the mask (not invented), px.
    found: f64,
    /// The share of the curve off its own mask.
    off_mask: f64,
    junctions: u32,
    end: Option<TrackEnd>,
}

/// Estimates one free cable with the self-critique (Section 3.4) as the module comment says.
pub fn estimate_free_cable(
    frame: &Frame,
    cable: &FreeCableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
) -> CableEstimate {
    let d = s.px_per_d;
    let n_same = cables_of_color(cable.color, &s.all_colors);
    let mut params = s.initial.unwrap_or(Params { mpc_max: FREE_MPC_MAX, ..Params::initial(d) });
    let mut critic = Critic::default();
    let mut iterations: Vec<IterationRecord> = Vec::new();
    let mut results: Vec<FreeAttempt> = Vec::new();
    let max_iterations = if s.critique { critique::MAX_ITERATIONS } else { 1 };
    let mut chosen = None;
    for k in 0..max_iterations {
        let (mask, tracked) = follow(frame, cable, s, cache, &params);
        let (curve, skeleton, found, obs) = match &tracked {
            Some(t) => {
                let weights: Vec<f64> = t.invented.iter().map(|&m| if m { INVENTED_WEIGHT } else { 1.0 }).collect();
                let (curve, _) = smooth_by_arc_length(&t.points, &weights, d, d / 2.0, cable.seed);
                let real: f64 = t
                    .points
                    .windows(2)
                    .zip(t.invented.windows(2))
                    .filter(|(_, m)| !m[1])
                    .map(|(w, _)| w[0].dist(w[1]))
                    .sum();
                let reached_length = cable.length_px.is_some_and(|l| polyline_length(&t.points) >= 0.95 * l);
                // Success: it reached the border or `length_mm`, or with no length given,
                // ended at its visible end (all it can know).
                let success = match t.end {
                    TrackEnd::Border | TrackEnd::Length => true,
                    TrackEnd::Lost => cable.length_px.is_none() || reached_length,
                    TrackEnd::Retraced => false,
                };
                let obs = Observation {
                    algorithm: Algorithm::Fwp,
                    success,
                    captured: captured(&mask, &curve, d),
                    segmented: mask.count(),
                    n_same_color: n_same,
                    line_likelihood: line_likelihood_across(&mask, &curve, d),
                    init_ok: true,
                    mp: t.misses,
                };
                (curve, t.points.clone(), real, obs)
            }
            None => {
                let obs = Observation {
                    algorithm: Algorithm::Fwp,
                    success: false,
                    captured: 0,
                    segmented: mask.count(),
                    n_same_color: n_same,
                    line_likelihood: 0.0,
                    init_ok: false,
                    mp: 0,
                };
                (Vec::new(), Vec::new(), 0.0, obs)
            }
        };
        let problem = critique::detect(&obs, &params);
        let last = k + 1 == max_iterations;
        let action =
            (s.critique && problem.is_some() && !last).then(|| critic.next_action(problem.expect("a problem")));
        iterations.push(IterationRecord {
            params,
            success: obs.success,
            init_ok: obs.init_ok,
            mp: obs.mp,
            mpc: tracked.as_ref().map_or(0, |t| t.invented.iter().rev().take_while(|&&m| m).count() as u32),
            captured: obs.captured,
            segmented: obs.segmented,
            line_likelihood: obs.line_likelihood,
            start_error: None,
            problem,
            action,
            reverted: false,
            debug: s.debug.then(|| IterationDebug {
                mask_runs: run_length(&mask),
                windows: Vec::new(),
                skeleton: tracked.as_ref().map(|t| to_arr(&t.points)).unwrap_or_default(),
                lines: Vec::new(),
            }),
        });
        let off_mask = if curve.is_empty() { 1.0 } else { critique::unsupported_share(&mask, &curve) };
        let junctions = tracked.as_ref().map_or(0, |t| t.junctions);
        let end = tracked.as_ref().map(|t| t.end);
        results.push(FreeAttempt { curve, skeleton, found, off_mask, junctions, end });
        if problem.is_none() && !results[k].curve.is_empty() {
            chosen = Some(k);
            break;
        }
        match action {
            Some(a) => params = critique::apply(a, &params, d),
            None => break,
        }
    }
    // `best_iteration`: none accepted, the one whose curve found the most cable.
    let accepted = chosen.is_some();
    let chosen = chosen.or_else(|| {
        results
            .iter()
            .enumerate()
            .filter(|(_, r)| !r.curve.is_empty())
            .max_by(|a, b| a.1.found.total_cmp(&b.1.found))
            .map(|(k, _)| k)
    });
    let problems: Vec<Problem> = iterations.iter().filter_map(|i| i.problem).collect();
    let (polyline, skeleton, status, off_mask, junctions, end) = match chosen {
        Some(k) => {
            let r = &results[k];
            // `supported_ok` for free cables: a curve off its own mask, or one that chose its
            // way at more than one crossing or branch, is not ok.
            let supported = !s.pipeline.verdict.supported_ok
                || (r.off_mask <= FREE_OK_OFF_MASK
                    && r.junctions <= FREE_OK_JUNCTIONS
                    && !(r.end == Some(TrackEnd::Lost)
                        && ends_at_another_colour(frame, cable, s, cache, &iterations[k].params, &r.skeleton)));
            let status = if accepted && supported { Status::Ok } else { Status::Uncertain };
            (to_arr(&r.curve), to_arr(&r.skeleton), status, Some(r.off_mask), Some(r.junctions), r.end)
        }
        None => (Vec::new(), Vec::new(), Status::Failed, None, None, None),
    };
    CableEstimate {
        id: cable.id.clone(),
        status,
        polyline,
        skeleton,
        model: None,
        iterations,
        chosen_iteration: chosen,
        problems,
        algorithm: Algorithm::Fwp,
        unsupported_share: off_mask.map(|v| (v * 1000.0).round() / 1000.0),
        agreement: None,
        junctions,
        end,
        free_tail_from: None,
    }
}

/// A free cable's tail running on another cable's curve for this long (diameters, within
/// D/2) has run onto that cable (`trim_shared_tails`).
pub const SHARED_TAIL_D: f64 = 5.0;

/// The harness-level pass for free cables (ours): two cables cannot lie on one path except
/// where they cross. A cable whose curve, from some point to its end, runs on another
/// cable's curve for `SHARED_TAIL_D` or more, where the other's curve does not end, has run
/// onto the other cable past its own end (its end hidden under it, or a crossing taken the
/// wrong way): its curve is cut where the shared stretch begins. Returns the cables cut.
pub fn trim_shared_tails(estimates: &mut [CableEstimate], d: f64) -> Vec<String> {
    let curves: Vec<Vec<Point>> =
        estimates.iter().map(|e| e.polyline.iter().map(|p| Point::new(p[0], p[1])).collect()).collect();
    let tolerance = SHARED_TOLERANCE_D * d;
    // For each cable, the first point of its tail that lies on another curve to the end.
    let tail_on = |a: &[Point], b: &[Point]| -> Option<usize> {
        if a.len() < 2 || b.len() < 2 {
            return None;
        }
        let index = SegmentIndex::new(b);
        let mut start = a.len();
        while start > 0 && index.within(a[start - 1], tolerance) {
            start -= 1;
        }
        (start < a.len() && polyline_length(&a[start..]) >= SHARED_TAIL_D * d).then_some(start)
    };
    let mut cut: Vec<Option<usize>> = vec![None; estimates.len()];
    for i in 0..curves.len() {
        for j in 0..curves.len() {
            if i == j {
                continue;
            }
            let Some(k) = tail_on(&curves[i], &curves[j]) else { continue };
            // Both tails on each other: the one that ran back along the other to its start is
            // cut (both, when both did: each took the other's branch where they meet); cables
            // that meet end to end are left as they are.
            let back_to_start = curves[i].last().zip(curves[j].first()).is_some_and(|(e, s)| e.dist(*s) <= 2.0 * d);
            if tail_on(&curves[j], &curves[i]).is_some() && !back_to_start {
                continue;
            }
            cut[i] = Some(cut[i].map_or(k, |c| c.min(k)));
        }
    }
    let mut changed = Vec::new();
    for (e, c) in estimates.iter_mut().zip(cut) {
        // Keep the point where the tail meets the other cable: the end lies under it.
        if let Some(k) = c.filter(|&k| k >= 1) {
            e.polyline.truncate(k + 1);
            changed.push(e.id.clone());
        }
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn estimate(id: &str, pts: &[(f64, f64)]) -> CableEstimate {
        CableEstimate {
            id: id.into(),
            status: Status::Ok,
            polyline: pts.iter().map(|&(x, y)| [x, y]).collect(),
            skeleton: Vec::new(),
            model: None,
            iterations: Vec::new(),
            chosen_iteration: Some(0),
            problems: Vec::new(),
            algorithm: Algorithm::Fwp,
            unsupported_share: None,
            agreement: None,
            junctions: None,
            end: None,
            free_tail_from: None,
        }
    }

    fn line(from: (f64, f64), to: (f64, f64), n: usize) -> Vec<(f64, f64)> {
        (0..=n)
            .map(|k| k as f64 / n as f64)
            .map(|t| (from.0 + t * (to.0 - from.0), from.1 + t * (to.1 - from.1)))
            .collect()
    }

    #[test]
    fn a_tail_run_onto_another_cable_is_cut_where_it_meets_it() {
        let d = 4.0;
        // Cable b runs along y = 50; cable a comes down x = 40 to b and then, past its own end
        // (hidden under b), runs along b to the right for 15 D.
        let b = line((0.0, 50.0), (200.0, 50.0), 100);
        let mut a = line((40.0, 0.0), (40.0, 50.0), 25);
        a.extend(line((40.0, 50.0), (100.0, 50.0), 30).into_iter().skip(1));
        let mut all = vec![estimate("a", &a), estimate("b", &b)];
        assert_eq!(trim_shared_tails(&mut all, d), vec!["a".to_string()]);
        let end = all[0].polyline.last().unwrap();
        assert!((end[0] - 40.0).abs() < 1e-9 && (end[1] - 50.0).abs() <= d / 2.0, "cut at {end:?}");
        assert_eq!(all[1].polyline.len(), b.len(), "the other cable keeps its curve");
    }

    #[test]
    fn crossing_cables_and_a_short_touch_are_left_alone() {
        let d = 4.0;
        let mut all = vec![
            estimate("a", &line((0.0, 0.0), (100.0, 100.0), 50)),
            estimate("b", &line((0.0, 100.0), (100.0, 0.0), 50)),
            // Ends on b, but only the last 2 D lie on it.
            estimate("c", &line((50.0, 120.0), (50.0, 58.0), 30)),
        ];
        assert!(trim_shared_tails(&mut all, d).is_empty());
    }
}
