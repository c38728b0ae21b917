//! DLO segmentation (Algorithm 1): an enhanced colour filter intersected with the
//! dilated Canny edges. Canny itself runs once per image in the driver (opencv.js);
//! the core receives its distance map, so any dilation radius is a threshold.

use crate::mask::Mask;

/// The per-image inputs of segmentation, in the working frame.
#[derive(Debug, Clone)]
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
mod tests {
    use super::*;

    fn frame_of(w: usize, h: usize, f: impl Fn(usize, usize) -> [u8; 3], edge_dist: Vec<f32>) -> Frame {
        let mut rgb = Vec::with_capacity(w * h * 3);
        for y in 0..h {
            for x in 0..w {
                rgb.extend_from_slice(&f(x, y));
            }
        }
        Frame { width: w, height: h, rgb, edge_dist, valid: None, x_min: 0 }
    }

    #[test]
    fn colour_filter_applies_thr1_per_channel() {
        let f = frame_of(3, 1, |x, _| [[100, 100, 100], [159, 100, 100], [161, 100, 100]][x], vec![0.0; 3]);
        let m = color_filter(&f, [100, 100, 100], &[[100, 100, 100]], 60.0, 1.5);
        assert_eq!(m.data, vec![true, true, false]);
    }

    #[test]
    fn colour_filter_rejects_pixels_closer_to_another_colour() {
        // Pixel at 40 from red and 20 from orange: cd2·thr2 = 30 < 40 → rejected at thr2 1.5, kept at 2.5.
        let f = frame_of(1, 1, |_, _| [200, 40, 40], vec![0.0]);
        let red = [200, 0, 40];
        let orange = [200, 60, 40];
        assert!(!color_filter(&f, red, &[red, orange], 60.0, 1.5).data[0]);
        assert!(color_filter(&f, red, &[red, orange], 60.0, 2.5).data[0]);
    }

    #[test]
    fn near_identical_picks_are_one_colour() {
        assert!(same_color([84, 155, 89], [83, 154, 90]));
        assert!(!same_color([84, 155, 89], [48, 99, 157]));
        // A second pick of the same colour does not reject the cable's own pixels.
        let f = frame_of(1, 1, |_, _| [84, 150, 90], vec![0.0]);
        assert!(color_filter(&f, [84, 155, 89], &[[84, 155, 89], [83, 152, 91]], 60.0, 1.5).data[0]);
    }

    #[test]
    fn segmentation_needs_an_edge_within_the_dilation_radius() {
        let f = frame_of(3, 1, |_, _| [10, 10, 10], vec![0.0, 2.0, 2.5]);
        let m = segment(&f, [10, 10, 10], &[[10, 10, 10]], 60.0, 1.5, 1.0, 4.0);
        assert_eq!(m.data, vec![true, true, false]); // radius 2 at 4 px/D
    }

    #[test]
    fn nothing_left_of_the_connector_or_outside_the_photo() {
        let mut f = frame_of(4, 1, |_, _| [10, 10, 10], vec![0.0; 4]);
        f.x_min = 1;
        f.valid = Some(vec![true, true, false, true]);
        let m = segment(&f, [10, 10, 10], &[[10, 10, 10]], 60.0, 1.5, 1.0, 4.0);
        assert_eq!(m.data, vec![false, true, false, true]);
    }
}
