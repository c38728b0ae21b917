//! Tests of `propagation::forward`.

use super::*;
use crate::options::{Candidates, PipelineOptions};
use crate::test_support::{cfg, draw, Lcg};

fn max_err(points: &[Point], f: impl Fn(f64) -> f64) -> f64 {
    points.iter().map(|p| (p.y - f(p.x)).abs()).fold(0.0, f64::max)
}

#[test]
fn the_paper_travels_along_the_two_previous_points_and_the_smoothed_direction_over_three_steps() {
    // A path that bends up steeply at its last step.
    let pts = [Point::new(0.0, 0.0), Point::new(4.0, 0.0), Point::new(8.0, 0.0), Point::new(9.0, 4.0)];
    let (dx, dy) = travel_direction(&pts, 1.0, TravelDirection::TwoPoints);
    assert!((dx - 1.0 / 17f64.sqrt()).abs() < 1e-12 && (dy - 4.0 / 17f64.sqrt()).abs() < 1e-12);
    // Smoothed: from the first point (three steps back), 9 × 4, well within ±75°.
    let (dx, dy) = travel_direction(&pts, 1.0, TravelDirection::Smoothed);
    assert!((dy.atan2(dx) - 4f64.atan2(9.0)).abs() < 1e-12);
    // Straight up is beyond ±75°: smoothed clamps, the paper follows it.
    let up = [Point::new(0.0, 0.0), Point::new(0.001, 5.0)];
    assert!(
        (travel_direction(&up, 1.0, TravelDirection::Smoothed)
            .1
            .atan2(travel_direction(&up, 1.0, TravelDirection::Smoothed).0)
            - 75f64.to_radians())
        .abs()
            < 1e-9
    );
    assert!(travel_direction(&up, 1.0, TravelDirection::TwoPoints).1 > 0.999);
}

#[test]
fn the_turn_check_agrees_with_the_angle_comparison() {
    let max = 40f64.to_radians();
    let mut lcg = Lcg(3);
    let mut next = || lcg.unit() * 2.0 - 1.0;
    let by_angles = |v: (f64, f64), d: (f64, f64)| angle_diff(v.1.atan2(v.0), d.1.atan2(d.0)) > max;
    for _ in 0..20_000 {
        let (v, d) = ((next() * 9.0, next() * 9.0), (next(), next()));
        assert_eq!(sharp_turn(v, d, max, max.cos()), by_angles(v, d), "{v:?} {d:?}");
    }
    // At the limit itself, both ways.
    for a in [max - 1e-12, max, max + 1e-12] {
        let v = (a.cos() * 8.0, a.sin() * 8.0);
        assert_eq!(sharp_turn(v, (1.0, 0.0), max, max.cos()), by_angles(v, (1.0, 0.0)));
    }
}

#[test]
fn follows_a_straight_cable_to_the_image_end() {
    let mut m = Mask::new(200, 60);
    draw(&mut m, 0, 200, 4.0, |_| 30.0);
    let r = propagate(&m, Point::new(2.0, 30.0), &cfg(200));
    assert!(r.success);
    assert_eq!(r.stop, Some(StopReason::ImageEnd));
    assert!(r.points.last().unwrap().x >= 190.0);
    assert!(max_err(&r.points, |_| 30.0) <= 2.0);
    assert_eq!(r.mp, 0);
}

#[test]
fn follows_a_curved_cable_within_a_pixel_or_two() {
    let f = |x: f64| 60.0 + 25.0 * (x / 40.0).sin();
    let mut m = Mask::new(300, 120);
    draw(&mut m, 0, 300, 4.0, f);
    let r = propagate(&m, Point::new(1.0, f(1.0).round()), &cfg(300));
    assert!(r.success);
    assert!(max_err(&r.points, f) <= 2.5, "err {}", max_err(&r.points, f));
}

#[test]
fn invents_points_through_a_short_gap_and_counts_the_misses() {
    let mut m = Mask::new(200, 60);
    draw(&mut m, 0, 90, 4.0, |_| 30.0);
    draw(&mut m, 110, 200, 4.0, |_| 30.0);
    let r = propagate(&m, Point::new(2.0, 30.0), &cfg(200));
    assert!(r.success);
    assert!(r.mp >= 1 && r.mpc >= 1);
    assert!(r.invented.iter().any(|&v| v));
    assert!(max_err(&r.points, |_| 30.0) <= 2.0);
}

#[test]
fn stops_after_too_many_consecutive_misses_and_drops_invented_tail() {
    let mut m = Mask::new(300, 60);
    draw(&mut m, 0, 100, 4.0, |_| 30.0);
    let r = propagate(&m, Point::new(2.0, 30.0), &cfg(300));
    assert_eq!(r.stop, Some(StopReason::Misses));
    assert!(!r.success);
    let last = r.points.last().unwrap();
    assert!(last.x <= 100.0 && last.x >= 90.0, "last {last:?}");
    assert!(!r.invented.last().unwrap());
}

#[test]
fn window_connectivity_by_bits_equals_the_pixel_flood_fill() {
    // Random masks, windows in both directions: the same reachable set.
    let mut lcg = Lcg(12345);
    let mut rnd = move || lcg.u32();
    for trial in 0..300 {
        let mut m = Mask::new(60, 60);
        let density = 30 + trial % 50;
        for i in 0..m.data.len() {
            m.data[i] = rnd() % 100 < density;
        }
        let (depth, hh, dir) = (4 + (trial % 9) as i64, 2 + (trial % 7) as i64, if trial % 2 == 0 { 1 } else { -1 });
        let p = (30, 30);
        let bits = connected_in_window(&m, p, depth, hh, dir, WindowReach::Bits(Vec::new()));
        let pixels = connected_in_window_by_pixels(&m, p, depth, hh, dir);
        for k in 0..=depth {
            for r in 0..=2 * hh {
                let c = Point::new((p.0 + dir * k) as f64, (p.1 + r - hh) as f64);
                assert_eq!(bits.contains(&c, p, hh, dir), pixels.contains(&c, p, hh, dir), "trial {trial} k {k} r {r}");
            }
        }
    }
}

#[test]
fn keeps_the_invented_points_that_bridge_an_occlusion_at_the_image_end() {
    // The cable is hidden over its last 20 px, up to the image border.
    let mut m = Mask::new(200, 60);
    draw(&mut m, 0, 180, 4.0, |_| 30.0);
    let r = propagate(&m, Point::new(2.0, 30.0), &cfg(200));
    assert_eq!(r.stop, Some(StopReason::ImageEnd));
    assert!(*r.invented.last().unwrap());
    assert!(r.points.last().unwrap().x >= 198.0);
    // The same when x_stop is only a length limit: the tail is an extrapolation, dropped.
    let mut c = cfg(200);
    c.x_stop_is_border = false;
    let r = propagate(&m, Point::new(2.0, 30.0), &c);
    assert!(!r.invented.last().unwrap());
    assert!(r.points.last().unwrap().x <= 180.0);
}

#[test]
fn stops_at_the_requested_length() {
    let mut m = Mask::new(300, 60);
    draw(&mut m, 0, 300, 4.0, |_| 30.0);
    let mut c = cfg(300);
    c.max_arc = 100.0;
    let r = propagate(&m, Point::new(2.0, 30.0), &c);
    assert_eq!(r.stop, Some(StopReason::Length));
    let x = r.points.last().unwrap().x;
    assert!((100.0..=120.0).contains(&x), "x {x}");
}

#[test]
fn keeps_to_its_cable_when_another_runs_one_diameter_away() {
    // Two cables 4 px wide with centres 8 px apart (one diameter of gap), one converging.
    let mut m = Mask::new(240, 80);
    draw(&mut m, 0, 240, 4.0, |_| 30.0);
    draw(&mut m, 0, 240, 4.0, |x| 38.0 + 0.02 * x);
    let r = propagate(&m, Point::new(2.0, 30.0), &cfg(240));
    assert!(r.success);
    assert!(max_err(&r.points, |_| 30.0) <= 2.0);
}

#[test]
fn connected_turns_follow_a_tight_bend_the_turn_limit_cuts() {
    // A V with arms at ±50°: its vertex turns 100°, more than the authors' 40° per step.
    let v = |x: f64| 20.0 + 1.2 * (x - 100.0).abs();
    let mut m = Mask::new(200, 150);
    draw(&mut m, 0, 200, 6.0, v);
    let run = |connected_turns: bool| {
        let mut c = cfg(200);
        let connectivity = if connected_turns { Connectivity::PreferAndFollowBends } else { Connectivity::Prefer };
        c.options = PropagationOptions { connectivity, ..PipelineOptions::paper().propagation };
        propagate(&m, Point::new(2.0, v(2.0)), &c)
    };
    let plain = run(false);
    assert!(plain.points.last().unwrap().x < 120.0, "without it the propagation leaves at the vertex");
    let bent = run(true);
    assert!(bent.success);
    assert!(bent.points.last().unwrap().x > 190.0);
    assert!(max_err(&bent.points, v) <= 3.0, "err {}", max_err(&bent.points, v));
}

#[test]
fn a_wider_turn_limit_follows_a_kink_across_a_gap() {
    // A cable that kinks by 45° where a gap hides it: the candidate past the gap turns
    // more than the authors' 40°, less than `pipeline::WIDER_TURN_DEG`.
    let kink = |x: f64| if x < 100.0 { 30.0 } else { 30.0 + (x - 100.0) };
    let mut m = Mask::new(200, 150);
    draw(&mut m, 0, 98, 5.0, kink);
    draw(&mut m, 101, 200, 7.0, kink);
    let run = |max_turn_deg: f64| {
        let mut c = cfg(200);
        c.max_turn_deg = max_turn_deg;
        propagate(&m, Point::new(2.0, 30.0), &c)
    };
    let strict = run(crate::options::MAX_TURN_DEG);
    assert!(max_err(&strict.points, kink) > 6.0, "the 40° limit sends it straight on");
    let wider = run(crate::options::WIDER_TURN_DEG);
    assert!(wider.points.last().unwrap().x > 190.0);
    assert!(max_err(&wider.points, kink) <= 4.0, "err {}", max_err(&wider.points, kink));
}

#[test]
fn connected_turns_still_go_straight_through_a_crossing_of_one_colour() {
    // Ours runs straight; a cable of the same colour crosses it at 60°.
    let mut m = Mask::new(240, 140);
    draw(&mut m, 0, 240, 4.0, |_| 70.0);
    draw(&mut m, 80, 160, 6.0, |x| 70.0 + 1.7 * (x - 120.0));
    let mut c = cfg(240);
    c.options =
        PropagationOptions { connectivity: Connectivity::PreferAndFollowBends, ..PipelineOptions::paper().propagation };
    let r = propagate(&m, Point::new(2.0, 70.0), &c);
    assert!(r.success);
    assert!(max_err(&r.points, |_| 70.0) <= 2.0, "err {}", max_err(&r.points, |_| 70.0));
}

#[test]
fn goes_straight_through_a_crossing() {
    let mut m = Mask::new(240, 120);
    draw(&mut m, 0, 240, 4.0, |x| 30.0 + 0.25 * x); // ours, 14° down
    draw(&mut m, 0, 240, 4.0, |x| 90.0 - 0.25 * x); // crosses at x = 120
    let r = propagate(&m, Point::new(2.0, 30.0), &cfg(240));
    assert!(r.success);
    assert!(max_err(&r.points, |x| 30.0 + 0.25 * x) <= 3.0);
}

#[test]
fn backward_propagation_runs_towards_minus_x() {
    let mut m = Mask::new(200, 60);
    draw(&mut m, 20, 200, 4.0, |_| 30.0);
    let mut c = cfg(200);
    c.direction = -1.0;
    c.x_stop = 20.0;
    let r = propagate(&m, Point::new(198.0, 30.0), &c);
    assert!(r.success);
    assert!(r.points.last().unwrap().x <= 30.0);
}

#[test]
fn locate_start_snaps_to_the_nearest_segmented_pixel() {
    let mut m = Mask::new(50, 50);
    draw(&mut m, 10, 50, 4.0, |_| 20.0);
    let p = locate_start(&m, Point::new(8.0, 25.0), 8.0).unwrap();
    assert_eq!((p.x, p.y), (10.0, 22.0));
    assert!(locate_start(&m, Point::new(8.0, 45.0), 8.0).is_none());
}

/// How far from its own axis a propagation with `candidates` from `offset` across a ribbon
/// whose middle is `middle` strays (the worst point, px).
fn off_axis(m: &Mask, middle: impl Fn(f64) -> f64, candidates: Candidates, offset: f64) -> f64 {
    let mut c = cfg(m.width);
    c.options.candidates = candidates;
    let r = propagate(m, Point::new(2.0, middle(2.0) + offset), &c);
    max_err(&r.points, |x| middle(x) + offset)
}

#[test]
fn ribbon_axes_keep_each_of_three_touching_cables_of_one_colour_on_its_own_axis() {
    // Three 4 px cables side by side with no seam between them: one 12 px ribbon in the
    // mask, leaving the connector straight and bending down and up (radius 32 D at the
    // turns). A cable's candidates in a column are the three axes, so a propagation from any
    // of them stays on it. (Where the radius is under about 25 D, the direction of travel,
    // which lags the bend, jumps to the stripe outside it: `ribbon_lanes`, below.)
    let middle = |x: f64| 60.0 + 16.0 * (x / 45.0).cos();
    let mut m = Mask::new(300, 120);
    draw(&mut m, 0, 300, 12.0, middle);
    for offset in [-4.0, 0.0, 4.0] {
        let err = off_axis(&m, middle, Candidates::RunsAndRibbons, offset);
        assert!(err <= 2.0, "offset {offset}: {err} px off its axis");
    }
    // With a run's every pixel as candidates, the outer cables slide across the ribbon.
    let worst = [-4.0, 4.0].map(|o| off_axis(&m, middle, Candidates::Runs, o)).into_iter().fold(0.0, f64::max);
    assert!(worst > 2.5, "without ribbon axes: {worst}");
}

#[test]
fn ribbon_lanes_keep_each_cable_of_a_ribbon_in_its_place_through_tight_bends() {
    // The ribbon of the test above bending twice as tightly (radius 14 D at the turns).
    let middle = |x: f64| 60.0 + 16.0 * (x / 30.0).cos();
    let mut m = Mask::new(300, 120);
    draw(&mut m, 0, 300, 12.0, middle);
    for offset in [-4.0, 0.0, 4.0] {
        let err = off_axis(&m, middle, Candidates::RibbonLanes, offset);
        assert!(err <= 2.0, "offset {offset}: {err} px off its axis");
    }
    // Axes alone: the direction of travel lags the bend and the outer cables change places.
    let worst =
        [-4.0, 0.0, 4.0].map(|o| off_axis(&m, middle, Candidates::RunsAndRibbons, o)).into_iter().fold(0.0, f64::max);
    assert!(worst > 2.5, "without ribbon lanes: {worst}");
}

#[test]
fn ribbon_lanes_go_on_where_the_seams_of_a_ribbon_open() {
    // The tight ribbon above, its two seams opened into 1 px gaps over 3 D at each turn
    // (x = 84–96 and 178–190: there each cable is a run of its own). Inside the ribbon the
    // band is measured across such gaps, so each cable keeps its place through them.
    let middle = |x: f64| 60.0 + 16.0 * (x / 30.0).cos();
    let mut m = Mask::new(300, 120);
    draw(&mut m, 0, 300, 12.0, middle);
    for x in (84..=96).chain(178..=190) {
        for seam in [-2.0, 2.0] {
            let y = round_i64(middle(x as f64) + seam);
            let i = m.idx(x as usize, y as usize);
            m.data[i] = false;
        }
    }
    for offset in [-4.0, 0.0, 4.0] {
        let err = off_axis(&m, middle, Candidates::RibbonLanes, offset);
        assert!(err <= 2.0, "offset {offset}: {err} px off its axis");
    }
}
