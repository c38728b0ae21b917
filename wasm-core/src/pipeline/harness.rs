//! The harness-level pass, once per photo after every cable is estimated: cables of one
//! colour whose curves run on one another. With `distinct_lines` (BWP) the one
//! that took the other's line is estimated again with that curve to avoid; then every pair
//! still sharing a stretch is flagged (`CableResult.shares_curve_with` in the contract).

use super::*;
use std::cmp::Ordering;

/// Two curves of one colour running together this long (diameters, within D/2) flag each
/// other: two cables cannot lie on one path. Enhanced BWP-C on the synthetic scenes 0–79 and
/// 240–279 flags 17 pairs, none of two correct cables (correct pairs of one colour there
/// share under 3 D).
pub const SHARED_STRETCH_D: f64 = 5.0;

/// One cable as the pass sees it: its request and its estimate (None when it failed outright).
pub struct HarnessCable {
    pub request: CableRequest,
    pub estimate: Option<CableEstimate>,
}

/// A stretch one cable's curve shares with another's (`shares_curve_with`).
#[derive(Debug, Clone, Serialize)]
pub struct SharedStretch {
    pub id: String,
    /// Diameters, to one decimal.
    pub length_d: f64,
}

/// What the pass did: the cables estimated again (their estimates replaced in place when the
/// new one no longer follows the other's curve), and each cable's shared stretches.
#[derive(Debug, Default, Serialize)]
pub struct HarnessPass {
    pub estimated_again: Vec<String>,
    /// Cables the critique accepted that the verdict (`supported_ok`) reports uncertain.
    pub demoted: Vec<String>,
    pub shared: Vec<(String, Vec<SharedStretch>)>,
    /// Each estimated cable's `confidence` and the evidence it was computed from.
    pub confidence: Vec<(String, f64, Evidence)>,
}

fn points(e: &CableEstimate) -> Vec<Point> {
    e.polyline.iter().map(|p| Point::new(p[0], p[1])).collect()
}

/// BWP's start error of an estimate's returned iteration, working px. An FWP answer
/// (`forward_fallback`) has none and counts as infinite, so of a pair it is the one estimated
/// again; counting it as 0 (it begins at the start) measured 2 cables worse on scenes 80–99.
fn start_error(e: &CableEstimate) -> f64 {
    e.iterations.get(e.chosen_iteration.unwrap_or(0)).and_then(|r| r.start_error).unwrap_or(f64::INFINITY)
}

/// Every pair of estimated (not failed) cables of one colour, in request order; the caller
/// reads the estimates as each pair comes up, so a pair sees what earlier pairs replaced.
fn same_colour_pair(cables: &[HarnessCable], i: usize, j: usize) -> bool {
    let ok = |c: &HarnessCable| c.estimate.as_ref().is_some_and(|e| e.status != Status::Failed);
    ok(&cables[i]) && ok(&cables[j]) && same_color(cables[i].request.color, cables[j].request.color)
}

/// Runs the pass over `cables` (in request order). `margin`: how much farther from its start
/// (working px, one diameter) the line of the one estimated again must pass.
pub fn harness_pass(
    frame: &Frame,
    s: &EngineSettings,
    cache: &mut Cache,
    cables: &mut [HarnessCable],
    margin: f64,
) -> HarnessPass {
    let tolerance = SHARED_TOLERANCE_D * s.px_per_d;
    let follows = |a: &[Point], b: &[Point]| {
        share_near(a, b, tolerance) > SHARED_SHARE || share_near(b, a, tolerance) > SHARED_SHARE
    };
    let mut pass = HarnessPass::default();
    let n = cables.len();
    if s.pipeline.second_opinions.distinct_lines && s.algorithm == Algorithm::Bwp {
        for i in 0..n {
            for j in i + 1..n {
                if !same_colour_pair(cables, i, j) {
                    continue;
                }
                let (ei, ej) = (cables[i].estimate.as_ref().unwrap(), cables[j].estimate.as_ref().unwrap());
                let (pi, pj) = (points(ei), points(ej));
                if !follows(&pi, &pj) {
                    continue;
                }
                let (si, sj) = (start_error(ei), start_error(ej));
                // Two FWP answers (both infinite) are not judged: the difference is NaN.
                if (si - sj).abs().partial_cmp(&margin) != Some(Ordering::Greater) {
                    continue;
                }
                let (thief, owner_points) = if si > sj { (i, pj) } else { (j, pi) };
                if !pass.estimated_again.contains(&cables[thief].request.id) {
                    pass.estimated_again.push(cables[thief].request.id.clone());
                }
                let owner_polyline: Vec<[f64; 2]> = owner_points.iter().map(|p| [p.x, p.y]).collect();
                let again_request = CableRequest { avoid: vec![owner_polyline], ..cables[thief].request.clone() };
                let again = estimate_cable_observed(frame, &again_request, s, cache, &mut |_| {});
                if again.status != Status::Failed && !follows(&points(&again), &owner_points) {
                    cables[thief].estimate = Some(again);
                }
            }
        }
    }
    let mut shared: Vec<Vec<SharedStretch>> = (0..n).map(|_| Vec::new()).collect();
    let d = s.px_per_d;
    for i in 0..n {
        for j in i + 1..n {
            if !same_colour_pair(cables, i, j) {
                continue;
            }
            let (a, b) = (points(cables[i].estimate.as_ref().unwrap()), points(cables[j].estimate.as_ref().unwrap()));
            let length = shared_run(&a, &b, tolerance).max(shared_run(&b, &a, tolerance)) / d;
            if !matches!(length.partial_cmp(&SHARED_STRETCH_D), Some(Ordering::Greater | Ordering::Equal)) {
                continue;
            }
            let length_d = (length * 10.0).round() / 10.0;
            shared[i].push(SharedStretch { id: cables[j].request.id.clone(), length_d });
            shared[j].push(SharedStretch { id: cables[i].request.id.clone(), length_d });
        }
    }
    for (c, stretches) in cables.iter().zip(&shared) {
        let Some(e) = c.estimate.as_ref() else { continue };
        let evidence = Evidence::of(e, &c.request, frame, s, !stretches.is_empty());
        pass.confidence.push((c.request.id.clone(), confidence(e, &evidence), evidence));
    }
    if s.pipeline.verdict.supported_ok {
        for (c, stretches) in cables.iter_mut().zip(&shared) {
            let Some(e) = c.estimate.as_mut() else { continue };
            let off_mask = e.unsupported_share.is_some_and(|u| u > SUPPORT_CHECK_SHARE);
            let unsure = pass.confidence.iter().any(|(id, p, _)| *id == c.request.id && *p < OK_CONFIDENCE);
            if e.status == Status::Ok && (off_mask || !stretches.is_empty() || unsure) {
                e.status = Status::Uncertain;
                pass.demoted.push(c.request.id.clone());
            }
        }
    }
    pass.shared =
        cables.iter().zip(shared).filter(|(_, v)| !v.is_empty()).map(|(c, v)| (c.request.id.clone(), v)).collect();
    pass
}
