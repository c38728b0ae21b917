//! Tests of `pipeline`.

use super::*;

fn attempt(skeleton: Vec<Point>, fit: Polynomial, x_from: f64) -> Attempt {
    Attempt { skeleton, fit: Some(fit), success: true, ..Attempt::nothing(x_from, true, vec![]) }
}

fn request(start: [f64; 2]) -> CableRequest {
    CableRequest { id: "c1".into(), color: [0, 0, 0], start, length_px: None, seed: 1, avoid: vec![], via: vec![] }
}

#[test]
fn extend_to_border_continues_a_line_hidden_before_the_border_and_nothing_else() {
    use crate::test_support::{cfg, draw};
    let f = |x: f64| 30.0 + 0.05 * x;
    let mut m = Mask::new(200, 60);
    draw(&mut m, 0, 180, 4.0, f); // hidden over the last 20 px
    let line: Vec<Point> = (0..23).map(|i| Point::new(i as f64 * 8.0, f(i as f64 * 8.0))).collect();
    let fit = fitting::fit_order(&line, 1).unwrap();
    let mut back = cfg(200);
    back.direction = -1.0;
    let (ext, refit) = extend_to_border(&m, line.clone(), fit.clone(), 199.0, &back, 1);
    assert!(ext.last().unwrap().x >= 198.0, "reaches the border");
    assert!((refit.eval(195.0) - f(195.0)).abs() < 1.0);
    // When the cable simply ends well before the border, nothing is added.
    let mut short = Mask::new(300, 60);
    draw(&mut short, 0, 180, 4.0, f);
    let (same, _) = extend_to_border(&short, line.clone(), fit, 299.0, &back, 1);
    assert_eq!(same.len(), line.len());
}

#[test]
fn bridge_replaces_a_wrong_head_by_the_path_from_the_start_and_leaves_an_unmet_line() {
    use crate::test_support::{cfg, draw};
    // The cable runs along y = 30 from the start at x = 0; the BWP line reached the
    // connector along a wrong diagonal from (0, 50) and joins the cable at x = 40.
    let mut m = Mask::new(300, 80);
    draw(&mut m, 0, 300, 4.0, |_| 30.0);
    let mut line: Vec<Point> = (0..6).map(|i| Point::new(i as f64 * 8.0, 50.0 - 0.5 * i as f64 * 8.0)).collect();
    line.extend((6..37).map(|i| Point::new(i as f64 * 8.0, 30.0)));
    let mut back = cfg(300);
    back.direction = -1.0;
    let start = Point::new(0.0, 30.0);
    let (spliced, fit) = bridge_from_start(&m, start, &line, &back, 4.0, 1).expect("the bridge meets the line");
    assert!(spliced.iter().all(|p| (p.y - 30.0).abs() < 1.0), "the diagonal head is gone");
    assert!(spliced.windows(2).all(|w| w[0].x < w[1].x));
    assert!((fit.eval(0.0) - 30.0).abs() < 1.0);
    // A line the path from the start never meets (another cable) is left alone.
    let other: Vec<Point> = (0..37).map(|i| Point::new(i as f64 * 8.0, 60.0)).collect();
    assert!(bridge_from_start(&m, start, &other, &back, 4.0, 1).is_none());
}

#[test]
fn share_near_measures_how_much_of_a_curve_follows_another() {
    let along = |y: f64, n: usize| (0..n).map(|i| Point::new(i as f64 * 8.0, y)).collect::<Vec<_>>();
    let other = along(20.0, 10);
    assert_eq!(share_near(&along(22.0, 10), &other, 4.0), 1.0);
    assert_eq!(share_near(&along(30.0, 10), &other, 4.0), 0.0);
    // Half of a twice-as-long curve runs beside it: a share of one half, not "follows".
    let half = share_near(&along(21.0, 20), &other, 4.0);
    assert!((half - 0.5).abs() < 0.06, "{half}");
    let mut cable = request([0.0, 20.0]);
    cable.avoid = vec![other.iter().map(|p| [p.x, p.y]).collect()];
    assert!(follows_avoided(&along(21.0, 10), &cable, 4.0));
    assert!(!follows_avoided(&along(40.0, 10), &cable, 4.0));
    // Two cables running side by side, one diameter apart, do not follow each other.
    assert!(!follows_avoided(&along(24.0, 10), &cable, 4.0));
}

#[test]
fn shared_run_is_the_longest_stretch_on_the_other_curve() {
    let other: Vec<Point> = (0..=20).map(|i| Point::new(i as f64 * 10.0, 50.0)).collect();
    // On the other curve from x = 40 to x = 120, off it before and after.
    let points: Vec<Point> = (0..=20)
        .map(|i| i as f64 * 10.0)
        .map(|x| Point::new(x, if (40.0..=120.0).contains(&x) { 51.0 } else { 60.0 }))
        .collect();
    assert_eq!(shared_run(&points, &other, 2.0), 80.0);
    // A curve beside it one diameter (4 px) away shares nothing at half a diameter.
    let beside: Vec<Point> = other.iter().map(|p| Point::new(p.x, p.y + 4.0)).collect();
    assert_eq!(shared_run(&beside, &other, 2.0), 0.0);
}

#[test]
fn forward_check_takes_fwp_only_when_it_succeeds_and_captures_clearly_more() {
    let line: Vec<Point> = (0..10).map(|i| Point::new(i as f64 * 8.0, 20.0)).collect();
    let fit = fitting::fit_order(&line, 1).unwrap();
    let with =
        |captured: usize, success: bool| Attempt { captured, success, ..attempt(line.clone(), fit.clone(), 0.0) };
    let backward = with(500, true);
    assert!(forward_check_prefers(&with(600, true), &backward));
    assert!(!forward_check_prefers(&with(510, true), &backward), "within the margin: BWP stays");
    assert!(!forward_check_prefers(&with(900, false), &backward), "FWP that did not succeed is no check");
    assert!(!forward_check_prefers(
        &Attempt { captured: 900, success: true, ..Attempt::nothing(0.0, true, vec![]) },
        &backward
    ));
}

#[test]
fn anchor_bends_the_extrapolated_stretch_onto_the_start_and_leaves_the_rest() {
    // Skeleton from x = 40 (the first 40 px occluded), fitted line y = 50; the start is at y = 56.
    let skeleton: Vec<Point> = (0..20).map(|i| Point::new(40.0 + 8.0 * i as f64, 50.0)).collect();
    let fit = fitting::fit_order(&skeleton, 1).unwrap();
    let a = attempt(skeleton, fit, 0.0);
    let cable = request([0.0, 56.0]);
    let paper = PipelineOptions::paper().output_curve;
    let plain = output_polyline(&a, &cable, 4.0, &paper);
    let anchored = output_polyline(&a, &cable, 4.0, &OutputCurveOptions { anchor_start: true, ..paper });
    assert!((plain[0].y - 50.0).abs() < 1e-6);
    assert!((anchored[0].y - 56.0).abs() < 1e-6, "starts at the start point");
    let y_at = |pts: &[Point], x: f64| pts.iter().min_by(|p, q| (p.x - x).abs().total_cmp(&(q.x - x).abs())).unwrap().y;
    assert!(y_at(&anchored, 20.0) > 50.0 && y_at(&anchored, 20.0) < 56.0, "blends over the gap");
    assert!((y_at(&anchored, 60.0) - 50.0).abs() < 1e-6, "beyond the first skeleton point + 3 D: unchanged");
    // An offset of more than 4 D is another cable's line: no anchoring.
    let far = output_polyline(&a, &request([0.0, 70.0]), 4.0, &OutputCurveOptions { anchor_start: true, ..paper });
    assert!((far[0].y - 50.0).abs() < 1e-6);
}

#[test]
fn bwp_reach_sends_a_line_that_stops_at_73_percent_to_the_critique() {
    use crate::test_support::draw;
    // One cable from the connector (x = 0) that the mask loses at x = 146 of 199: 73 %
    // of the analysed length, enough for the authors' 70 % and short of `BWP_REACH_SHARE`.
    let (w, h) = (200, 60);
    let mut m = Mask::new(w, h);
    draw(&mut m, 0, 146, 4.0, |_| 30.0);
    let frame =
        Frame { width: w, height: h, rgb: vec![0; w * h * 3], edge_dist: vec![0.0; w * h], valid: None, x_min: 0 };
    let settings = |bwp_reach| EngineSettings {
        px_per_d: 4.0,
        px_per_mm: 4.0,
        algorithm: Algorithm::Bwp,
        critique: true,
        all_colors: vec![[0, 0, 0]],
        debug: false,
        initial: None,
        pipeline: PipelineOptions {
            line_choice: LineChoiceOptions { bwp_reach, ..PipelineOptions::paper().line_choice },
            ..PipelineOptions::paper()
        },
    };
    let p = Params::initial(4.0);
    let run = |bwp_reach| run_bwp(&m, &frame, &request([0.0, 30.0]), &p, &settings(bwp_reach), &mut Cache::default());
    let reaching = run(true);
    assert!(reaching.fit.is_some() && reaching.start_error.unwrap() < 4.0, "the line is found and meets the start");
    assert!(!reaching.success, "73 % is short of the required reach");
    assert!(run(false).success, "without bwp_reach the start alone decides");
}

/// An accepted estimate along y over x in [0, 50) with the given line likelihood.
fn accepted_estimate(id: &str, y: f64, share: f64, line_likelihood: f64) -> CableEstimate {
    CableEstimate {
        id: id.into(),
        status: Status::Ok,
        polyline: (0..50).map(|x| [x as f64, y]).collect(),
        skeleton: (0..13).map(|i| [i as f64 * 4.0, y]).collect(),
        model: None,
        iterations: vec![IterationRecord {
            params: Params::initial(4.0),
            success: true,
            init_ok: true,
            mp: 0,
            mpc: 0,
            captured: 100,
            segmented: 100,
            line_likelihood,
            start_error: Some(0.5),
            problem: None,
            action: None,
            reverted: false,
            debug: None,
        }],
        chosen_iteration: Some(0),
        problems: vec![],
        algorithm: Algorithm::Bwp,
        unsupported_share: Some(share),
        agreement: None,
        junctions: None,
        end: None,
        free_tail_from: None,
    }
}

#[test]
fn the_verdict_keeps_ok_for_supported_confident_curves_of_their_own() {
    // Six accepted cables: two red ones on one line, a blue one whose curve is 40 % off its
    // mask, a blue one on its own, well supported, a blue one one diameter beside it, and a
    // green one with a poor line likelihood.
    let (w, h) = (60, 40);
    let frame =
        Frame { width: w, height: h, rgb: vec![0; w * h * 3], edge_dist: vec![0.0; w * h], valid: None, x_min: 0 };
    let cable = |id: &str, color: [u8; 3], y: f64, share: f64, lkh: f64| HarnessCable {
        request: CableRequest {
            id: id.into(),
            color,
            start: [0.0, y],
            length_px: None,
            seed: 1,
            avoid: vec![],
            via: vec![],
        },
        estimate: Some(accepted_estimate(id, y, share, lkh)),
    };
    let run = |supported_ok: bool| {
        let settings = EngineSettings {
            px_per_d: 4.0,
            px_per_mm: 4.0,
            algorithm: Algorithm::Bwp,
            critique: true,
            all_colors: vec![[200, 0, 0], [200, 0, 0], [0, 0, 200], [0, 0, 200], [0, 0, 200], [0, 200, 0]],
            debug: false,
            initial: None,
            pipeline: PipelineOptions { verdict: VerdictOptions { supported_ok }, ..PipelineOptions::best() },
        };
        let mut cables = vec![
            cable("r1", [200, 0, 0], 5.0, 0.0, 0.95),
            cable("r2", [200, 0, 0], 5.5, 0.0, 0.95),
            cable("b1", [0, 0, 200], 15.0, 0.4, 0.95),
            cable("b2", [0, 0, 200], 25.0, 0.1, 0.95),
            cable("b3", [0, 0, 200], 29.0, 0.0, 0.95),
            cable("g1", [0, 200, 0], 35.0, 0.0, 0.3),
        ];
        let pass = harness_pass(&frame, &settings, &mut Cache::default(), &mut cables);
        let statuses = cables.iter().map(|c| c.estimate.as_ref().unwrap().status).collect::<Vec<_>>();
        let confidence = pass.confidence.iter().map(|(_, p, _)| *p).collect::<Vec<_>>();
        let alongside = pass.confidence.iter().map(|(_, _, e)| e.alongside).collect::<Vec<_>>();
        (statuses, confidence, alongside)
    };
    use Status::*;
    let (statuses, p, alongside) = run(true);
    assert_eq!(statuses, vec![Uncertain, Uncertain, Uncertain, Ok, Ok, Uncertain]);
    // Beside a cable of its colour (one diameter apart), not on it (the red pair: `shared`).
    assert_eq!(alongside, vec![0.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
    assert!(p[3] >= OK_CONFIDENCE, "the supported cable of its own is confident: {p:?}");
    assert!(p[0] < p[3] && p[2] < p[3] && p[5] < p[3], "sharing, off the mask and a poor line cost confidence: {p:?}");
    assert!(p.iter().all(|v| (0.0..=1.0).contains(v)));
    let (paper, same, _) = run(false);
    assert_eq!(paper, vec![Ok; 6], "the paper's verdict: ok when the critique accepts");
    assert_eq!(same, p, "the confidence does not depend on the verdict");
}

#[test]
fn a_curve_the_second_propagation_leaves_is_trusted_less() {
    // A well-supported BWP curve, checked by FWP from the start: when FWP's skeleton runs on
    // the curve all the way the cable is `ok`-confident; when most of FWP's skeleton leaves
    // the curve (the two propagations followed different cables), the odds that it is wrong
    // are several times higher.
    let estimate = |other_on_curve: f64| CableEstimate {
        agreement: Some(Agreement { curve_on_other: 1.0, other_on_curve }),
        ..accepted_estimate("c1", 10.0, 0.0, 0.95)
    };
    let evidence = |e: &CableEstimate| {
        let (checked, agreement, other_on_curve) = Agreement::evidence(e.agreement);
        Evidence {
            accepted: 1.0,
            line_likelihood: 0.95,
            reach: 1.0,
            checked,
            agreement,
            other_on_curve,
            ..Evidence::default()
        }
    };
    let (agrees, leaves) = (estimate(1.0), estimate(0.2));
    let (p_agrees, p_leaves) = (confidence(&agrees, &evidence(&agrees)), confidence(&leaves, &evidence(&leaves)));
    assert!(p_agrees >= OK_CONFIDENCE, "{p_agrees}");
    let wrong_odds = |p: f64| (1.0 - p) / p;
    assert!(wrong_odds(p_leaves) > 5.0 * wrong_odds(p_agrees), "{p_leaves} against {p_agrees}");
}

#[test]
fn a_memo_serves_the_same_frame_under_settings_that_differ_only_in_the_critique() {
    let settings = EngineSettings {
        px_per_d: 4.0,
        px_per_mm: 4.0,
        algorithm: Algorithm::Bwp,
        critique: false,
        all_colors: vec![[200, 0, 0], [0, 0, 200]],
        debug: false,
        initial: None,
        pipeline: PipelineOptions::best(),
    };
    let full = EngineSettings { critique: true, debug: true, ..settings.clone() };
    assert!(settings.fill_caches_alike(&full));
    assert!(!settings.fill_caches_alike(&EngineSettings { pipeline: PipelineOptions::paper(), ..full.clone() }));
    assert!(!settings.fill_caches_alike(&EngineSettings { all_colors: vec![[200, 0, 0]], ..full.clone() }));
    assert!(!settings.fill_caches_alike(&EngineSettings { px_per_d: 5.0, ..full }));
    let frame = Frame { width: 2, height: 1, rgb: vec![1; 6], edge_dist: vec![0.5, 1.0], valid: None, x_min: 0 };
    assert!(frame == frame.clone());
    assert!(frame != Frame { edge_dist: vec![0.5, 1.5], ..frame.clone() });
    assert!(frame != Frame { rgb: vec![1, 1, 1, 1, 1, 2], ..frame.clone() });
    assert!(frame != Frame { valid: Some(vec![true, false]), ..frame.clone() });
    assert!(frame != Frame { x_min: 1, ..frame.clone() });
}
