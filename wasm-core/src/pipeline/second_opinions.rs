//! The second opinions applied around the critique loop, each a refinement beyond the
//! paper: the bridge from the start, the extension to the border, the forward check and
//! the fallback, and the support check.

use super::*;

/// `bridge_start`: a BWP line that begins well after the start leaves the
/// stretch to the connector to the polynomial's extrapolation, which can land on another
/// slot. The start is known, so FWP (Section 3.2) is run from it; when its skeleton meets
/// the line within `BRIDGE_REACH_D` of the line's beginning, the two are spliced there and
/// refitted. Otherwise the line is left as it was.
pub(super) fn bridge_from_start(
    mask: &Mask,
    start: Point,
    line: &[Point],
    backward: &PropagationConfig,
    px_per_d: f64,
    seed: u64,
) -> Option<(Vec<Point>, Polynomial)> {
    let _stage = crate::profile::enter(crate::profile::Stage::SecondOpinions);
    let first = *line.first()?;
    let from = locate_start(mask, start, BRIDGE_START_D * px_per_d)?;
    let x_stop = first.x.max(start.x) + BRIDGE_REACH_D * px_per_d;
    let cfg = PropagationConfig { direction: 1.0, x_stop, x_stop_is_border: false, ..backward.clone() };
    let bridge = propagate(mask, from, &cfg);
    let head: Vec<Point> = line.iter().copied().take_while(|q| q.x <= x_stop).collect();
    let meet = BRIDGE_MEET_D * px_per_d;
    let (k, j) = bridge
        .points
        .iter()
        .enumerate()
        .find_map(|(k, &p)| nearest_segment(&head, p).and_then(|(j, d)| (d <= meet).then_some((k, j))))?;
    let joint = bridge.points[k];
    let mut spliced: Vec<Point> = bridge.points[..=k].to_vec();
    spliced.extend(line[j..].iter().copied().filter(|q| q.x > joint.x));
    let fit = fit_cross_validated(&spliced, seed)?;
    Some((spliced, fit))
}

/// Index of the segment of `pl` closest to `p` and the distance to it.
pub(super) fn nearest_segment(pl: &[Point], p: Point) -> Option<(usize, f64)> {
    if pl.len() == 1 {
        return Some((0, pl[0].dist(p)));
    }
    pl.windows(2).enumerate().map(|(i, w)| (i, segment_dist2(p, w[0], w[1]).sqrt())).min_by(|a, b| a.1.total_cmp(&b.1))
}

/// `extend_to_border`: a BWP line starts at its farthest seed, so a cable hidden
/// over its last stretch before the image border ends early. From the line's far end the
/// propagation continues forward (inventing through the occlusion, Section 3.2); only when
/// it reaches the image border is the extension kept, and the curve refitted. Only for
/// axis-aligned frames, whose x end is the photo's border.
pub(super) fn extend_to_border(
    mask: &Mask,
    points: Vec<Point>,
    fit: Polynomial,
    x_max: f64,
    backward: &PropagationConfig,
    seed: u64,
) -> (Vec<Point>, Polynomial) {
    let _stage = crate::profile::enter(crate::profile::Stage::SecondOpinions);
    let Some(&far_end) = points.last() else { return (points, fit) };
    if x_max - far_end.x < 1.0 {
        return (points, fit);
    }
    let cfg = PropagationConfig { direction: 1.0, x_stop: x_max, x_stop_is_border: true, ..backward.clone() };
    let ext = propagate(mask, far_end, &cfg);
    let reached = ext.stop == Some(crate::propagation::forward::StopReason::ImageEnd)
        && ext.points.last().is_some_and(|p| x_max - p.x < 1.0);
    if !reached || ext.points.len() < 2 {
        return (points, fit);
    }
    let mut extended = points;
    extended.extend_from_slice(&ext.points[1..]);
    match fit_cross_validated(&extended, seed) {
        Some(refit) => (extended, refit),
        None => (extended, fit),
    }
}

/// `forward_check`: BWP's chosen line against FWP (Section 3.2) run from the
/// known start on the same mask. A line that captures fewer of the mask's pixels than the
/// propagation from the start, which must succeed on its own terms, has left the cable
/// somewhere (a neighbour's head, a swap at a crossing).
pub(super) fn forward_check_prefers(forward: &Attempt, backward: &Attempt) -> bool {
    forward.success
        && forward.fit.is_some()
        && forward.captured as f64 > (1.0 + FORWARD_CHECK_MARGIN) * backward.captured as f64
}

/// `support_check`: the unsupported share of an estimate's curve on the mask of
/// its returned iteration (None when it has no curve).
pub(super) fn unsupported(
    e: &CableEstimate,
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
) -> Option<f64> {
    let _stage = crate::profile::enter(crate::profile::Stage::SecondOpinions);
    let it = e.chosen_iteration?;
    if e.status == Status::Failed || e.polyline.len() < 2 {
        return None;
    }
    let mask = cache.mask(frame, cable.color, &e.iterations[it].params, s);
    let curve: Vec<Point> = e.polyline.iter().map(|p| Point::new(p[0], p[1])).collect();
    Some(critique::unsupported_share(&mask, &curve))
}
