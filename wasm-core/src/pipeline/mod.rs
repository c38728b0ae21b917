//! The per-cable loop of Fig. 2: segment → propagate (FWP or BWP) → fit → critique,
//! repeated with retuned parameters until the critique accepts or six iterations pass.

use crate::centring;
use crate::critique::{self, Algorithm, Critic, Observation, Problem};
use crate::fitting::{self, fit_cross_validated, Polynomial};
use crate::geometry::{polyline_length, segment_dist2, Point, SegmentIndex};
use crate::joining::MergedLine;
use crate::mask::Mask;
use crate::options::*;
use crate::params::Params;
use crate::propagation::backward::{choose_line_with, merged_lines, BwpConfig, ChoiceRules, StartAwareChoice};
use crate::propagation::forward::{locate_start, propagate, propagate_after, PropagationConfig, Window};
use crate::segmentation::{
    background_palette, color_evidence, dilation_radius, same_color, segment_with, ColorEvidence, Frame, Rivals,
};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::rc::Rc;

mod attempt;
mod cache;
mod confidence;
mod free;
mod free_tail;
mod harness;
mod output;
mod second_opinions;
mod shared;
mod via;
pub use attempt::*;
pub use cache::*;
pub use confidence::*;
pub use free::*;
pub use harness::*;
use output::*;
use second_opinions::*;
pub use shared::*;
pub use via::*;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineSettings {
    pub px_per_d: f64,
    /// Working-frame pixels per millimetre.
    pub px_per_mm: f64,
    pub algorithm: Algorithm,
    pub critique: bool,
    /// The reference colour of every cable in the harness, excluded ones too (Algorithm 1, c_all;
    /// also gives n, the number of cables of each colour).
    pub all_colors: Vec<[u8; 3]>,
    /// Return masks, windows and skeletons per iteration.
    #[serde(default)]
    pub debug: bool,
    /// Overrides of the initial parameters.
    #[serde(default)]
    pub initial: Option<Params>,
    /// The pipeline's options by stage (default: the best measured; `PipelineOptions::paper`
    /// is the paper's method).
    #[serde(default)]
    pub pipeline: PipelineOptions,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CableRequest {
    pub id: String,
    pub color: [u8; 3],
    /// Theoretical start in the working frame.
    pub start: [f64; 2],
    /// Arc length to analyse, working px; None for the whole image.
    pub length_px: Option<f64>,
    /// Seed for the cross-validation split.
    #[serde(default)]
    pub seed: u64,
    /// `line_assignment`: other cables' estimates (working frame) that this
    /// cable's estimate must not follow.
    #[serde(default)]
    pub avoid: Vec<Vec<[f64; 2]>>,
    /// `via_px` (contract), working frame: points the curve must pass through, in increasing x.
    #[serde(default)]
    pub via: Vec<[f64; 2]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Uncertain,
    Failed,
}

/// What the app draws for one iteration (only with `debug`).
#[derive(Debug, Clone, Serialize)]
pub struct IterationDebug {
    /// Run-length encoded segmentation mask: pairs of (start index, run length).
    pub mask_runs: Vec<[u32; 2]>,
    pub windows: Vec<Window>,
    pub skeleton: Vec<[f64; 2]>,
    /// BWP: every merged line before the final choice (Fig. 10(e)).
    pub lines: Vec<Vec<[f64; 2]>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct IterationRecord {
    pub params: Params,
    pub success: bool,
    pub init_ok: bool,
    pub mp: u32,
    pub mpc: u32,
    pub captured: usize,
    pub segmented: usize,
    pub line_likelihood: f64,
    /// BWP: distance of the chosen fit from the start, px.
    pub start_error: Option<f64>,
    pub problem: Option<Problem>,
    /// The action taken after this iteration, if any.
    pub action: Option<critique::Action>,
    /// This iteration was worse than the one before, so its parameters were abandoned.
    pub reverted: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub debug: Option<IterationDebug>,
}

#[derive(Debug, Clone, Serialize)]
pub struct CableEstimate {
    pub id: String,
    pub status: Status,
    /// Fitted centreline in the working frame, from the start outward.
    pub polyline: Vec<[f64; 2]>,
    /// Skeleton points of the returned iteration.
    pub skeleton: Vec<[f64; 2]>,
    pub model: Option<Polynomial>,
    pub iterations: Vec<IterationRecord>,
    /// Index into `iterations` of the estimate returned.
    pub chosen_iteration: Option<usize>,
    pub problems: Vec<Problem>,
    /// The algorithm whose estimate this is (`forward_fallback` and
    /// `support_check` may answer a BWP request with FWP).
    pub algorithm: Algorithm,
    /// The share of the curve that does not run on its own mask (`critique::unsupported_share`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unsupported_share: Option<f64>,
    /// BWP with `forward_check`: how the curve and the other propagation's skeleton agree.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agreement: Option<Agreement>,
    /// Free cables: the crossings and branches the propagation chose a way through.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub junctions: Option<u32>,
    /// Free cables: why the returned curve ended (the border, `length_mm`, its visible end, or
    /// running back along itself).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end: Option<crate::propagation::tangent::TrackEnd>,
    /// Harness cables continued past the y(x) model (`free_tails`): where the tracked tail
    /// begins, working frame.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub free_tail_from: Option<[f64; 2]>,
}

/// Scalar quality used to decide whether an iteration made things worse (our choice):
/// success dominates, then how far along the analysed length the skeleton reached, then
/// the line likelihood.
fn quality(a: &Attempt, line_lkh: f64, frame: &Frame, cable: &CableRequest) -> f64 {
    let analysed = ((frame.width - 1) as f64 - cable.start[0]).min(cable.length_px.unwrap_or(f64::INFINITY)).max(1.0);
    let reached = a.skeleton.last().map_or(0.0, |p| ((p.x - cable.start[0]) / analysed).clamp(0.0, 1.0));
    let reached = if a.skeleton.is_empty() { 0.0 } else { reached };
    (a.success as u8 as f64) * 10.0 + reached * 2.0 + line_lkh
}

fn run_length(mask: &Mask) -> Vec<[u32; 2]> {
    let mut out: Vec<[u32; 2]> = Vec::new();
    for (i, &v) in mask.data.iter().enumerate() {
        if v {
            match out.last_mut() {
                Some(last) if last[0] + last[1] == i as u32 => last[1] += 1,
                _ => out.push([i as u32, 1]),
            }
        }
    }
    out
}

fn to_arr(p: &[Point]) -> Vec<[f64; 2]> {
    p.iter().map(|q| [q.x, q.y]).collect()
}

/// Cables of `color` in the harness (n in Algorithm 2 and Table 3).
fn cables_of_color(color: [u8; 3], all: &[[u8; 3]]) -> usize {
    all.iter().filter(|&&c| same_color(c, color)).count().max(1)
}

/// Estimates one cable (Fig. 2), with or without the self-critique, telling `on_iteration` about every critique iteration as it ends
/// (the app shows progress per iteration).
pub fn estimate_cable_observed(
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    on_iteration: &mut dyn FnMut(&IterationRecord),
) -> CableEstimate {
    let e = estimate_with_support_check(frame, cable, s, cache, on_iteration);
    let e = through_via_points(e, frame, cable, s, cache);
    let mut e = free_tail::continue_free_tail(e, frame, cable, s, cache);
    e.unsupported_share = unsupported(&e, frame, cable, s, cache).map(|v| (v * 1000.0).round() / 1000.0);
    e
}

fn estimate_with_support_check(
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    on_iteration: &mut dyn FnMut(&IterationRecord),
) -> CableEstimate {
    let first = critiqued_with_fallback(frame, cable, s, cache, on_iteration);
    if !s.pipeline.second_opinions.support_check {
        return first;
    }
    // `support_check`: a curve running over unsegmented pixels has likely left
    // its cable; of the estimates from each alternative start, the best supported answers.
    let Some(mut best_share) = unsupported(&first, frame, cable, s, cache) else { return first };
    if best_share <= SUPPORT_CHECK_SHARE {
        return first;
    }
    let initial = s.initial.unwrap_or_else(|| Params::initial(s.px_per_d));
    let unchecked = s.pipeline.without(&[Refinement::SupportCheck]);
    let from_params = SUPPORT_CHECK_ACTIONS.iter().map(|&action| EngineSettings {
        initial: Some(critique::apply(action, &initial, s.px_per_d)),
        pipeline: unchecked,
        ..s.clone()
    });
    // Last, for BWP: FWP from the known start, with its critique (+1 BWP-C cable on scenes
    // 0–79, +6 over 40–59 and 80–159, which decided keeping it).
    let from_start = (s.algorithm == Algorithm::Bwp).then(|| EngineSettings {
        algorithm: Algorithm::Fwp,
        pipeline: unchecked,
        ..s.clone()
    });
    let mut best = first;
    for again in from_params.chain(from_start) {
        let e = critiqued_with_fallback(frame, cable, &again, cache, on_iteration);
        if let Some(share) = unsupported(&e, frame, cable, &again, cache) {
            if share < best_share {
                (best, best_share) = (e, share);
            }
        }
        if best_share <= SUPPORT_CHECK_SHARE {
            break; // supported well enough: the remaining starts are not needed
        }
    }
    best
}

/// The critique loop, then `forward_fallback`: an accepted BWP line that misses
/// the start by more than `FALLBACK_START_ERROR_D` diameters is likely a neighbour's; FWP
/// with its own critique, which starts at the known start, answers instead when it is
/// accepted. (The fallback runs the loop again for FWP, after it, never from inside it.)
fn critiqued_with_fallback(
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    on_iteration: &mut dyn FnMut(&IterationRecord),
) -> CableEstimate {
    let Critiqued { estimate, accepted, forward_taken } = estimate_critiqued(frame, cable, s, cache, on_iteration);
    if !(s.pipeline.second_opinions.forward_fallback && s.algorithm == Algorithm::Bwp && accepted && !forward_taken) {
        return estimate;
    }
    let missed = estimate
        .chosen_iteration
        .and_then(|it| estimate.iterations[it].start_error)
        .is_some_and(|e| e > FALLBACK_START_ERROR_D * s.px_per_d);
    if missed {
        let fwp = EngineSettings { algorithm: Algorithm::Fwp, ..s.clone() };
        let forward = estimate_critiqued(frame, cable, &fwp, cache, on_iteration).estimate;
        if forward.status == Status::Ok {
            let followed = forward.skeleton.iter().map(|p| Point::new(p[0], p[1])).collect::<Vec<_>>();
            if !follows_avoided(&followed, cable, s.px_per_d) {
                return forward;
            }
        }
    }
    estimate
}

/// What the critique loop returns: the estimate, whether the critique accepted an
/// iteration, and whether the forward check's FWP answer replaced BWP's.
struct Critiqued {
    estimate: CableEstimate,
    accepted: bool,
    forward_taken: bool,
}

/// The critique loop (Fig. 2) with the forward check after it.
fn estimate_critiqued(
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    on_iteration: &mut dyn FnMut(&IterationRecord),
) -> Critiqued {
    let n_same_color = cables_of_color(cable.color, &s.all_colors);
    let mut params = s.initial.unwrap_or_else(|| Params::initial(s.px_per_d));
    let max_iter = if s.critique { critique::MAX_ITERATIONS } else { 1 };
    let mut critic = Critic::default();
    let mut iterations: Vec<IterationRecord> = Vec::new();
    let mut best: Option<(f64, usize, Attempt)> = None;
    let mut previous: Option<(f64, Params)> = None;
    let mut accepted = false;

    for it in 0..max_iter {
        let mask = cache.mask(frame, cable.color, &params, s);
        let segmented = mask.count();
        let attempt = match s.algorithm {
            Algorithm::Fwp => run_fwp(&mask, frame, cable, &params, s),
            Algorithm::Bwp => run_bwp(&mask, frame, cable, &params, s, cache),
        };
        let line_lkh = critique::line_likelihood(&mask, &attempt.skeleton, s.px_per_d);
        let obs = Observation {
            algorithm: s.algorithm,
            success: attempt.success,
            captured: attempt.captured,
            segmented,
            n_same_color,
            line_likelihood: line_lkh,
            init_ok: attempt.init_ok,
            mp: attempt.mp,
        };
        let problem = critique::detect(&obs, &params);
        let q = quality(&attempt, line_lkh, frame, cable);
        // `best_iteration`: an iteration worse than the one before is reverted.
        let best_iteration = s.pipeline.critique.returns == CritiqueReturns::Best;
        let reverted = best_iteration && previous.is_some_and(|(pq, _)| q < pq - 1e-9);
        let mut record = IterationRecord {
            params,
            success: attempt.success,
            init_ok: attempt.init_ok,
            mp: attempt.mp,
            mpc: attempt.mpc,
            captured: attempt.captured,
            segmented,
            line_likelihood: line_lkh,
            start_error: attempt.start_error,
            problem,
            action: None,
            reverted,
            debug: s.debug.then(|| IterationDebug {
                mask_runs: run_length(&mask),
                windows: attempt.windows.clone(),
                skeleton: to_arr(&attempt.skeleton),
                lines: attempt.lines.iter().map(|l| to_arr(l)).collect(),
            }),
        };
        let has_estimate = attempt.fit.is_some() && !attempt.skeleton.is_empty();
        if problem.is_none() && has_estimate {
            // The critique accepts: this iteration is the answer.
            best = Some((q, it, attempt));
            accepted = true;
            on_iteration(&record);
            iterations.push(record);
            break;
        }
        // The paper returns the last estimation; `best_iteration` the best.
        if has_estimate && (!best_iteration || best.as_ref().is_none_or(|(bq, _, _)| q > *bq)) {
            best = Some((q, it, attempt));
        }
        if it + 1 < max_iter {
            if let Some(problem) = problem {
                // Return to the previous parameters when this iteration made things worse.
                let base = if reverted { previous.map(|(_, p)| p).unwrap_or(params) } else { params };
                let action = critic.next_action(problem);
                record.action = Some(action);
                if !reverted {
                    previous = Some((q, params));
                }
                params = critique::apply(action, &base, s.px_per_d);
            }
        }
        on_iteration(&record);
        iterations.push(record);
    }

    let problems = {
        let mut v: Vec<Problem> = Vec::new();
        for p in iterations.iter().filter_map(|r| r.problem) {
            if !v.contains(&p) {
                v.push(p);
            }
        }
        v
    };
    let mut forward_taken = false;
    // The other propagation's skeleton, for `agreement`.
    let mut other_skeleton: Option<Vec<Point>> = None;
    if let (Some((_, it, a)), Algorithm::Bwp, true) = (&mut best, s.algorithm, s.pipeline.second_opinions.forward_check)
    {
        let p = iterations[*it].params;
        let mask = cache.mask(frame, cable.color, &p, s);
        let forward = run_fwp(&mask, frame, cable, &p, s);
        if forward_check_prefers(&forward, a) && !follows_avoided(&forward.skeleton, cable, s.px_per_d) {
            other_skeleton = Some(std::mem::replace(a, forward).skeleton);
            forward_taken = true;
        } else {
            other_skeleton = Some(forward.skeleton);
        }
    }
    let estimate = match best {
        Some((_, it, a)) => {
            let mut polyline = output_polyline(&a, cable, s.px_per_d, &s.pipeline.output_curve);
            if s.pipeline.output_curve.centre_snap && polyline.len() >= 2 {
                let mask = cache.mask(frame, cable.color, &iterations[it].params, s);
                polyline = centring::snap_to_mask_centre(&polyline, &mask, s.px_per_d);
            }
            let agreement = other_skeleton.map(|o| Agreement::between(&polyline, &o, s.px_per_d));
            let status = if polyline.len() < 2 {
                Status::Failed
            } else if accepted {
                Status::Ok
            } else {
                Status::Uncertain
            };
            CableEstimate {
                id: cable.id.clone(),
                status,
                polyline: if status == Status::Failed { vec![] } else { to_arr(&polyline) },
                skeleton: to_arr(&a.skeleton),
                model: a.fit,
                iterations,
                chosen_iteration: Some(it),
                problems,
                algorithm: s.algorithm,
                unsupported_share: None,
                agreement,
                junctions: None,
                end: None,
                free_tail_from: None,
            }
        }
        None => CableEstimate {
            id: cable.id.clone(),
            status: Status::Failed,
            polyline: vec![],
            skeleton: vec![],
            model: None,
            iterations,
            chosen_iteration: None,
            problems,
            algorithm: s.algorithm,
            unsupported_share: None,
            agreement: None,
            junctions: None,
            end: None,
            free_tail_from: None,
        },
    };
    Critiqued { estimate, accepted, forward_taken }
}

#[cfg(test)]
mod tests;
