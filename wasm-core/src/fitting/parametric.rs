//! The curve of a free cable (issue 16): x(s) and y(s) over the arc length s, smoothed by
//! local quadratic regression, the bandwidth chosen by cross-validation as the paper chooses
//! its polynomial's order (Section 3.2's fit, made parametric so that any curve in the plane,
//! loops included, is one).

use crate::geometry::Point;

/// Bandwidths tried, in diameters (Gaussian weights' standard deviation along the arc).
pub const BANDWIDTHS_D: [f64; 5] = [1.0, 1.5, 2.0, 3.0, 4.5];
/// Folds of the cross-validation (the paper's polynomial order uses k-fold too).
pub const FOLDS: usize = 5;

/// The arc length at each point of `points` (the chord lengths summed).
pub fn arc_lengths(points: &[Point]) -> Vec<f64> {
    let mut s = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            acc += p.dist(points[i - 1]);
        }
        s.push(acc);
    }
    s
}

/// Local quadratic regression of `points` (weights `weight`) at arc length `at`, with
/// Gaussian weights of deviation `h` over `s`; `skip` leaves points out (a held-out fold).
fn local_quadratic(
    points: &[Point],
    s: &[f64],
    weight: &[f64],
    at: f64,
    h: f64,
    skip: &dyn Fn(usize) -> bool,
) -> Option<Point> {
    // Weighted normal equations for [1, t, t²], t = (s − at) / h, both coordinates at once.
    let mut m = [[0.0f64; 3]; 3];
    let mut bx = [0.0f64; 3];
    let mut by = [0.0f64; 3];
    for i in 0..points.len() {
        if skip(i) {
            continue;
        }
        let t = (s[i] - at) / h;
        if t.abs() > 4.0 {
            continue;
        }
        let w = weight[i] * (-0.5 * t * t).exp();
        let b = [1.0, t, t * t];
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] += w * b[r] * b[c];
            }
            bx[r] += w * b[r] * points[i].x;
            by[r] += w * b[r] * points[i].y;
        }
    }
    let m = nalgebra::Matrix3::from_fn(|r, c| m[r][c]);
    let lu = m.lu();
    let x = lu.solve(&nalgebra::Vector3::from(bx))?;
    let y = lu.solve(&nalgebra::Vector3::from(by))?;
    (x[0].is_finite() && y[0].is_finite()).then(|| Point::new(x[0], y[0]))
}

/// Held-out squared error of bandwidth `h`: each fold's points predicted from the others.
fn cv_error(points: &[Point], s: &[f64], weight: &[f64], h: f64, fold_of: &[usize]) -> f64 {
    let mut err = 0.0;
    for (i, p) in points.iter().enumerate() {
        let f = fold_of[i];
        match local_quadratic(points, s, weight, s[i], h, &|j| fold_of[j] == f) {
            Some(q) => err += q.dist2(*p),
            None => return f64::INFINITY,
        }
    }
    err
}

/// A smoothed free-cable curve: points at most `step` apart along it, from the first point
/// of `points` to its last, and the bandwidth chosen (px). `weight` per point (invented
/// points count less); `d` one diameter. Under 5 points, the points themselves, densified.
pub fn smooth_by_arc_length(
    points: &[Point],
    weight: &[f64],
    d: f64,
    step: f64,
    seed: u64,
) -> (Vec<Point>, Option<f64>) {
    let s = arc_lengths(points);
    let total = *s.last().unwrap_or(&0.0);
    let densify = |pts: &[Point]| -> Vec<Point> {
        let mut out: Vec<Point> = pts.first().copied().into_iter().collect();
        for w in pts.windows(2) {
            let n = (w[0].dist(w[1]) / step).ceil().max(1.0) as usize;
            out.extend((1..=n).map(|k| {
                let t = k as f64 / n as f64;
                Point::new(w[0].x + t * (w[1].x - w[0].x), w[0].y + t * (w[1].y - w[0].y))
            }));
        }
        out
    };
    if points.len() < 5 || total <= 0.0 {
        return (densify(points), None);
    }
    // Folds by a seeded shuffle of the points (as the paper's cross-validation splits).
    let mut order: Vec<usize> = (0..points.len()).collect();
    let mut state = seed ^ 0x9E37_79B9_7F4A_7C15;
    for i in (1..order.len()).rev() {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        order.swap(i, (state >> 33) as usize % (i + 1));
    }
    let mut fold_of = vec![0; points.len()];
    for (k, &i) in order.iter().enumerate() {
        fold_of[i] = k % FOLDS;
    }
    let best = BANDWIDTHS_D
        .iter()
        .map(|&b| (b * d, cv_error(points, &s, weight, b * d, &fold_of)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(h, _)| h)
        .expect("bandwidths");
    let n = (total / step).ceil().max(1.0) as usize;
    let smooth: Option<Vec<Point>> =
        (0..=n).map(|k| local_quadratic(points, &s, weight, total * k as f64 / n as f64, best, &|_| false)).collect();
    match smooth {
        // The smoothed curve is a little longer than the chords: gaps over `step` are filled.
        Some(curve) => (densify(&curve), Some(best)),
        None => (densify(points), None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_noisy_circle_comes_out_round_and_dense() {
        // Points every 8 px on a circle of radius 16 (a loop of 4 D at 4 px/D), ±0.7 px noise.
        let r = 16.0;
        let n = (std::f64::consts::TAU * r / 8.0) as usize;
        let noise = |i: usize| if i % 2 == 0 { 0.7 } else { -0.7 };
        let pts: Vec<Point> = (0..=n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                Point::new(50.0 + (r + noise(i)) * a.cos(), 50.0 + (r + noise(i)) * a.sin())
            })
            .collect();
        let (curve, h) = smooth_by_arc_length(&pts, &vec![1.0; pts.len()], 4.0, 2.0, 1);
        assert!(h.is_some());
        assert!(curve.windows(2).all(|w| w[0].dist(w[1]) <= 2.0 + 1e-9));
        // Closer to the true circle than the noisy points are.
        let worst = curve.iter().map(|p| ((p.x - 50.0).hypot(p.y - 50.0) - r).abs()).fold(0.0, f64::max);
        assert!(worst < 0.7, "{worst}");
    }

    #[test]
    fn few_points_are_kept_and_densified() {
        let pts = [Point::new(0.0, 0.0), Point::new(10.0, 0.0)];
        let (curve, h) = smooth_by_arc_length(&pts, &[1.0, 1.0], 4.0, 4.0, 1);
        assert_eq!(h, None);
        assert_eq!(curve.len(), 4);
        assert_eq!(curve[3], Point::new(10.0, 0.0));
    }
}
