//! The tunable parameters of the system, with their initial values.

use serde::{Deserialize, Serialize};

/// Parameters the self-critique module retunes (Section 3.4, Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Colour filter: maximum per-channel difference to the reference (Algorithm 1, line 11).
    pub thr1: f64,
    /// Colour filter: reject a pixel when another harness colour is `thr2` times closer (Algorithm 1, line 17).
    pub thr2: f64,
    /// Edge dilation factor: the disc radius is `thr3 · px/D / 2` (Algorithm 1, line 26; the paper leaves the formula open).
    pub thr3: f64,
    /// Evaluation window depth along the cable, px (Section 3.2; authors' code: 2 px/D).
    pub ws_depth: f64,
    /// Evaluation window half-height across the cable, px (authors' code: 1.5 px/D).
    pub ws_half_height: f64,
    /// Maximum consecutive windows with no segmented pixel before the DLO is taken to end (mpc_max, Section 3.2).
    pub mpc_max: u32,
    /// Maximum total windows with no segmented pixel before the segmentation is judged too restrictive (mp_max, Table 3).
    pub mp_max: u32,
}

impl Params {
    /// Initial values: thr1 = 60 and thr2 = 1.5 as in the authors' code; thr3 = 1 fills a
    /// cable exactly from its two Canny borders; windows 2 × 1.5 px/D as in the authors' code.
    pub fn initial(px_per_d: f64) -> Self {
        Self {
            thr1: 60.0,
            thr2: 1.5,
            thr3: 1.0,
            ws_depth: 2.0 * px_per_d,
            ws_half_height: 1.5 * px_per_d,
            mpc_max: 5,
            mp_max: 10,
        }
    }
}

/// Changes beyond the paper, each off by default so the paper's method stays reproducible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Refinements {
    /// Window candidates are the midpoints of runs of segmented pixels (one per cable
    /// crossing the border) instead of every border pixel.
    pub run_candidates: bool,
    /// Prefer candidates connected to the current point through segmented pixels inside
    /// the window; unconnected ones only when none is (occlusions).
    pub connected_candidates: bool,
    /// The output curve is a local regression of the skeleton where the single polynomial
    /// misses it by more than `LOCAL_FIT_TRIGGER` diameters.
    #[serde(default)]
    pub local_fit: bool,
    /// The output curve is bent onto the known start point over the stretch before the
    /// first skeleton point, where it would otherwise be extrapolated.
    #[serde(default)]
    pub anchor_start: bool,
    /// BWP: when none of the n largest lines passes near the start, a smaller line that
    /// does is taken (`backward::StartAwareChoice`).
    #[serde(default)]
    pub start_aware_choice: bool,
    /// Algorithm 1's thr2 also rejects pixels closer to one of the background's own colours
    /// (`segmentation::background_palette`) than to the cable's.
    #[serde(default)]
    pub background_colors: bool,
    /// BWP succeeds only when its line also reaches 70 % of the analysed length, so the
    /// critique retunes lines that stop early.
    #[serde(default)]
    pub bwp_reach: bool,
    /// BWP: a line that ends short of the image border is continued forward through an
    /// occlusion when that reaches the border (`pipeline::second_opinions::extend_to_border`).
    #[serde(default)]
    pub extend_to_border: bool,
    /// Algorithm 1's thr2 measures distances to each colour's shading ray (the colour scaled
    /// by `segmentation::SHADING_RANGE`), so a shadowed pixel of one cable, or a cable's
    /// shadow on the background, is not taken for a darker cable of another hue.
    #[serde(default)]
    pub shading_rays: bool,
    /// BWP: a line that begins well after the start is reached from the start by FWP and
    /// spliced (`pipeline::second_opinions::bridge_from_start`) instead of extrapolated to the connector.
    #[serde(default)]
    pub bridge_start: bool,
    /// Algorithm 1's thr2 also rejects pixels closer to a blend of two rival colours (the
    /// blurred border of another cable over the background or over a third cable) than to
    /// the cable's colour (`segmentation::Rivals::mixed_pixels`).
    #[serde(default)]
    pub mixed_pixels: bool,
    /// BWP: a line whose fit passes closer to another same-coloured cable's start than to
    /// this one's is left to that cable unless all n largest are (`backward::ChoiceRules`).
    #[serde(default)]
    pub exclusive_lines: bool,
    /// BWP: the line choice judges each line without the points before its first run of
    /// segmented points (`backward::trim_invented_head`); the chosen line is kept whole.
    #[serde(default)]
    pub real_heads: bool,
    /// BWP: FWP is also run from the start on the returned iteration's mask, and taken when
    /// it succeeds and captures clearly more pixels (`pipeline::second_opinions::forward_check_prefers`).
    #[serde(default)]
    pub forward_check: bool,
    /// BWP with repeated colours: when two cables of one colour come out following one
    /// curve, the one whose line passes clearly farther from its start is estimated again
    /// with the other's curve to avoid (the driver's `resolveSharedCurves`;
    /// `pipeline::CableRequest::avoid`).
    #[serde(default)]
    pub distinct_lines: bool,
    /// With `local_fit`: the local regression's span is chosen by the same cross-validation
    /// among `pipeline::output::LOCAL_FIT_SPANS_D`, so tight waves are not smoothed flat.
    #[serde(default)]
    pub local_fit_span: bool,
    /// BWP: an accepted line that misses the start by more than three diameters gives way to
    /// FWP with its own critique from the known start, when that is accepted
    /// (`pipeline::second_opinions::FALLBACK_START_ERROR_D`).
    #[serde(default)]
    pub forward_fallback: bool,
    /// With `shading_rays`: the rival colours' rays reach deeper into shadow than the cable's
    /// own (`segmentation::DEEP_SHADOW_LOW`), so another cable's dark rims and cast shadow
    /// are not taken for a darker cable.
    #[serde(default)]
    pub deep_shadows: bool,
    /// An estimate whose curve runs over unsegmented pixels for more than
    /// `pipeline::second_opinions::SUPPORT_CHECK_SHARE` of its length is estimated again from the initial
    /// parameters moved by Table 3's `pipeline::second_opinions::SUPPORT_CHECK_ACTIONS` (and, for BWP, by FWP
    /// from the start when those are unsupported too); the estimate whose curve is best
    /// supported by its own mask answers (`critique::unsupported_share`).
    #[serde(default)]
    pub support_check: bool,
    /// With `connected_candidates`: a step turning more than the authors' 40° is followed,
    /// up to `forward::MAX_BEND_DEG`, when its candidate is connected to the current point in
    /// the window (a tight bend), instead of being replaced by the direction point.
    #[serde(default)]
    pub connected_turns: bool,
    /// Steps may turn up to `pipeline::WIDER_TURN_DEG` before the direction point replaces
    /// them (the authors' code: 40°).
    #[serde(default)]
    pub wider_turns: bool,
    /// The returned curve is moved across itself onto the centre of its own mask where the
    /// mask shows one cable within reach (`centring::snap_to_mask_centre`).
    #[serde(default)]
    pub centre_snap: bool,
    /// The critique returns its best iteration by `pipeline::quality`, and an action that
    /// made things worse is applied to the parameters before it instead (shown as
    /// `reverted`). The paper (Section 3.4, Fig. 2) returns the last estimation and always
    /// applies the next action to the current parameters. Our departure `best_iteration`.
    #[serde(default)]
    pub best_iteration: bool,
    /// The direction of travel is taken over the last three steps and clamped to ±75° of
    /// the propagation axis (`forward::travel_direction`). The paper (Section 3.2) takes the
    /// line through the two previous points. Our departure `smoothed_direction`.
    #[serde(default)]
    pub smoothed_direction: bool,
}

/// Refinements that refine another and mean nothing without it: (the one, what it needs).
/// A combination with one on and its prerequisite off is refused, so it cannot be run.
pub const REQUIRES: [(&str, &str); 3] =
    [("local_fit_span", "local_fit"), ("deep_shadows", "shading_rays"), ("connected_turns", "connected_candidates")];

impl Refinements {
    /// The first refinement on without the one it refines (`REQUIRES`), if any.
    pub fn unmet_requirement(&self) -> Option<(&'static str, &'static str)> {
        let unmet = [
            self.local_fit_span && !self.local_fit,
            self.deep_shadows && !self.shading_rays,
            self.connected_turns && !self.connected_candidates,
        ];
        unmet.iter().zip(REQUIRES).find(|(u, _)| **u).map(|(_, r)| r)
    }

    /// Every refinement on.
    pub fn all() -> Self {
        Self {
            run_candidates: true,
            connected_candidates: true,
            local_fit: true,
            anchor_start: true,
            start_aware_choice: true,
            background_colors: true,
            bwp_reach: true,
            extend_to_border: true,
            shading_rays: true,
            bridge_start: true,
            mixed_pixels: true,
            exclusive_lines: true,
            real_heads: true,
            forward_check: true,
            distinct_lines: true,
            local_fit_span: true,
            forward_fallback: true,
            deep_shadows: true,
            support_check: true,
            connected_turns: true,
            wider_turns: true,
            centre_snap: true,
            best_iteration: true,
            smoothed_direction: true,
        }
    }
}
