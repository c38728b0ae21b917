//! The harness-level pass, once per photo after every cable is estimated: two cables
//! cannot run on the same pixels except where they cross. With `line_assignment` (BWP)
//! claims on one curve by cables of one colour are resolved by confidence, surest first, and
//! with `assignment_global` (BWP and FWP) each colour is then assigned as a whole; then every
//! pair still sharing a stretch is flagged (`CableResult.shares_curve_with` in the contract).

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
/// new one conflicts with no curve taken before it), and each cable's shared stretches.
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

/// Whether cables `i` and `j` are both estimated (not failed) and of one colour.
fn same_colour_pair(cables: &[HarnessCable], i: usize, j: usize) -> bool {
    let ok = |c: &HarnessCable| c.estimate.as_ref().is_some_and(|e| e.status != Status::Failed);
    ok(&cables[i]) && ok(&cables[j]) && same_color(cables[i].request.color, cables[j].request.color)
}

/// Runs the pass over `cables` (in request order).
pub fn harness_pass(frame: &Frame, s: &EngineSettings, cache: &mut Cache, cables: &mut [HarnessCable]) -> HarnessPass {
    let _stage = crate::profile::enter(crate::profile::Stage::HarnessPass);
    let tolerance = SHARED_TOLERANCE_D * s.px_per_d;
    // Two curves conflict when one follows the other (`SHARED_SHARE` of it within D/2) or
    // they run together for a flagged stretch.
    let conflict = |a: &[Point], b: &[Point]| {
        share_near(a, b, tolerance) > SHARED_SHARE
            || share_near(b, a, tolerance) > SHARED_SHARE
            || shared_run(a, b, tolerance).max(shared_run(b, a, tolerance)) >= SHARED_STRETCH_D * s.px_per_d
    };
    let mut pass = HarnessPass::default();
    // Only BWP's line choice can be told which curves to avoid; FWP's curves are assigned as a
    // whole only (`assignment_global`).
    let assignment = s.pipeline.second_opinions.line_assignment;
    if assignment != LineAssignment::Off && (s.algorithm == Algorithm::Bwp || assignment == LineAssignment::Global) {
        assign_lines_by_confidence(frame, s, cache, cables, &conflict, &mut pass.estimated_again);
    }
    let n = cables.len();
    // Each estimated curve once, for the flags and the evidence.
    let curves: Vec<Vec<Point>> = cables.iter().map(|c| c.estimate.as_ref().map(points).unwrap_or_default()).collect();
    let mut shared: Vec<Vec<SharedStretch>> = (0..n).map(|_| Vec::new()).collect();
    let d = s.px_per_d;
    for i in 0..n {
        for j in i + 1..n {
            if !same_colour_pair(cables, i, j) {
                continue;
            }
            let (a, b) = (&curves[i], &curves[j]);
            let length = shared_run(a, b, tolerance).max(shared_run(b, a, tolerance)) / d;
            if !matches!(length.partial_cmp(&SHARED_STRETCH_D), Some(Ordering::Greater | Ordering::Equal)) {
                continue;
            }
            let length_d = (length * 10.0).round() / 10.0;
            shared[i].push(SharedStretch { id: cables[j].request.id.clone(), length_d });
            shared[j].push(SharedStretch { id: cables[i].request.id.clone(), length_d });
        }
    }
    let near = ALONGSIDE_D * d;
    let alongside: Vec<f64> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j != i && same_colour_pair(cables, i, j))
                .map(|j| share_beside(&curves[i], &curves[j], tolerance, near))
                .fold(0.0, f64::max)
        })
        .collect();
    for ((c, stretches), &alongside) in cables.iter().zip(&shared).zip(&alongside) {
        let Some(e) = c.estimate.as_ref() else { continue };
        let evidence = Evidence::of(e, &c.request, frame, s, !stretches.is_empty(), alongside);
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

/// `line_assignment` (ours; it replaced `distinct_lines`, which estimated again the one of a
/// pair whose line passed farther from its start): within each colour, claims on a curve go
/// to the cables the engine is surest of. The cables are taken by confidence (as if
/// unflagged), most sure first, instead of first come; one whose curve conflicts with a curve
/// already taken is estimated again with every taken curve to avoid, and keeps the new curve
/// when that one conflicts with none of them; with `assignment_forward`, else FWP's from its
/// start when that conflicts with none; else its own, which the flags then report.
fn assign_lines_by_confidence(
    frame: &Frame,
    s: &EngineSettings,
    cache: &mut Cache,
    cables: &mut [HarnessCable],
    conflict: &dyn Fn(&[Point], &[Point]) -> bool,
    estimated_again: &mut Vec<String>,
) {
    let n = cables.len();
    let estimated = |c: &HarnessCable| c.estimate.as_ref().is_some_and(|e| e.status != Status::Failed);
    let mut other_answers = OtherAnswers::default();
    let mut grouped = vec![false; n];
    for first in 0..n {
        if grouped[first] || !estimated(&cables[first]) {
            continue;
        }
        let group: Vec<usize> = (first..n)
            .filter(|&k| {
                !grouped[k] && estimated(&cables[k]) && same_color(cables[k].request.color, cables[first].request.color)
            })
            .collect();
        for &k in &group {
            grouped[k] = true;
        }
        if group.len() < 2 {
            continue;
        }
        // First come by confidence: only BWP's line choice can be told which curves to avoid.
        if s.algorithm == Algorithm::Bwp {
            assign_first_come(frame, s, cache, cables, &group, conflict, &mut other_answers, estimated_again);
        }
        if s.pipeline.second_opinions.line_assignment == LineAssignment::Global {
            let changed = assign_group_globally(frame, s, cache, cables, &group, conflict, &mut other_answers);
            note_again(estimated_again, changed);
        }
    }
}

/// `line_assignment`'s first-come pass over one colour's `group` (BWP): surest first, a cable
/// whose curve conflicts with one taken is estimated again with the taken curves to avoid,
/// then (`assignment_forward`) offered FWP's curve from its start.
#[allow(clippy::too_many_arguments)]
fn assign_first_come(
    frame: &Frame,
    s: &EngineSettings,
    cache: &mut Cache,
    cables: &mut [HarnessCable],
    group: &[usize],
    conflict: &dyn Fn(&[Point], &[Point]) -> bool,
    other_answers: &mut OtherAnswers,
    estimated_again: &mut Vec<String>,
) {
    let mut order: Vec<(f64, usize)> = group
        .iter()
        .map(|&k| (confidence_alone(cables[k].estimate.as_ref().unwrap(), &cables[k].request, frame, s), k))
        .collect();
    // Most sure first; ties in request order.
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut taken: Vec<Vec<Point>> = Vec::new();
    for (_, k) in order {
        let own = points(cables[k].estimate.as_ref().unwrap());
        if !taken.iter().any(|t| conflict(&own, t)) {
            taken.push(own);
            continue;
        }
        let avoid = taken.iter().map(|t| t.iter().map(|p| [p.x, p.y]).collect()).collect();
        let request = CableRequest { avoid, ..cables[k].request.clone() };
        let again = estimate_cable_observed(frame, &request, s, cache, &mut |_| {});
        estimated_again.push(cables[k].request.id.clone());
        let new = points(&again);
        if again.status != Status::Failed && !taken.iter().any(|t| conflict(&new, t)) {
            cables[k].estimate = Some(again);
            taken.push(new);
            continue;
        }
        if !matches!(
            s.pipeline.second_opinions.line_assignment,
            LineAssignment::AgainThenForward | LineAssignment::Global
        ) {
            taken.push(own);
            continue;
        }
        // `assignment_forward`: FWP from the known start, with its own critique.
        let forward = other_answers.of(k, &cables[k].request, frame, s, cache);
        let followed = points(&forward);
        if forward.status != Status::Failed && !taken.iter().any(|t| conflict(&followed, t)) {
            cables[k].estimate = Some(forward);
            taken.push(followed);
        } else {
            taken.push(own);
        }
    }
}

/// A cable's confidence as if unflagged and alone: what the assignment weighs, the curves
/// being what it decides.
fn confidence_alone(e: &CableEstimate, request: &CableRequest, frame: &Frame, s: &EngineSettings) -> f64 {
    confidence(e, &Evidence::of(e, request, frame, s, false, 0.0))
}

/// The other propagation's estimate of each cable from its own request, with its critique (FWP
/// from the start for a BWP request, BWP for an FWP one), once per pass: `assignment_forward`
/// and `assignment_global` ask for the same one.
#[derive(Default)]
struct OtherAnswers(HashMap<usize, CableEstimate>);

impl OtherAnswers {
    fn of(
        &mut self,
        k: usize,
        request: &CableRequest,
        frame: &Frame,
        s: &EngineSettings,
        cache: &mut Cache,
    ) -> CableEstimate {
        self.0
            .entry(k)
            .or_insert_with(|| {
                let algorithm = if s.algorithm == Algorithm::Bwp { Algorithm::Fwp } else { Algorithm::Bwp };
                estimate_cable_observed(frame, request, &EngineSettings { algorithm, ..s.clone() }, cache, &mut |_| {})
            })
            .clone()
    }
}

/// One curve `assignment_global` may give a cable: None for the estimate it has.
struct Proposal {
    estimate: Option<CableEstimate>,
    curve: Vec<Point>,
    confidence: f64,
}

/// `assignment_global`: the cables of `group` (one colour) whose curves still conflict, or
/// whose confidence (as if unflagged) is under `OK_CONFIDENCE`, propose their curve and the
/// other propagation's (`OtherAnswers`); the combination of proposals in which no two curves
/// of the group conflict and whose confidences sum highest answers (the most cables right that
/// the engine can expect); returns the cables whose estimate it replaced. Nothing changes when
/// no combination is free of conflicts. Cables of a colour of their own are left alone: asked
/// the same way, FWP's answer gained 0 and lost 2 cables on the development scenes.
fn assign_group_globally(
    frame: &Frame,
    s: &EngineSettings,
    cache: &mut Cache,
    cables: &mut [HarnessCable],
    group: &[usize],
    conflict: &dyn Fn(&[Point], &[Point]) -> bool,
    other_answers: &mut OtherAnswers,
) -> Vec<String> {
    let curves: Vec<Vec<Point>> = group.iter().map(|&k| points(cables[k].estimate.as_ref().unwrap())).collect();
    let sure = |e: &CableEstimate, k: usize| confidence_alone(e, &cables[k].request, frame, s);
    let current: Vec<f64> = group.iter().map(|&k| sure(cables[k].estimate.as_ref().unwrap(), k)).collect();
    let reconsidered: Vec<bool> = (0..group.len())
        .map(|i| current[i] < OK_CONFIDENCE || (0..group.len()).any(|j| j != i && conflict(&curves[i], &curves[j])))
        .collect();
    if !reconsidered.contains(&true) {
        return Vec::new();
    }
    // Per cable of the group, its proposals; the current one first.
    let mut proposals: Vec<Vec<Proposal>> = Vec::new();
    for (i, &k) in group.iter().enumerate() {
        let mut own = vec![Proposal { estimate: None, curve: curves[i].clone(), confidence: current[i] }];
        if reconsidered[i] && cables[k].estimate.as_ref().unwrap().algorithm == s.algorithm {
            let answer = other_answers.of(k, &cables[k].request, frame, s, cache);
            if answer.status != Status::Failed {
                let (curve, confidence) = (points(&answer), sure(&answer, k));
                own.push(Proposal { estimate: Some(answer), curve, confidence });
            }
        }
        proposals.push(own);
    }
    // Which proposals conflict, once each.
    let flat: Vec<(usize, usize)> =
        proposals.iter().enumerate().flat_map(|(i, o)| (0..o.len()).map(move |k| (i, k))).collect();
    let mut conflicting = std::collections::HashSet::new();
    for (x, &(i, a)) in flat.iter().enumerate() {
        for &(j, b) in &flat[x + 1..] {
            if i != j && conflict(&proposals[i][a].curve, &proposals[j][b].curve) {
                conflicting.insert(((i, a), (j, b)));
                conflicting.insert(((j, b), (i, a)));
            }
        }
    }
    let scores: Vec<Vec<f64>> = proposals.iter().map(|o| o.iter().map(|p| p.confidence).collect()).collect();
    let Some(choice) = best_free_combination(&scores, &|x, y| conflicting.contains(&(x, y))) else { return Vec::new() };
    let mut changed = Vec::new();
    for ((&k, options), o) in group.iter().zip(proposals).zip(choice) {
        if let Some(Proposal { estimate: Some(e), .. }) = options.into_iter().nth(o) {
            cables[k].estimate = Some(e);
            changed.push(cables[k].request.id.clone());
        }
    }
    changed
}

/// Adds the cables `changed` to the pass's `estimated_again`, each once.
fn note_again(estimated_again: &mut Vec<String>, changed: Vec<String>) {
    for id in changed {
        if !estimated_again.contains(&id) {
            estimated_again.push(id);
        }
    }
}

/// `assignment_global`'s search: one option per cable (`scores[cable][option]`), no two chosen
/// options in `conflict` (given as (cable, option) pairs), the highest sum of scores (ties: the
/// earlier options); None when every combination has a conflict. Depth first over every
/// combination: a colour's cables in conflict are a few, with two options each.
pub fn best_free_combination(
    scores: &[Vec<f64>],
    conflict: &dyn Fn((usize, usize), (usize, usize)) -> bool,
) -> Option<Vec<usize>> {
    fn search(
        scores: &[Vec<f64>],
        conflict: &dyn Fn((usize, usize), (usize, usize)) -> bool,
        chosen: &mut Vec<usize>,
        sum: f64,
        best: &mut Option<(f64, Vec<usize>)>,
    ) {
        let i = chosen.len();
        if i == scores.len() {
            if best.as_ref().is_none_or(|(b, _)| sum > *b + 1e-9) {
                *best = Some((sum, chosen.clone()));
            }
            return;
        }
        for (option, score) in scores[i].iter().enumerate() {
            if chosen.iter().enumerate().all(|(j, &o)| !conflict((i, option), (j, o))) {
                chosen.push(option);
                search(scores, conflict, chosen, sum + score, best);
                chosen.pop();
            }
        }
    }
    let mut best = None;
    search(scores, conflict, &mut Vec::new(), 0.0, &mut best);
    best.map(|(_, choice)| choice)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_surest_curve_gives_way_when_only_that_frees_both_cables() {
        // Cable 0's surest curve (0.95) runs on cable 1's stripe, where cable 1's only curve
        // (0.90) runs; cable 0's other proposal (0.80, FWP from its start) is its own stripe.
        // First come by confidence keeps 0.95 and leaves cable 1 nowhere to go.
        let on_one_stripe = |x: (usize, usize), y: (usize, usize)| {
            let mut pair = [x, y];
            pair.sort();
            pair == [(0, 0), (1, 0)]
        };
        assert_eq!(best_free_combination(&[vec![0.95, 0.80], vec![0.90]], &on_one_stripe), Some(vec![1, 0]));
    }

    #[test]
    fn of_two_free_combinations_the_surer_answers_and_none_when_all_conflict() {
        let free = |_: (usize, usize), _: (usize, usize)| false;
        assert_eq!(best_free_combination(&[vec![0.6, 0.9], vec![0.7, 0.2]], &free), Some(vec![1, 0]));
        let all = |x: (usize, usize), y: (usize, usize)| x.0 != y.0;
        assert_eq!(best_free_combination(&[vec![0.6, 0.9], vec![0.7]], &all), None);
    }
}
