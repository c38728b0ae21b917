//! The synthetic generator's painting: the random numbers, the palette, cable paths'
//! wander, cylinder shading, the backgrounds and the blur.

use super::*;

/// SplitMix64: small, fast, and the same on every platform.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed ^ 0x5DEE_CE66_D1CE_4E5B)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-12);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Insulation colours and their names (what an operator would call them).
pub(super) const PALETTE: [(&str, [f64; 3]); 11] = [
    ("black", [48.0, 42.0, 44.0]),
    ("red", [190.0, 40.0, 45.0]),
    ("blue", [40.0, 90.0, 165.0]),
    ("green", [45.0, 120.0, 50.0]),
    ("yellow", [215.0, 180.0, 40.0]),
    ("white", [225.0, 222.0, 215.0]),
    ("orange", [225.0, 110.0, 30.0]),
    ("brown", [110.0, 65.0, 40.0]),
    ("violet", [120.0, 60.0, 150.0]),
    ("grey", [130.0, 130.0, 135.0]),
    ("pink", [230.0, 120.0, 160.0]),
];

pub(super) struct CablePath {
    /// Canonical frame: u along the exit direction from the connector edge, v across.
    pub(super) points: Vec<Point>,
    pub(super) color: [f64; 3],
    pub(super) label: &'static str,
    pub(super) z_phase: f64,
    pub(super) z_freq: f64,
}

/// Smooth noise: a few sinusoids in the distance from the connector, amplitude ~1.
pub(super) fn wander_fn(rng: &mut Rng, bend: f64) -> impl Fn(f64) -> f64 {
    let terms: Vec<(f64, f64, f64)> = (0..3)
        .map(|k| {
            let wavelength = rng.range(40.0, 160.0) / (k as f64 + 1.0);
            (rng.range(-0.35, 0.35) * bend / (k as f64 + 1.0), std::f64::consts::TAU / wavelength, rng.range(0.0, 6.3))
        })
        .collect();
    let base = rng.range(-0.12, 0.12) * bend;
    move |s_mm: f64| base + terms.iter().map(|(a, w, p)| a * (w * s_mm + p).sin()).sum::<f64>()
}

/// The turn of a loop (an α): a full turn less 0.3–1.2 rad, so that the arms cross at that
/// angle (17–70°). A full turn and more would lay the cable on itself instead, over a stretch.
pub(super) fn loop_turn(rng: &mut Rng) -> f64 {
    std::f64::consts::TAU - rng.range(0.3, 1.2)
}

pub(super) fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Colour of a cylinder at signed normalised distance `u` ∈ [−1, 1] from its axis.
pub(super) fn cylinder_shade(base: [f64; 3], u: f64, drift: f64) -> [f64; 3] {
    let nz = (1.0 - u * u).max(0.0).sqrt();
    let (lx, lz) = (-0.45f64, 0.89f64); // light from one side and above
    let diffuse = (u * lx + nz * lz).max(0.0);
    let (hx, hz) = {
        let (x, z) = (lx, lz + 1.0);
        let n = (x * x + z * z).sqrt();
        (x / n, z / n)
    };
    let spec = (u * hx + nz * hz).max(0.0).powi(40);
    let shade = 0.3 + 0.8 * diffuse;
    base.map(|c| (c * shade * drift + 110.0 * spec).clamp(0.0, 255.0))
}

pub(super) fn background_color(
    cfg: &SceneConfig,
    x: f64,
    y: f64,
    blocks: &[(f64, f64, f64, [f64; 3])],
    marble: &[f64; 6],
) -> [f64; 3] {
    match cfg.background {
        Background::Homogeneous => cfg.background_rgb.unwrap_or([206.0, 204.0, 198.0]),
        Background::Marbled => {
            let [f1, f2, f3, p1, p2, p3] = *marble;
            let t = 0.5 + 0.5 * (x * f1 + 2.5 * (y * f2 + p1).sin() + 1.5 * ((x + y) * f3 + p2).sin() + p3).sin();
            let a = [120.0, 200.0, 215.0];
            let b = [220.0, 160.0, 205.0];
            let vein = smoothstep(0.04, 0.0, (t - 0.5).abs()) * 0.35;
            let c: [f64; 3] = std::array::from_fn(|k| a[k] * t + b[k] * (1.0 - t));
            c.map(|v| v * (1.0 - vein))
        }
        Background::Blocks => {
            // Stripes of colour along two rotated directions, like the paper's mat.
            let mut c = [60.0, 55.0, 55.0];
            for &(ang, period, offset, col) in blocks {
                let s = x * ang.cos() + y * ang.sin() + offset;
                if (s / period).rem_euclid(1.0) < 0.45 {
                    c = col;
                }
            }
            let texture = 1.0 + 0.04 * ((x * 1.7).sin() * (y * 1.9).sin());
            c.map(|v| v * texture)
        }
        Background::Stripes => {
            // Two of the blocks' colours in bands 1.5–8 mm wide along the first block's angle.
            let (ang, period, offset, a) = blocks[0];
            let b = blocks[1].3;
            let width = (1.5 + 6.5 * (period - 180.0) / 240.0) * cfg.px_per_mm;
            let s = x * ang.cos() + y * ang.sin() + offset;
            if (s / width).rem_euclid(2.0) < 1.0 {
                a
            } else {
                b
            }
        }
        Background::Wood => {
            // Rings across the grain, bent by a slow wave, with fine fibres along it.
            let [f1, f2, _, p1, p2, _] = *marble;
            let along = x * p1.cos() + y * p1.sin();
            let across = -x * p1.sin() + y * p1.cos() + 30.0 * (along * f1 + p2).sin();
            let ring = 0.5 + 0.5 * (across * f2 * 6.0).sin();
            let fibre = 0.04 * (across * 1.3 + (along * 0.05).sin()).sin();
            let base = [168.0, 118.0, 72.0];
            base.map(|v| v * (0.78 + 0.22 * ring + fibre))
        }
    }
}

pub(super) fn gaussian_blur(img: &[[f64; 3]], w: usize, h: usize, sigma: f64) -> Vec<[f64; 3]> {
    let r = (sigma * 3.0).ceil() as i64;
    let k: Vec<f64> = (-r..=r).map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp()).collect();
    let sum: f64 = k.iter().sum();
    let k: Vec<f64> = k.iter().map(|v| v / sum).collect();
    let pass = |src: &[[f64; 3]], horizontal: bool| -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0.0; 3];
                for (j, kv) in k.iter().enumerate() {
                    let o = j as i64 - r;
                    let (sx, sy) = if horizontal {
                        ((x as i64 + o).clamp(0, w as i64 - 1) as usize, y)
                    } else {
                        (x, (y as i64 + o).clamp(0, h as i64 - 1) as usize)
                    };
                    let s = src[sy * w + sx];
                    for c in 0..3 {
                        acc[c] += kv * s[c];
                    }
                }
                out[y * w + x] = acc;
            }
        }
        out
    };
    pass(&pass(img, true), false)
}

/// The background of a scene, per pixel: its random blocks and marbling drawn from `rng`
/// (always, whatever the kind, so that the draws after it do not depend on it).
pub(super) fn paint_background(rng: &mut Rng, look: &SceneConfig, w: usize, h: usize) -> Vec<[f64; 3]> {
    let blocks: Vec<(f64, f64, f64, [f64; 3])> = (0..5)
        .map(|_| {
            let c = PALETTE[(rng.next_u64() % PALETTE.len() as u64) as usize].1;
            let c = c.map(|v| (v * 0.85 + 20.0).min(250.0));
            (rng.range(0.0, 3.1), rng.range(180.0, 420.0), rng.range(0.0, 400.0), c)
        })
        .collect();
    let marble = [
        rng.range(0.004, 0.01),
        rng.range(0.005, 0.012),
        rng.range(0.002, 0.006),
        rng.range(0.0, 6.0),
        rng.range(0.0, 6.0),
        rng.range(0.0, 6.0),
    ];
    let mut bg: Vec<[f64; 3]> = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            bg.push(background_color(look, x as f64, y as f64, &blocks, &marble));
        }
    }
    bg
}

/// A clutter stroke: a slowly turning path from a random point of the photo, `length` px
/// long (drawn after the start and the heading).
pub(super) fn clutter_stroke(rng: &mut Rng, w: usize, h: usize, length: impl FnOnce(&mut Rng) -> f64) -> Vec<Point> {
    let (mut x, mut y) = (rng.range(0.0, w as f64), rng.range(0.0, h as f64));
    let mut a = rng.range(0.0, 6.3);
    let len = length(rng);
    (0..(len / 2.0) as usize)
        .map(|_| {
            let p = Point::new(x, y);
            a += rng.range(-0.08, 0.08);
            x += 2.0 * a.cos();
            y += 2.0 * a.sin();
            p
        })
        .collect()
}

/// The camera's last steps: defocus, motion blur, noise, 8-bit pixels.
pub(super) fn expose(
    mut img: Vec<[f64; 3]>,
    w: usize,
    h: usize,
    blur: f64,
    motion: (f64, f64),
    noise: f64,
    rng: &mut Rng,
) -> Vec<u8> {
    if blur > 0.05 {
        img = gaussian_blur(&img, w, h, blur);
    }
    if motion.0 >= 1.0 {
        img = super::hazards::motion_blur(&img, w, h, motion.0, motion.1);
    }
    let mut rgb = Vec::with_capacity(w * h * 3);
    for c in &img {
        for &v in c {
            rgb.push((v + noise * rng.normal()).round().clamp(0.0, 255.0) as u8);
        }
    }
    rgb
}

/// A colour table's value: the per-channel median of the samples (black with none).
pub(super) fn median_color(samples: &[[u8; 3]]) -> [u8; 3] {
    std::array::from_fn(|ch| {
        let mut v: Vec<u8> = samples.iter().map(|c| c[ch]).collect();
        v.sort_unstable();
        v.get(v.len() / 2).copied().unwrap_or(0)
    })
}

/// The palette's indices for the colour names asked for (all colours when none), shuffled.
pub(super) fn shuffled_palette(colors: &[String], rng: &mut Rng) -> Result<Vec<usize>, String> {
    let mut order: Vec<usize> = Vec::new();
    for name in colors {
        match PALETTE.iter().position(|(n, _)| n == name) {
            Some(i) => order.push(i),
            None => return Err(format!("unknown colour \"{name}\"; known: {}", PALETTE.map(|(n, _)| n).join(", "))),
        }
    }
    if order.is_empty() {
        order = (0..PALETTE.len()).collect();
    }
    for i in (1..order.len()).rev() {
        order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    Ok(order)
}
