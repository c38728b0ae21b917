//! DLO shape estimation: polynomial regression y(x) of the skeleton points, the order
//! chosen by cross-validation on a 70/30 split, maximum order 8 (Section 3.1).

use crate::geometry::Point;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

pub mod parametric;

pub const MAX_ORDER: usize = 8; // Section 3.1: "maximum possible order ... eight"
const TRAIN_SHARE: f64 = 0.7; // Section 3.1: 70 % training, 30 % testing

/// A polynomial in the normalised abscissa t = (x − x_center) / x_scale ∈ [−1, 1],
/// which keeps order 8 well conditioned.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Polynomial {
    pub coefficients: Vec<f64>,
    pub x_center: f64,
    pub x_scale: f64,
    pub order: usize,
    /// The x range of the points it was fitted to.
    pub x_range: [f64; 2],
}

impl Polynomial {
    pub fn eval(&self, x: f64) -> f64 {
        let t = (x - self.x_center) / self.x_scale;
        self.coefficients.iter().rev().fold(0.0, |acc, &c| acc * t + c)
    }

    /// Samples the curve from `x0` to `x1` so that consecutive points are at most `max_step` apart.
    pub fn sample(&self, x0: f64, x1: f64, max_step: f64) -> Vec<Point> {
        let fine = (max_step / 4.0).max(1e-3);
        let n = ((x1 - x0).abs() / fine).ceil().max(1.0) as usize;
        let mut out = vec![Point::new(x0, self.eval(x0))];
        let mut last = out[0];
        for i in 1..=n {
            let x = x0 + (x1 - x0) * i as f64 / n as f64;
            let p = Point::new(x, self.eval(x));
            let prev_fine_x = x0 + (x1 - x0) * (i - 1) as f64 / n as f64;
            let prev = Point::new(prev_fine_x, self.eval(prev_fine_x));
            // Keep a point when the next would be too far from the last kept one.
            if p.dist(last) > max_step && prev != last {
                out.push(prev);
                last = prev;
            }
            if i == n {
                out.push(p);
            }
        }
        out
    }
}

fn normalisation(xs: &[f64]) -> (f64, f64, [f64; 2]) {
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let scale = ((hi - lo) / 2.0).max(1e-9);
    ((hi + lo) / 2.0, scale, [lo, hi])
}

/// Least-squares fit of the given order (SVD, so rank deficiency is handled).
pub fn fit_order(points: &[Point], order: usize) -> Option<Polynomial> {
    if points.is_empty() {
        return None;
    }
    let xs: Vec<f64> = points.iter().map(|p| p.x).collect();
    let (x_center, x_scale, x_range) = normalisation(&xs);
    fit_with(points, order, x_center, x_scale, x_range)
}

fn fit_with(points: &[Point], order: usize, x_center: f64, x_scale: f64, x_range: [f64; 2]) -> Option<Polynomial> {
    let a = DMatrix::from_fn(points.len(), order + 1, |r, c| ((points[r].x - x_center) / x_scale).powi(c as i32));
    let b = DVector::from_iterator(points.len(), points.iter().map(|p| p.y));
    let coef = a.svd(true, true).solve(&b, 1e-10).ok()?;
    Some(Polynomial { coefficients: coef.iter().copied().collect(), x_center, x_scale, order, x_range })
}

/// Deterministic shuffle (SplitMix64), so the same points always pick the same order.
fn shuffled(n: usize, seed: u64) -> Vec<usize> {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut idx: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        idx.swap(i, j);
    }
    idx
}

/// Section 3.1: the order in 0..=8 with the lowest test error on a seeded 70/30 split,
/// then refitted on all points. Orders the training share cannot determine are skipped.
pub fn fit_cross_validated(points: &[Point], seed: u64) -> Option<Polynomial> {
    let _stage = crate::profile::enter(crate::profile::Stage::Fitting);
    if points.len() < 2 {
        return fit_order(points, 0);
    }
    let xs: Vec<f64> = points.iter().map(|p| p.x).collect();
    let (x_center, x_scale, x_range) = normalisation(&xs);
    let idx = shuffled(points.len(), seed);
    let n_train = ((points.len() as f64) * TRAIN_SHARE).round().clamp(1.0, (points.len() - 1) as f64) as usize;
    let train: Vec<Point> = idx[..n_train].iter().map(|&i| points[i]).collect();
    let test: Vec<Point> = idx[n_train..].iter().map(|&i| points[i]).collect();
    let mut best: Option<(f64, usize)> = None;
    for order in 0..=MAX_ORDER.min(n_train.saturating_sub(1)) {
        let Some(p) = fit_with(&train, order, x_center, x_scale, x_range) else {
            continue;
        };
        let mse = test.iter().map(|q| (p.eval(q.x) - q.y).powi(2)).sum::<f64>() / test.len() as f64;
        // Strictly better only: ties keep the lower order.
        if best.is_none_or(|(b, _)| mse < b * (1.0 - 1e-9)) {
            best = Some((mse, order));
        }
    }
    let (_, order) = best?;
    fit_with(points, order, x_center, x_scale, x_range)
}

/// Beyond the paper (`local_fit`): locally weighted regression (tricube
/// weights over `half_width` on each side, quadratic where points lie on both sides of x,
/// linear at the ends) for cables whose bends one polynomial of order ≤ 8 cannot follow.
/// A `half_width` of 0 interpolates linearly between the nearest points on each side of x
/// (None outside the points' range).
pub fn local_eval(points: &[Point], x: f64, half_width: f64) -> Option<f64> {
    if half_width <= 0.0 {
        let left = points.iter().filter(|p| p.x <= x).max_by(|a, b| a.x.total_cmp(&b.x))?;
        let right = points.iter().filter(|p| p.x >= x).min_by(|a, b| a.x.total_cmp(&b.x))?;
        let dx = right.x - left.x;
        return Some(if dx < 1e-9 {
            (left.y + right.y) / 2.0
        } else {
            left.y + (right.y - left.y) * (x - left.x) / dx
        });
    }
    let mut h = half_width;
    for _ in 0..4 {
        let near: Vec<(Point, f64)> = points
            .iter()
            .filter_map(|p| {
                let u = (p.x - x).abs() / h;
                (u < 1.0).then(|| (*p, (1.0 - u * u * u).powi(3)))
            })
            .collect();
        let both_sides = near.iter().any(|(p, _)| p.x < x) && near.iter().any(|(p, _)| p.x > x);
        let order = if both_sides { 2 } else { 1 };
        if near.len() > order + 1 {
            if let Some(c0) = local_intercept(&near, x, h, order) {
                return Some(c0);
            }
            let a = DMatrix::from_fn(near.len(), order + 1, |r, c| {
                near[r].1.sqrt() * ((near[r].0.x - x) / h).powi(c as i32)
            });
            let b = DVector::from_iterator(near.len(), near.iter().map(|(p, w)| w.sqrt() * p.y));
            if let Ok(coef) = a.svd(true, true).solve(&b, 1e-10) {
                return Some(coef[0]);
            }
        }
        h *= 1.5;
    }
    None
}

/// The weighted least-squares line or parabola through `near` (points with weights), in
/// u = (x' − x) / h, evaluated at u = 0: from the normal equations, a 3×3 solve instead of
/// an SVD per evaluation (issue 17). None when they are close to singular (the SVD then
/// answers, as it always did); otherwise the same value to rounding, u lying in (−1, 1).
fn local_intercept(near: &[(Point, f64)], x: f64, h: f64, order: usize) -> Option<f64> {
    let n = order + 1;
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for &(p, w) in near {
        let u = (p.x - x) / h;
        let basis = [1.0, u, u * u];
        for r in 0..n {
            atb[r] += w * basis[r] * p.y;
            for c in 0..n {
                ata[(r, c)] += w * basis[r] * basis[c];
            }
        }
    }
    if n == 2 {
        let det = ata[(0, 0)] * ata[(1, 1)] - ata[(0, 1)] * ata[(1, 0)];
        let scale = ata[(0, 0)] * ata[(1, 1)];
        return (scale > 0.0 && det > 1e-9 * scale).then(|| (atb[0] * ata[(1, 1)] - ata[(0, 1)] * atb[1]) / det);
    }
    let lu = ata.lu();
    let det = lu.determinant();
    let scale = ata[(0, 0)] * ata[(1, 1)] * ata[(2, 2)];
    if !(scale > 0.0 && det > 1e-9 * scale) {
        return None;
    }
    lu.solve(&atb).map(|c| c[0])
}

/// Beyond the paper: the cross-validation of Section 3.1 extended to the model class. Over a
/// seeded 5-fold split (one 70/30 split is too noisy for this choice on ~50 points), the
/// local regression must predict the held-out points clearly better (by `LOCAL_MARGIN`)
/// than the polynomial of the chosen order, so it is not taken to follow noise or a jump
/// between cables. `half_widths` lists candidate spans widest first (0: interpolation); each
/// later one replaces the current choice only when it predicts clearly better (the same
/// margin). Returns the span to use, or None to keep the polynomial.
pub fn local_fit_span(points: &[Point], order: usize, seed: u64, half_widths: &[f64]) -> Option<f64> {
    const LOCAL_MARGIN: f64 = 0.7;
    const FOLDS: usize = 5;
    if points.len() < 2 * FOLDS || half_widths.is_empty() {
        return None;
    }
    let xs: Vec<f64> = points.iter().map(|p| p.x).collect();
    let (x_center, x_scale, x_range) = normalisation(&xs);
    let idx = shuffled(points.len(), seed);
    let mut poly_sse = 0.0;
    let mut local_sse = vec![0.0; half_widths.len()];
    for fold in 0..FOLDS {
        let in_test = |k: usize| k % FOLDS == fold;
        let train: Vec<Point> = idx.iter().enumerate().filter(|&(k, _)| !in_test(k)).map(|(_, &i)| points[i]).collect();
        let test: Vec<Point> = idx.iter().enumerate().filter(|&(k, _)| in_test(k)).map(|(_, &i)| points[i]).collect();
        let poly = fit_with(&train, order.min(train.len().saturating_sub(1)), x_center, x_scale, x_range)?;
        for q in test {
            let p = poly.eval(q.x);
            poly_sse += (p - q.y).powi(2);
            for (sse, &h) in local_sse.iter_mut().zip(half_widths) {
                *sse += (local_eval(&train, q.x, h).unwrap_or(p) - q.y).powi(2);
            }
        }
    }
    // A later (narrower) span must beat the first clearly, by the same margin.
    let (best, sse) =
        local_sse
            .iter()
            .enumerate()
            .skip(1)
            .fold((0, local_sse[0]), |b, (i, &v)| if v < LOCAL_MARGIN * b.1 { (i, v) } else { b });
    (sse < LOCAL_MARGIN * poly_sse).then_some(half_widths[best])
}

/// The largest distance in y between the skeleton and a fitted polynomial.
pub fn max_residual(fit: &Polynomial, points: &[Point]) -> f64 {
    points.iter().map(|p| (fit.eval(p.x) - p.y).abs()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight line with ±1.5 px alternating noise: nothing for a local fit to follow.
    fn noisy_line() -> Vec<Point> {
        pts(|x| 50.0 + 0.01 * x, 120)
            .into_iter()
            .enumerate()
            .map(|(i, q)| Point::new(q.x, q.y + if i % 2 == 0 { 1.5 } else { -1.5 }))
            .collect()
    }

    fn pts(f: impl Fn(f64) -> f64, n: usize) -> Vec<Point> {
        (0..n).map(|i| Point::new(i as f64 * 8.0, f(i as f64 * 8.0))).collect()
    }

    #[test]
    fn local_fit_follows_bends_a_single_polynomial_cannot() {
        // Five waves over the range: order 8 cannot follow them, the local fit can.
        let f = |x: f64| 100.0 + 6.0 * (x / 40.0).sin();
        let p = pts(f, 120);
        let poly = fit_cross_validated(&p, 3).unwrap();
        assert!(max_residual(&poly, &p) > 2.0);
        for x in [20.0, 333.0, 500.0, 900.0] {
            assert!((local_eval(&p, x, 24.0).unwrap() - f(x)).abs() < 0.6, "at {x}");
        }
        assert_eq!(local_fit_span(&p, poly.order, 3, &[24.0]), Some(24.0));
        // Noise around a smooth curve: the polynomial keeps winning.
        let noisy = noisy_line();
        let line = fit_cross_validated(&noisy, 3).unwrap();
        assert_eq!(local_fit_span(&noisy, line.order, 3, &[24.0]), None);
        // At and beyond the ends it extends the last trend instead of the quadratic.
        assert!((local_eval(&p, -4.0, 24.0).unwrap() - f(-4.0)).abs() < 1.0);
    }

    #[test]
    fn local_fit_span_narrows_for_tight_waves_and_keeps_noise_smooth() {
        // Waves of period 40 px sampled every 4 px: a ±20 px quadratic flattens them.
        let f = |x: f64| 100.0 + 4.0 * (x * std::f64::consts::TAU / 40.0).sin();
        let p: Vec<Point> = (0..160).map(|i| Point::new(i as f64 * 4.0, f(i as f64 * 4.0))).collect();
        let poly = fit_cross_validated(&p, 3).unwrap();
        let span = local_fit_span(&p, poly.order, 3, &[20.0, 12.0, 0.0]).expect("local beats the polynomial");
        assert!(span < 20.0, "span {span}");
        let wide_err = (local_eval(&p, 110.0, 20.0).unwrap() - f(110.0)).abs();
        let chosen_err = (local_eval(&p, 110.0, span).unwrap() - f(110.0)).abs();
        assert!(chosen_err < wide_err, "{chosen_err} vs {wide_err}");
        // Noise around a line: no span is taken.
        let noisy = noisy_line();
        let line = fit_cross_validated(&noisy, 3).unwrap();
        assert_eq!(local_fit_span(&noisy, line.order, 3, &[20.0, 12.0, 0.0]), None);
    }

    #[test]
    fn zero_span_interpolates_between_neighbours() {
        let p = vec![Point::new(0.0, 0.0), Point::new(10.0, 5.0), Point::new(20.0, -5.0)];
        assert_eq!(local_eval(&p, 5.0, 0.0), Some(2.5));
        assert_eq!(local_eval(&p, 15.0, 0.0), Some(0.0));
        assert_eq!(local_eval(&p, 25.0, 0.0), None);
    }

    #[test]
    fn recovers_a_line_exactly() {
        let p = fit_cross_validated(&pts(|x| 3.0 + 0.5 * x, 30), 1).unwrap();
        assert!((p.eval(100.0) - 53.0).abs() < 1e-6);
        assert!(p.order <= 2);
    }

    #[test]
    fn order_eight_is_stable_on_a_wide_range() {
        // Raw x up to 2000 would make x^8 ~ 2.6e26: normalisation keeps the fit exact.
        let f = |x: f64| 100.0 + 40.0 * (x / 300.0).sin();
        let points: Vec<Point> = (0..250).map(|i| Point::new(i as f64 * 8.0, f(i as f64 * 8.0))).collect();
        let p = fit_order(&points, 8).unwrap();
        let err = points.iter().map(|q| (p.eval(q.x) - q.y).abs()).fold(0.0, f64::max);
        assert!(err < 1.0, "max error {err}");
    }

    #[test]
    fn cross_validation_prefers_a_curve_for_curved_points_and_is_deterministic() {
        let f = |x: f64| 50.0 + 0.002 * (x - 150.0).powi(2);
        let a = fit_cross_validated(&pts(f, 40), 7).unwrap();
        let b = fit_cross_validated(&pts(f, 40), 7).unwrap();
        assert_eq!(a, b);
        assert!(a.order >= 2);
        assert!((a.eval(150.0) - 50.0).abs() < 0.5);
    }

    #[test]
    fn samples_are_at_most_the_step_apart() {
        let p = fit_order(&pts(|x| 0.01 * x * x, 20), 2).unwrap();
        let s = p.sample(0.0, 150.0, 4.0);
        assert!(s.windows(2).all(|w| w[0].dist(w[1]) <= 4.0 + 1e-9));
        assert_eq!(s.first().unwrap().x, 0.0);
        assert_eq!(s.last().unwrap().x, 150.0);
    }
}
