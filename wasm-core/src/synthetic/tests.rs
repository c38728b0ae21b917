//! Tests of `synthetic`.

use super::*;

#[test]
fn deterministic_and_truth_starts_at_the_contract_start_points() {
    let cfg = SceneConfig { width: 400, height: 300, px_per_mm: 4.0, n_cables: 4, ..Default::default() };
    let a = render(&cfg).unwrap();
    let b = render(&cfg).unwrap();
    assert_eq!(a.rgb, b.rgb);
    let h = &a.description["harness"];
    let t = &a.description["truth"];
    let f: Vec<f64> = serde_json::from_value(h["connector"]["first_corner"].clone()).unwrap();
    let s: Vec<f64> = serde_json::from_value(h["connector"]["second_corner"].clone()).unwrap();
    for i in 0..4 {
        let frac = (i + 1) as f64 / 5.0;
        let expect = [f[0] + frac * (s[0] - f[0]), f[1] + frac * (s[1] - f[1])];
        let start: Vec<f64> = serde_json::from_value(t["cables"][i]["polyline"][0].clone()).unwrap();
        assert!((start[0] - expect[0]).abs() < 0.5 && (start[1] - expect[1]).abs() < 0.5, "{start:?} vs {expect:?}");
    }
}

#[test]
fn a_cable_pixel_has_roughly_the_reference_colour() {
    let cfg = SceneConfig {
        width: 400,
        height: 300,
        px_per_mm: 5.0,
        n_cables: 3,
        repeated_colors: false,
        ..Default::default()
    };
    let sc = render(&cfg).unwrap();
    // Along the cable (crossings aside) the pixels are near the reference colour.
    let c: Vec<f64> = serde_json::from_value(sc.description["harness"]["cables"][1]["color_rgb"].clone()).unwrap();
    let poly: Vec<[f64; 2]> = serde_json::from_value(sc.description["truth"]["cables"][1]["polyline"].clone()).unwrap();
    let mut diffs: Vec<f64> = poly
        .iter()
        .map(|p| {
            let i = 3 * (p[1].round() as usize * 400 + p[0].round() as usize);
            (0..3).map(|k| (sc.rgb[i + k] as f64 - c[k]).abs()).fold(0.0, f64::max)
        })
        .collect();
    diffs.sort_by(f64::total_cmp);
    assert!(diffs[diffs.len() / 2] < 40.0, "median channel difference {}", diffs[diffs.len() / 2]);
}

#[test]
fn rejects_absurd_configs() {
    assert!(render(&SceneConfig { n_cables: 1, ..Default::default() }).unwrap_err().contains("n_cables"));
    assert!(render(&SceneConfig { width: 10, ..Default::default() }).is_err());
}

#[test]
fn every_occluder_covers_the_starts_and_nothing_far_from_them() {
    // The kinds draw from their own random stream, so against the clamp only the covers differ.
    let base = SceneConfig {
        width: 500,
        height: 360,
        px_per_mm: 5.0,
        n_cables: 6,
        occluded_starts: true,
        ..Default::default()
    };
    let clamp = render(&base).unwrap();
    let first: Vec<f64> =
        serde_json::from_value(clamp.description["harness"]["connector"]["first_corner"].clone()).unwrap();
    for kind in [Occluder::BlackTape, Occluder::ClearTape, Occluder::Tie, Occluder::Pen, Occluder::SecondRow] {
        let other = render(&SceneConfig { occluder: kind, ..base.clone() }).unwrap();
        let changed: Vec<(usize, usize)> = (0..500 * 360)
            .filter(|&i| (0..3).any(|k| clamp.rgb[3 * i + k].abs_diff(other.rgb[3 * i + k]) > 30))
            .map(|i| (i % 500, i / 500))
            .collect();
        assert!(changed.len() > 200, "{kind:?} covers {} pixels", changed.len());
        let far =
            changed.iter().filter(|&&(x, y)| (x as f64 - first[0]).hypot(y as f64 - first[1]) > 40.0 * 5.0).count();
        assert_eq!(far, 0, "{kind:?} reaches {far} pixels more than 40 mm from the connector");
    }
}

#[test]
fn a_spec_from_the_second_corner_describes_the_same_photo() {
    let cfg = SceneConfig { width: 400, height: 300, px_per_mm: 4.0, n_cables: 4, ..Default::default() };
    let a = render(&cfg).unwrap();
    let b = render(&SceneConfig { from_second_corner: true, ..cfg }).unwrap();
    assert_eq!(a.rgb, b.rgb);
    let (ha, hb) = (&a.description["harness"], &b.description["harness"]);
    assert_eq!(ha["connector"]["first_corner"], hb["connector"]["second_corner"]);
    assert_eq!(hb["exit_side"], "left");
    let ids =
        |h: &serde_json::Value| h["cables"].as_array().unwrap().iter().map(|c| c["id"].clone()).collect::<Vec<_>>();
    let mut reversed = ids(ha);
    reversed.reverse();
    assert_eq!(ids(hb), reversed);
}

#[test]
fn mixed_diameters_thicken_cables_and_keep_d_the_smallest() {
    // Cables drawn thicker cover more pixels; the spec's diameter and the truth stay.
    let cfg = SceneConfig {
        width: 400,
        height: 300,
        px_per_mm: 5.0,
        n_cables: 5,
        blur_sigma: 0.0,
        noise_sigma: 0.0,
        ..Default::default()
    };
    let thin = render(&cfg).unwrap();
    let thick = render(&SceneConfig { diameter_spread: 0.5, ..cfg.clone() }).unwrap();
    let background = |s: &Scene| {
        s.rgb
            .chunks(3)
            .filter(|p| p[0].abs_diff(206) < 12 && p[1].abs_diff(204) < 12 && p[2].abs_diff(198) < 12)
            .count()
    };
    assert!(background(&thick) < background(&thin), "thicker cables cover more of the background");
    assert_eq!(thin.description["harness"]["cable_diameter_mm"], thick.description["harness"]["cable_diameter_mm"]);
    assert_eq!(thin.description["truth"]["cables"], thick.description["truth"]["cables"]);
    assert!(render(&SceneConfig { diameter_spread: 0.8, ..cfg }).unwrap_err().contains("diameter_spread"));
}

/// The truth's centrelines of a rendered scene, with each cable's label.
fn truth_lines(sc: &Scene) -> Vec<(String, Vec<[f64; 2]>)> {
    let cables = sc.description["truth"]["cables"].as_array().unwrap();
    cables
        .iter()
        .map(|c| (c["label"].as_str().unwrap().to_owned(), serde_json::from_value(c["polyline"].clone()).unwrap()))
        .collect()
}

/// Distance from `p` to the nearest vertex of `line` (the truth is sampled finely).
fn near(p: [f64; 2], line: &[[f64; 2]]) -> f64 {
    line.iter().map(|q| (p[0] - q[0]).hypot(p[1] - q[1])).fold(f64::INFINITY, f64::min)
}

#[test]
fn same_colour_followers_touch_their_neighbour_and_part_after_the_touching_share() {
    let base = SceneConfig {
        width: 700,
        height: 400,
        px_per_mm: 5.0,
        n_cables: 3,
        adjacent: true,
        bend: 0.3,
        ..Default::default()
    };
    let d_px = base.cable_diameter_mm * base.px_per_mm;
    let alike = render(&SceneConfig { same_colour_followers: 1.0, ..base.clone() }).unwrap();
    let lines = truth_lines(&alike);
    // A bundle of three: the followers take the colour of the cable before them.
    assert!(lines.iter().all(|(l, _)| *l == lines[0].0), "{:?}", lines.iter().map(|(l, _)| l).collect::<Vec<_>>());
    // Halfway along, neighbours touch: centres about one diameter apart.
    let mid = lines[1].1[lines[1].1.len() / 2];
    let gap = near(mid, &lines[0].1);
    assert!((gap - d_px).abs() < 0.2 * d_px, "gap {gap} px, D {d_px} px");
    // Without the option the scene is as it was: colours from the palette, no draw taken.
    let before = render(&base).unwrap();
    let after = render(&SceneConfig { same_colour_followers: 0.0, touching_share: 0.0, ..base.clone() }).unwrap();
    assert_eq!(before.rgb, after.rgb);
    // With a touching share, a follower is far from its leader near the end of the run.
    let parting = render(&SceneConfig { touching_share: 0.3, ..base.clone() }).unwrap();
    let lines = truth_lines(&parting);
    let inside: Vec<[f64; 2]> =
        lines[1].1.iter().copied().filter(|p| p[0] >= 0.0 && p[0] < 700.0 && p[1] >= 0.0 && p[1] < 400.0).collect();
    let late = inside[inside.len() * 9 / 10];
    assert!(near(late, &lines[0].1) > 2.0 * d_px, "{} px from the leader", near(late, &lines[0].1));
}

#[test]
fn a_shifted_connector_moves_its_corners_and_cables_by_the_shift() {
    let cfg = SceneConfig { width: 400, height: 300, px_per_mm: 4.0, n_cables: 4, bend: 0.5, ..Default::default() };
    let a = render(&cfg).unwrap();
    // Exit direction 0°: u is +x, v is +y (mm, 4 px each).
    let b = render(&SceneConfig { connector_shift_mm: [3.0, -2.0], ..cfg.clone() }).unwrap();
    let corner = |s: &Scene, k: &str| -> Vec<f64> {
        serde_json::from_value(s.description["harness"]["connector"][k].clone()).unwrap()
    };
    for k in ["first_corner", "second_corner"] {
        let (p, q) = (corner(&a, k), corner(&b, k));
        assert!((q[0] - p[0] - 12.0).abs() < 1e-9 && (q[1] - p[1] + 8.0).abs() < 1e-9, "{k}: {p:?} → {q:?}");
    }
    let start = |s: &Scene| -> Vec<f64> {
        serde_json::from_value(s.description["truth"]["cables"][0]["polyline"][0].clone()).unwrap()
    };
    let (p, q) = (start(&a), start(&b));
    assert!((q[0] - p[0] - 12.0).abs() < 1e-9 && (q[1] - p[1] + 8.0).abs() < 1e-9);
    // The background stays where it was: a corner of the photo far from the harness is unchanged.
    assert_eq!(a.rgb[(299 * 400 + 399) * 3], b.rgb[(299 * 400 + 399) * 3]);
    assert!(a.rgb != b.rgb);
    // Without the shift the truth's scene is written as before.
    assert!(a.description["truth"]["scene"].get("connector_shift_mm").is_none_or(|v| v.is_null()));
    assert!(render(&SceneConfig { connector_shift_mm: [f64::NAN, 0.0], ..cfg })
        .unwrap_err()
        .contains("connector_shift_mm"));
}

#[test]
fn a_turned_connector_turns_its_corners_about_its_middle() {
    let cfg = SceneConfig { width: 400, height: 300, px_per_mm: 4.0, n_cables: 4, ..Default::default() };
    let a = render(&cfg).unwrap();
    let b = render(&SceneConfig { connector_turn_deg: 12.0, ..cfg.clone() }).unwrap();
    let corners = |s: &Scene| -> [Vec<f64>; 2] {
        ["first_corner", "second_corner"]
            .map(|k| serde_json::from_value(s.description["harness"]["connector"][k].clone()).unwrap())
    };
    let ([p1, p2], [q1, q2]) = (corners(&a), corners(&b));
    // The same middle; the edge from one corner to the other turned by 12°.
    assert!(((p1[0] + p2[0]) - (q1[0] + q2[0])).abs() < 1e-9 && ((p1[1] + p2[1]) - (q1[1] + q2[1])).abs() < 1e-9);
    let turn = (q2[1] - q1[1]).atan2(q2[0] - q1[0]) - (p2[1] - p1[1]).atan2(p2[0] - p1[0]);
    assert!((turn.to_degrees() - 12.0).abs() < 1e-9, "{}", turn.to_degrees());
    assert!(render(&SceneConfig { connector_turn_deg: 91.0, ..cfg }).unwrap_err().contains("connector_turn_deg"));
}

#[test]
fn moved_free_cables_swing_from_the_scene_unmoved_and_come_in_from_the_border() {
    let base =
        FreeSceneConfig { seed: 3, width: 480, height: 360, n_cables: 4, from_border: 0.5, ..Default::default() };
    let still = render_free(&base).unwrap();
    let moving =
        |phase: f64| FreeSceneConfig { motion_px: 30.0, motion_deg: 10.0, motion_phase: phase, ..base.clone() };
    let first = render_free(&moving(0.0)).unwrap();
    let later = render_free(&moving(0.25)).unwrap();
    let (s0, f0, l0) = (truth_lines(&still), truth_lines(&first), truth_lines(&later));
    let border = |p: [f64; 2]| p[0].min(p[1]).min(479.0 - p[0]).min(359.0 - p[1]);
    for (k, spec) in first.description["harness"]["cables"].as_array().unwrap().iter().enumerate() {
        let on_border = spec["start_on_border"] == serde_json::json!(true);
        // Unmoved at phase 0: each truth starts where it did (a border start within a step).
        assert!(near(f0[k].1[0], &s0[k].1) < 1.0, "cable {k} starts elsewhere at phase 0");
        // Moved at a quarter: by no more than the slide and the turn allow, and a cable that
        // comes in from the border still starts on it.
        let moved = near(l0[k].1[1], &f0[k].1);
        assert!(moved < 30.0 + 480.0 * 5f64.to_radians() + 1.0, "cable {k} moved {moved} px");
        if on_border {
            assert!(border(l0[k].1[0]) < 1.0, "cable {k} starts at {:?}, off the border", l0[k].1[0]);
        }
    }
    assert_ne!(first.rgb, later.rgb);
    // The same phase twice is the same frame.
    assert_eq!(later.rgb, render_free(&moving(0.25)).unwrap().rgb);
    // Settings out of range are named.
    assert!(render_free(&FreeSceneConfig { motion_px: -3.0, ..base.clone() }).unwrap_err().contains("motion_px"));
    assert!(render_free(&FreeSceneConfig { motion_deg: 120.0, ..base.clone() }).unwrap_err().contains("motion_deg"));
    assert!(render_free(&FreeSceneConfig { motion_phase: f64::NAN, ..base }).unwrap_err().contains("motion_phase"));
}

#[test]
fn a_hand_covers_what_it_lies_over_and_nothing_else() {
    let cfg = SceneConfig { width: 400, height: 300, px_per_mm: 4.0, n_cables: 4, ..Default::default() };
    let hand = Hand { from: [200.0, -40.0], to: [200.0, 150.0], width_px: 60.0, color_rgb: None, fingers: None };
    let (bare, covered) = (render(&cfg).unwrap(), render(&SceneConfig { hand: Some(hand), ..cfg.clone() }).unwrap());
    let px = |s: &Scene, x: usize, y: usize| [0, 1, 2].map(|k| s.rgb[3 * (y * 400 + x) + k] as f64);
    // Under the middle of the arm: skin, whatever lay there.
    let skin = px(&covered, 200, 60);
    assert!((0..3).all(|k| (skin[k] - Hand::COLOR[k]).abs() < 40.0), "{skin:?}");
    // Farther than the blur reaches from it: the same photo.
    for (x, y) in [(100, 60), (300, 200), (200, 250), (20, 280)] {
        assert_eq!(px(&bare, x, y), px(&covered, x, y), "at ({x}, {y})");
    }
    // The operator's picks are taken where the hand is not: no colour takes the skin's.
    for (a, b) in bare.description["harness"]["cables"]
        .as_array()
        .unwrap()
        .iter()
        .zip(covered.description["harness"]["cables"].as_array().unwrap())
    {
        let [a, b] = [a, b].map(|c| serde_json::from_value::<[f64; 3]>(c["color_rgb"].clone()).unwrap());
        assert!((0..3).all(|k| (a[k] - b[k]).abs() <= 6.0), "{a:?} against {b:?}");
    }
    // The truth's scene names it; a scene without one is written as before.
    assert_eq!(covered.description["truth"]["scene"]["hand"]["width_px"], 60.0);
    assert!(bare.description["truth"]["scene"].get("hand").is_none());
    // A glove is painted in its own colour.
    let blue = [60.0, 90.0, 200.0];
    let gloved = render(&SceneConfig { hand: Some(Hand { color_rgb: Some(blue), ..hand }), ..cfg.clone() }).unwrap();
    let glove = px(&gloved, 200, 60);
    assert!((0..3).all(|k| (glove[k] - blue[k]).abs() < 40.0), "{glove:?}");
    let bad = SceneConfig { hand: Some(Hand { width_px: f64::NAN, ..hand }), ..cfg.clone() };
    assert!(render(&bad).unwrap_err().contains("hand: width_px"));
    let bad = SceneConfig { hand: Some(Hand { color_rgb: Some([0.0, 256.0, 0.0]), ..hand }), ..cfg.clone() };
    assert!(render(&bad).unwrap_err().contains("hand: color_rgb"));
    let bad = SceneConfig { hand: Some(Hand { fingers: Some(6), ..hand }), ..cfg };
    assert!(render(&bad).unwrap_err().contains("hand: fingers must be 0 to 5, got 6"));
}

#[test]
fn a_hand_with_fingers_covers_them_and_leaves_the_bench_between_them() {
    let cfg = SceneConfig { width: 400, height: 300, px_per_mm: 4.0, n_cables: 4, ..Default::default() };
    let fist = Hand { from: [200.0, -40.0], to: [200.0, 100.0], width_px: 60.0, color_rgb: None, fingers: None };
    let open = Hand { fingers: Some(4), ..fist };
    let (bare, fisted, opened) =
        [None, Some(fist), Some(open)].map(|hand| render(&SceneConfig { hand, ..cfg.clone() }).unwrap()).into();
    let px = |s: &Scene, x: usize, y: usize| [0, 1, 2].map(|k| s.rgb[3 * (y * 400 + x) + k] as f64);
    // 0.7 of a hand width past the palm's end: on a finger (1.5 pitches off the axis), painted;
    // between two fingers (on the axis) and beyond the fist, the photo as it was.
    let (finger_x, gap_x, y) = (200 + (1.5 * Hand::FINGER_PITCH * 60.0) as usize, 200, 142);
    assert!(open.covers(crate::geometry::Point::new(finger_x as f64, y as f64)));
    assert!(!open.covers(crate::geometry::Point::new(gap_x as f64, y as f64)));
    let (skin, under) = (px(&opened, finger_x, y), px(&bare, finger_x, y));
    assert!((0..3).any(|k| (skin[k] - under[k]).abs() > 40.0), "{skin:?} against {under:?}");
    // (The blur carries a little of the fingers into the gap.)
    let near = |s: &Scene, x: usize| (0..3).all(|k| (px(s, x, y)[k] - px(&bare, x, y)[k]).abs() <= 16.0);
    assert!(near(&opened, gap_x), "{:?} against {:?}", px(&opened, gap_x, y), px(&bare, gap_x, y));
    assert!(near(&fisted, finger_x));
    // The fist is painted as before fingers existed: the arm alone.
    assert_eq!(px(&fisted, 200, 60), px(&opened, 200, 60));
    assert_eq!(opened.description["truth"]["scene"]["hand"]["fingers"], 4);
    assert!(fisted.description["truth"]["scene"]["hand"].get("fingers").is_none());
}
