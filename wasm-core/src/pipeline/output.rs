//! The returned curve: the fitted polynomial from the start to the skeleton's end, or the
//! local regression where the polynomial misses the skeleton (`local_fit`),
//! bent onto the known start (`anchor_start`).

use super::*;

/// The fitted curve from the start's x to the skeleton's end, cut at the analysed arc length.
pub(super) fn output_polyline(
    a: &Attempt,
    cable: &CableRequest,
    px_per_d: f64,
    options: &OutputCurveOptions,
) -> Vec<Point> {
    let _stage = crate::profile::enter(crate::profile::Stage::OutputCurve);
    let local_fit = options.local_fit != LocalFit::Off;
    let half_width = LOCAL_FIT_HALF_WIDTH_D * px_per_d;
    let (Some(fit), Some(last)) = (&a.fit, a.skeleton.iter().map(|p| p.x).reduce(f64::max)) else {
        return vec![];
    };
    // Half a diameter between points keeps the contract's "at most one diameter" after mapping.
    let step = px_per_d * 0.5;
    let x1 = last.max(a.x_from);
    let spans: Vec<f64> = if options.local_fit == LocalFit::SpanByCrossValidation {
        LOCAL_FIT_SPANS_D.iter().map(|d| d * px_per_d).collect()
    } else {
        vec![half_width]
    };
    let span = (local_fit && fitting::max_residual(fit, &a.skeleton) > LOCAL_FIT_TRIGGER * px_per_d)
        .then(|| fitting::local_fit_span(&a.skeleton, fit.order, cable.seed, &spans))
        .flatten();
    let mut pts = if let Some(half_width) = span {
        let n = ((x1 - a.x_from) / step).ceil().max(1.0) as usize;
        (0..=n)
            .map(|i| {
                let x = a.x_from + (x1 - a.x_from) * i as f64 / n as f64;
                let y = fitting::local_eval(&a.skeleton, x, half_width)
                    .or_else(|| fitting::local_eval(&a.skeleton, x, LOCAL_FIT_HALF_WIDTH_D * px_per_d))
                    .unwrap_or_else(|| fit.eval(x));
                Point::new(x, y)
            })
            .collect()
    } else {
        fit.sample(a.x_from, x1, step)
    };
    if options.anchor_start {
        anchor_at_start(&mut pts, a, cable, px_per_d);
    }
    if let Some(limit) = cable.length_px {
        cut_at_length(&mut pts, limit);
    }
    pts
}

/// Drops the points of `pts` beyond arc length `limit` (`length_mm`).
pub(super) fn cut_at_length(pts: &mut Vec<Point>, limit: f64) {
    let mut acc = 0.0;
    if let Some(cut) = (1..pts.len()).find(|&i| {
        acc += pts[i].dist(pts[i - 1]);
        acc > limit
    }) {
        pts.truncate(cut);
    }
}

/// `anchor_start`: the curve is only extrapolated between the start and the
/// first skeleton point (an occluded start, or BWP lines that end before the connector); the
/// start point is known, so that stretch is bent smoothly onto it. Offsets beyond
/// `ANCHOR_MAX_D` diameters are left alone: the line is then more likely another cable.
pub(super) fn anchor_at_start(pts: &mut [Point], a: &Attempt, cable: &CableRequest, px_per_d: f64) {
    const ANCHOR_MAX_D: f64 = 4.0;
    const ANCHOR_BLEND_D: f64 = 3.0;
    let Some(first) = pts.first().copied() else { return };
    let offset = cable.start[1] - first.y;
    if offset.abs() > ANCHOR_MAX_D * px_per_d {
        return;
    }
    let first_skeleton = a.skeleton.iter().map(|p| p.x).fold(f64::INFINITY, f64::min).max(first.x);
    let x_end = first_skeleton + ANCHOR_BLEND_D * px_per_d;
    for p in pts.iter_mut().filter(|p| p.x < x_end) {
        let t = ((p.x - first.x) / (x_end - first.x)).clamp(0.0, 1.0);
        p.y += offset * (1.0 - t * t * (3.0 - 2.0 * t));
    }
}
