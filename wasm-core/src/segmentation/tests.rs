//! Tests of `segmentation`.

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
fn background_palette_finds_the_background_and_not_the_cables() {
    // A grey background with two blocks of a second colour, and a thin red cable with edges around it.
    let (w, h) = (120, 80);
    let mut rgb = vec![0u8; w * h * 3];
    let mut edge_dist = vec![100.0f32; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let c: [u8; 3] = if (38..42).contains(&y) {
                [200, 30, 30]
            } else if x > 80 {
                [40, 90, 160]
            } else {
                [190, 190, 185]
            };
            rgb[3 * i..3 * i + 3].copy_from_slice(&c);
            edge_dist[i] = (y as f32 - 37.5).abs().min((y as f32 - 42.5).abs());
        }
    }
    let f = Frame { width: w, height: h, rgb, edge_dist, valid: None, x_min: 0 };
    let mut p = background_palette(&f, 4.0);
    p.sort();
    assert_eq!(p, vec![[40, 90, 160], [190, 190, 185]]);
}

#[test]
fn background_palette_of_stripes_finer_than_two_diameters_is_sampled_half_a_diameter_from_the_edges() {
    // Stripes 7 px wide (under 2 D at 4 px/D), two colours, an edge between each pair: no pixel
    // is a diameter from every edge, some are more than half of one.
    let (w, h) = (120, 80);
    let stripe = |y: usize| if (y / 7).is_multiple_of(2) { [200, 120, 50] } else { [50, 110, 60] };
    let edge_dist = (0..w * h)
        .map(|i| {
            let y = (i / w) as f32 + 0.5;
            let into = y % 7.0;
            into.min(7.0 - into)
        })
        .collect();
    let f = frame_of(w, h, |_, y| stripe(y), edge_dist);
    assert!(f.edge_dist.iter().all(|&d| d <= 4.0));
    let mut p = background_palette(&f, 4.0);
    p.sort();
    assert_eq!(p, vec![[50, 110, 60], [200, 120, 50]]);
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

/// A 40 × 30 frame of random colours and edge distances (0–6.4 px), from `seed`.
fn noise_frame(seed: u64) -> Frame {
    let mut lcg = crate::test_support::Lcg(seed);
    let mut next = || lcg.u32() as u8;
    let (w, h) = (40, 30);
    let rgb: Vec<u8> = (0..w * h * 3).map(|_| next()).collect();
    let edge_dist: Vec<f32> = (0..w * h).map(|_| next() as f32 / 40.0).collect();
    Frame { width: w, height: h, rgb, edge_dist, valid: None, x_min: 0 }
}

#[test]
fn precomputed_evidence_gives_exactly_algorithm_1() {
    let mut f = noise_frame(7);
    f.x_min = 3;
    f.valid = Some((0..f.width * f.height).map(|i| i % 7 != 0).collect());
    let colors = [[120, 60, 60], [60, 120, 60], [60, 60, 120], [118, 62, 61]];
    let rivals = Rivals { harness: &colors, ..Rivals::default() };
    let ev = color_evidence(&f, colors[0], &rivals, 256.0, f32::INFINITY, None);
    for (t1, t2, t3) in [(60.0, 1.5, 1.0), (40.0, 1.0, 0.8), (90.0, 2.5, 1.5), (255.0, 10.0, 3.0)] {
        assert_eq!(segment_with(&f, &ev, t1, t2, t3, 4.0), segment(&f, colors[0], &colors, t1, t2, t3, 4.0));
    }
    // Limited to what the thresholds can reach: the same masks within the limits.
    let limited = color_evidence(&f, colors[0], &rivals, 91.0, dilation_radius(1.5, 4.0) as f32, None);
    for (t1, t2, t3) in [(60.0, 1.5, 1.0), (40.0, 1.0, 0.8), (90.0, 2.5, 1.5)] {
        assert_eq!(segment_with(&f, &limited, t1, t2, t3, 4.0), segment(&f, colors[0], &colors, t1, t2, t3, 4.0));
    }
}

#[test]
fn shading_rays_keep_a_shadowed_blue_out_of_the_green_mask() {
    let (green, blue) = ([50, 108, 43], [48, 99, 157]);
    let shadowed_blue = [31, 64, 102]; // 0.65 × blue: within thr1 = 60 of green in every channel
    let lit_green = [62, 130, 52];
    let f = frame_of(2, 1, |x, _| if x == 0 { shadowed_blue } else { lit_green }, vec![0.0; 2]);
    let harness = [green, blue];
    let mask = |shading_rays| {
        let shading = if shading_rays { Shading::Rays } else { Shading::Off };
        let rivals = Rivals { harness: &harness, shading, ..Rivals::default() };
        segment_with(&f, &color_evidence(&f, green, &rivals, 60.0, 2.0, None), 60.0, 1.5, 1.0, 4.0).data
    };
    assert_eq!(mask(false), vec![true, true]); // Algorithm 1 as written takes the blue pixel
    assert_eq!(mask(true), vec![false, true]);
}

#[test]
fn deep_shadows_keep_another_cables_dark_rim_out_of_the_black_mask() {
    let (black, violet) = ([87, 81, 82], [146, 93, 172]);
    let violet_rim = [66, 42, 77]; // 0.45 × violet: darker than its ray under shading_rays alone
    let lit_black = [80, 75, 76];
    let f = frame_of(2, 1, |x, _| if x == 0 { violet_rim } else { lit_black }, vec![0.0; 2]);
    let harness = [black, violet];
    let mask = |deep_shadows| {
        let shading = if deep_shadows { Shading::RaysDeeperRivals } else { Shading::Rays };
        let rivals = Rivals { harness: &harness, shading, ..Rivals::default() };
        segment_with(&f, &color_evidence(&f, black, &rivals, 60.0, 2.0, None), 60.0, 1.5, 1.0, 4.0).data
    };
    assert_eq!(mask(false), vec![true, true]);
    assert_eq!(mask(true), vec![false, true]);
    // The cable's own ray is not deepened: a black pixel at 0.45 of black stays black.
    let f = frame_of(1, 1, |_, _| [39, 36, 37], vec![0.0]);
    let rivals = Rivals { harness: &harness, shading: Shading::RaysDeeperRivals, ..Rivals::default() };
    assert_eq!(
        segment_with(&f, &color_evidence(&f, black, &rivals, 60.0, 2.0, None), 60.0, 1.5, 1.0, 4.0).data,
        vec![true]
    );
}

#[test]
fn mixed_pixels_keep_a_blue_border_over_the_background_out_of_the_grey_mask() {
    let (grey, blue, background) = ([160, 160, 165], [60, 110, 190], [200, 200, 195]);
    let border = [130, 155, 193]; // blue blurred into the background: nearest to grey of the three
    let f = frame_of(2, 1, |x, _| if x == 0 { border } else { grey }, vec![0.0; 2]);
    let harness = [grey, blue];
    let mask = |mixed_pixels| {
        let rivals = Rivals { harness: &harness, background: &[background], mixed_pixels, ..Rivals::default() };
        segment_with(&f, &color_evidence(&f, grey, &rivals, 60.0, 2.0, None), 60.0, 1.5, 1.0, 4.0).data
    };
    assert_eq!(mask(false), vec![true, true]);
    assert_eq!(mask(true), vec![false, true]);
}

/// Three cable colours and two background ones, with every rival refinement on.
fn every_rival(thr2_limit: Option<f64>) -> Rivals<'static> {
    const COLORS: [[u8; 3]; 3] = [[120, 60, 60], [60, 120, 60], [60, 60, 120]];
    const BACKGROUND: [[u8; 3]; 2] = [[200, 190, 180], [40, 40, 40]];
    Rivals {
        harness: &COLORS,
        background: &BACKGROUND,
        shading: Shading::RaysDeeperRivals,
        mixed_pixels: true,
        thr2_limit,
    }
}

#[test]
fn a_thr2_limit_changes_no_mask_up_to_the_limit() {
    let mut f = noise_frame(11);
    f.edge_dist.iter_mut().for_each(|d| *d = 0.0);
    let all = every_rival(None);
    let colors = all.harness;
    let limited = Rivals { thr2_limit: Some(2.5), ..all.clone() };
    let (a, b) = (
        color_evidence(&f, colors[0], &all, 256.0, 1.0, None),
        color_evidence(&f, colors[0], &limited, 256.0, 1.0, None),
    );
    for t2 in [1.0, 1.5, 2.0, 2.5] {
        assert_eq!(segment_with(&f, &a, 255.0, t2, 1.0, 4.0), segment_with(&f, &b, 255.0, t2, 1.0, 4.0));
    }
}

#[test]
fn widened_evidence_is_the_evidence_computed_afresh() {
    // The critique raises thr1 and thr3 (A2.2, A2.3): evidence widened from the narrower
    // one must be exactly what a fresh computation gives, blends and all.
    let mut f = noise_frame(11);
    f.x_min = 2;
    let rivals = every_rival(Some(4.5));
    let colors = rivals.harness;
    let narrow = color_evidence(&f, colors[0], &rivals, 60.0, 2.0, None);
    let widened = color_evidence(&f, colors[0], &rivals, 72.0, 2.4, Some(&narrow));
    let fresh = color_evidence(&f, colors[0], &rivals, 72.0, 2.4, None);
    assert!(widened.candidates.len() > narrow.candidates.len());
    assert_eq!(widened.candidates, fresh.candidates);
    assert_eq!(widened.max_channel_diff, fresh.max_channel_diff);
    assert_eq!(widened.dist2, fresh.dist2);
    assert_eq!(widened.others_dist2, fresh.others_dist2);
    // Evidence for another thr2 limit skipped other blends: it lends nothing.
    let other_limit = Rivals { thr2_limit: Some(9.0), ..rivals.clone() };
    let from_other = color_evidence(&f, colors[0], &other_limit, 72.0, 2.4, Some(&narrow));
    let fresh_other = color_evidence(&f, colors[0], &other_limit, 72.0, 2.4, None);
    assert_eq!(from_other.others_dist2, fresh_other.others_dist2);
}

#[test]
fn nothing_left_of_the_connector_or_outside_the_photo() {
    let mut f = frame_of(4, 1, |_, _| [10, 10, 10], vec![0.0; 4]);
    f.x_min = 1;
    f.valid = Some(vec![true, true, false, true]);
    let m = segment(&f, [10, 10, 10], &[[10, 10, 10]], 60.0, 1.5, 1.0, 4.0);
    assert_eq!(m.data, vec![false, true, false, true]);
}
