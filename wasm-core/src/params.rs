//! The tunable parameters of the system, with their initial values.

use serde::{Deserialize, Serialize};

/// Parameters the self-critique module retunes (Section 3.4, Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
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

/// Initial thr1 (authors' code).
pub const INITIAL_THR1: f64 = 60.0;
/// Initial thr2 (authors' code).
pub const INITIAL_THR2: f64 = 1.5;
/// Initial thr3: 1 fills a cable exactly from its two Canny borders (our choice; the paper
/// leaves the dilation open).
pub const INITIAL_THR3: f64 = 1.0;
/// Window depth in diameters (authors' code: 2 px/D).
pub const WS_DEPTH_D: f64 = 2.0;
/// Window half-height in diameters (authors' code: 1.5 px/D).
pub const WS_HALF_HEIGHT_D: f64 = 1.5;
/// Initial mpc_max (authors' code).
pub const INITIAL_MPC_MAX: u32 = 5;
/// Initial mp_max (authors' code).
pub const INITIAL_MP_MAX: u32 = 10;

/// Canny thresholds for Algorithm 1's edges (the paper does not give them; our choice),
/// applied by opencv.js with the L2 gradient and a 3×3 Sobel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct CannySettings {
    pub low: f64,
    pub high: f64,
}

pub const DEFAULT_CANNY: CannySettings = CannySettings { low: 20.0, high: 60.0 };

impl Params {
    /// The initial values above, windows scaled to px/D.
    pub fn initial(px_per_d: f64) -> Self {
        Self {
            thr1: INITIAL_THR1,
            thr2: INITIAL_THR2,
            thr3: INITIAL_THR3,
            ws_depth: WS_DEPTH_D * px_per_d,
            ws_half_height: WS_HALF_HEIGHT_D * px_per_d,
            mpc_max: INITIAL_MPC_MAX,
            mp_max: INITIAL_MP_MAX,
        }
    }
}
