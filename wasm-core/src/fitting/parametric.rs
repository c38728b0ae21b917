//! The curve of a free cable (issue 16): x(s) and y(s) over the arc length s, smoothed by
//! local quadratic regression, the bandwidth chosen by cross-validation as the paper chooses
//! its polynomial's order (Section 3.2's fit, made parametric so that any curve in the plane,
//! loops included, is one).

use crate::geometry::Point;

/// Bandwidths tried, in diameters (Gaussian weights' standard deviation along the arc).
pub const BANDWIDTHS_D: [f64; 6] = [0.5, 0.75, 1.0, 1.5, 2.0, 3.0];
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

/// The weighted moments of the points about arc length `at` (Gaussian weights of deviation
/// `h` over `s`, `skip` leaving a held-out fold out): the normal equations of the local
/// regression on [1, t, t²], t = (s − at) / h, for x and for y, and the points in reach.
struct Moments {
    m: [[f64; 3]; 3],
    bx: [f64; 3],
    by: [f64; 3],
    n: usize,
}

fn moments(points: &[Point], s: &[f64], weight: &[f64], at: f64, h: f64, skip: &dyn Fn(usize) -> bool) -> Moments {
    let mut out = Moments { m: [[0.0; 3]; 3], bx: [0.0; 3], by: [0.0; 3], n: 0 };
    for i in 0..points.len() {
        let t = (s[i] - at) / h;
        if skip(i) || t.abs() > 4.0 {
            continue;
        }
        let w = weight[i] * (-0.5 * t * t).exp();
        let b = [1.0, t, t * t];
        for r in 0..3 {
            for c in 0..3 {
                out.m[r][c] += w * b[r] * b[c];
            }
            out.bx[r] += w * b[r] * points[i].x;
            out.by[r] += w * b[r] * points[i].y;
        }
        out.n += 1;
    }
    out
}

/// Local regression at arc length `at`: quadratic, which keeps a bend's radius where a linear
/// fit cuts inside it; linear where the quadratic rests on too few points (it lands farther
/// than the bandwidth from the linear fit: with points a window's depth apart a quadratic on
/// two or three of them can swing far between them). None with fewer than two points in reach.
fn local_fit(
    points: &[Point],
    s: &[f64],
    weight: &[f64],
    at: f64,
    h: f64,
    skip: &dyn Fn(usize) -> bool,
) -> Option<Point> {
    let Moments { m, bx, by, n } = moments(points, s, weight, at, h, skip);
    // The linear fit's intercept from the [1, t] block.
    let det = m[0][0] * m[1][1] - m[0][1] * m[0][1];
    if n < 2 || det <= 1e-9 * m[0][0] * m[0][0] {
        return None;
    }
    let linear = Point::new((m[1][1] * bx[0] - m[0][1] * bx[1]) / det, (m[1][1] * by[0] - m[0][1] * by[1]) / det);
    if !(linear.x.is_finite() && linear.y.is_finite()) {
        return None;
    }
    let lu = nalgebra::Matrix3::from_fn(|r, c| m[r][c]).lu();
    let quadratic = match (lu.solve(&nalgebra::Vector3::from(bx)), lu.solve(&nalgebra::Vector3::from(by))) {
        (Some(x), Some(y)) if x[0].is_finite() && y[0].is_finite() => Point::new(x[0], y[0]),
        _ => return Some(linear),
    };
    Some(if quadratic.dist(linear) <= h { quadratic } else { linear })
}

/// Held-out squared error of bandwidth `h`: each fold's points predicted from the others.
fn cv_error(points: &[Point], s: &[f64], weight: &[f64], h: f64, fold_of: &[usize]) -> f64 {
    let mut err = 0.0;
    for (i, p) in points.iter().enumerate() {
        let f = fold_of[i];
        match local_fit(points, s, weight, s[i], h, &|j| fold_of[j] == f) {
            Some(q) => err += q.dist2(*p),
            None => return f64::INFINITY,
        }
    }
    err
}

/// A smoothed free-cable curve: points at most `step` apart along it, from near the first
/// point of `points` to near its last, and the bandwidth chosen (px). `weight` per point (invented
/// points count less); `d` one diameter. Under 5 points, the points themselves, densified.
pub fn smooth_by_arc_length(
    points: &[Point],
    weight: &[f64],
    d: f64,
    step: f64,
    seed: u64,
) -> (Vec<Point>, Option<f64>) {
    let _stage = crate::profile::enter(crate::profile::Stage::Fitting);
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
    // The points smoothed where they are, then a centripetal Catmull–Rom spline through them:
    // it passes through every smoothed point and does not overshoot, so a tight loop keeps
    // its radius (a smoother evaluated between points a window apart cuts corners).
    let smoothed: Option<Vec<Point>> =
        (0..points.len()).map(|i| local_fit(points, &s, weight, s[i], best, &|_| false)).collect();
    match smoothed {
        Some(knots) => (densify(&catmull_rom(&knots, step)), Some(best)),
        None => (densify(points), None),
    }
}

/// A centripetal Catmull–Rom spline through `knots` (the ends doubled), sampled so that
/// consecutive points are about `step` apart.
pub fn catmull_rom(knots: &[Point], step: f64) -> Vec<Point> {
    if knots.len() < 3 {
        return knots.to_vec();
    }
    let mut out = vec![knots[0]];
    let n = knots.len();
    for i in 0..n - 1 {
        let p0 = knots[i.saturating_sub(1)];
        let (p1, p2) = (knots[i], knots[i + 1]);
        let p3 = knots[(i + 2).min(n - 1)];
        // Knot spacing by the square root of the chord (centripetal, α = 1/2).
        let dt = |a: Point, b: Point| a.dist(b).sqrt().max(1e-6);
        let (t1, t2, t3) = (dt(p0, p1), dt(p1, p2), dt(p2, p3));
        let (t0, t1, t2, t3) = (0.0, t1, t1 + t2, t1 + t2 + t3);
        let k = (p1.dist(p2) / step).ceil().max(1.0) as usize;
        for j in 1..=k {
            let t = t1 + (t2 - t1) * j as f64 / k as f64;
            let lerp = |a: Point, b: Point, ta: f64, tb: f64| {
                let (u, v) = ((tb - t) / (tb - ta), (t - ta) / (tb - ta));
                Point::new(u * a.x + v * b.x, u * a.y + v * b.y)
            };
            let a1 = lerp(p0, p1, t0, t1);
            let a2 = lerp(p1, p2, t1, t2);
            let a3 = lerp(p2, p3, t2, t3);
            let b1 = lerp(a1, a2, t0, t2);
            let b2 = lerp(a2, a3, t1, t3);
            out.push(lerp(b1, b2, t1, t2));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_noisy_circle_comes_out_round_and_dense() {
        // Points every 8 px on a circle of radius 16 (a loop of 4 D at 4 px/D), ±0.7 px noise.
        let r = 16.0;
        let n = (std::f64::consts::TAU * r / 8.0) as usize;
        let noise = |i: usize| if i.is_multiple_of(2) { 0.7 } else { -0.7 };
        let pts: Vec<Point> = (0..=n)
            .map(|i| {
                let a = i as f64 / n as f64 * std::f64::consts::TAU;
                Point::new(50.0 + (r + noise(i)) * a.cos(), 50.0 + (r + noise(i)) * a.sin())
            })
            .collect();
        let (curve, h) = smooth_by_arc_length(&pts, &vec![1.0; pts.len()], 4.0, 2.0, 1);
        assert!(h.is_some());
        assert!(curve.windows(2).all(|w| w[0].dist(w[1]) <= 2.0 + 1e-9));
        // Within a quarter diameter of the true circle everywhere, between the points too.
        let devs: Vec<f64> = curve.iter().map(|p| (p.x - 50.0).hypot(p.y - 50.0) - r).collect();
        let worst = devs.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(worst < 1.0, "{worst}");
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
