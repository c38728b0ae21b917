//! The per-cable loop of Fig. 2: segment → propagate (FWP or BWP) → fit → critique,
//! repeated with retuned parameters until the critique accepts or six iterations pass.

use crate::centring;
use crate::critique::{self, Algorithm, Critic, Observation, Problem};
use crate::fitting::{self, fit_cross_validated, Polynomial};
use crate::geometry::{segment_dist2, Point, SegmentIndex};
use crate::joining::MergedLine;
use crate::mask::Mask;
use crate::params::{Params, Refinements};
use crate::propagation::backward::{choose_line_with, merged_lines, BwpConfig, ChoiceRules, StartAwareChoice};
use crate::propagation::forward::{locate_start, propagate, PropagationConfig, Window};
use crate::segmentation::{
    background_palette, color_evidence, dilation_radius, same_color, segment_with, ColorEvidence, Frame, Rivals,
};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::rc::Rc;

/// BWP accepts its line when the fit passes within this distance of the start (authors' code).
pub const BWP_START_TOLERANCE_MM: f64 = 15.0;
/// FWP looks for its initial point within this many diameters of the theoretical one (our choice).
pub const START_SEARCH_DIAMETERS: f64 = 3.0;
/// Turns sharper than this between two steps are replaced by the direction point (authors' code).
pub const MAX_TURN_DEG: f64 = 40.0;
/// `Refinements::wider_turns`: the turn limit with it (our choice, measured on scenes 0–79).
pub const WIDER_TURN_DEG: f64 = 50.0;

/// The turn limit in force.
fn max_turn_deg(r: &Refinements) -> f64 {
    if r.wider_turns {
        WIDER_TURN_DEG
    } else {
        MAX_TURN_DEG
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EngineSettings {
    pub px_per_d: f64,
    /// Working-frame pixels per millimetre.
    pub px_per_mm: f64,
    pub algorithm: Algorithm,
    pub critique: bool,
    /// The reference colour of every cable in the harness, excluded ones too (Algorithm 1, c_all;
    /// also gives n, the number of cables of each colour).
    pub all_colors: Vec<[u8; 3]>,
    /// The theoretical start of every cable, working frame, in the order of `all_colors`
    /// (`Refinements::exclusive_lines`).
    #[serde(default)]
    pub all_starts: Vec<[f64; 2]>,
    /// Return masks, windows and skeletons per iteration.
    #[serde(default)]
    pub debug: bool,
    /// Overrides of the initial parameters.
    #[serde(default)]
    pub initial: Option<Params>,
    /// Changes beyond the paper (all off: the paper's method).
    #[serde(default)]
    pub refinements: Refinements,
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
    /// `Refinements::distinct_lines`: other cables' estimates (working frame) that this
    /// cable's estimate must not follow.
    #[serde(default)]
    pub avoid: Vec<Vec<[f64; 2]>>,
}

/// `Refinements::distinct_lines`: a curve follows another when this share of its points lies
/// within `SHARED_TOLERANCE_D` diameters of it.
pub const SHARED_SHARE: f64 = 0.5;
/// Half a diameter: two cables running side by side are a diameter apart and do not count;
/// a cable on another's line is on it.
pub const SHARED_TOLERANCE_D: f64 = 0.5;

/// Share of `points` within `tolerance` of the polyline `other`.
pub fn share_near(points: &[Point], other: &[Point], tolerance: f64) -> f64 {
    if points.is_empty() || other.is_empty() {
        return 0.0;
    }
    let index = SegmentIndex::new(other);
    let near = points.iter().filter(|&&p| index.within(p, tolerance)).count();
    near as f64 / points.len() as f64
}

/// The longest stretch of `points` (arc length along it) whose points lie within `tolerance`
/// of the polyline `other`: how long one curve runs on another.
pub fn shared_run(points: &[Point], other: &[Point], tolerance: f64) -> f64 {
    if other.is_empty() {
        return 0.0;
    }
    let index = SegmentIndex::new(other);
    let on: Vec<bool> = points.iter().map(|&p| index.within(p, tolerance)).collect();
    let (mut best, mut current) = (0.0f64, 0.0);
    for (w, near) in points.windows(2).zip(on.windows(2)) {
        if near[0] && near[1] {
            current += w[0].dist(w[1]);
            best = best.max(current);
        } else {
            current = 0.0;
        }
    }
    best
}

/// Whether `points` follows one of `cable.avoid` (`Refinements::distinct_lines`).
fn follows_avoided(points: &[Point], cable: &CableRequest, px_per_d: f64) -> bool {
    cable.avoid.iter().any(|a| {
        let other: Vec<Point> = a.iter().map(|q| Point::new(q[0], q[1])).collect();
        share_near(points, &other, SHARED_TOLERANCE_D * px_per_d) > SHARED_SHARE
    })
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
    /// The algorithm whose estimate this is (`Refinements::forward_fallback` and
    /// `Refinements::support_check` may answer a BWP request with FWP).
    pub algorithm: Algorithm,
}

/// One propagation outcome, whichever algorithm produced it.
struct Attempt {
    skeleton: Vec<Point>,
    fit: Option<Polynomial>,
    x_from: f64,
    success: bool,
    init_ok: bool,
    mp: u32,
    mpc: u32,
    captured: usize,
    start_error: Option<f64>,
    windows: Vec<Window>,
    lines: Vec<Vec<Point>>,
}

/// A kept invented tail (it reached the working frame's end) may run past the photo's own
/// border when the frame is rotated: the part outside the photo is not the cable.
fn drop_invented_outside_photo(r: &mut crate::propagation::forward::Propagation, frame: &Frame) {
    let Some(valid) = &frame.valid else { return };
    let inside = |p: &Point| {
        let (x, y) = (p.x.round(), p.y.round());
        x >= 0.0
            && y >= 0.0
            && (x as usize) < frame.width
            && (y as usize) < frame.height
            && valid[y as usize * frame.width + x as usize]
    };
    while r.points.len() > 1 && r.invented.last() == Some(&true) && !inside(r.points.last().expect("non-empty")) {
        r.points.pop();
        r.invented.pop();
        r.windows.pop();
    }
}

impl Attempt {
    /// No estimate: FWP found no start (`init_ok` false), or BWP no line.
    fn nothing(x_from: f64, init_ok: bool, lines: Vec<Vec<Point>>) -> Self {
        Attempt {
            skeleton: vec![],
            fit: None,
            x_from,
            success: false,
            init_ok,
            mp: 0,
            mpc: 0,
            captured: 0,
            start_error: None,
            windows: vec![],
            lines,
        }
    }
}

fn run_fwp(mask: &Mask, frame: &Frame, cable: &CableRequest, p: &Params, s: &EngineSettings) -> Attempt {
    let theoretical = Point::new(cable.start[0], cable.start[1]);
    let x_stop = (frame.width - 1) as f64;
    let Some(start) = locate_start(mask, theoretical, START_SEARCH_DIAMETERS * s.px_per_d) else {
        return Attempt::nothing(theoretical.x, false, vec![]);
    };
    let cfg = PropagationConfig {
        depth: p.ws_depth,
        half_height: p.ws_half_height,
        mpc_max: p.mpc_max,
        direction: 1.0,
        x_stop: x_stop.min(start.x + cable.length_px.unwrap_or(f64::INFINITY)),
        x_stop_is_border: start.x + cable.length_px.unwrap_or(f64::INFINITY) >= x_stop,
        max_arc: cable.length_px.unwrap_or(f64::INFINITY),
        max_turn_deg: max_turn_deg(&s.refinements),
        cable_width: s.px_per_d,
        refinements: s.refinements,
    };
    let mut r = propagate(mask, start, &cfg);
    drop_invented_outside_photo(&mut r, frame);
    let fit = fit_cross_validated(&r.points, cable.seed);
    Attempt {
        fit,
        x_from: start.x,
        success: r.success,
        init_ok: true,
        mp: r.mp,
        mpc: r.mpc,
        captured: r.captured.len(),
        start_error: None,
        windows: r.windows,
        lines: vec![],
        skeleton: r.points,
    }
}

/// Per-image memo of work that depends only on (colour, parameters): the segmentation
/// mask and BWP's merged lines. Cables of one colour, and critique actions that leave
/// the mask alone, reuse them; results are identical to recomputing.
#[derive(Default)]
pub struct Cache {
    /// `Refinements::background_colors`: the background's colours, once per image.
    background: Option<Vec<[u8; 3]>>,
    evidence: HashMap<ColorKey, Rc<ColorEvidence>>,
    masks: HashMap<(ColorKey, [u64; 3]), Rc<Mask>>,
    /// Every distinct mask once, by content: parameters that segment the same pixels (a thr2
    /// change with no rival colour near) share one mask, and so its BWP lines.
    distinct: HashMap<u64, Vec<Rc<Mask>>>,
    /// BWP's merged lines per distinct mask (its address), window and n.
    lines: HashMap<(usize, [u64; 4], usize), Rc<Vec<MergedLine>>>,
}

/// A fingerprint of a mask's pixels (equal masks, equal fingerprints; equality is checked).
fn fingerprint(mask: &Mask) -> u64 {
    let mut h = 0x9e37_79b9_7f4a_7c15u64 ^ mask.data.len() as u64;
    for chunk in mask.data.chunks(8) {
        let word = chunk.iter().enumerate().fold(0u64, |w, (k, &b)| w | (u64::from(b) << (8 * k)));
        h = (h ^ word).wrapping_mul(0x0100_0000_01b3).rotate_left(23);
    }
    h
}

type ColorKey = [u8; 3];

/// Colour evidence serves thr2 up to this multiple of the value in use: six A2.1 steps (× 1.2).
const EVIDENCE_THR2_HEADROOM: f64 = 3.0;

fn mask_key(color: [u8; 3], p: &Params) -> (ColorKey, [u64; 3]) {
    (color, [p.thr1.to_bits(), p.thr2.to_bits(), p.thr3.to_bits()])
}

impl Cache {
    fn mask(&mut self, frame: &Frame, color: [u8; 3], p: &Params, s: &EngineSettings) -> Rc<Mask> {
        let key = mask_key(color, p);
        if let Some(m) = self.masks.get(&key) {
            return m.clone();
        }
        // Evidence is computed for the thresholds in use and recomputed only when an action
        // (A2.2, A2.3, A3.3) raises thr1 or thr3 beyond what it covers.
        let radius = dilation_radius(p.thr3, s.px_per_d) as f32;
        let ev = match self.evidence.get(&color) {
            Some(ev) if ev.thr1_limit >= p.thr1 && ev.edge_limit >= radius && ev.thr2_limit >= p.thr2 => ev.clone(),
            previous => {
                let (t1, r) =
                    previous.map_or((p.thr1, radius), |ev| (ev.thr1_limit.max(p.thr1), ev.edge_limit.max(radius)));
                // Room for the critique's thr2 increases (A2.1, A2.3) without recomputing.
                let t2 = previous.map_or(0.0, |ev| ev.thr2_limit).max(p.thr2 * EVIDENCE_THR2_HEADROOM);
                let background: &[[u8; 3]] = if s.refinements.background_colors {
                    self.background.get_or_insert_with(|| background_palette(frame, s.px_per_d))
                } else {
                    &[]
                };
                let rivals = Rivals {
                    harness: &s.all_colors,
                    background,
                    shading_rays: s.refinements.shading_rays,
                    deep_shadows: s.refinements.deep_shadows,
                    mixed_pixels: s.refinements.mixed_pixels,
                    thr2_limit: Some(t2),
                };
                let ev = Rc::new(color_evidence(frame, color, &rivals, t1, r, previous.map(|ev| ev.as_ref())));
                self.evidence.insert(color, ev.clone());
                ev
            }
        };
        let m = segment_with(frame, &ev, p.thr1, p.thr2, p.thr3, s.px_per_d);
        let same = self.distinct.entry(fingerprint(&m)).or_default();
        let m = match same.iter().find(|k| k.data == m.data) {
            Some(known) => known.clone(),
            None => {
                let m = Rc::new(m);
                same.push(m.clone());
                m
            }
        };
        self.masks.insert(key, m.clone());
        m
    }
}

/// BWP (Section 3.3, Algorithm 2) on `mask`, which must be one of `cache`'s masks.
fn run_bwp(
    mask: &Mask,
    frame: &Frame,
    cable: &CableRequest,
    p: &Params,
    s: &EngineSettings,
    cache: &mut Cache,
) -> Attempt {
    let start = Point::new(cable.start[0], cable.start[1]);
    let x_max = (start.x + cable.length_px.unwrap_or(f64::INFINITY)).min((frame.width - 1) as f64);
    let cfg = BwpConfig {
        propagation: PropagationConfig {
            depth: p.ws_depth,
            half_height: p.ws_half_height,
            mpc_max: p.mpc_max,
            direction: -1.0,
            x_stop: frame.x_min as f64,
            x_stop_is_border: true,
            max_arc: f64::INFINITY,
            max_turn_deg: max_turn_deg(&s.refinements),
            cable_width: s.px_per_d,
            refinements: s.refinements,
        },
        x_min: frame.x_min,
        x_max: x_max.max(0.0) as usize,
        n_same_color: cables_of_color(cable.color, &s.all_colors),
        px_per_mm: s.px_per_mm,
    };
    // The mask is the cache's own (one per distinct content), so its address names it; the
    // rest of `cfg` is the same for every cable of the image.
    let key = (
        mask as *const Mask as usize,
        [p.ws_depth.to_bits(), p.ws_half_height.to_bits(), u64::from(p.mpc_max), cfg.n_same_color as u64],
        cfg.x_max,
    );
    let merged = cache.lines.entry(key).or_insert_with(|| Rc::new(merged_lines(mask, &cfg))).clone();
    let start_aware = s.refinements.start_aware_choice.then_some(StartAwareChoice {
        tolerance: START_AWARE_TOLERANCE_D * s.px_per_d,
        reach: START_AWARE_REACH_MM * s.px_per_mm,
        min_share: START_AWARE_MIN_SHARE,
    });
    let other_starts =
        if s.refinements.exclusive_lines { other_starts_of_color(cable.color, start, s) } else { vec![] };
    let rules =
        ChoiceRules { start_aware, other_starts, real_head_run: s.refinements.real_heads.then_some(REAL_HEAD_RUN) };
    let candidates: Vec<MergedLine> = if cable.avoid.is_empty() {
        (*merged).clone()
    } else {
        merged.iter().filter(|m| !follows_avoided(&m.points, cable, s.px_per_d)).cloned().collect()
    };
    let r = choose_line_with(candidates, start, cfg.n_same_color, cable.seed, &rules);
    let tolerance = BWP_START_TOLERANCE_MM * s.px_per_mm;
    let lines: Vec<Vec<Point>> = if s.debug { r.merged.iter().map(|m| m.points.clone()).collect() } else { vec![] };
    match r.chosen {
        Some((line, fit)) => {
            // The line's reach is judged before any extension (bwp_reach).
            let reach = line.points.iter().map(|q| q.x).fold(f64::NEG_INFINITY, f64::max) - start.x;
            let bridged = if s.refinements.bridge_start {
                bridge_from_start(mask, start, &line.points, &cfg.propagation, s.px_per_d, cable.seed)
            } else {
                None
            };
            let (points, fit, start_error) = match bridged {
                Some((points, fit)) => {
                    let err = (fit.eval(start.x) - start.y).abs();
                    (points, fit, err)
                }
                None => (line.points, fit, r.start_error),
            };
            let (skeleton, fit) =
                if s.refinements.extend_to_border && frame.valid.is_none() && x_max >= (frame.width - 1) as f64 {
                    extend_to_border(mask, points, fit, x_max, &cfg.propagation, cable.seed)
                } else {
                    (points, fit)
                };
            Attempt {
                // Beyond the paper (`Refinements::bwp_reach`): like FWP's success, the line must
                // also reach `BWP_REACH_SHARE` of the analysed length.
                success: start_error <= tolerance
                    && (!s.refinements.bwp_reach || reach >= BWP_REACH_SHARE * (x_max - start.x)),
                init_ok: true,
                mp: line.invented.iter().filter(|&&v| v).count() as u32,
                mpc: 0,
                captured: r.captured,
                start_error: Some(start_error),
                windows: vec![],
                lines,
                fit: Some(fit),
                x_from: start.x,
                skeleton,
            }
        }
        None => Attempt::nothing(start.x, true, lines),
    }
}

/// `Refinements::bwp_reach`: the share of the analysed length a BWP line must reach to be
/// accepted without the critique. FWP's success (authors' code) asks 70 %; a BWP line that
/// stops between 70 and 75 % has usually lost the cable to a colour it was mistaken for
/// (our choice: dev 0–79 −1, `wh1_multicolor` c6 found).
pub const BWP_REACH_SHARE: f64 = 0.75;

/// `Refinements::real_heads`: consecutive segmented points that mark where a line's head is real.
const REAL_HEAD_RUN: usize = 3;

/// `Refinements::exclusive_lines`: the theoretical starts of the other cables of `color`.
fn other_starts_of_color(color: [u8; 3], own: Point, s: &EngineSettings) -> Vec<Point> {
    s.all_colors
        .iter()
        .zip(&s.all_starts)
        .map(|(&c, o)| (c, Point::new(o[0], o[1])))
        .filter(|&(c, o)| same_color(c, color) && o.dist(own) > 0.5)
        .map(|(_, o)| o)
        .collect()
}

/// `Refinements::bridge_start`: how far past the line's first point the bridge may meet it (diameters).
const BRIDGE_REACH_D: f64 = 25.0;
/// `Refinements::bridge_start`: the cable must be segmented this close to the start (diameters);
/// FWP's wider search (`START_SEARCH_DIAMETERS`) finds a neighbour when the start is hidden.
const BRIDGE_START_D: f64 = 1.5;
/// `Refinements::bridge_start`: the bridge meets the line when it passes this close (diameters).
const BRIDGE_MEET_D: f64 = 0.5;

/// `Refinements::bridge_start`: a BWP line that begins well after the start leaves the
/// stretch to the connector to the polynomial's extrapolation, which can land on another
/// slot. The start is known, so FWP (Section 3.2) is run from it; when its skeleton meets
/// the line within `BRIDGE_REACH_D` of the line's beginning, the two are spliced there and
/// refitted. Otherwise the line is left as it was.
fn bridge_from_start(
    mask: &Mask,
    start: Point,
    line: &[Point],
    backward: &PropagationConfig,
    px_per_d: f64,
    seed: u64,
) -> Option<(Vec<Point>, Polynomial)> {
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
fn nearest_segment(pl: &[Point], p: Point) -> Option<(usize, f64)> {
    if pl.len() == 1 {
        return Some((0, pl[0].dist(p)));
    }
    pl.windows(2).enumerate().map(|(i, w)| (i, segment_dist2(p, w[0], w[1]).sqrt())).min_by(|a, b| a.1.total_cmp(&b.1))
}

/// `Refinements::extend_to_border`: a BWP line starts at its farthest seed, so a cable hidden
/// over its last stretch before the image border ends early. From the line's far end the
/// propagation continues forward (inventing through the occlusion, Section 3.2); only when
/// it reaches the image border is the extension kept, and the curve refitted. Only for
/// axis-aligned frames, whose x end is the photo's border.
fn extend_to_border(
    mask: &Mask,
    points: Vec<Point>,
    fit: Polynomial,
    x_max: f64,
    backward: &PropagationConfig,
    seed: u64,
) -> (Vec<Point>, Polynomial) {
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

/// `Refinements::forward_fallback`: BWP start error beyond which FWP is asked (diameters).
const FALLBACK_START_ERROR_D: f64 = 3.0;

/// `Refinements::forward_check`: FWP must capture this share more pixels than BWP's line.
const FORWARD_CHECK_MARGIN: f64 = 0.05;

/// `Refinements::forward_check`: BWP's chosen line against FWP (Section 3.2) run from the
/// known start on the same mask. A line that captures fewer of the mask's pixels than the
/// propagation from the start, which must succeed on its own terms, has left the cable
/// somewhere (a neighbour's head, a swap at a crossing).
fn forward_check_prefers(forward: &Attempt, backward: &Attempt) -> bool {
    forward.success
        && forward.fit.is_some()
        && forward.captured as f64 > (1.0 + FORWARD_CHECK_MARGIN) * backward.captured as f64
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

/// `Refinements::start_aware_choice`: a line this close to the start (diameters) is taken
/// from beyond the n largest when none of those is.
const START_AWARE_TOLERANCE_D: f64 = 2.0;
/// `Refinements::start_aware_choice`: the line must reach this close to the start's x (mm).
const START_AWARE_REACH_MM: f64 = 15.0;
/// `Refinements::start_aware_choice`: and hold this share of the pixels of the smallest of the n.
const START_AWARE_MIN_SHARE: f64 = 0.4;

/// `Refinements::local_fit`: the polynomial must stay within this many diameters of every skeleton point.
const LOCAL_FIT_TRIGGER: f64 = 0.5;
/// `Refinements::local_fit`: half the span of the local regression, diameters.
const LOCAL_FIT_HALF_WIDTH_D: f64 = 5.0;
/// `Refinements::local_fit_span`: the spans the cross-validation chooses among, diameters.
const LOCAL_FIT_SPANS_D: [f64; 3] = [5.0, 3.0, 0.0];

/// The fitted curve from the start's x to the skeleton's end, cut at the analysed arc length.
fn output_polyline(a: &Attempt, cable: &CableRequest, px_per_d: f64, refinements: &Refinements) -> Vec<Point> {
    let local_fit = refinements.local_fit;
    let half_width = LOCAL_FIT_HALF_WIDTH_D * px_per_d;
    let (Some(fit), Some(last)) = (&a.fit, a.skeleton.iter().map(|p| p.x).reduce(f64::max)) else {
        return vec![];
    };
    // Half a diameter between points keeps the contract's "at most one diameter" after mapping.
    let step = px_per_d * 0.5;
    let x1 = last.max(a.x_from);
    let spans: Vec<f64> = if refinements.local_fit_span {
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
    if refinements.anchor_start {
        anchor_at_start(&mut pts, a, cable, px_per_d);
    }
    if let Some(limit) = cable.length_px {
        let mut acc = 0.0;
        let mut cut = pts.len();
        for i in 1..pts.len() {
            acc += pts[i].dist(pts[i - 1]);
            if acc > limit {
                cut = i;
                break;
            }
        }
        pts.truncate(cut);
    }
    pts
}

/// `Refinements::anchor_start`: the curve is only extrapolated between the start and the
/// first skeleton point (an occluded start, or BWP lines that end before the connector); the
/// start point is known, so that stretch is bent smoothly onto it. Offsets beyond
/// `ANCHOR_MAX_D` diameters are left alone: the line is then more likely another cable.
fn anchor_at_start(pts: &mut [Point], a: &Attempt, cable: &CableRequest, px_per_d: f64) {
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

fn to_arr(p: &[Point]) -> Vec<[f64; 2]> {
    p.iter().map(|q| [q.x, q.y]).collect()
}

/// Cables of `color` in the harness (n in Algorithm 2 and Table 3).
fn cables_of_color(color: [u8; 3], all: &[[u8; 3]]) -> usize {
    all.iter().filter(|&&c| same_color(c, color)).count().max(1)
}

/// `Refinements::support_check`: an estimate with a larger share of its curve unsupported
/// by its mask is estimated again (our choice on scenes 0–79: 0.1 to 0.25 gained alike, and
/// the higher the share, the fewer cables pay for a second estimate).
const SUPPORT_CHECK_SHARE: f64 = 0.25;
/// `Refinements::support_check`: the estimates again start from the initial parameters with
/// one of Table 3's colour-filter actions applied, thr1 lowered (A1.2) and raised (A2.2): the
/// two worth most alone on scenes 0–79; A1.1 and A2.1 as well added little and cost time.
const SUPPORT_CHECK_ACTIONS: [critique::Action; 2] = [critique::Action::A1_2, critique::Action::A2_2];

/// Estimates one cable (Fig. 2), with or without the self-critique, telling `on_iteration` about every critique iteration as it ends
/// (the app shows progress per iteration).
pub fn estimate_cable_observed(
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    on_iteration: &mut dyn FnMut(&IterationRecord),
) -> CableEstimate {
    let first = estimate_critiqued(frame, cable, s, cache, on_iteration);
    if !s.refinements.support_check {
        return first;
    }
    // `Refinements::support_check`: a curve running over unsegmented pixels has likely left
    // its cable; of the estimates from each alternative start, the best supported answers.
    let Some(mut best_share) = unsupported(&first, frame, cable, s, cache) else { return first };
    if best_share <= SUPPORT_CHECK_SHARE {
        return first;
    }
    let initial = s.initial.unwrap_or_else(|| Params::initial(s.px_per_d));
    let unchecked = Refinements { support_check: false, ..s.refinements };
    let from_params = SUPPORT_CHECK_ACTIONS.iter().map(|&action| EngineSettings {
        initial: Some(critique::apply(action, &initial, s.px_per_d)),
        refinements: unchecked,
        ..s.clone()
    });
    // Last, for BWP: FWP from the known start, with its critique (+1 BWP-C cable on scenes
    // 0–79, +6 over 40–59 and 80–159, which decided keeping it).
    let from_start = (s.algorithm == Algorithm::Bwp).then(|| EngineSettings {
        algorithm: Algorithm::Fwp,
        refinements: unchecked,
        ..s.clone()
    });
    let mut best = first;
    for again in from_params.chain(from_start) {
        let e = estimate_critiqued(frame, cable, &again, cache, on_iteration);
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

/// `Refinements::support_check`: the unsupported share of an estimate's curve on the mask of
/// its returned iteration (None when it has no curve).
fn unsupported(
    e: &CableEstimate,
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
) -> Option<f64> {
    let it = e.chosen_iteration?;
    if e.status == Status::Failed || e.polyline.len() < 2 {
        return None;
    }
    let mask = cache.mask(frame, cable.color, &e.iterations[it].params, s);
    let curve: Vec<Point> = e.polyline.iter().map(|p| Point::new(p[0], p[1])).collect();
    Some(critique::unsupported_share(&mask, &curve))
}

/// The critique loop (Fig. 2) with the BWP refinements that follow it.
fn estimate_critiqued(
    frame: &Frame,
    cable: &CableRequest,
    s: &EngineSettings,
    cache: &mut Cache,
    on_iteration: &mut dyn FnMut(&IterationRecord),
) -> CableEstimate {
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
        // `Refinements::best_iteration`: an iteration worse than the one before is reverted.
        let reverted = s.refinements.best_iteration && previous.is_some_and(|(pq, _)| q < pq - 1e-9);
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
        // The paper returns the last estimation; `Refinements::best_iteration` the best.
        if has_estimate && (!s.refinements.best_iteration || best.as_ref().is_none_or(|(bq, _, _)| q > *bq)) {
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
    if let (Some((_, it, a)), Algorithm::Bwp, true) = (&mut best, s.algorithm, s.refinements.forward_check) {
        let p = iterations[*it].params;
        let mask = cache.mask(frame, cable.color, &p, s);
        let forward = run_fwp(&mask, frame, cable, &p, s);
        if forward_check_prefers(&forward, a) && !follows_avoided(&forward.skeleton, cable, s.px_per_d) {
            *a = forward;
            forward_taken = true;
        }
    }
    // `Refinements::forward_fallback`: an accepted BWP line that misses the start by more
    // than `FALLBACK_START_ERROR_D` diameters is likely a neighbour's; FWP with its own
    // critique, which starts at the known start, answers instead when it is accepted.
    if s.refinements.forward_fallback && s.algorithm == Algorithm::Bwp && accepted && !forward_taken {
        let missed = best
            .as_ref()
            .and_then(|(_, it, _)| iterations[*it].start_error)
            .is_some_and(|e| e > FALLBACK_START_ERROR_D * s.px_per_d);
        if missed {
            let fwp = EngineSettings { algorithm: Algorithm::Fwp, ..s.clone() };
            let forward = estimate_critiqued(frame, cable, &fwp, cache, on_iteration);
            if forward.status == Status::Ok {
                let followed = forward.skeleton.iter().map(|p| Point::new(p[0], p[1])).collect::<Vec<_>>();
                if !follows_avoided(&followed, cable, s.px_per_d) {
                    return forward;
                }
            }
        }
    }
    match best {
        Some((_, it, a)) => {
            let mut polyline = output_polyline(&a, cable, s.px_per_d, &s.refinements);
            if s.refinements.centre_snap && polyline.len() >= 2 {
                let mask = cache.mask(frame, cable.color, &iterations[it].params, s);
                polyline = centring::snap_to_mask_centre(&polyline, &mask, s.px_per_d);
            }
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
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attempt(skeleton: Vec<Point>, fit: Polynomial, x_from: f64) -> Attempt {
        Attempt { skeleton, fit: Some(fit), success: true, ..Attempt::nothing(x_from, true, vec![]) }
    }

    fn request(start: [f64; 2]) -> CableRequest {
        CableRequest { id: "c1".into(), color: [0, 0, 0], start, length_px: None, seed: 1, avoid: vec![] }
    }

    #[test]
    fn extend_to_border_continues_a_line_hidden_before_the_border_and_nothing_else() {
        use crate::test_support::{cfg, draw};
        let f = |x: f64| 30.0 + 0.05 * x;
        let mut m = Mask::new(200, 60);
        draw(&mut m, 0, 180, 4.0, f); // hidden over the last 20 px
        let line: Vec<Point> = (0..23).map(|i| Point::new(i as f64 * 8.0, f(i as f64 * 8.0))).collect();
        let fit = fitting::fit_order(&line, 1).unwrap();
        let mut back = cfg(200);
        back.direction = -1.0;
        let (ext, refit) = extend_to_border(&m, line.clone(), fit.clone(), 199.0, &back, 1);
        assert!(ext.last().unwrap().x >= 198.0, "reaches the border");
        assert!((refit.eval(195.0) - f(195.0)).abs() < 1.0);
        // When the cable simply ends well before the border, nothing is added.
        let mut short = Mask::new(300, 60);
        draw(&mut short, 0, 180, 4.0, f);
        let (same, _) = extend_to_border(&short, line.clone(), fit, 299.0, &back, 1);
        assert_eq!(same.len(), line.len());
    }

    #[test]
    fn bridge_replaces_a_wrong_head_by_the_path_from_the_start_and_leaves_an_unmet_line() {
        use crate::test_support::{cfg, draw};
        // The cable runs along y = 30 from the start at x = 0; the BWP line reached the
        // connector along a wrong diagonal from (0, 50) and joins the cable at x = 40.
        let mut m = Mask::new(300, 80);
        draw(&mut m, 0, 300, 4.0, |_| 30.0);
        let mut line: Vec<Point> = (0..6).map(|i| Point::new(i as f64 * 8.0, 50.0 - 0.5 * i as f64 * 8.0)).collect();
        line.extend((6..37).map(|i| Point::new(i as f64 * 8.0, 30.0)));
        let mut back = cfg(300);
        back.direction = -1.0;
        let start = Point::new(0.0, 30.0);
        let (spliced, fit) = bridge_from_start(&m, start, &line, &back, 4.0, 1).expect("the bridge meets the line");
        assert!(spliced.iter().all(|p| (p.y - 30.0).abs() < 1.0), "the diagonal head is gone");
        assert!(spliced.windows(2).all(|w| w[0].x < w[1].x));
        assert!((fit.eval(0.0) - 30.0).abs() < 1.0);
        // A line the path from the start never meets (another cable) is left alone.
        let other: Vec<Point> = (0..37).map(|i| Point::new(i as f64 * 8.0, 60.0)).collect();
        assert!(bridge_from_start(&m, start, &other, &back, 4.0, 1).is_none());
    }

    #[test]
    fn share_near_measures_how_much_of_a_curve_follows_another() {
        let along = |y: f64, n: usize| (0..n).map(|i| Point::new(i as f64 * 8.0, y)).collect::<Vec<_>>();
        let other = along(20.0, 10);
        assert_eq!(share_near(&along(22.0, 10), &other, 4.0), 1.0);
        assert_eq!(share_near(&along(30.0, 10), &other, 4.0), 0.0);
        // Half of a twice-as-long curve runs beside it: a share of one half, not "follows".
        let half = share_near(&along(21.0, 20), &other, 4.0);
        assert!((half - 0.5).abs() < 0.06, "{half}");
        let mut cable = request([0.0, 20.0]);
        cable.avoid = vec![other.iter().map(|p| [p.x, p.y]).collect()];
        assert!(follows_avoided(&along(21.0, 10), &cable, 4.0));
        assert!(!follows_avoided(&along(40.0, 10), &cable, 4.0));
        // Two cables running side by side, one diameter apart, do not follow each other.
        assert!(!follows_avoided(&along(24.0, 10), &cable, 4.0));
    }

    #[test]
    fn shared_run_is_the_longest_stretch_on_the_other_curve() {
        let other: Vec<Point> = (0..=20).map(|i| Point::new(i as f64 * 10.0, 50.0)).collect();
        // On the other curve from x = 40 to x = 120, off it before and after.
        let points: Vec<Point> = (0..=20)
            .map(|i| i as f64 * 10.0)
            .map(|x| Point::new(x, if (40.0..=120.0).contains(&x) { 51.0 } else { 60.0 }))
            .collect();
        assert_eq!(shared_run(&points, &other, 2.0), 80.0);
        // A curve beside it one diameter (4 px) away shares nothing at half a diameter.
        let beside: Vec<Point> = other.iter().map(|p| Point::new(p.x, p.y + 4.0)).collect();
        assert_eq!(shared_run(&beside, &other, 2.0), 0.0);
    }

    #[test]
    fn forward_check_takes_fwp_only_when_it_succeeds_and_captures_clearly_more() {
        let line: Vec<Point> = (0..10).map(|i| Point::new(i as f64 * 8.0, 20.0)).collect();
        let fit = fitting::fit_order(&line, 1).unwrap();
        let with =
            |captured: usize, success: bool| Attempt { captured, success, ..attempt(line.clone(), fit.clone(), 0.0) };
        let backward = with(500, true);
        assert!(forward_check_prefers(&with(600, true), &backward));
        assert!(!forward_check_prefers(&with(510, true), &backward), "within the margin: BWP stays");
        assert!(!forward_check_prefers(&with(900, false), &backward), "FWP that did not succeed is no check");
        assert!(!forward_check_prefers(
            &Attempt { captured: 900, success: true, ..Attempt::nothing(0.0, true, vec![]) },
            &backward
        ));
    }

    #[test]
    fn anchor_bends_the_extrapolated_stretch_onto_the_start_and_leaves_the_rest() {
        // Skeleton from x = 40 (the first 40 px occluded), fitted line y = 50; the start is at y = 56.
        let skeleton: Vec<Point> = (0..20).map(|i| Point::new(40.0 + 8.0 * i as f64, 50.0)).collect();
        let fit = fitting::fit_order(&skeleton, 1).unwrap();
        let a = attempt(skeleton, fit, 0.0);
        let cable = request([0.0, 56.0]);
        let plain = output_polyline(&a, &cable, 4.0, &Refinements::default());
        let anchored = output_polyline(&a, &cable, 4.0, &Refinements { anchor_start: true, ..Refinements::default() });
        assert!((plain[0].y - 50.0).abs() < 1e-6);
        assert!((anchored[0].y - 56.0).abs() < 1e-6, "starts at the start point");
        let y_at =
            |pts: &[Point], x: f64| pts.iter().min_by(|p, q| (p.x - x).abs().total_cmp(&(q.x - x).abs())).unwrap().y;
        assert!(y_at(&anchored, 20.0) > 50.0 && y_at(&anchored, 20.0) < 56.0, "blends over the gap");
        assert!((y_at(&anchored, 60.0) - 50.0).abs() < 1e-6, "beyond the first skeleton point + 3 D: unchanged");
        // An offset of more than 4 D is another cable's line: no anchoring.
        let far = output_polyline(
            &a,
            &request([0.0, 70.0]),
            4.0,
            &Refinements { anchor_start: true, ..Refinements::default() },
        );
        assert!((far[0].y - 50.0).abs() < 1e-6);
    }

    #[test]
    fn bwp_reach_sends_a_line_that_stops_at_73_percent_to_the_critique() {
        use crate::test_support::draw;
        // One cable from the connector (x = 0) that the mask loses at x = 146 of 199: 73 %
        // of the analysed length, enough for the authors' 70 % and short of `BWP_REACH_SHARE`.
        let (w, h) = (200, 60);
        let mut m = Mask::new(w, h);
        draw(&mut m, 0, 146, 4.0, |_| 30.0);
        let frame =
            Frame { width: w, height: h, rgb: vec![0; w * h * 3], edge_dist: vec![0.0; w * h], valid: None, x_min: 0 };
        let settings = |bwp_reach| EngineSettings {
            px_per_d: 4.0,
            px_per_mm: 4.0,
            algorithm: Algorithm::Bwp,
            critique: true,
            all_colors: vec![[0, 0, 0]],
            all_starts: vec![[0.0, 30.0]],
            debug: false,
            initial: None,
            refinements: Refinements { bwp_reach, ..Refinements::default() },
        };
        let p = Params::initial(4.0);
        let run =
            |bwp_reach| run_bwp(&m, &frame, &request([0.0, 30.0]), &p, &settings(bwp_reach), &mut Cache::default());
        let reaching = run(true);
        assert!(reaching.fit.is_some() && reaching.start_error.unwrap() < 4.0, "the line is found and meets the start");
        assert!(!reaching.success, "73 % is short of the required reach");
        assert!(run(false).success, "without bwp_reach the start alone decides");
    }
}
