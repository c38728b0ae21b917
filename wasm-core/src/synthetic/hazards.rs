//! What the generator adds over the cables to make a photo hard: the objects that hide the
//! starts (a clamp, black or clear tape, a cable tie, a pen, a second row of cables), a hand
//! reaching over the bench, and motion blur.

use super::*;

/// What an occluder does to a pixel: replaces it, or tints what is beneath (clear tape).
#[derive(Debug, Clone, Copy)]
pub(super) enum Cover {
    Opaque([f64; 3]),
    Tint(f64, [f64; 3]),
}

/// The connector's axes in the image: `u` along the exit, `v` along the edge, mm.
pub(super) struct ConnectorFrame {
    pub mid: Point,
    pub n_dir: (f64, f64),
    pub v_dir: (f64, f64),
    pub ppm: f64,
}

impl ConnectorFrame {
    fn uv(&self, x: usize, y: usize) -> (f64, f64) {
        let (dx, dy) = (x as f64 - self.mid.x, y as f64 - self.mid.y);
        ((dx * self.n_dir.0 + dy * self.n_dir.1) / self.ppm, (dx * self.v_dir.0 + dy * self.v_dir.1) / self.ppm)
    }
}

/// Covers the run of cables between `v` = `run.0` and `run.1` over their first millimetres
/// (`u_hi`, the clamp's reach) with `cfg.occluder`. Its own random draws come from a stream
/// of their own, so the clamp (the default) leaves every earlier scene as it was.
pub(super) fn cover_starts(
    cfg: &SceneConfig,
    f: &ConnectorFrame,
    run: (f64, f64),
    u_hi: f64,
    w: usize,
    h: usize,
    out: &mut [Option<Cover>],
) {
    let mut rng = Rng::new(cfg.seed ^ 0x0CC1_0DE5);
    let (v_lo, v_hi) = run;
    let in_run = |v: f64, margin: f64| (v_lo - margin..v_hi + margin).contains(&v);
    match cfg.occluder {
        Occluder::Clamp | Occluder::BlackTape | Occluder::ClearTape => {
            let u_hi = if cfg.occluder == Occluder::Clamp { u_hi } else { u_hi + rng.range(0.0, 4.0) };
            for y in 0..h {
                for x in 0..w {
                    let (u, v) = f.uv(x, y);
                    if !((0.0..u_hi).contains(&u) && in_run(v, 0.0)) {
                        continue;
                    }
                    out[y * w + x] = Some(match cfg.occluder {
                        Occluder::Clamp => Cover::Opaque([95.0, 98.0, 104.0]),
                        Occluder::BlackTape => {
                            let sheen = 1.0 + 0.15 * (u * 2.1 + v * 0.3).sin();
                            Cover::Opaque([30.0 * sheen, 30.0 * sheen, 33.0 * sheen])
                        }
                        _ => Cover::Tint(0.3 + 0.1 * (v * 0.7).sin().abs(), [240.0, 240.0, 236.0]),
                    });
                }
            }
        }
        Occluder::Tie => {
            let u0 = rng.range(1.0, 6.0);
            let width = rng.range(2.5, 4.0);
            let colour = if rng.range(0.0, 1.0) < 0.5 { [232.0, 228.0, 218.0] } else { [38.0, 38.0, 40.0] };
            for y in 0..h {
                for x in 0..w {
                    let (u, v) = f.uv(x, y);
                    if (u0..u0 + width).contains(&u) && in_run(v, 1.0) {
                        let ridge = 1.0 - 0.12 * ((v * 3.0).sin().abs());
                        out[y * w + x] = Some(Cover::Opaque(colour.map(|c| c * ridge)));
                    }
                }
            }
        }
        Occluder::Pen => {
            // A cylinder 8 mm thick lying across the run at 20–70° to the connector edge.
            let centre = (rng.range(3.0, 10.0), (v_lo + v_hi) / 2.0);
            let tilt = rng.range(0.35, 1.2) * if rng.range(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 };
            let body = [[30.0, 60.0, 160.0], [35.0, 35.0, 38.0], [180.0, 40.0, 40.0]][(rng.next_u64() % 3) as usize];
            lay_cylinder(f, centre, tilt, 4.0, (v_hi - v_lo) / 2.0 + 8.0, body, w, h, out);
        }
        Occluder::SecondRow => {
            // 3–5 loose cables of any palette colour (the harness's own too) across the run.
            for _ in 0..3 + rng.next_u64() % 3 {
                let centre = (rng.range(1.0, 8.0), rng.range(v_lo, v_hi));
                let tilt = rng.range(-0.7, 0.7);
                let colour = PALETTE[(rng.next_u64() % PALETTE.len() as u64) as usize].1;
                let radius = cfg.cable_diameter_mm / 2.0 * rng.range(1.0, 1.3);
                lay_cylinder(f, centre, tilt, radius, (v_hi - v_lo) / 2.0 + 6.0, colour, w, h, out);
            }
        }
    }
}

/// A shaded cylinder of `radius` mm centred at `centre` (u, v) whose axis is tilted by `tilt`
/// radians from the connector edge, `half_len` mm either side of its centre.
#[allow(clippy::too_many_arguments)]
fn lay_cylinder(
    f: &ConnectorFrame,
    centre: (f64, f64),
    tilt: f64,
    radius: f64,
    half_len: f64,
    colour: [f64; 3],
    w: usize,
    h: usize,
    out: &mut [Option<Cover>],
) {
    let (ax, ay) = (tilt.sin(), tilt.cos()); // the axis in (u, v)
    for y in 0..h {
        for x in 0..w {
            let (u, v) = f.uv(x, y);
            let (du, dv) = (u - centre.0, v - centre.1);
            let along = du * ax + dv * ay;
            let across = -du * ay + dv * ax;
            if along.abs() <= half_len && across.abs() <= radius {
                let t = across / radius;
                let shade = 0.55 + 0.45 * (1.0 - t * t).sqrt() + 0.25 * (-(t + 0.4).powi(2) * 20.0).exp();
                out[y * w + x] = Some(Cover::Opaque(colour.map(|c| (c * shade).min(255.0))));
            }
        }
    }
}

/// Averages each pixel over a line `length` px long at `deg` (a camera moved during exposure).
pub(super) fn motion_blur(img: &[[f64; 3]], w: usize, h: usize, length: f64, deg: f64) -> Vec<[f64; 3]> {
    let n = length.round().max(1.0) as i64;
    let (dx, dy) = (deg.to_radians().cos(), deg.to_radians().sin());
    let offsets: Vec<(i64, i64)> = (0..n)
        .map(|k| {
            let t = k as f64 - (n - 1) as f64 / 2.0;
            ((t * dx).round() as i64, (t * dy).round() as i64)
        })
        .collect();
    let mut out = vec![[0.0; 3]; w * h];
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let mut acc = [0.0; 3];
            for &(ox, oy) in &offsets {
                let (sx, sy) = ((x + ox).clamp(0, w as i64 - 1), (y + oy).clamp(0, h as i64 - 1));
                let c = img[(sy as usize) * w + sx as usize];
                for k in 0..3 {
                    acc[k] += c[k];
                }
            }
            out[(y as usize) * w + x as usize] = acc.map(|v| v / n as f64);
        }
    }
    out
}

/// Paints `hand` over `img` (before exposure, so that blur and noise reach it as they reach
/// the rest): the arm, then each finger over it, each edge anti-aliased over a pixel and each
/// shaded across as a cylinder.
pub(super) fn paint_hand(img: &mut [[f64; 3]], w: usize, h: usize, hand: &Hand) {
    for (a, b, r) in hand.capsules() {
        paint_capsule(img, w, h, (a, b, r), hand.color());
    }
}

fn paint_capsule(img: &mut [[f64; 3]], w: usize, h: usize, (a, b, r): (Point, Point, f64), color: [f64; 3]) {
    let (x0, x1) = (a.x.min(b.x) - r - 1.0, a.x.max(b.x) + r + 1.0);
    let (y0, y1) = (a.y.min(b.y) - r - 1.0, a.y.max(b.y) + r + 1.0);
    let len = a.dist(b).max(1e-9);
    let (tx, ty) = ((b.x - a.x) / len, (b.y - a.y) / len);
    let dist = |p: Point| crate::geometry::segment_dist2(p, a, b).sqrt();
    // Casts saturate: a box off the photo gives an empty range or one whose pixels are all
    // farther than the radius.
    for y in (y0.floor().max(0.0) as usize)..=(y1.ceil().min(h as f64 - 1.0) as usize) {
        for x in (x0.floor().max(0.0) as usize)..=(x1.ceil().min(w as f64 - 1.0) as usize) {
            let p = Point::new(x as f64, y as f64);
            let alpha = (r - dist(p) + 0.5).clamp(0.0, 1.0);
            if alpha <= 0.0 {
                continue;
            }
            // Shaded by the offset across the capsule, its round end too.
            let across = (p.x - a.x) * ty - (p.y - a.y) * tx;
            let c = cylinder_shade(color, (across / r).clamp(-1.0, 1.0), 1.0);
            let i = y * w + x;
            img[i] = std::array::from_fn(|k| img[i][k] * (1.0 - alpha) + c[k] * alpha);
        }
    }
}
