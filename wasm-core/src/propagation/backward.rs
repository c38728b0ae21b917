//! Backward DLO propagation (BWP, Section 3.3, Algorithm 2): potential lines grown
//! from every uncaptured segmented pixel towards the connector, repeated lines
//! removed, segments joined, the n strongest kept and the cable picked by its start.

use crate::fitting::{fit_cross_validated, Polynomial};
use crate::geometry::Point;
use crate::joining::{join_lines, Line, MergedLine};
use crate::mask::Mask;
use crate::propagation::forward::{propagate, PropagationConfig, StopReason};

pub const MIN_SHARE: f64 = 0.05; // Algorithm 2, line 8: lines capturing > 5 % / n of the pixels
pub const REPEATED_SHARE: f64 = 0.8; // Algorithm 2, line 16: ≥ 80 % shared pixels
pub const SEED_STEP: usize = 2; // authors' code: seeds every second pixel

#[derive(Debug, Clone)]
pub struct BwpConfig {
    /// Propagation settings; `direction` must be −1 and `x_stop` the connector column.
    pub propagation: PropagationConfig,
    /// Seeds are taken in x ∈ [x_min, x_max].
    pub x_min: usize,
    pub x_max: usize,
    /// Number of cables of this colour (n).
    pub n_same_color: usize,
    pub px_per_mm: f64,
}

/// Algorithm 2, `GETPOTENTIALLINES`. Lines are returned in forward order.
/// A potential line counts as a success when it made at least one step: a segment
/// that ends at an occlusion is what joining is for (our reading of line 8).
pub fn potential_lines(mask: &Mask, cfg: &BwpConfig) -> Vec<Line> {
    let binp = mask.count().max(1) as f64;
    let mut cp = vec![false; mask.width * mask.height];
    let mut out = Vec::new();
    let x_max = cfg.x_max.min(mask.width.saturating_sub(1));
    // Scanning from the far end is the paper's mirrored image read from x = 0.
    for x in (cfg.x_min..=x_max).rev().step_by(SEED_STEP) {
        for y in (0..mask.height).step_by(SEED_STEP) {
            let i = mask.idx(x, y);
            if !mask.data[i] || cp[i] {
                continue;
            }
            cp[i] = true;
            let prop = propagate(mask, Point::new(x as f64, y as f64), &cfg.propagation);
            for &c in &prop.captured {
                cp[c as usize] = true;
            }
            let success = prop.points.len() >= 2 && prop.stop != Some(StopReason::Stalled) || prop.success;
            if success && prop.captured.len() as f64 / binp > MIN_SHARE / cfg.n_same_color as f64 {
                let mut points = prop.points;
                let mut invented = prop.invented;
                points.reverse();
                invented.reverse();
                out.push(Line { points, invented, captured: prop.captured });
            }
        }
    }
    out
}

/// Algorithm 2, `REMOVEREPEATEDLINES`: largest first; a line sharing ≥ 80 % of its
/// captured pixels with a kept line is dropped. Overlaps are counted through a
/// per-pixel list of the kept lines owning it, so the cost is linear in the pixels.
pub fn remove_repeated_lines(mut lines: Vec<Line>) -> Vec<Line> {
    lines.sort_by_key(|l| std::cmp::Reverse(l.captured.len()));
    let size = lines.iter().flat_map(|l| l.captured.iter()).max().map_or(0, |&m| m as usize + 1);
    // Owners as linked lists: head[pixel] → (kept line, next) in `nodes`.
    const NONE: u32 = u32::MAX;
    let mut head = vec![NONE; size];
    let mut nodes: Vec<(u32, u32)> = Vec::new();
    let mut kept: Vec<Line> = Vec::new();
    let mut counts: Vec<u32> = Vec::new();
    for l in lines {
        counts.clear();
        counts.resize(kept.len(), 0);
        let n = l.captured.len().max(1) as f64;
        // The smallest shared count that makes the line a repeat: stop counting there.
        let repeat_at = (REPEATED_SHARE * n).ceil() as u32;
        let mut repeated = false;
        let mut most = 0u32;
        let total = l.captured.len() as u32;
        'pixels: for (seen, &px) in l.captured.iter().enumerate() {
            // No kept line can reach the share any more: the line is not a repeat.
            if most + (total - seen as u32) < repeat_at {
                break;
            }
            let mut node = head[px as usize];
            while node != NONE {
                let (owner, next) = nodes[node as usize];
                let c = &mut counts[owner as usize];
                *c += 1;
                most = most.max(*c);
                if *c >= repeat_at && (*c as f64) / n >= REPEATED_SHARE {
                    repeated = true;
                    break 'pixels;
                }
                node = next;
            }
        }
        if !repeated {
            let k = kept.len() as u32;
            for &px in &l.captured {
                nodes.push((k, head[px as usize]));
                head[px as usize] = (nodes.len() - 1) as u32;
            }
            kept.push(l);
        }
    }
    kept
}

#[derive(Debug, Clone)]
pub struct BwpResult {
    /// The chosen line, if any, with its fit.
    pub chosen: Option<(MergedLine, Polynomial)>,
    /// Distance between the chosen fit at the start's x and the start, px.
    pub start_error: f64,
    /// All merged lines (for display).
    pub merged: Vec<MergedLine>,
    /// Pixels captured by the chosen line.
    pub captured: usize,
}

/// Algorithm 2, `MAIN`: the n merged lines with most captured pixels, and of those the
/// one whose fit passes closest to the theoretical start at its x.
pub fn backward_propagation(mask: &Mask, start: Point, cfg: &BwpConfig, seed: u64) -> BwpResult {
    choose_line(merged_lines(mask, cfg), start, cfg.n_same_color, seed)
}

/// Algorithm 2, lines 61–63: potential lines, independent lines, merged lines (ML),
/// sorted by captured pixels. They depend only on the mask and the settings, so cables
/// of one colour share them.
pub fn merged_lines(mask: &Mask, cfg: &BwpConfig) -> Vec<MergedLine> {
    let _stage = crate::profile::enter(crate::profile::Stage::Joining);
    let lines = remove_repeated_lines(potential_lines(mask, cfg));
    let mut merged = join_lines(&lines, cfg.px_per_mm);
    merged.sort_by_key(|m| std::cmp::Reverse(m.captured_count));
    merged
}

/// Algorithm 2, lines 64–66: of the n merged lines with most pixels (FL), the one whose
/// fit passes closest to the theoretical start at its x.
pub fn choose_line(merged: Vec<MergedLine>, start: Point, n_same_color: usize, seed: u64) -> BwpResult {
    choose_line_with(merged, start, n_same_color, seed, &ChoiceRules::default())
}

/// Beyond the paper (`start_aware_choice`): when none of the n largest lines
/// passes within `tolerance` px of the start, the largest line further down the list that
/// does (and reaches to within `reach` px of the start's x) is taken instead. Repeated
/// colours and same-coloured clutter otherwise hand the cable a neighbour's line.
#[derive(Debug, Clone, Copy)]
pub struct StartAwareChoice {
    pub tolerance: f64,
    pub reach: f64,
    pub min_share: f64,
}

/// How a cable's line is picked from the merged lines, beyond Algorithm 2's rule.
#[derive(Debug, Clone, Default)]
pub struct ChoiceRules {
    pub start_aware: Option<StartAwareChoice>,
    /// `real_heads`: the choice judges lines without the points before their
    /// first run of this many consecutive segmented (not invented) points.
    pub real_head_run: Option<usize>,
}

/// `real_heads`: a line's head toward the connector, where BWP invents through
/// hidden stretches, may drift onto a neighbour's pixels; the points before the first run
/// of `run` consecutive points that found segmented pixels are dropped, so the choice rests
/// on the cable's own pixels (a line with no such run is left whole).
pub fn trim_invented_head(line: &mut MergedLine, run: usize) {
    let mut streak = 0;
    let Some(first) = line.invented.iter().position(|&inv| {
        streak = if inv { 0 } else { streak + 1 };
        streak >= run
    }) else {
        return;
    };
    let from = first + 1 - run;
    line.points.drain(..from);
    line.invented.drain(..from);
}

pub fn choose_line_with(
    merged: Vec<MergedLine>,
    start: Point,
    n_same_color: usize,
    seed: u64,
    rules: &ChoiceRules,
) -> BwpResult {
    let _stage = crate::profile::enter(crate::profile::Stage::LineChoice);
    // The lines the choice looks at (`real_heads`: without invented heads); the chosen
    // line is returned whole.
    let judged: Option<Vec<MergedLine>> = rules.real_head_run.map(|run| {
        let mut lines = merged.clone();
        lines.iter_mut().for_each(|m| trim_invented_head(m, run));
        lines
    });
    let whole = merged;
    let merged: &[MergedLine] = judged.as_deref().unwrap_or(&whole);
    let error_at = |fit: &Polynomial, p: Point| (fit.eval(p.x) - p.y).abs();
    let mut best: Option<(f64, usize, Polynomial)> = None;
    for (k, m) in merged.iter().enumerate().take(n_same_color) {
        let Some(fit) = fit_cross_validated(&m.points, seed) else {
            continue;
        };
        let err = error_at(&fit, start);
        if best.as_ref().is_none_or(|(e, _, _)| err < *e) {
            best = Some((err, k, fit));
        }
    }
    if let Some(rule) = rules.start_aware {
        if best.as_ref().is_none_or(|(e, _, _)| *e > rule.tolerance) {
            // Not a fragment: at least `min_share` of the pixels of the smallest of the n.
            let smallest = merged.iter().take(n_same_color).map(|m| m.captured_count).min().unwrap_or(0);
            let min_pixels = (smallest as f64 * rule.min_share).ceil() as usize;
            for (k, m) in merged.iter().enumerate().skip(n_same_color) {
                if m.captured_count < min_pixels {
                    break; // sorted by pixels: the rest are smaller still
                }
                let reaches =
                    m.points.iter().map(|p| (p.x - start.x).abs()).fold(f64::INFINITY, f64::min) <= rule.reach;
                if !reaches {
                    continue;
                }
                let Some(fit) = fit_cross_validated(&m.points, seed) else {
                    continue;
                };
                let err = error_at(&fit, start);
                if err <= rule.tolerance {
                    best = Some((err, k, fit));
                    break;
                }
            }
        }
    }
    match best {
        Some((err, k, fit)) => {
            let chosen = whole[k].clone();
            let (fit, err) = if chosen.points.len() == merged[k].points.len() {
                (fit, err)
            } else {
                match fit_cross_validated(&chosen.points, seed) {
                    Some(f) => {
                        let e = error_at(&f, start);
                        (f, e)
                    }
                    None => (fit, err),
                }
            };
            BwpResult { captured: chosen.captured_count, chosen: Some((chosen, fit)), start_error: err, merged: whole }
        }
        None => BwpResult { chosen: None, start_error: f64::INFINITY, merged: whole, captured: 0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{cfg, draw};

    fn bwp_cfg(w: usize, n: usize) -> BwpConfig {
        let mut p = cfg(w);
        p.direction = -1.0;
        p.x_stop = 0.0;
        BwpConfig { propagation: p, x_min: 0, x_max: w - 1, n_same_color: n, px_per_mm: 3.0 }
    }

    #[test]
    fn finds_a_cable_whose_start_is_occluded() {
        let f = |x: f64| 40.0 + 0.1 * x;
        let mut m = Mask::new(300, 100);
        draw(&mut m, 40, 300, 4.0, f); // first 40 px hidden
        let r = backward_propagation(&m, Point::new(0.0, 40.0), &bwp_cfg(300, 1), 1);
        let (line, fit) = r.chosen.unwrap();
        assert!(r.start_error < 4.0, "start error {}", r.start_error); // within one diameter
        assert!(line.points.first().unwrap().x <= 50.0);
        assert!((fit.eval(150.0) - f(150.0)).abs() < 2.0);
    }

    #[test]
    fn joins_across_an_occlusion() {
        let f = |x: f64| 50.0 - 0.05 * x;
        let mut m = Mask::new(300, 100);
        draw(&mut m, 0, 120, 4.0, f);
        draw(&mut m, 160, 300, 4.0, f);
        let mut c = bwp_cfg(300, 1);
        c.propagation.mpc_max = 2; // too few to bridge 40 px: joining must do it
        let r = backward_propagation(&m, Point::new(0.0, 50.0), &c, 1);
        let (line, _) = r.chosen.unwrap();
        assert_eq!(line.members.len(), 2);
        assert!(line.points.last().unwrap().x >= 290.0);
    }

    #[test]
    fn tells_two_cables_of_one_colour_apart_by_their_start() {
        let fa = |x: f64| 30.0 + 0.15 * x;
        let fb = |x: f64| 70.0 - 0.1 * x;
        let mut m = Mask::new(300, 120);
        draw(&mut m, 0, 300, 4.0, fa);
        draw(&mut m, 0, 300, 4.0, fb);
        for (start, f) in [(Point::new(0.0, 30.0), &fa as &dyn Fn(f64) -> f64), (Point::new(0.0, 70.0), &fb)] {
            let r = backward_propagation(&m, start, &bwp_cfg(300, 2), 1);
            let (_, fit) = r.chosen.unwrap();
            for x in [20.0, 100.0, 250.0] {
                assert!((fit.eval(x) - f(x)).abs() < 3.0, "x {x}: {} vs {}", fit.eval(x), f(x));
            }
        }
    }

    #[test]
    fn start_aware_choice_passes_over_a_larger_line_away_from_the_start() {
        // One cable of this colour (n = 1) from y = 30, and a longer same-coloured stroke
        // elsewhere that holds more pixels.
        let cable = |x: f64| 30.0 + 0.05 * x;
        let stroke = |x: f64| 90.0 - 0.02 * x;
        let mut m = Mask::new(300, 120);
        draw(&mut m, 0, 200, 4.0, cable);
        draw(&mut m, 0, 300, 6.0, stroke);
        let c = bwp_cfg(300, 1);
        let start = Point::new(0.0, 30.0);
        let plain = choose_line(merged_lines(&m, &c), start, 1, 1);
        assert!(plain.start_error > 20.0, "the paper's rule takes the stroke");
        let rule = StartAwareChoice { tolerance: 8.0, reach: 30.0, min_share: 0.4 };
        let aware = choose_line_with(
            merged_lines(&m, &c),
            start,
            1,
            1,
            &ChoiceRules { start_aware: Some(rule), ..ChoiceRules::default() },
        );
        let (_, fit) = aware.chosen.unwrap();
        assert!(aware.start_error < 3.0);
        assert!((fit.eval(150.0) - cable(150.0)).abs() < 2.0);
        // A fragment (under 40 % of the pixels) near the start is not taken.
        let mut m2 = Mask::new(300, 120);
        draw(&mut m2, 0, 30, 4.0, cable);
        draw(&mut m2, 0, 300, 6.0, stroke);
        let r = choose_line_with(
            merged_lines(&m2, &c),
            start,
            1,
            1,
            &ChoiceRules { start_aware: Some(rule), ..ChoiceRules::default() },
        );
        assert!(r.start_error > 20.0);
    }

    #[test]
    fn real_heads_drop_an_invented_drift_before_the_cable_is_found() {
        let pts: Vec<Point> = (0..8).map(|i| Point::new(i as f64 * 8.0, 10.0)).collect();
        let invented = vec![true, false, false, true, false, false, false, true];
        let mut m = MergedLine { points: pts.clone(), invented, captured_count: 10, members: vec![0] };
        trim_invented_head(&mut m, 3);
        assert_eq!(m.points, pts[4..].to_vec());
        assert_eq!(m.invented, vec![false, false, false, true]);
        // No run long enough: the line stays whole.
        let mut short = MergedLine {
            points: pts[..3].to_vec(),
            invented: vec![true, false, true],
            captured_count: 1,
            members: vec![0],
        };
        trim_invented_head(&mut short, 3);
        assert_eq!(short.points.len(), 3);
    }

    #[test]
    fn drops_a_line_that_repeats_another() {
        let a = Line {
            points: vec![Point::new(0.0, 0.0), Point::new(8.0, 0.0)],
            invented: vec![false; 2],
            captured: (0..100).collect(),
        };
        let b = Line { captured: (10..95).collect(), ..a.clone() };
        let c = Line { captured: (50..200).collect(), ..a.clone() };
        let kept = remove_repeated_lines(vec![b, a, c]);
        assert_eq!(kept.iter().map(|l| l.captured.len()).collect::<Vec<_>>(), vec![150, 100]);
    }
}
