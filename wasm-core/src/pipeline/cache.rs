//! What one photo's cables share across critique iterations and cables: colour evidence,
//! masks by parameters, BWP's merged lines by mask.

use super::*;

/// Per-image memo of work that depends only on (colour, parameters): the segmentation
/// mask and BWP's merged lines. Cables of one colour, and critique actions that leave
/// the mask alone, reuse them; results are identical to recomputing.
#[derive(Default)]
pub struct Cache {
    /// `background_colors`: the background's colours, once per image.
    pub(super) background: Option<Vec<[u8; 3]>>,
    pub(super) evidence: HashMap<ColorKey, Rc<ColorEvidence>>,
    pub(super) masks: HashMap<(ColorKey, [u64; 3]), Rc<Mask>>,
    /// Every distinct mask once, by content: parameters that segment the same pixels (a thr2
    /// change with no rival colour near) share one mask, and so its BWP lines.
    pub(super) distinct: HashMap<u64, Vec<Rc<Mask>>>,
    /// BWP's merged lines per distinct mask (its address), window and n.
    pub(super) lines: HashMap<(usize, [u64; 4], usize), Rc<Vec<MergedLine>>>,
}

/// A fingerprint of a mask's pixels (equal masks, equal fingerprints; equality is checked).
pub(super) fn fingerprint(mask: &Mask) -> u64 {
    let mut h = 0x9e37_79b9_7f4a_7c15u64 ^ mask.data.len() as u64;
    for chunk in mask.data.chunks(8) {
        let word = chunk.iter().enumerate().fold(0u64, |w, (k, &b)| w | (u64::from(b) << (8 * k)));
        h = (h ^ word).wrapping_mul(0x0100_0000_01b3).rotate_left(23);
    }
    h
}

pub(super) type ColorKey = [u8; 3];

/// Colour evidence serves thr2 up to this multiple of the value in use: six A2.1 steps (× 1.2).
pub(super) const EVIDENCE_THR2_HEADROOM: f64 = 3.0;

pub(super) fn mask_key(color: [u8; 3], p: &Params) -> (ColorKey, [u64; 3]) {
    (color, [p.thr1.to_bits(), p.thr2.to_bits(), p.thr3.to_bits()])
}

impl EngineSettings {
    /// Whether a `Cache` filled under `self` serves `other` as it is: everything but whether
    /// the critique runs and the debug output is equal (neither changes what the memo holds;
    /// any setting added later counts until said otherwise here).
    pub fn fill_caches_alike(&self, other: &EngineSettings) -> bool {
        EngineSettings { critique: other.critique, debug: other.debug, ..self.clone() } == *other
    }
}

impl Cache {
    pub(super) fn mask(&mut self, frame: &Frame, color: [u8; 3], p: &Params, s: &EngineSettings) -> Rc<Mask> {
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
                let background: &[[u8; 3]] = if s.pipeline.segmentation.background_colors {
                    self.background.get_or_insert_with(|| background_palette(frame, s.px_per_d))
                } else {
                    &[]
                };
                let rivals = Rivals {
                    harness: &s.all_colors,
                    background,
                    shading: s.pipeline.segmentation.shading,
                    mixed_pixels: s.pipeline.segmentation.mixed_pixels,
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
