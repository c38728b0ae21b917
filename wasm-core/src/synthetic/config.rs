//! What a synthetic scene is made of: every option of the generator, with its default.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Background {
    #[default]
    Homogeneous,
    /// Rotated colour blocks with a fabric texture (like a printed mat).
    Blocks,
    /// Marbled paint: two colours swirled together, with spots.
    Marbled,
    /// Parallel stripes of two colours, about a cable's width to a few wide.
    Stripes,
    /// Wood grain: brown rings bent by a slow wave.
    Wood,
}

/// What covers the first millimetres of some cables with `occluded_starts`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Occluder {
    /// A grey clamp block.
    #[default]
    Clamp,
    /// Black insulating tape.
    BlackTape,
    /// Clear tape: the cables show through, paler and glossy.
    ClearTape,
    /// A cable tie: a narrow band across the run.
    Tie,
    /// A pen lying across the cables near the connector.
    Pen,
    /// A second row of loose cables lying across the first millimetres of the run.
    SecondRow,
}

/// A hand over the bench (issue 17: an operator reaching in under the camera), painted over
/// everything else, the connector included: a skin-coloured arm and hand as one capsule from
/// `from` (off the photo, where the arm comes from) to `to` (the fingertips, or where the
/// fingers start), `width_px` wide, shaded across as a cylinder, and `fingers` past it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hand {
    pub from: [f64; 2],
    pub to: [f64; 2],
    pub width_px: f64,
    /// Its colour before shading, 0–255 per channel: another skin tone, or a glove (nitrile
    /// gloves are blue or black on many benches). Default [`Hand::COLOR`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color_rgb: Option<[f64; 3]>,
    /// How many fingers reach on past `to` (0–5; none: the capsule alone, a fist or a mitt):
    /// each [`Hand::FINGER_LENGTH`] × `width_px` long from `to`, [`Hand::FINGER_WIDTH`] ×
    /// `width_px` wide, [`Hand::FINGER_PITCH`] × `width_px` apart, the bench between them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingers: Option<u32>,
}

impl Hand {
    /// A finger's length from `to`, width and pitch across, in hand widths (a hand about
    /// 85 mm wide with fingers 75 mm long, 18 mm wide, 20 mm apart).
    pub const FINGER_LENGTH: f64 = 0.9;
    pub const FINGER_WIDTH: f64 = 0.2;
    pub const FINGER_PITCH: f64 = 0.24;

    /// The capsules it is made of (ends and radius, px): the arm, then each finger.
    pub fn capsules(&self) -> Vec<(crate::geometry::Point, crate::geometry::Point, f64)> {
        use crate::geometry::Point;
        let (a, b) = (Point::new(self.from[0], self.from[1]), Point::new(self.to[0], self.to[1]));
        let mut out = vec![(a, b, self.width_px / 2.0)];
        let n = self.fingers.unwrap_or(0);
        let len = a.dist(b).max(1e-9);
        let (tx, ty) = ((b.x - a.x) / len, (b.y - a.y) / len);
        for i in 0..n {
            let across = (f64::from(i) - f64::from(n - 1) / 2.0) * Self::FINGER_PITCH * self.width_px;
            let base = Point::new(b.x - ty * across, b.y + tx * across);
            let reach = Self::FINGER_LENGTH * self.width_px;
            out.push((
                base,
                Point::new(base.x + tx * reach, base.y + ty * reach),
                Self::FINGER_WIDTH * self.width_px / 2.0,
            ));
        }
        out
    }

    /// The hand's colour before shading (a light skin tone).
    pub const COLOR: [f64; 3] = [222.0, 170.0, 138.0];

    /// The colour it is painted in, before shading.
    pub fn color(&self) -> [f64; 3] {
        self.color_rgb.unwrap_or(Self::COLOR)
    }

    /// Whether the hand lies over `p` (image px).
    pub fn covers(&self, p: crate::geometry::Point) -> bool {
        self.capsules().iter().any(|&(a, b, r)| crate::geometry::segment_dist2(p, a, b) <= r * r)
    }

    /// Every field finite and the width positive, each fault named.
    pub fn check(&self) -> Result<(), String> {
        if !self.from.iter().chain(&self.to).all(|v| v.is_finite()) {
            return Err("hand: from and to must be finite points".into());
        }
        if !(self.width_px.is_finite() && self.width_px > 0.0) {
            return Err(format!("hand: width_px must be positive, got {}", self.width_px));
        }
        if self.fingers.is_some_and(|n| n > 5) {
            return Err(format!("hand: fingers must be 0 to 5, got {}", self.fingers.unwrap_or(0)));
        }
        if let Some(c) = self.color_rgb {
            if !c.iter().all(|v| v.is_finite() && (0.0..=255.0).contains(v)) {
                return Err("hand: color_rgb must be three numbers from 0 to 255".into());
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct SceneConfig {
    pub seed: u64,
    pub width: u32,
    pub height: u32,
    pub n_cables: usize,
    /// Native scale of the photo.
    pub px_per_mm: f64,
    pub cable_diameter_mm: f64,
    /// Free space between neighbouring cables at the connector.
    pub gap_mm: f64,
    pub background: Background,
    /// Draw colours from a small palette so several cables share one.
    pub repeated_colors: bool,
    /// Strokes of the harness colours scattered over the background.
    pub clutter: usize,
    /// Bundles of cables that run touching for long stretches.
    pub adjacent: bool,
    /// With `adjacent`: the share of the cables following a bundle's leader that take the
    /// colour of the cable before them, so that two cables of one colour touch (issue 15).
    pub same_colour_followers: f64,
    /// With `adjacent`: a follower touches its leader over this share of its run, then
    /// parts from it (0 = over the whole run).
    pub touching_share: f64,
    /// How much the cables bend and so cross (0 = straight).
    pub bend: f64,
    /// An object over the first millimetres of some cables.
    pub occluded_starts: bool,
    /// Brightness falls by this share across the photo.
    pub lighting_gradient: f64,
    pub blur_sigma: f64,
    pub noise_sigma: f64,
    /// Direction the cables leave in, degrees (0 = connector on the left, cables going right).
    pub exit_angle_deg: f64,
    pub length_mm: f64,
    /// Colour names to draw from (see `PALETTE`); empty for all.
    pub colors: Vec<String>,
    /// What covers the starts with `occluded_starts`.
    pub occluder: Occluder,
    /// Mixed diameters: each cable up to this share thicker than `cable_diameter_mm`, which
    /// stays the smallest (0 = all alike; at most 0.5).
    pub diameter_spread: f64,
    /// Motion blur: its length in px (0 = none) and direction in degrees.
    pub motion_blur_px: f64,
    pub motion_blur_deg: f64,
    /// Cast shadows: their offset from the cable in cable radii (x, y; the default is the
    /// shadow the generator always drew) and how much light they take.
    pub shadow_offset_r: [f64; 2],
    pub shadow_strength: f64,
    /// A homogeneous background of this colour instead of the default light grey (e.g. one
    /// as bright as a cable's colour).
    pub background_rgb: Option<[f64; 3]>,
    /// The spec names the connector from its other corner: corners swapped, cables listed
    /// the other way, exit side left (the same harness).
    pub from_second_corner: bool,
    /// Share of the cables that, past the fan-out, make a loop or a U-turn and so leave the
    /// y(x) model (issue 16, item 2); none in a bundle's leader. Left out of the truth's
    /// `scene` when 0, so that scenes without it are written as they were.
    #[serde(skip_serializing_if = "is_zero")]
    pub free_tails: f64,
    /// The connector and its cables slid over the background by (u, v) mm from where the
    /// generator puts them: u along the exit direction (into the photo), v along the
    /// connector (issue 17: a harness moved on the bench under a camera). Left out of the
    /// truth's `scene` when zero, so that scenes without it are written as they were.
    #[serde(skip_serializing_if = "is_zero_pair")]
    pub connector_shift_mm: [f64; 2],
    /// The connector and its cables turned by this many degrees about the connector's middle
    /// (after `connector_shift_mm`), the background left as it is: a harness turned on the
    /// bench. Left out of the truth's `scene` when zero.
    #[serde(skip_serializing_if = "is_zero")]
    pub connector_turn_deg: f64,
    /// A hand over the bench ([`Hand`]). Left out of the truth's `scene` when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hand: Option<Hand>,
}

fn is_zero_pair(v: &[f64; 2]) -> bool {
    v[0] == 0.0 && v[1] == 0.0
}

pub(super) fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl Default for SceneConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            width: 1280,
            height: 900,
            n_cables: 10,
            px_per_mm: 8.4,
            cable_diameter_mm: 1.32,
            gap_mm: 1.0,
            background: Background::Homogeneous,
            repeated_colors: true,
            clutter: 0,
            adjacent: false,
            same_colour_followers: 0.0,
            touching_share: 0.0,
            bend: 1.0,
            occluded_starts: false,
            lighting_gradient: 0.15,
            blur_sigma: 0.7,
            noise_sigma: 3.0,
            exit_angle_deg: 0.0,
            length_mm: 550.0,
            colors: Vec::new(),
            occluder: Occluder::Clamp,
            diameter_spread: 0.0,
            motion_blur_px: 0.0,
            motion_blur_deg: 0.0,
            shadow_offset_r: [0.35, 0.5],
            shadow_strength: 0.35,
            background_rgb: None,
            from_second_corner: false,
            free_tails: 0.0,
            connector_shift_mm: [0.0, 0.0],
            connector_turn_deg: 0.0,
            hand: None,
        }
    }
}
