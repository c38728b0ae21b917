//! `confidence` (contract): the engine's probability that a cable is correct by the contract's
//! scoring. Beyond the paper (ours): a logistic model on what the engine knows of its own
//! estimate after the harness pass, fitted on development scenes only
//! (`npm run bench:calibrate`, which prints `WEIGHTS`); its calibration on held-out scenes
//! is in the bench report (`npm run bench:conditions`).

use super::*;

/// What the engine knows of one estimate, each as a number the model weighs.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Evidence {
    /// The critique accepted an iteration (before the verdict's own checks).
    pub accepted: f64,
    /// `unsupported_share`: the share of the curve off the cable's own mask.
    pub unsupported: f64,
    /// The curve shares a stretch with another cable of its colour (`shares_curve_with`).
    pub shared: f64,
    /// Critique iterations run, less one, over the most there can be less one (0 when the first was accepted).
    pub retries: f64,
    /// The returned iteration's line likelihood (Table 3's P1 measure).
    pub line_likelihood: f64,
    /// BWP: the fit's distance from the start, diameters, at most 10; 0 for FWP.
    pub start_error: f64,
    /// The share of the skeleton's windows that found no segmented pixel (mp over the steps).
    pub invented: f64,
    /// How far the curve reaches along what there was to analyse (0–1).
    pub reach: f64,
    /// The answer is FWP's for a BWP request (`forward_fallback`, `support_check`).
    pub other_algorithm: f64,
    /// The request was FWP.
    pub fwp: f64,
    /// How far `unsupported` exceeds the support check's share, times 4 (0 within it).
    pub off_mask_excess: f64,
    /// Other cables of the same colour in the harness, at most 3, over 3.
    pub colour_repeats: f64,
    /// The largest share of the curve beside another estimated cable of its colour, within
    /// `ALONGSIDE_D` of its curve but not on it (within D/2): a bundle of one colour, where a
    /// curve can slip onto its neighbour's stripe. Running on it is `shared`'s.
    pub alongside: f64,
    /// A second propagation checked the curve (BWP's forward check ran).
    pub checked: f64,
    /// `Agreement::curve_on_other` where checked, else 0.
    pub agreement: f64,
    /// `Agreement::other_on_curve` where checked, else 0.
    pub other_on_curve: f64,
}

/// BWP's forward check as a second opinion on the curve: FWP from the known start, or BWP's
/// line when FWP's answer was taken. Two propagations from opposite ends that follow one
/// cable agree along it (ours).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Agreement {
    /// The share of the curve within D of the other propagation's skeleton.
    pub curve_on_other: f64,
    /// The share of that skeleton within D of the curve: low where the two followed
    /// different cables, whatever the other's reach.
    pub other_on_curve: f64,
}

impl Agreement {
    /// Between the returned `curve` and the `other` skeleton; `d`: the cable diameter, px.
    pub fn between(curve: &[Point], other: &[Point], d: f64) -> Self {
        Agreement { curve_on_other: share_near(curve, other, d), other_on_curve: share_near(other, curve, d) }
    }

    /// As the model's evidence: (checked, agreement, other_on_curve), zeros when no check ran.
    pub fn evidence(a: Option<Self>) -> (f64, f64, f64) {
        a.map_or((0.0, 0.0, 0.0), |a| (1.0, a.curve_on_other, a.other_on_curve))
    }
}

/// `alongside`: a neighbour's curve this near (diameters) runs beside this one (our choice:
/// touching cables are one diameter apart, with half a diameter for the estimates' error).
pub const ALONGSIDE_D: f64 = 1.5;

/// The names of `Evidence`'s fields in the order of `WEIGHTS` (after the intercept).
pub const EVIDENCE_NAMES: [&str; 16] = [
    "accepted",
    "unsupported",
    "shared",
    "retries",
    "line_likelihood",
    "start_error",
    "invented",
    "reach",
    "other_algorithm",
    "fwp",
    "off_mask_excess",
    "colour_repeats",
    "alongside",
    "checked",
    "agreement",
    "other_on_curve",
];

impl Evidence {
    pub fn as_array(&self) -> [f64; 16] {
        [
            self.accepted,
            self.unsupported,
            self.shared,
            self.retries,
            self.line_likelihood,
            self.start_error,
            self.invented,
            self.reach,
            self.other_algorithm,
            self.fwp,
            self.off_mask_excess,
            self.colour_repeats,
            self.alongside,
            self.checked,
            self.agreement,
            self.other_on_curve,
        ]
    }

    /// The evidence on `e`, the estimate of `request` (`shared`: whether the harness pass
    /// flagged its curve; `alongside`: as the field).
    pub fn of(
        e: &CableEstimate,
        request: &CableRequest,
        frame: &Frame,
        s: &EngineSettings,
        shared: bool,
        alongside: f64,
    ) -> Self {
        let record = e.chosen_iteration.and_then(|i| e.iterations.get(i));
        let d = s.px_per_d;
        let analysed =
            ((frame.width - 1) as f64 - request.start[0]).min(request.length_px.unwrap_or(f64::INFINITY)).max(1.0);
        let end = e.polyline.iter().map(|p| p[0]).fold(request.start[0], f64::max);
        let steps = e.skeleton.len().max(2) as f64 - 1.0;
        let unsupported = e.unsupported_share.unwrap_or(1.0);
        let (checked, agreement, other_on_curve) = Agreement::evidence(e.agreement);
        Evidence {
            accepted: (e.iterations.iter().any(|r| r.problem.is_none()) && e.status != Status::Failed) as u8 as f64,
            unsupported,
            shared: shared as u8 as f64,
            retries: (e.iterations.len().max(1) - 1) as f64 / (critique::MAX_ITERATIONS - 1) as f64,
            line_likelihood: record.map_or(0.0, |r| r.line_likelihood),
            start_error: record.and_then(|r| r.start_error).map_or(0.0, |v| (v / d).min(10.0)),
            invented: record.map_or(1.0, |r| (r.mp as f64 / steps).min(1.0)),
            reach: ((end - request.start[0]) / analysed).clamp(0.0, 1.0),
            other_algorithm: (e.algorithm != s.algorithm) as u8 as f64,
            fwp: (s.algorithm == Algorithm::Fwp) as u8 as f64,
            off_mask_excess: ((unsupported - SUPPORT_CHECK_SHARE) * 4.0).max(0.0),
            colour_repeats: ((cables_of_color(request.color, &s.all_colors) - 1).min(3)) as f64 / 3.0,
            alongside,
            checked,
            agreement,
            other_on_curve,
        }
    }
}

/// Intercept, then one weight per `EVIDENCE_NAMES`: fitted by `npm run bench:calibrate` on the
/// development scenes 100–114 of each group of the wide and wide3 sets (wide3 has bundles of
/// one colour), FWP-C and BWP-C (2164 cables; ridge 1e-5 by five-fold cross-validation, log
/// loss 0.1629; refitted after `assignment_global`, which changed the estimates it sees).
/// Never on the held-out scenes 0–39.
pub const WEIGHTS: [f64; 17] = [
    -8.939, 0.050, -17.474, -2.367, -0.373, 11.686, -0.488, -3.147, 2.842, 0.056, 0.061, 3.582, -1.574, 3.873, -1.422,
    -0.830, 2.937,
];

/// The verdict (`supported_ok`) reports `ok` only from this confidence on: the lowest
/// 0.05-step threshold whose cables were right 98 % of the time on those development scenes
/// (0.85: 97.7 %, 0.90: 98.3 %; the target is 98 %).
pub const OK_CONFIDENCE: f64 = 0.90;

/// The probability that the estimate is correct; 0 for a failed cable.
pub fn confidence(e: &CableEstimate, evidence: &Evidence) -> f64 {
    if e.status == Status::Failed {
        return 0.0;
    }
    let z = WEIGHTS[0] + evidence.as_array().iter().zip(&WEIGHTS[1..]).map(|(x, w)| x * w).sum::<f64>();
    let p = 1.0 / (1.0 + (-z).exp());
    (p * 1000.0).round() / 1000.0
}
