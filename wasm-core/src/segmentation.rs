//! DLO segmentation (Algorithm 1): an enhanced colour filter intersected with the
//! dilated Canny edges. Canny itself runs once per image in the driver (opencv.js);
//! the core receives its distance map, so any dilation radius is a threshold.

use crate::mask::Mask;
use crate::options::{Shading, DEEP_SHADOW_LOW, SHADING_RANGE};

/// The per-image inputs of segmentation, in the working frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub width: usize,
    pub height: usize,
    /// Interleaved RGB, `width * height * 3` bytes.
    pub rgb: Vec<u8>,
    /// Euclidean distance of each pixel to the nearest Canny edge pixel.
    pub edge_dist: Vec<f32>,
    /// Pixels that come from the photo (false where the rotation brought in border fill).
    pub valid: Option<Vec<bool>>,
    /// First column of the region the cables occupy (the connector edge); left of it is the connector body.
    pub x_min: usize,
}

impl Frame {
    /// Whether `p` (rounded to its pixel) lies in the photo: inside the frame, and not where
    /// the frame's rotation brought in border fill.
    pub fn in_photo(&self, p: crate::geometry::Point) -> bool {
        let (x, y) = (p.x.round(), p.y.round());
        x >= 0.0
            && y >= 0.0
            && (x as usize) < self.width
            && (y as usize) < self.height
            && self.valid.as_ref().is_none_or(|v| v[y as usize * self.width + x as usize])
    }
}

/// Colours closer than this (RGB distance) are one harness colour: two picks on two
/// blue cables never give identical values (our choice; the paper assumes a colour table).
pub const SAME_COLOR_TOLERANCE: f64 = 25.0;

/// Whether two reference colours name the same cable colour.
pub fn same_color(a: [u8; 3], b: [u8; 3]) -> bool {
    rgb_dif(a.map(f64::from), b.map(f64::from)) < SAME_COLOR_TOLERANCE
}

/// Algorithm 1, `rgbDif`: Euclidean distance in RGB.
#[inline]
fn rgb_dif(p: [f64; 3], c: [f64; 3]) -> f64 {
    ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
}

/// Algorithm 1, `colorFilter`: pixels within `thr1` of `color` in every channel and
/// not `thr2` times closer to another harness colour.
pub fn color_filter(frame: &Frame, color: [u8; 3], all_colors: &[[u8; 3]], thr1: f64, thr2: f64) -> Mask {
    let c = color.map(f64::from);
    let others: Vec<[f64; 3]> = all_colors
        .iter()
        .filter(|&&o| !same_color(o, color)) // Algorithm 1, line 15: c2 ≠ c
        .map(|o| o.map(f64::from))
        .collect();
    let mut out = Mask::new(frame.width, frame.height);
    for (i, px) in frame.rgb.chunks_exact(3).enumerate() {
        let p = [px[0] as f64, px[1] as f64, px[2] as f64];
        // Algorithm 1, line 11: per-channel threshold thr1.
        if (p[0] - c[0]).abs() >= thr1 || (p[1] - c[1]).abs() >= thr1 || (p[2] - c[2]).abs() >= thr1 {
            continue;
        }
        let cd = rgb_dif(p, c);
        // Algorithm 1, line 17: rejected when cd2 · thr2 < cd for any other colour.
        out.data[i] = others.iter().all(|&o| rgb_dif(p, o) * thr2 >= cd);
    }
    out
}

/// Beyond the paper (`background_colors`): the main colours of the background,
/// to be rejected by thr2 like another harness colour (Algorithm 1, line 17). Pixels more
/// than one diameter from any edge cannot be inside a cable (a cable is one diameter wide,
/// between two edges), so they sample the background (more than half a diameter where too
/// few are: `palette_half_diameter`, below); a deterministic k-means (k ≤ 5,
/// farthest-point start) gives its colours, each kept when it holds ≥ 3 % of the samples.
pub fn background_palette(frame: &Frame, px_per_d: f64) -> Vec<[u8; 3]> {
    let _stage = crate::profile::enter(crate::profile::Stage::BackgroundPalette);
    const K: usize = 5;
    const MAX_SAMPLES: usize = 20_000;
    const MIN_SHARE: f64 = 0.03;
    const MIN_SAMPLES: usize = 100;
    let background_at = |far: f32| {
        move |i: usize| {
            i % frame.width >= frame.x_min && frame.edge_dist[i] > far && frame.valid.as_ref().is_none_or(|v| v[i])
        }
    };
    let counted = |far: f32| (0..frame.width * frame.height).filter(|&i| background_at(far)(i)).count();
    // Counted first, then every `stride`-th taken: no list of every such pixel (issue 17).
    let mut far = px_per_d as f32;
    let mut count = counted(far);
    // `palette_half_diameter`: a background textured finer than about 2 D (stripes) leaves
    // almost no pixel a diameter from every edge, and whether the few pass MIN_SAMPLES then
    // hangs on a hair (development seed 29: 322 at its rendered angle, under 100 with the
    // connector 0.1° off, and every cable of the stripes' colours lost). A pixel farther than
    // D/2 from every edge still cannot lie inside a cable; the full diameter is a margin for
    // edges Canny placed a little off, given up only where it leaves too few samples.
    if count < MIN_SAMPLES {
        far = px_per_d as f32 / 2.0;
        count = counted(far);
    }
    if count < MIN_SAMPLES {
        return vec![];
    }
    let is_background = background_at(far);
    let stride = count.div_ceil(MAX_SAMPLES);
    let samples: Vec<[f64; 3]> = (0..frame.width * frame.height)
        .filter(|&i| is_background(i))
        .step_by(stride)
        .map(|i| [frame.rgb[3 * i] as f64, frame.rgb[3 * i + 1] as f64, frame.rgb[3 * i + 2] as f64])
        .collect();
    let mean =
        samples.iter().fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]).map(|v| v / samples.len() as f64);
    let mut centres = vec![mean];
    // Each sample's squared distance to its nearest centre, kept up to date as centres are
    // added (the same minima as measuring all centres again, at one distance per sample).
    let d2 = |p: &[f64; 3], c: &[f64; 3]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
    let mut to_nearest: Vec<f64> = samples.iter().map(|p| d2(p, &mean)).collect();
    while centres.len() < K {
        // The last of equally far samples, as `Iterator::max_by` picks.
        let far = (0..samples.len()).max_by(|&a, &b| to_nearest[a].total_cmp(&to_nearest[b])).expect("samples");
        if to_nearest[far] < SAME_COLOR_TOLERANCE * SAME_COLOR_TOLERANCE {
            break;
        }
        let centre = samples[far];
        centres.push(centre);
        to_nearest.iter_mut().zip(&samples).for_each(|(t, p)| *t = t.min(d2(p, &centre)));
    }
    let mut counts = vec![0usize; centres.len()];
    for _ in 0..10 {
        let mut sums = vec![[0.0; 3]; centres.len()];
        counts.iter_mut().for_each(|c| *c = 0);
        for p in &samples {
            let (k, _) = nearest(&centres, p);
            counts[k] += 1;
            (0..3).for_each(|c| sums[k][c] += p[c]);
        }
        let mut moved = false;
        for (k, c) in centres.iter_mut().enumerate() {
            if counts[k] > 0 {
                let mean = sums[k].map(|v| v / counts[k] as f64);
                moved |= mean != *c;
                *c = mean;
            }
        }
        // Converged: every further round would assign the samples as this one did.
        if !moved {
            break;
        }
    }
    centres
        .iter()
        .zip(&counts)
        .filter(|(_, &n)| n as f64 >= MIN_SHARE * samples.len() as f64)
        .map(|(c, _)| c.map(|v| v.round().clamp(0.0, 255.0) as u8))
        .collect()
}

/// The nearest centre and the squared distance to it (squared: the same order, no root).
fn nearest(centres: &[[f64; 3]], p: &[f64; 3]) -> (usize, f64) {
    let d2 = |c: &[f64; 3]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
    centres.iter().enumerate().map(|(k, c)| (k, d2(c))).min_by(|a, b| a.1.total_cmp(&b.1)).expect("a centre")
}

/// What the colour filter needs from each pixel for one reference colour, computed once:
/// the largest channel difference (tested against thr1) and the ratio of the distance to
/// the reference over the distance to the closest other harness colour (tested against
/// thr2). Thresholding these is exactly Algorithm 1's colour filter, for any thr1, thr2,
/// so critique iterations do not redo the per-pixel colour arithmetic.
#[derive(Debug, Clone)]
pub struct ColorEvidence {
    /// The pixels some thresholds within the limits can let through (right of the connector,
    /// from the photo, near an edge, within thr1), in increasing order: the only ones a mask
    /// needs to test. The vectors below hold one value per candidate, not per pixel: the
    /// other pixels cost neither memory nor a pass (issue 17).
    pub candidates: Vec<u32>,
    /// The largest channel difference from the reference colour (tested against thr1).
    pub max_channel_diff: Vec<u8>,
    /// Squared RGB distance to the reference colour.
    pub dist2: Vec<u32>,
    /// Squared RGB distance to the closest other harness colour (u32::MAX when there is none).
    pub others_dist2: Vec<u32>,
    /// The limits it was computed for: valid for any thr1 ≤ `thr1_limit` and dilation
    /// radius ≤ `edge_limit`.
    pub thr1_limit: f64,
    pub edge_limit: f32,
    /// And for thr2 ≤ `thr2_limit` (`Rivals::thr2_limit`).
    pub thr2_limit: f64,
}

/// What thr2 compares a pixel with (Algorithm 1, lines 13–17): the other harness colours
/// and, with `background_colors`, the background's.
#[derive(Debug, Clone, Default)]
pub struct Rivals<'a> {
    pub harness: &'a [[u8; 3]],
    pub background: &'a [[u8; 3]],
    /// Distances to the colours themselves or to their shading rays (`Shading`).
    pub shading: Shading,
    /// `mixed_pixels`: blends of two rival colours (another cable's border over
    /// the background or over a third cable) are rivals too.
    pub mixed_pixels: bool,
    /// Blends are measured only where they can change the mask for some thr2 ≤ this
    /// (None: everywhere); the evidence then serves thr2 up to it.
    pub thr2_limit: Option<f64>,
}

/// A segment in RGB from `a` to `b` (a shading ray, a blend of two colours, or a point),
/// with what the distance to it needs precomputed.
#[derive(Debug, Clone, Copy)]
struct ColorSegment {
    a: [f32; 3],
    ab: [f32; 3],
    inv_len2: f32,
}

impl ColorSegment {
    fn new(a: [f32; 3], b: [f32; 3]) -> Self {
        let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
        ColorSegment { a, ab, inv_len2: if len2 > 0.0 { 1.0 / len2 } else { 0.0 } }
    }

    /// Squared distance from `p` to the segment.
    #[inline]
    fn d2(&self, p: [f32; 3]) -> f32 {
        let ap = [p[0] - self.a[0], p[1] - self.a[1], p[2] - self.a[2]];
        let t = ((ap[0] * self.ab[0] + ap[1] * self.ab[1] + ap[2] * self.ab[2]) * self.inv_len2).clamp(0.0, 1.0);
        (0..3).map(|k| (ap[k] - t * self.ab[k]).powi(2)).sum()
    }
}

/// Segments four at a time, by component (issue 17): the nearest of many rivals is then
/// measured four segments per instruction where the target has SIMD, each distance with
/// exactly [`ColorSegment::d2`]'s arithmetic, so the minimum is the same.
struct SegmentSet {
    /// The last quad padded by repeating the last segment (a repeat cannot change a minimum).
    quads: Vec<SegmentQuad>,
}

#[derive(Clone, Copy)]
struct SegmentQuad {
    a: [[f32; 4]; 3],
    ab: [[f32; 4]; 3],
    inv_len2: [f32; 4],
}

impl SegmentSet {
    fn new(segments: &[ColorSegment]) -> Self {
        let quads = (0..segments.len().div_ceil(4))
            .map(|q| {
                let s = |l: usize| segments[(4 * q + l).min(segments.len() - 1)];
                let lanes = |f: &dyn Fn(ColorSegment) -> f32| [f(s(0)), f(s(1)), f(s(2)), f(s(3))];
                SegmentQuad {
                    a: [lanes(&|s| s.a[0]), lanes(&|s| s.a[1]), lanes(&|s| s.a[2])],
                    ab: [lanes(&|s| s.ab[0]), lanes(&|s| s.ab[1]), lanes(&|s| s.ab[2])],
                    inv_len2: lanes(&|s| s.inv_len2),
                }
            })
            .collect();
        SegmentSet { quads }
    }

    fn is_empty(&self) -> bool {
        self.quads.is_empty()
    }

    /// The smallest squared distance from `p` to a segment of the set (∞ for none).
    #[inline]
    fn nearest(&self, p: [f32; 3]) -> f32 {
        let mut best = [f32::INFINITY; 4];
        for q in &self.quads {
            for (l, best) in best.iter_mut().enumerate() {
                let ap = [p[0] - q.a[0][l], p[1] - q.a[1][l], p[2] - q.a[2][l]];
                let t =
                    ((ap[0] * q.ab[0][l] + ap[1] * q.ab[1][l] + ap[2] * q.ab[2][l]) * q.inv_len2[l]).clamp(0.0, 1.0);
                let d = [ap[0] - t * q.ab[0][l], ap[1] - t * q.ab[1][l], ap[2] - t * q.ab[2][l]];
                let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                // Not `f32::min`, whose NaN rule keeps the loop scalar; no distance is NaN.
                *best = if d2 < *best { d2 } else { *best };
            }
        }
        best.into_iter().fold(f32::INFINITY, f32::min)
    }
}

/// What a reference colour stands for: the colour itself, or with `shading_rays` its
/// shading segment from `low` times the colour (a point is a segment of length zero).
fn reference(c: [u8; 3], shading: bool, low: f32) -> ColorSegment {
    let c = c.map(f32::from);
    if shading {
        ColorSegment::new(c.map(|v| v * low), c.map(|v| v * SHADING_RANGE.1))
    } else {
        ColorSegment::new(c, c)
    }
}

/// Only pixels that some thr1 ≤ `thr1_limit` and dilation radius ≤ `edge_limit` can let
/// through get their distances computed; the result serves any thresholds within both.
/// `previous`, evidence for the same colour and rivals with smaller limits, lends the
/// distances it has (they do not depend on the limits), so widening them costs only the
/// pixels newly let in.
pub fn color_evidence(
    frame: &Frame,
    color: [u8; 3],
    rivals: &Rivals,
    thr1_limit: f64,
    edge_limit: f32,
    previous: Option<&ColorEvidence>,
) -> ColorEvidence {
    let _stage = crate::profile::enter(crate::profile::Stage::ColourEvidence);
    let mut others: Vec<[u8; 3]> = rivals.harness.iter().copied().filter(|&o| !same_color(o, color)).collect();
    // Repeated cable colours give the same distance: each is measured once.
    others.sort_unstable();
    others.dedup();
    // A background colour as close as another pick of the cable's own colour is the cable.
    let background: Vec<[u8; 3]> = rivals.background.iter().copied().filter(|&o| !same_color(o, color)).collect();
    let shading = rivals.shading != Shading::Off;
    let t2_limit_sq = rivals.thr2_limit.map_or(f64::INFINITY, |t| t * t);
    let own = reference(color, shading, SHADING_RANGE.0);
    let rival_low = if rivals.shading == Shading::RaysDeeperRivals { DEEP_SHADOW_LOW } else { SHADING_RANGE.0 };
    let plain: Vec<ColorSegment> =
        others.iter().chain(&background).map(|&c| reference(c, shading, rival_low)).collect();
    let rival_colors: Vec<[f32; 3]> = others.iter().chain(&background).map(|c| c.map(f32::from)).collect();
    let blends: Vec<ColorSegment> = if rivals.mixed_pixels {
        (0..rival_colors.len())
            .flat_map(|i| (i + 1..rival_colors.len()).map(move |j| (i, j)))
            .map(|(i, j)| ColorSegment::new(rival_colors[i], rival_colors[j]))
            .collect()
    } else {
        vec![]
    };
    let (plain, blends) = (SegmentSet::new(&plain), SegmentSet::new(&blends));
    // Which blends were skipped depends on the thr2 limit, so only evidence for the same
    // limit can lend its distances.
    let lender = previous.filter(|ev| ev.thr2_limit == rivals.thr2_limit.unwrap_or(f64::INFINITY));
    let mut candidates = Vec::new();
    let mut max_channel_diff = Vec::new();
    let mut dist2 = Vec::new();
    let mut others_dist2 = Vec::new();
    // Both lists of candidates are in increasing order: one pointer walks the lender's.
    let mut lent = lender.map(|ev| (ev, 0usize));
    let valid = frame.valid.as_deref();
    for y in 0..frame.height {
        for x in frame.x_min..frame.width {
            let i = y * frame.width + x;
            if frame.edge_dist[i] > edge_limit {
                continue;
            }
            let px = &frame.rgb[3 * i..3 * i + 3];
            let d = (0..3).map(|k| px[k].abs_diff(color[k])).max().unwrap_or(0);
            if (d as f64) >= thr1_limit || valid.is_some_and(|v| !v[i]) {
                continue;
            }
            candidates.push(i as u32);
            max_channel_diff.push(d);
            if let Some((ev, j)) = lent.as_mut() {
                while *j < ev.candidates.len() && (ev.candidates[*j] as usize) < i {
                    *j += 1;
                }
                if *j < ev.candidates.len() && ev.candidates[*j] as usize == i {
                    dist2.push(ev.dist2[*j]);
                    others_dist2.push(ev.others_dist2[*j]);
                    continue;
                }
            }
            let pf = [px[0] as f32, px[1] as f32, px[2] as f32];
            // Integer distances are exact in f32 (< 2^24), so without the refinements this is
            // Algorithm 1's arithmetic exactly.
            let own_d2 = own.d2(pf).round() as u32;
            let mut nearest = plain.nearest(pf);
            // Rejected for every thr2 up to the limit already, or exactly the colour: blends
            // cannot change the mask.
            let decided = own_d2 == 0 || (nearest.round() as f64) * t2_limit_sq < own_d2 as f64;
            if !blends.is_empty() && !decided {
                nearest = nearest.min(blends.nearest(pf));
            }
            dist2.push(own_d2);
            others_dist2.push(if nearest.is_finite() { nearest.round() as u32 } else { u32::MAX });
        }
    }
    let thr2_limit = rivals.thr2_limit.unwrap_or(f64::INFINITY);
    ColorEvidence { candidates, max_channel_diff, dist2, others_dist2, thr1_limit, edge_limit, thr2_limit }
}

/// Algorithm 1 from precomputed evidence: identical to [`segment`] for thr1 below the
/// evidence's limit.
pub fn segment_with(frame: &Frame, ev: &ColorEvidence, thr1: f64, thr2: f64, thr3: f64, px_per_d: f64) -> Mask {
    let _stage = crate::profile::enter(crate::profile::Stage::Segmentation);
    let r = dilation_radius(thr3, px_per_d) as f32;
    let t22 = thr2 * thr2;
    let mut m = Mask::new(frame.width, frame.height);
    // Only the evidence's candidates can pass (x ≥ x_min and the photo's own pixels among them).
    for (k, &i) in ev.candidates.iter().enumerate() {
        let i = i as usize;
        // cd2 · thr2 ≥ cd for every other colour  ⟺  min(cd2)² · thr2² ≥ cd².
        m.data[i] = (ev.max_channel_diff[k] as f64) < thr1
            && (ev.others_dist2[k] == u32::MAX || ev.others_dist2[k] as f64 * t22 >= ev.dist2[k] as f64)
            && frame.edge_dist[i] <= r;
    }
    m
}

/// Radius of the edge dilation disc: thr3 · (px/D) / 2, so that with thr3 = 1 the two
/// borders of a cable grow until they meet (Algorithm 1, line 26; formula is our choice).
pub fn dilation_radius(thr3: f64, px_per_d: f64) -> f64 {
    thr3 * px_per_d * 0.5
}

/// Algorithm 1, `MAIN`: colour filter ∩ dilated edges, restricted to the photo and to
/// the side of the connector edge the cables leave from.
pub fn segment(
    frame: &Frame,
    color: [u8; 3],
    all_colors: &[[u8; 3]],
    thr1: f64,
    thr2: f64,
    thr3: f64,
    px_per_d: f64,
) -> Mask {
    let mut m = color_filter(frame, color, all_colors, thr1, thr2);
    let r = dilation_radius(thr3, px_per_d) as f32;
    for y in 0..frame.height {
        for x in 0..frame.width {
            let i = y * frame.width + x;
            if !m.data[i] {
                continue;
            }
            let valid = frame.valid.as_ref().is_none_or(|v| v[i]);
            m.data[i] = valid && x >= frame.x_min && frame.edge_dist[i] <= r;
        }
    }
    m
}

#[cfg(test)]
mod tests;
