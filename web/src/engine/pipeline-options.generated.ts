// Generated from wasm-core/src/options.rs by `npm run gen:options`; do not edit.
// The core's tests fail when this file differs from what they generate.

export type PreprocessingOptions = { 
/**
 * One of every mirror pair of photos has its rows flipped after the quarter turns, so a
 * photo and its mirror image reach the engine as one input (`flipsRows`). Off in the
 * paper's method, which works on the photo as given: on the authors' photos, flipped,
 * it scored 6 instead of 13 of 20 cables (BWP-C).
 */
mirror_canonical: boolean, };

export type Shading = "off" | "rays" | "rays_deeper_rivals";

export type SegmentationOptions = { 
/**
 * Algorithm 1's thr2 also rejects pixels closer to one of the background's own colours
 * (`segmentation::background_palette`) than to the cable's.
 */
background_colors: boolean, 
/**
 * How thr2 measures a pixel's distance to a colour.
 */
shading: Shading, 
/**
 * Algorithm 1's thr2 also rejects pixels closer to a blend of two rival colours (the
 * blurred border of another cable over the background or over a third cable) than to
 * the cable's colour (`segmentation::Rivals::mixed_pixels`).
 */
mixed_pixels: boolean, };

export type Connectivity = "off" | "prefer" | "prefer_and_follow_bends";

export type TravelDirection = "two_points" | "smoothed";

export type Candidates = "pixels" | "runs" | "runs_and_ribbons" | "ribbon_lanes";

export type LineAssignment = "off" | "again" | "again_then_forward" | "global";

export type PropagationOptions = { 
/**
 * Which points of a window's border are its candidates.
 */
candidates: Candidates, 
/**
 * Whether a candidate's connection to the current point inside the window counts.
 */
connectivity: Connectivity, 
/**
 * Steps may turn up to `WIDER_TURN_DEG` before the direction point replaces them.
 */
wider_turns: boolean, 
/**
 * How the direction of travel is taken.
 */
direction: TravelDirection, };

export type LineChoiceOptions = { 
/**
 * When none of the n largest lines passes near the start, a smaller line that does is
 * taken (`backward::StartAwareChoice`).
 */
start_aware_choice: boolean, 
/**
 * A BWP line succeeds only when it also reaches `BWP_REACH_SHARE` of the analysed
 * length, so the critique retunes lines that stop early.
 */
bwp_reach: boolean, 
/**
 * The choice judges each line without the points before its first run of
 * `REAL_HEAD_RUN` segmented points (`backward::trim_invented_head`); the chosen line is
 * kept whole.
 */
real_heads: boolean, };

export type LocalFit = "off" | "fixed_span" | "span_by_cross_validation";

export type OutputCurveOptions = { 
/**
 * Where the single polynomial misses the skeleton.
 */
local_fit: LocalFit, 
/**
 * The curve is bent onto the known start point over the stretch before the first
 * skeleton point, where it would otherwise be extrapolated.
 */
anchor_start: boolean, 
/**
 * The curve is moved across itself onto the centre of its own mask where the mask shows
 * one cable within `SNAP_REACH_D` (`centring::snap_to_mask_centre`).
 */
centre_snap: boolean, };

export type CritiqueReturns = "last" | "best";

export type CritiqueOptions = { 
/**
 * Which iteration the critique loop returns.
 */
returns: CritiqueReturns, };

export type SecondOpinionOptions = { 
/**
 * BWP: FWP is also run from the start on the returned iteration's mask, and taken when
 * it succeeds and captures `FORWARD_CHECK_MARGIN` more pixels.
 */
forward_check: boolean, 
/**
 * BWP: an accepted line that misses the start by more than `FALLBACK_START_ERROR_D`
 * gives way to FWP with its own critique from the known start, when that is accepted.
 */
forward_fallback: boolean, 
/**
 * An estimate whose curve runs over unsegmented pixels for more than
 * `SUPPORT_CHECK_SHARE` of its length is estimated again from the initial parameters
 * moved by `SUPPORT_CHECK_ACTIONS` (and, for BWP, by FWP from the start); the estimate
 * best supported by its own mask answers (`critique::unsupported_share`).
 */
support_check: boolean, 
/**
 * BWP: a line that begins well after the start is reached from the start by FWP and
 * spliced instead of extrapolated to the connector.
 */
bridge_start: boolean, 
/**
 * BWP: a line that ends short of the image border is continued forward through an
 * occlusion when that reaches the border.
 */
extend_to_border: boolean, 
/**
 * BWP with repeated colours: claims of cables of one colour on one curve are resolved by
 * confidence, surest first (`pipeline::harness`).
 */
line_assignment: LineAssignment, 
/**
 * A cable that leaves the y(x) model past the fan-out (a loop, a U-turn) is continued by
 * the free-cable tracker (`pipeline::free_tail`; issue 16).
 */
free_tails: boolean, };

export type VerdictOptions = { 
/**
 * A cable the critique accepts is `ok` only when its curve also runs on its own mask
 * (at most `SUPPORT_CHECK_SHARE` of it off, the support check's limit, not tuned) and
 * does not share a stretch with another cable of its colour, and its `confidence` is at
 * least `pipeline::OK_CONFIDENCE`; else `uncertain`.
 */
supported_ok: boolean, };

export type PipelineOptions = { preprocessing: PreprocessingOptions, segmentation: SegmentationOptions, propagation: PropagationOptions, line_choice: LineChoiceOptions, output_curve: OutputCurveOptions, critique: CritiqueOptions, second_opinions: SecondOpinionOptions, verdict: VerdictOptions, };

export type Refinement = "mirror_canonical" | "background_colors" | "shading_rays" | "deep_shadows" | "mixed_pixels" | "run_candidates" | "ribbon_axes" | "ribbon_lanes" | "connected_candidates" | "connected_turns" | "wider_turns" | "smoothed_direction" | "start_aware_choice" | "bwp_reach" | "real_heads" | "local_fit" | "local_fit_span" | "anchor_start" | "centre_snap" | "best_iteration" | "forward_check" | "forward_fallback" | "support_check" | "bridge_start" | "extend_to_border" | "line_assignment" | "assignment_forward" | "assignment_global" | "supported_verdict" | "free_tails";

export type Params = { 
/**
 * Colour filter: maximum per-channel difference to the reference (Algorithm 1, line 11).
 */
thr1: number, 
/**
 * Colour filter: reject a pixel when another harness colour is `thr2` times closer (Algorithm 1, line 17).
 */
thr2: number, 
/**
 * Edge dilation factor: the disc radius is `thr3 · px/D / 2` (Algorithm 1, line 26; the paper leaves the formula open).
 */
thr3: number, 
/**
 * Evaluation window depth along the cable, px (Section 3.2; authors' code: 2 px/D).
 */
ws_depth: number, 
/**
 * Evaluation window half-height across the cable, px (authors' code: 1.5 px/D).
 */
ws_half_height: number, 
/**
 * Maximum consecutive windows with no segmented pixel before the DLO is taken to end (mpc_max, Section 3.2).
 */
mpc_max: number, 
/**
 * Maximum total windows with no segmented pixel before the segmentation is judged too restrictive (mp_max, Table 3).
 */
mp_max: number, };

export type CannySettings = { low: number, high: number, };

/** Every change on: the best measured pipeline, the default. */
export const BEST_PIPELINE: PipelineOptions = {
  "preprocessing": {
    "mirror_canonical": true
  },
  "segmentation": {
    "background_colors": true,
    "shading": "rays_deeper_rivals",
    "mixed_pixels": true
  },
  "propagation": {
    "candidates": "ribbon_lanes",
    "connectivity": "prefer_and_follow_bends",
    "wider_turns": true,
    "direction": "smoothed"
  },
  "line_choice": {
    "start_aware_choice": true,
    "bwp_reach": true,
    "real_heads": true
  },
  "output_curve": {
    "local_fit": "span_by_cross_validation",
    "anchor_start": true,
    "centre_snap": true
  },
  "critique": {
    "returns": "best"
  },
  "second_opinions": {
    "forward_check": true,
    "forward_fallback": true,
    "support_check": true,
    "bridge_start": true,
    "extend_to_border": true,
    "line_assignment": "global",
    "free_tails": true
  },
  "verdict": {
    "supported_ok": true
  }
};

/** The paper's method: every change off. */
export const PAPER_PIPELINE: PipelineOptions = {
  "preprocessing": {
    "mirror_canonical": false
  },
  "segmentation": {
    "background_colors": false,
    "shading": "off",
    "mixed_pixels": false
  },
  "propagation": {
    "candidates": "pixels",
    "connectivity": "off",
    "wider_turns": false,
    "direction": "two_points"
  },
  "line_choice": {
    "start_aware_choice": false,
    "bwp_reach": false,
    "real_heads": false
  },
  "output_curve": {
    "local_fit": "off",
    "anchor_start": false,
    "centre_snap": false
  },
  "critique": {
    "returns": "last"
  },
  "second_opinions": {
    "forward_check": false,
    "forward_fallback": false,
    "support_check": false,
    "bridge_start": false,
    "extend_to_border": false,
    "line_assignment": "off",
    "free_tails": false
  },
  "verdict": {
    "supported_ok": false
  }
};

/** The changes by name, for `--without`. */
export const REFINEMENTS: readonly Refinement[] = ['mirror_canonical', 'background_colors', 'shading_rays', 'deep_shadows', 'mixed_pixels', 'run_candidates', 'ribbon_axes', 'ribbon_lanes', 'connected_candidates', 'connected_turns', 'wider_turns', 'smoothed_direction', 'start_aware_choice', 'bwp_reach', 'real_heads', 'local_fit', 'local_fit_span', 'anchor_start', 'centre_snap', 'best_iteration', 'forward_check', 'forward_fallback', 'support_check', 'bridge_start', 'extend_to_border', 'line_assignment', 'assignment_forward', 'assignment_global', 'supported_verdict', 'free_tails'];

/** Table 3's parameters before the critique retunes them, windows scaled to px/D (`params::Params::initial`). */
export function initialParams(pxPerD: number): Params {
  return { thr1: 60.0, thr2: 1.5, thr3: 1.0, ws_depth: 2.0 * pxPerD, ws_half_height: 1.5 * pxPerD, mpc_max: 5, mp_max: 10 };
}

/** Canny thresholds (`params::DEFAULT_CANNY`). */
export const DEFAULT_CANNY: CannySettings = {"low":20.0,"high":60.0};
