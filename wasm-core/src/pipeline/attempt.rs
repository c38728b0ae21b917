//! One attempt of Fig. 2's loop on one mask: FWP (Section 3.2) or BWP (Section 3.3,
//! Algorithm 2) with its fit, and what the critique needs to judge it.

use super::*;

/// BWP accepts its line when the fit passes within this distance of the start (authors' code).
pub const BWP_START_TOLERANCE_MM: f64 = 15.0;

/// FWP looks for its initial point within this many diameters of the theoretical one (our choice).
pub const START_SEARCH_DIAMETERS: f64 = 3.0;

/// The turn limit in force.
pub(super) fn max_turn_deg(o: &PropagationOptions) -> f64 {
    if o.wider_turns {
        WIDER_TURN_DEG
    } else {
        MAX_TURN_DEG
    }
}

/// One propagation outcome, whichever algorithm produced it.
pub(super) struct Attempt {
    pub(super) skeleton: Vec<Point>,
    pub(super) fit: Option<Polynomial>,
    pub(super) x_from: f64,
    pub(super) success: bool,
    pub(super) init_ok: bool,
    pub(super) mp: u32,
    pub(super) mpc: u32,
    pub(super) captured: usize,
    pub(super) start_error: Option<f64>,
    pub(super) windows: Vec<Window>,
    pub(super) lines: Vec<Vec<Point>>,
}

/// A kept invented tail (it reached the working frame's end) may run past the photo's own
/// border when the frame is rotated: the part outside the photo is not the cable.
pub(super) fn drop_invented_outside_photo(r: &mut crate::propagation::forward::Propagation, frame: &Frame) {
    if frame.valid.is_none() {
        return;
    }
    while r.points.len() > 1
        && r.invented.last() == Some(&true)
        && !frame.in_photo(*r.points.last().expect("non-empty"))
    {
        r.points.pop();
        r.invented.pop();
        r.windows.pop();
    }
}

impl Attempt {
    /// No estimate: FWP found no start (`init_ok` false), or BWP no line.
    pub(super) fn nothing(x_from: f64, init_ok: bool, lines: Vec<Vec<Point>>) -> Self {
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

pub(super) fn run_fwp(mask: &Mask, frame: &Frame, cable: &CableRequest, p: &Params, s: &EngineSettings) -> Attempt {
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
        max_turn_deg: max_turn_deg(&s.pipeline.propagation),
        cable_width: s.px_per_d,
        options: s.pipeline.propagation,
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

/// BWP (Section 3.3, Algorithm 2) on `mask`, which must be one of `cache`'s masks.
pub(super) fn run_bwp(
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
            max_turn_deg: max_turn_deg(&s.pipeline.propagation),
            cable_width: s.px_per_d,
            options: s.pipeline.propagation,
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
    let start_aware = s.pipeline.line_choice.start_aware_choice.then_some(StartAwareChoice {
        tolerance: START_AWARE_TOLERANCE_D * s.px_per_d,
        reach: START_AWARE_REACH_MM * s.px_per_mm,
        min_share: START_AWARE_MIN_SHARE,
    });
    let rules = ChoiceRules { start_aware, real_head_run: s.pipeline.line_choice.real_heads.then_some(REAL_HEAD_RUN) };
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
            let bridged = if s.pipeline.second_opinions.bridge_start {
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
            let (skeleton, fit) = if s.pipeline.second_opinions.extend_to_border
                && frame.valid.is_none()
                && x_max >= (frame.width - 1) as f64
            {
                extend_to_border(mask, points, fit, x_max, &cfg.propagation, cable.seed)
            } else {
                (points, fit)
            };
            Attempt {
                // Beyond the paper (`bwp_reach`): like FWP's success, the line must
                // also reach `BWP_REACH_SHARE` of the analysed length.
                success: start_error <= tolerance
                    && (!s.pipeline.line_choice.bwp_reach || reach >= BWP_REACH_SHARE * (x_max - start.x)),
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
