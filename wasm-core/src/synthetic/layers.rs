//! The generator's layers: every cable stamped as a shaded cylinder, the top layer's colour,
//! coverage and height per pixel, the composite beneath it, and the cast shadow.

use super::*;

pub(super) struct Layers {
    w: usize,
    h: usize,
    ppm: f64,
    shadow_offset_r: [f64; 2],
    /// Per pixel: the top layer's colour, coverage and height.
    pub(super) top: Vec<Option<([f64; 3], f64, f64)>>,
    /// What lies beneath the top layer, composited.
    pub(super) under: Vec<[f64; 3]>,
    /// How much light the cables' cast shadows take, 0–1.
    pub(super) shadow: Vec<f64>,
}

impl Layers {
    pub(super) fn new(background: Vec<[f64; 3]>, w: usize, h: usize, ppm: f64, shadow_offset_r: [f64; 2]) -> Self {
        Layers { w, h, ppm, shadow_offset_r, top: vec![None; w * h], under: background, shadow: vec![0.0; w * h] }
    }

    /// What the photo shows at pixel `i` before lighting: the top layer over what lies
    /// beneath it, or the background darkened by the cables' cast shadows.
    pub(super) fn composite(&self, i: usize, background: &[[f64; 3]], shadow_strength: f64) -> [f64; 3] {
        let ub = if self.top[i].is_none() {
            background[i].map(|v| v * (1.0 - shadow_strength * self.shadow[i]))
        } else {
            self.under[i]
        };
        match self.top[i] {
            Some((c, a, _)) => std::array::from_fn(|k| ub[k] * (1.0 - a) + c[k] * a),
            None => ub,
        }
    }

    /// Stamps a cylinder of radius `r_px` along `pts` (image pixels), its height along the
    /// run `z_of(s)` (s in px from its first point): higher layers hide lower ones.
    pub(super) fn stamp(
        &mut self,
        pts: &[Point],
        color: [f64; 3],
        z_of: &dyn Fn(f64) -> f64,
        drift_phase: f64,
        r_px: f64,
        shadows: bool,
    ) {
        let mut best: std::collections::HashMap<usize, (f64, f64)> = std::collections::HashMap::new();
        let step_px = 0.3;
        let mut s_px = 0.0;
        let mut last: Option<Point> = None;
        for seg in pts.windows(2) {
            let (a, b) = (seg[0], seg[1]);
            let len = a.dist(b);
            let k = (len / step_px).ceil().max(1.0) as usize;
            let (tx, ty) = ((b.x - a.x) / len.max(1e-9), (b.y - a.y) / len.max(1e-9));
            for j in 0..k {
                let t = j as f64 / k as f64;
                let p = Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
                if let Some(l) = last {
                    s_px += p.dist(l);
                }
                last = Some(p);
                let reach = r_px * 1.8 + 2.0;
                let (x0, x1) =
                    ((p.x - reach).floor().max(0.0) as usize, ((p.x + reach).ceil() as usize).min(self.w - 1));
                let (y0, y1) =
                    ((p.y - reach).floor().max(0.0) as usize, ((p.y + reach).ceil() as usize).min(self.h - 1));
                if p.x + reach < 0.0 || p.y + reach < 0.0 || x0 >= self.w || y0 >= self.h {
                    continue;
                }
                for y in y0..=y1 {
                    for x in x0..=x1 {
                        let (dx, dy) = (x as f64 - p.x, y as f64 - p.y);
                        let along = dx * tx + dy * ty;
                        if along.abs() > step_px {
                            continue;
                        }
                        let signed = dx * ty - dy * tx;
                        let i = y * self.w + x;
                        if signed.abs() <= r_px + 1.0 {
                            let e = best.entry(i).or_insert((f64::INFINITY, s_px));
                            if signed.abs() < e.0.abs() {
                                *e = (signed, s_px);
                            }
                        }
                        if shadows {
                            let sd = ((dx - self.shadow_offset_r[0] * r_px).powi(2)
                                + (dy - self.shadow_offset_r[1] * r_px).powi(2))
                            .sqrt();
                            let st = smoothstep(r_px * 1.7, r_px * 0.5, sd);
                            if st > self.shadow[i] {
                                self.shadow[i] = st;
                            }
                        }
                    }
                }
            }
        }
        for (i, (signed, s)) in best {
            let alpha = (r_px - signed.abs() + 0.5).clamp(0.0, 1.0);
            if alpha <= 0.0 {
                continue;
            }
            let drift = 1.0 + 0.06 * (s / (9.0 * self.ppm) + drift_phase).sin();
            let c = cylinder_shade(color, (signed / r_px).clamp(-1.0, 1.0), drift);
            let z = z_of(s);
            match self.top[i] {
                None => self.top[i] = Some((c, alpha, z)),
                Some((tc, ta, tz)) if z > tz => {
                    self.under[i] = std::array::from_fn(|k| self.under[i][k] * (1.0 - ta) + tc[k] * ta);
                    self.top[i] = Some((c, alpha, z));
                }
                Some(_) => self.under[i] = std::array::from_fn(|k| self.under[i][k] * (1.0 - alpha) + c[k] * alpha),
            }
        }
    }
}
