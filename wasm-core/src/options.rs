//! The pipeline's options, grouped by the stage of the method they change, with the
//! constants each one uses and where they come from.
//!
//! This file is the one source of truth: the TypeScript types and the two presets
//! (`PipelineOptions::best`, `PipelineOptions::paper`) are generated from it into
//! `web/src/engine/pipeline-options.generated.ts` (`npm run gen:options`; a test fails when
//! that file is stale). Where one change only makes sense with another they are one enum,
//! so an impossible combination cannot be written.
//!
//! Every option is a change beyond the paper (or one of our two named departures from it,
//! `TravelDirection::Smoothed` and `CritiqueReturns::Best`); `paper()` switches every one
//! off, `best()` (the default) every one on. `Refinement` names each single change for
//! ablation (`--without a,b`).

use crate::critique::Action;
use serde::{Deserialize, Serialize};

#[cfg(test)]
use ts_rs::TS;

/// Every option of the pipeline, by stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct PipelineOptions {
    pub preprocessing: PreprocessingOptions,
    pub segmentation: SegmentationOptions,
    pub propagation: PropagationOptions,
    pub line_choice: LineChoiceOptions,
    pub output_curve: OutputCurveOptions,
    pub critique: CritiqueOptions,
    pub second_opinions: SecondOpinionOptions,
    pub verdict: VerdictOptions,
}

impl Default for PipelineOptions {
    /// The best measured pipeline.
    fn default() -> Self {
        Self::best()
    }
}

impl PipelineOptions {
    /// Every change on: the best measured pipeline, the default everywhere.
    pub fn best() -> Self {
        Self {
            preprocessing: PreprocessingOptions { mirror_canonical: true },
            segmentation: SegmentationOptions {
                background_colors: true,
                shading: Shading::RaysDeeperRivals,
                mixed_pixels: true,
            },
            propagation: PropagationOptions {
                candidates: Candidates::RibbonLanes,
                connectivity: Connectivity::PreferAndFollowBends,
                wider_turns: true,
                direction: TravelDirection::Smoothed,
            },
            line_choice: LineChoiceOptions { start_aware_choice: true, bwp_reach: true, real_heads: true },
            output_curve: OutputCurveOptions {
                local_fit: LocalFit::SpanByCrossValidation,
                anchor_start: true,
                centre_snap: true,
            },
            critique: CritiqueOptions { returns: CritiqueReturns::Best },
            second_opinions: SecondOpinionOptions {
                forward_check: true,
                forward_fallback: true,
                support_check: true,
                bridge_start: true,
                extend_to_border: true,
                line_assignment: LineAssignment::Global,
                free_tails: true,
            },
            verdict: VerdictOptions { supported_ok: true },
        }
    }

    /// The paper's method: every change off.
    pub fn paper() -> Self {
        Self {
            preprocessing: PreprocessingOptions { mirror_canonical: false },
            segmentation: SegmentationOptions { background_colors: false, shading: Shading::Off, mixed_pixels: false },
            propagation: PropagationOptions {
                candidates: Candidates::Pixels,
                connectivity: Connectivity::Off,
                wider_turns: false,
                direction: TravelDirection::TwoPoints,
            },
            line_choice: LineChoiceOptions { start_aware_choice: false, bwp_reach: false, real_heads: false },
            output_curve: OutputCurveOptions { local_fit: LocalFit::Off, anchor_start: false, centre_snap: false },
            critique: CritiqueOptions { returns: CritiqueReturns::Last },
            second_opinions: SecondOpinionOptions {
                forward_check: false,
                forward_fallback: false,
                support_check: false,
                bridge_start: false,
                extend_to_border: false,
                line_assignment: LineAssignment::Off,
                free_tails: false,
            },
            verdict: VerdictOptions { supported_ok: false },
        }
    }

    /// These options with the named changes switched off (and with them the levels that
    /// build on them: no shading rays means no deeper rivals either).
    pub fn without(mut self, changes: &[Refinement]) -> Self {
        for c in changes {
            c.switch_off(&mut self);
        }
        self
    }
}

// ---------------------------------------------------------------------------------------
// Preprocessing (Section 3.1; applied by the driver, `web/src/engine/preprocess.ts`)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct PreprocessingOptions {
    /// One of every mirror pair of photos has its rows flipped after the quarter turns, so a
    /// photo and its mirror image reach the engine as one input (`flipsRows`). Off in the
    /// paper's method, which works on the photo as given: on the authors' photos, flipped,
    /// it scored 6 instead of 13 of 20 cables (BWP-C).
    pub mirror_canonical: bool,
}

// ---------------------------------------------------------------------------------------
// Segmentation (Algorithm 1)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct SegmentationOptions {
    /// Algorithm 1's thr2 also rejects pixels closer to one of the background's own colours
    /// (`segmentation::background_palette`) than to the cable's.
    pub background_colors: bool,
    /// How thr2 measures a pixel's distance to a colour.
    pub shading: Shading,
    /// Algorithm 1's thr2 also rejects pixels closer to a blend of two rival colours (the
    /// blurred border of another cable over the background or over a third cable) than to
    /// the cable's colour (`segmentation::Rivals::mixed_pixels`).
    pub mixed_pixels: bool,
}

/// Distances for Algorithm 1's thr2 (the paper: to the colour itself).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(rename_all = "snake_case")]
pub enum Shading {
    /// To the colour (Algorithm 1, line 17).
    #[default]
    Off,
    /// To each colour's shading ray t · c, t in `SHADING_RANGE`, so a shadowed pixel of one
    /// cable, or a cable's shadow on the background, is not taken for a darker cable of
    /// another hue.
    Rays,
    /// Rays, with the rival colours' reaching down to `DEEP_SHADOW_LOW`, so another cable's
    /// dark rims and cast shadow are not taken for a darker cable.
    RaysDeeperRivals,
}

/// `Shading::Rays`: a surface in shadow or highlight keeps its hue and scales its brightness,
/// so each colour (cable or background) stands for the segment t · c, t in this range
/// (our measurement on scenes 0–79 and the shared photos).
pub const SHADING_RANGE: (f32, f32) = (0.6, 1.3);

/// `Shading::RaysDeeperRivals`: how dark a rival colour's shading ray reaches. A cable's rims
/// and the shadow it casts beside itself fall to about a third of its brightness and keep
/// its hue; without this they are closer to a darker cable's ray (black's above all) than
/// to their own. The cable's own ray keeps `SHADING_RANGE` (our measurement).
pub const DEEP_SHADOW_LOW: f32 = 0.35;

// ---------------------------------------------------------------------------------------
// Propagation (Section 3.2, FWP; used by BWP too)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct PropagationOptions {
    /// Which points of a window's border are its candidates.
    pub candidates: Candidates,
    /// Whether a candidate's connection to the current point inside the window counts.
    pub connectivity: Connectivity,
    /// Steps may turn up to `WIDER_TURN_DEG` before the direction point replaces them.
    pub wider_turns: bool,
    /// How the direction of travel is taken.
    pub direction: TravelDirection,
}

/// A window's candidates, from the runs of consecutive segmented pixels on its border.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(rename_all = "snake_case")]
pub enum Candidates {
    /// Every segmented border pixel (the paper).
    Pixels,
    /// `run_candidates`: the midpoint of each run (one per cable crossing the border); a run
    /// wider than `RUN_MAX_D` is more than one cable and gives all its pixels.
    Runs,
    /// `ribbon_axes` (ours, builds on `run_candidates`): a run across the window as wide as
    /// k cables side by side (k = its length over one cable's along the direction of
    /// travel) gives k candidates, one on each cable's axis. Touching cables of one colour
    /// are one wide run in the mask; with all its pixels the closest to the direction point,
    /// often a seam between two cables, is followed.
    RunsAndRibbons,
    /// `ribbon_lanes` (ours, builds on `ribbon_axes`): as `RunsAndRibbons`, and a propagation
    /// inside a ribbon keeps its lane: while the ribbon's width changes by less than
    /// `LANE_MAX_WIDTH_CHANGE` cables from step to step, the point at the same place across
    /// it is taken, not the candidate closest to the direction point; seams that open inside
    /// it for a few columns (gaps up to `LANE_SEAM_GAP`) are bridged. Cables lying side by
    /// side cannot change places without crossing, and where two cross the run narrows to
    /// about one cable, which ends the lane.
    RibbonLanes,
}

/// `run_candidates`: the widest run, in diameters, taken as one cable (our choice).
pub const RUN_MAX_D: f64 = 1.5;

/// `ribbon_axes`: the direction of travel's component along the axis is taken as at least
/// cos 75°, the steepest that `smoothed_direction` allows.
pub const RIBBON_MIN_AXIS_COS: f64 = 0.2588;

/// `ribbon_axes`: a ribbon is measured beyond the window over at most this many cables (our
/// choice; wider bundles are not in our sets).
pub const RIBBON_MAX_CABLES: f64 = 8.0;

/// `ribbon_lanes`: a band more than this many cables across is a ribbon (two cables side by
/// side; a single cable with a blob of background beside it measured 1.8 in `wh1_multicolor`).
pub const RIBBON_MIN_CABLES: f64 = 2.0;

/// `ribbon_lanes`: a ribbon whose width changes by more than this many cables between two
/// steps has gained or lost a cable, and the lanes are taken again (our choice).
pub const LANE_MAX_WIDTH_CHANGE: f64 = 0.6;

/// `ribbon_lanes`: inside a ribbon, gaps across it up to this many cables are open seams
/// (our choice).
pub const LANE_SEAM_GAP: f64 = 0.5;

/// Candidates connected to the current point through segmented pixels inside the window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(rename_all = "snake_case")]
pub enum Connectivity {
    /// Every candidate alike (the paper).
    Off,
    /// Connected candidates are preferred; unconnected ones only when none is (occlusions).
    Prefer,
    /// Preferred, and a step turning more than the turn limit is followed, up to
    /// `MAX_BEND_DEG`, when its candidate is connected (a tight bend) instead of being
    /// replaced by the direction point.
    PreferAndFollowBends,
}

/// The direction of travel at each step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(rename_all = "snake_case")]
pub enum TravelDirection {
    /// The line through the two previous points (Section 3.2).
    TwoPoints,
    /// Our departure `smoothed_direction`: over the last three steps, clamped to ±75° of the
    /// propagation axis (the model is y(x), so a cable cannot turn back).
    Smoothed,
}

/// Turns sharper than this between two steps are replaced by the direction point (authors' code).
pub const MAX_TURN_DEG: f64 = 40.0;

/// `wider_turns`: the turn limit with it (our measurement on scenes 0–79).
pub const WIDER_TURN_DEG: f64 = 50.0;

/// `Connectivity::PreferAndFollowBends`: the sharpest bend followed in one step (our measurement).
pub const MAX_BEND_DEG: f64 = 100.0;

// ---------------------------------------------------------------------------------------
// Line choice (Section 3.3, Algorithm 2: which BWP line is the cable)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct LineChoiceOptions {
    /// When none of the n largest lines passes near the start, a smaller line that does is
    /// taken (`backward::StartAwareChoice`).
    pub start_aware_choice: bool,
    /// A BWP line succeeds only when it also reaches `BWP_REACH_SHARE` of the analysed
    /// length, so the critique retunes lines that stop early.
    pub bwp_reach: bool,
    /// The choice judges each line without the points before its first run of
    /// `REAL_HEAD_RUN` segmented points (`backward::trim_invented_head`); the chosen line is
    /// kept whole.
    pub real_heads: bool,
}

/// `start_aware_choice`: a line this close to the start (diameters) is taken from beyond
/// the n largest when none of those is (our measurement).
pub const START_AWARE_TOLERANCE_D: f64 = 2.0;
/// `start_aware_choice`: the line must reach this close to the start's x (mm; the authors'
/// start tolerance).
pub const START_AWARE_REACH_MM: f64 = 15.0;
/// `start_aware_choice`: and hold this share of the pixels of the smallest of the n.
pub const START_AWARE_MIN_SHARE: f64 = 0.4;

/// `bwp_reach`: FWP's success (authors' code) asks 70 %; a BWP line that stops between 70
/// and 75 % has usually lost the cable to a colour it was mistaken for (our measurement:
/// dev 0–79 −1, `wh1_multicolor` c6 found).
pub const BWP_REACH_SHARE: f64 = 0.75;

/// `real_heads`: consecutive segmented points that mark where a line's head is real.
pub const REAL_HEAD_RUN: usize = 3;

// ---------------------------------------------------------------------------------------
// Output curve (Section 3.1: the polynomial chosen by cross-validation, and after it)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct OutputCurveOptions {
    /// Where the single polynomial misses the skeleton.
    pub local_fit: LocalFit,
    /// The curve is bent onto the known start point over the stretch before the first
    /// skeleton point, where it would otherwise be extrapolated.
    pub anchor_start: bool,
    /// The curve is moved across itself onto the centre of its own mask where the mask shows
    /// one cable within `SNAP_REACH_D` (`centring::snap_to_mask_centre`).
    pub centre_snap: bool,
}

/// The output curve where the polynomial misses the skeleton by more than `LOCAL_FIT_TRIGGER`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(rename_all = "snake_case")]
pub enum LocalFit {
    /// The polynomial everywhere (Section 3.1).
    Off,
    /// A local regression of the skeleton, half-span `LOCAL_FIT_HALF_WIDTH_D`.
    FixedSpan,
    /// A local regression whose span the cross-validation chooses among `LOCAL_FIT_SPANS_D`,
    /// so tight waves are not smoothed flat.
    SpanByCrossValidation,
}

/// `local_fit`: the polynomial must stay within this many diameters of every skeleton point.
pub const LOCAL_FIT_TRIGGER: f64 = 0.5;
/// `LocalFit::FixedSpan`: half the span of the local regression, diameters.
pub const LOCAL_FIT_HALF_WIDTH_D: f64 = 5.0;
/// `LocalFit::SpanByCrossValidation`: the spans chosen among, diameters (0: the skeleton).
pub const LOCAL_FIT_SPANS_D: [f64; 3] = [5.0, 3.0, 0.0];

/// `centre_snap`: how far across the curve the mask is looked for, in diameters.
pub const SNAP_REACH_D: f64 = 0.75;
/// `centre_snap`: a run across the curve wider than this (diameters) is more than one cable.
pub const SNAP_MAX_RUN_D: f64 = 1.5;
/// `centre_snap`: offsets are averaged over this arc length on each side (diameters), so
/// single noisy pixels do not bend the curve.
pub const SNAP_SMOOTH_D: f64 = 2.0;

// ---------------------------------------------------------------------------------------
// Critique (Section 3.4, Fig. 2)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct CritiqueOptions {
    /// Which iteration the critique loop returns.
    pub returns: CritiqueReturns,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(rename_all = "snake_case")]
pub enum CritiqueReturns {
    /// The last estimation, each action applied to the current parameters (Section 3.4, Fig. 2).
    Last,
    /// Our departure `best_iteration`: the best iteration by `pipeline::quality`, and an
    /// action that made things worse is applied to the parameters before it instead (shown
    /// as `reverted`).
    Best,
}

// ---------------------------------------------------------------------------------------
// Second opinions (after the critique loop, `pipeline::second_opinions`)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct SecondOpinionOptions {
    /// BWP: FWP is also run from the start on the returned iteration's mask, and taken when
    /// it succeeds and captures `FORWARD_CHECK_MARGIN` more pixels.
    pub forward_check: bool,
    /// BWP: an accepted line that misses the start by more than `FALLBACK_START_ERROR_D`
    /// gives way to FWP with its own critique from the known start, when that is accepted.
    pub forward_fallback: bool,
    /// An estimate whose curve runs over unsegmented pixels for more than
    /// `SUPPORT_CHECK_SHARE` of its length is estimated again from the initial parameters
    /// moved by `SUPPORT_CHECK_ACTIONS` (and, for BWP, by FWP from the start); the estimate
    /// best supported by its own mask answers (`critique::unsupported_share`).
    pub support_check: bool,
    /// BWP: a line that begins well after the start is reached from the start by FWP and
    /// spliced instead of extrapolated to the connector.
    pub bridge_start: bool,
    /// BWP: a line that ends short of the image border is continued forward through an
    /// occlusion when that reaches the border.
    pub extend_to_border: bool,
    /// BWP with repeated colours: claims of cables of one colour on one curve are resolved by
    /// confidence, surest first (`pipeline::harness`).
    pub line_assignment: LineAssignment,
    /// A cable that leaves the y(x) model past the fan-out (a loop, a U-turn) is continued by
    /// the free-cable tracker (`pipeline::free_tail`; issue 16).
    pub free_tails: bool,
}

/// How `line_assignment` gives a cable whose curve conflicts with a curve taken before it
/// another one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(rename_all = "snake_case")]
pub enum LineAssignment {
    /// Cables are estimated one by one (the paper).
    Off,
    /// `line_assignment`: estimated again with the taken curves to avoid.
    Again,
    /// `assignment_forward` (ours, builds on `line_assignment`): when that one conflicts too,
    /// FWP with its critique from the known start is the last proposal. In a ribbon of one
    /// colour every BWP line may wander across the stripes, while FWP follows the cable it
    /// starts on.
    AgainThenForward,
    /// `assignment_global` (ours, builds on `assignment_forward`; issue 15, "assignment, not
    /// first come"): then each colour of several cables is assigned again as a whole. Each
    /// cable in a conflict or under `OK_CONFIDENCE` proposes its curve and FWP's from its
    /// start (BWP's, for an FWP request, which has no first-come pass); of the combinations
    /// in which no two curves conflict, the surest in sum answers.
    /// First come by confidence fails where the surest curve is the wrong one: it takes a
    /// neighbour's stripe, and the neighbour, told to avoid it, has nowhere left to go.
    Global,
}

/// `bridge_start`: how far past the line's first point the bridge may meet it (diameters).
pub const BRIDGE_REACH_D: f64 = 25.0;
/// `bridge_start`: the cable must be segmented this close to the start (diameters); FWP's
/// wider search (`pipeline::START_SEARCH_DIAMETERS`) finds a neighbour when the start is hidden.
pub const BRIDGE_START_D: f64 = 1.5;
/// `bridge_start`: the bridge meets the line when it passes this close (diameters).
pub const BRIDGE_MEET_D: f64 = 0.5;

/// `forward_fallback`: BWP start error beyond which FWP is asked (diameters).
pub const FALLBACK_START_ERROR_D: f64 = 3.0;

/// `forward_check`: FWP must capture this share more pixels than BWP's line.
pub const FORWARD_CHECK_MARGIN: f64 = 0.05;

/// `support_check`: an estimate with a larger share of its curve unsupported by its mask is
/// estimated again (our measurement on scenes 0–79: 0.1 to 0.25 gained alike, and the
/// higher the share, the fewer cables pay for a second estimate).
pub const SUPPORT_CHECK_SHARE: f64 = 0.25;
/// `support_check`: Table 3's colour-filter actions the estimates again start from, thr1
/// lowered (A1.2) and raised (A2.2): the two worth most alone on scenes 0–79; A1.1 and A2.1
/// as well added little and cost time.
pub const SUPPORT_CHECK_ACTIONS: [Action; 2] = [Action::A1_2, Action::A2_2];

/// `line_assignment`: a curve follows another when this share of its points lies within
/// `SHARED_TOLERANCE_D` diameters of it (our measurement).
pub const SHARED_SHARE: f64 = 0.5;

// ---------------------------------------------------------------------------------------
// The verdict (each cable's `status`; the paper: ok when the critique accepts)

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(test, derive(TS))]
#[serde(deny_unknown_fields)]
pub struct VerdictOptions {
    /// A cable the critique accepts is `ok` only when its curve also runs on its own mask
    /// (at most `SUPPORT_CHECK_SHARE` of it off, the support check's limit, not tuned) and
    /// does not share a stretch with another cable of its colour, and its `confidence` is at
    /// least `pipeline::OK_CONFIDENCE`; else `uncertain`.
    pub supported_ok: bool,
}

// ---------------------------------------------------------------------------------------
// Ablation

/// Declares `Refinement` and `Refinement::ALL` from one list of names.
macro_rules! refinements {
    ($($change:ident),* $(,)?) => {
        /// One change beyond the paper, by the name `--without` takes. Switching one off takes
        /// the levels built on it along (`shading_rays` off: no deeper rivals either).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        #[cfg_attr(test, derive(TS))]
        #[serde(rename_all = "snake_case")]
        pub enum Refinement {
            $($change),*
        }

        impl Refinement {
            pub const ALL: [Refinement; [$(stringify!($change)),*].len()] = [$(Refinement::$change),*];
        }
    };
}

refinements!(
    MirrorCanonical,
    BackgroundColors,
    ShadingRays,
    DeepShadows,
    MixedPixels,
    RunCandidates,
    RibbonAxes,
    RibbonLanes,
    ConnectedCandidates,
    ConnectedTurns,
    WiderTurns,
    SmoothedDirection,
    StartAwareChoice,
    BwpReach,
    RealHeads,
    LocalFit,
    LocalFitSpan,
    AnchorStart,
    CentreSnap,
    BestIteration,
    ForwardCheck,
    ForwardFallback,
    SupportCheck,
    BridgeStart,
    ExtendToBorder,
    LineAssignment,
    AssignmentForward,
    AssignmentGlobal,
    SupportedVerdict,
    FreeTails,
);

impl Refinement {
    /// The name `--without` and the result's `refinements` use.
    pub fn name(self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
    }

    /// The change by its name.
    pub fn from_name(name: &str) -> Option<Self> {
        serde_json::from_value(serde_json::Value::String(name.to_owned())).ok()
    }

    /// The one table of what each change is: switching it off in `o`.
    pub fn switch_off(self, o: &mut PipelineOptions) {
        let (seg, prop, choice, out, opinions) =
            (&mut o.segmentation, &mut o.propagation, &mut o.line_choice, &mut o.output_curve, &mut o.second_opinions);
        match self {
            Self::MirrorCanonical => o.preprocessing.mirror_canonical = false,
            Self::BackgroundColors => seg.background_colors = false,
            Self::ShadingRays => seg.shading = Shading::Off,
            Self::DeepShadows if seg.shading == Shading::RaysDeeperRivals => seg.shading = Shading::Rays,
            Self::MixedPixels => seg.mixed_pixels = false,
            Self::RunCandidates => prop.candidates = Candidates::Pixels,
            Self::RibbonAxes if matches!(prop.candidates, Candidates::RunsAndRibbons | Candidates::RibbonLanes) => {
                prop.candidates = Candidates::Runs
            }
            Self::RibbonLanes if prop.candidates == Candidates::RibbonLanes => {
                prop.candidates = Candidates::RunsAndRibbons
            }
            Self::ConnectedCandidates => prop.connectivity = Connectivity::Off,
            Self::ConnectedTurns if prop.connectivity == Connectivity::PreferAndFollowBends => {
                prop.connectivity = Connectivity::Prefer
            }
            Self::WiderTurns => prop.wider_turns = false,
            Self::SmoothedDirection => prop.direction = TravelDirection::TwoPoints,
            Self::StartAwareChoice => choice.start_aware_choice = false,
            Self::BwpReach => choice.bwp_reach = false,
            Self::RealHeads => choice.real_heads = false,
            Self::LocalFit => out.local_fit = LocalFit::Off,
            Self::LocalFitSpan if out.local_fit == LocalFit::SpanByCrossValidation => {
                out.local_fit = LocalFit::FixedSpan
            }
            Self::AnchorStart => out.anchor_start = false,
            Self::CentreSnap => out.centre_snap = false,
            Self::BestIteration => o.critique.returns = CritiqueReturns::Last,
            Self::ForwardCheck => opinions.forward_check = false,
            Self::ForwardFallback => opinions.forward_fallback = false,
            Self::SupportCheck => opinions.support_check = false,
            Self::BridgeStart => opinions.bridge_start = false,
            Self::ExtendToBorder => opinions.extend_to_border = false,
            Self::LineAssignment => opinions.line_assignment = LineAssignment::Off,
            Self::AssignmentForward
                if matches!(opinions.line_assignment, LineAssignment::AgainThenForward | LineAssignment::Global) =>
            {
                opinions.line_assignment = LineAssignment::Again
            }
            Self::AssignmentGlobal if opinions.line_assignment == LineAssignment::Global => {
                opinions.line_assignment = LineAssignment::AgainThenForward
            }
            Self::SupportedVerdict => o.verdict.supported_ok = false,
            Self::FreeTails => opinions.free_tails = false,
            Self::DeepShadows
            | Self::ConnectedTurns
            | Self::LocalFitSpan
            | Self::RibbonAxes
            | Self::RibbonLanes
            | Self::AssignmentForward
            | Self::AssignmentGlobal => {}
        }
    }

    /// Whether this change is on in `o`.
    pub fn is_on(self, o: &PipelineOptions) -> bool {
        let mut off = *o;
        self.switch_off(&mut off);
        off != *o
    }
}

/// The options as one switch per change: the result's `refinements` record.
pub fn refinement_flags(o: &PipelineOptions) -> serde_json::Map<String, serde_json::Value> {
    Refinement::ALL.iter().map(|r| (r.name(), serde_json::Value::Bool(r.is_on(o)))).collect()
}

#[cfg(test)]
mod tests;
