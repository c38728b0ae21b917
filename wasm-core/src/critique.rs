//! Self-critique and tuning (Section 3.4, Table 3): detect a problem in an estimate,
//! pick one corrective action per iteration, cycling through each problem's actions.

use crate::geometry::{polyline_normal, Point};
use crate::mask::Mask;
use crate::params::Params;
use serde::{Deserialize, Serialize};

/// Section 3.4: "if the result is not successful after six iterations the last estimation ... is returned".
pub const MAX_ITERATIONS: usize = 6;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Problem {
    /// The segmentation filter is too permissive.
    P1,
    /// The segmentation filter is too restrictive.
    P2,
    /// Occlusion or DLO entanglement.
    P3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Action {
    #[serde(rename = "A1.1")]
    A1_1,
    #[serde(rename = "A1.2")]
    A1_2,
    #[serde(rename = "A1.3")]
    A1_3,
    #[serde(rename = "A1.4")]
    A1_4,
    #[serde(rename = "A2.1")]
    A2_1,
    #[serde(rename = "A2.2")]
    A2_2,
    #[serde(rename = "A2.3")]
    A2_3,
    #[serde(rename = "A3.1")]
    A3_1,
    #[serde(rename = "A3.2")]
    A3_2,
    #[serde(rename = "A3.3")]
    A3_3,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algorithm {
    Fwp,
    Bwp,
}

/// What one estimation tells the critique.
#[derive(Debug, Clone, Copy)]
pub struct Observation {
    pub algorithm: Algorithm,
    pub success: bool,
    /// Segmented pixels captured by the windows (cp).
    pub captured: usize,
    /// Segmented pixels in the image (bin_p).
    pub segmented: usize,
    /// Cables of this colour (n).
    pub n_same_color: usize,
    pub line_likelihood: f64,
    /// FWP found its initial point (init_ok).
    pub init_ok: bool,
    pub mp: u32,
}

/// Table 3, conditions. At mp = mp_max exactly (neither "<" nor ">") we call it P3.
pub fn detect(o: &Observation, p: &Params) -> Option<Problem> {
    let _stage = crate::profile::enter(crate::profile::Stage::Critique);
    let share = o.captured as f64 / o.segmented.max(1) as f64 * o.n_same_color as f64;
    if o.success {
        // P1: success and cp/bin_p · n < 0.6 and line_lkh < 0.75.
        (share < 0.6 && o.line_likelihood < 0.75).then_some(Problem::P1)
    } else if o.algorithm == Algorithm::Bwp || !o.init_ok || o.mp > p.mp_max {
        Some(Problem::P2) // not success and (BWP or not init_ok or mp > mp_max)
    } else {
        Some(Problem::P3) // not success and FWP and init_ok and mp < mp_max
    }
}

/// Table 3, actions in priority order.
pub fn actions(problem: Problem) -> &'static [Action] {
    use Action::*;
    match problem {
        Problem::P1 => &[A1_1, A1_2, A1_3, A1_4],
        Problem::P2 => &[A2_1, A2_2, A2_3],
        Problem::P3 => &[A3_1, A3_2, A3_3],
    }
}

/// Table 3, the effect of each action on the parameters.
pub fn apply(action: Action, p: &Params, px_per_d: f64) -> Params {
    let mut q = *p;
    match action {
        Action::A1_1 => q.thr2 *= 0.75,
        Action::A1_2 => q.thr1 *= 0.85,
        Action::A1_3 => q.thr3 *= 0.85,
        Action::A1_4 | Action::A3_1 => {
            q.ws_depth += px_per_d * 0.5;
            q.ws_half_height += px_per_d * 0.35;
        }
        Action::A2_1 => q.thr2 *= 1.2,
        Action::A2_2 => q.thr1 *= 1.2,
        Action::A2_3 => q.thr3 *= 1.2,
        Action::A3_2 => q.mpc_max += 1,
        Action::A3_3 => {
            q.thr2 *= 1.2;
            q.thr1 *= 1.2;
        }
    }
    q
}

/// Section 3.4: "if after a second iteration the same problem is detected, the module
/// executes the next corrective action and, when all of them are finished, it starts again".
#[derive(Debug, Default, Clone)]
pub struct Critic {
    next: [usize; 3],
}

impl Critic {
    pub fn next_action(&mut self, problem: Problem) -> Action {
        let k = problem as usize;
        let list = actions(problem);
        let a = list[self.next[k] % list.len()];
        self.next[k] += 1;
        a
    }
}

/// Section 3.4, line likelihood: segmented pixels inside windows one diameter high at the
/// estimated points over those inside windows twice as high. Each window spans the
/// x-interval between consecutive points; with no pixel at all it is 0.
pub fn line_likelihood(mask: &Mask, points: &[Point], px_per_d: f64) -> f64 {
    let _stage = crate::profile::enter(crate::profile::Stage::Critique);
    let (mut inner, mut outer) = (0usize, 0usize);
    let h1 = px_per_d / 2.0;
    for w in points.windows(2) {
        let (a, b) = if w[0].x <= w[1].x { (w[0], w[1]) } else { (w[1], w[0]) };
        for x in a.x.round() as i64..b.x.round() as i64 {
            let t = if b.x > a.x { (x as f64 - a.x) / (b.x - a.x) } else { 0.0 };
            let yc = a.y + t * (b.y - a.y);
            for y in (yc - 2.0 * h1).round() as i64..=(yc + 2.0 * h1).round() as i64 {
                if mask.get(x, y) {
                    outer += 1;
                    if (y as f64 - yc).abs() <= h1 {
                        inner += 1;
                    }
                }
            }
        }
    }
    if outer == 0 {
        0.0
    } else {
        inner as f64 / outer as f64
    }
}

/// Beyond the paper (`support_check`): the share of a curve, sampled every
/// pixel of arc length, with no segmented pixel on it or one pixel to either side across it.
/// A curve that left its cable for a neighbour's path, or bridged a gap it should not have,
/// runs over unsegmented pixels; one on its cable does not, but where the cable is hidden.
pub fn unsupported_share(mask: &Mask, curve: &[Point]) -> f64 {
    let _stage = crate::profile::enter(crate::profile::Stage::Critique);
    let mut samples: Vec<Point> = Vec::new();
    for w in curve.windows(2) {
        let n = w[0].dist(w[1]).ceil().max(1.0) as usize;
        samples.extend((0..n).map(|k| {
            let t = k as f64 / n as f64;
            Point::new(w[0].x + t * (w[1].x - w[0].x), w[0].y + t * (w[1].y - w[0].y))
        }));
    }
    if samples.is_empty() {
        return 1.0;
    }
    let on = |x: f64, y: f64| mask.get(x.round() as i64, y.round() as i64);
    let unsupported = (0..samples.len())
        .filter(|&i| {
            // The normal from the samples two pixels either side: one pixel's step is too coarse.
            let (nx, ny) = polyline_normal(&samples, i, 2).unwrap_or((0.0, 0.0));
            let p = samples[i];
            ![0.0, 1.0, -1.0].iter().any(|&t| on(p.x + t * nx, p.y + t * ny))
        })
        .count();
    unsupported as f64 / samples.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::draw;

    fn obs(success: bool) -> Observation {
        Observation {
            algorithm: Algorithm::Fwp,
            success,
            captured: 900,
            segmented: 1000,
            n_same_color: 1,
            line_likelihood: 0.95,
            init_ok: true,
            mp: 0,
        }
    }

    #[test]
    fn table_3_conditions() {
        let p = Params::initial(4.0);
        assert_eq!(detect(&obs(true), &p), None);
        assert_eq!(detect(&Observation { captured: 300, line_likelihood: 0.5, ..obs(true) }, &p), Some(Problem::P1));
        // A low share alone is not P1: the line likelihood must also be low.
        assert_eq!(detect(&Observation { captured: 300, ..obs(true) }, &p), None);
        // Two cables of the colour: half the pixels each is a full share.
        assert_eq!(
            detect(&Observation { captured: 450, n_same_color: 2, line_likelihood: 0.5, ..obs(true) }, &p),
            None
        );
        assert_eq!(detect(&obs(false), &p), Some(Problem::P3));
        assert_eq!(detect(&Observation { mp: 11, ..obs(false) }, &p), Some(Problem::P2));
        assert_eq!(detect(&Observation { mp: 10, ..obs(false) }, &p), Some(Problem::P3));
        assert_eq!(detect(&Observation { init_ok: false, ..obs(false) }, &p), Some(Problem::P2));
        assert_eq!(detect(&Observation { algorithm: Algorithm::Bwp, ..obs(false) }, &p), Some(Problem::P2));
    }

    #[test]
    fn actions_cycle_in_priority_order() {
        let mut c = Critic::default();
        let seq: Vec<Action> = (0..4).map(|_| c.next_action(Problem::P2)).collect();
        assert_eq!(seq, vec![Action::A2_1, Action::A2_2, Action::A2_3, Action::A2_1]);
        assert_eq!(c.next_action(Problem::P3), Action::A3_1);
    }

    #[test]
    fn actions_change_the_parameters_as_table_3_says() {
        let p = Params::initial(4.0);
        assert!((apply(Action::A1_1, &p, 4.0).thr2 - 1.125).abs() < 1e-12);
        assert!((apply(Action::A2_2, &p, 4.0).thr1 - 72.0).abs() < 1e-12);
        let w = apply(Action::A1_4, &p, 4.0);
        assert!((w.ws_depth - 10.0).abs() < 1e-12 && (w.ws_half_height - 7.4).abs() < 1e-12);
        assert_eq!(apply(Action::A3_2, &p, 4.0).mpc_max, p.mpc_max + 1);
    }

    #[test]
    fn line_likelihood_is_one_for_a_clean_cable_and_drops_with_noise() {
        let mut m = Mask::new(100, 40);
        draw(&mut m, 0, 100, 4.0, |_| 20.0);
        let pts: Vec<Point> = (0..12).map(|i| Point::new(i as f64 * 8.0, 20.0)).collect();
        assert!(line_likelihood(&m, &pts, 4.0) > 0.99);
        draw(&mut m, 0, 100, 1.5, |_| 23.5); // noise band between 1 D and 2 D high
        let l = line_likelihood(&m, &pts, 4.0);
        assert!(l < 0.75, "{l}");
    }

    #[test]
    fn unsupported_share_counts_the_curve_off_its_cable() {
        // A cable 4 px wide along y = 20 that dips to y = 26 over x in [40, 60).
        let mut m = Mask::new(100, 40);
        draw(&mut m, 0, 100, 4.0, |x| if (40.0..60.0).contains(&x) { 26.0 } else { 20.0 });
        let straight: Vec<Point> = (0..=10).map(|i| Point::new(i as f64 * 9.9, 20.0)).collect();
        // The straight curve misses the dip: about a fifth of its length is off the mask.
        let off = unsupported_share(&m, &straight);
        assert!((0.15..0.25).contains(&off), "{off}");
        // One that follows the dip, even a pixel beside the centre, is supported throughout.
        let follow: Vec<Point> =
            (0..=99).map(|x| Point::new(x as f64, if (40..60).contains(&x) { 27.0 } else { 21.0 })).collect();
        let on = unsupported_share(&m, &follow);
        assert!(on < 0.05, "{on}");
        // No curve at all has no support.
        assert_eq!(unsupported_share(&m, &[]), 1.0);
    }
}
