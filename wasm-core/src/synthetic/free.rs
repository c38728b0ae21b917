//! Free-cable scenes (issue 16): cables lying loose in the plane, with no connector, each a
//! curve of its own that may turn through any angle, loop, make U-turns, cross itself and
//! other cables (with a real over/under order), leave the photo, or end hidden under another
//! cable. The truth follows each cable from its start (one end) to its other end, under
//! occlusions, and stops where the cable leaves the photo.

use super::*;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FreeSceneConfig {
    pub seed: u64,
    pub width: u32,
    pub height: u32,
    /// 1–10 cables.
    pub n_cables: usize,
    /// The smallest cable diameter, px (4–20).
    pub diameter_px: f64,
    /// Each cable up to this share thicker than `diameter_px` (0–0.5).
    pub diameter_spread: f64,
    /// Arc length of each cable, as a share of the photo's larger side (drawn in this range).
    pub length_share: (f64, f64),
    /// Expected loops (full turns, which cross the cable itself) per cable.
    pub loops: f64,
    /// Expected U-turns (half turns) per cable.
    pub u_turns: f64,
    /// Share of the cables that start where they enter the photo (`start_on_border`), and
    /// are not steered back inside, so they may leave the photo again.
    pub from_border: f64,
    /// Share of the cables whose far end lies hidden under another cable.
    pub hidden_ends: f64,
    /// Share of the cables whose spec gives `start_dir`.
    pub start_dir_share: f64,
    pub repeated_colors: bool,
    /// Colour names to draw from (see `PALETTE`); empty for all.
    pub colors: Vec<String>,
    pub background: Background,
    pub background_rgb: Option<[f64; 3]>,
    /// Strokes of the cables' colours, as wide as a cable, lying under the cables.
    pub clutter: usize,
    pub lighting_gradient: f64,
    pub blur_sigma: f64,
    pub noise_sigma: f64,
    pub motion_blur_px: f64,
    pub motion_blur_deg: f64,
    pub shadow_offset_r: [f64; 2],
    pub shadow_strength: f64,
    /// Scale for the spec's `mm_per_px` and `length_mm` (mm per px).
    pub mm_per_px: f64,
    /// Cables moved on the bench (live mode's videos, issue 17): each cable slides by up to
    /// `motion_px` and turns by up to `motion_deg` / 2 either way about a point of its own, swinging
    /// smoothly with `motion_phase` (0–1, one loop; 0 is the scene unmoved). Every cable
    /// has its own direction, pivot and timing. Left out of a scene's description when zero,
    /// so that still scenes are described as before.
    #[serde(skip_serializing_if = "super::config::is_zero")]
    pub motion_px: f64,
    #[serde(skip_serializing_if = "super::config::is_zero")]
    pub motion_deg: f64,
    #[serde(skip_serializing_if = "super::config::is_zero")]
    pub motion_phase: f64,
    /// A hand over the bench ([`Hand`]). Left out of the truth's `scene` when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hand: Option<Hand>,
}

impl Default for FreeSceneConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            width: 960,
            height: 720,
            n_cables: 4,
            diameter_px: 10.0,
            diameter_spread: 0.0,
            length_share: (0.8, 1.6),
            loops: 0.5,
            u_turns: 0.5,
            from_border: 0.25,
            hidden_ends: 0.0,
            start_dir_share: 0.5,
            repeated_colors: false,
            colors: Vec::new(),
            background: Background::Homogeneous,
            background_rgb: None,
            clutter: 0,
            lighting_gradient: 0.15,
            blur_sigma: 0.7,
            noise_sigma: 3.0,
            motion_blur_px: 0.0,
            motion_blur_deg: 0.0,
            shadow_offset_r: [0.35, 0.5],
            shadow_strength: 0.35,
            mm_per_px: 0.2,
            motion_px: 0.0,
            motion_deg: 0.0,
            motion_phase: 0.0,
            hand: None,
        }
    }
}

/// How one cable moves over a video (`motion_px`, `motion_deg`): drawn from a stream of its
/// own, so scenes without motion stay as they were and every frame draws the same.
struct Motion {
    /// Unit direction of the slide, and the share of `motion_px` this cable slides.
    dir: Point,
    slide: f64,
    /// The signed share of `motion_deg` this cable turns, about the point `pivot` of its
    /// arc length (a share of it).
    turn: f64,
    pivot: f64,
    /// The swing's phase: the cable at phase t is moved by (sin(2π t + lag) − sin(lag)) / 2
    /// of its slide and turn, at most the whole of them.
    lag: f64,
}

impl Motion {
    fn draw(rng: &mut Rng) -> Motion {
        let a = rng.range(0.0, std::f64::consts::TAU);
        Motion {
            dir: Point::new(a.cos(), a.sin()),
            slide: rng.range(0.5, 1.0),
            turn: rng.range(-1.0, 1.0),
            pivot: rng.range(0.0, 1.0),
            lag: rng.range(0.0, std::f64::consts::TAU),
        }
    }

    /// `pts` moved to `cfg.motion_phase`. A cable that came in from the border is first
    /// continued straight back out past the border, so that moved it still comes in from
    /// beyond the picture.
    fn apply(&self, cfg: &FreeSceneConfig, mut pts: Vec<Point>, from_border: bool, d: f64) -> Vec<Point> {
        if from_border && pts.len() > 1 {
            let k = ((2.0 * d / STEP_PX) as usize).min(pts.len() - 1);
            let l = pts[0].dist(pts[k]).max(1e-9);
            let back = Point::new((pts[0].x - pts[k].x) / l, (pts[0].y - pts[k].y) / l);
            let n = ((cfg.motion_px + 4.0 * d + cfg.width.max(cfg.height) as f64 * cfg.motion_deg.abs().to_radians())
                / STEP_PX) as usize;
            let p0 = pts[0];
            let mut ext: Vec<Point> = (1..=n)
                .rev()
                .map(|j| Point::new(p0.x + back.x * j as f64 * STEP_PX, p0.y + back.y * j as f64 * STEP_PX))
                .collect();
            ext.append(&mut pts);
            pts = ext;
        }
        let swing = 0.5 * ((std::f64::consts::TAU * cfg.motion_phase + self.lag).sin() - self.lag.sin());
        let shift = cfg.motion_px * self.slide * swing;
        let angle = (cfg.motion_deg / 2.0).to_radians() * self.turn * swing;
        let c = pts[((pts.len() - 1) as f64 * self.pivot) as usize];
        let (sin, cos) = angle.sin_cos();
        pts.iter()
            .map(|p| {
                let (x, y) = (p.x - c.x, p.y - c.y);
                Point::new(c.x + x * cos - y * sin + shift * self.dir.x, c.y + x * sin + y * cos + shift * self.dir.y)
            })
            .collect()
    }
}

/// The tightest loop or U-turn a cable makes, in its own diameters (cables are stiff).
const MIN_TURN_RADIUS_D: f64 = 3.0;
/// Arc step of the generated paths, px.
const STEP_PX: f64 = 0.5;

/// One turn event along a path: from arc length `at`, a total turn of `angle` over `arc`.
struct Turn {
    at: f64,
    angle: f64,
    arc: f64,
}

/// A cable's path: heading integrated from a gentle wander, its turn events and, unless it
/// came in from the border, a steer back from the photo's edges.
fn free_path(rng: &mut Rng, cfg: &FreeSceneConfig, d: f64, length: f64, from_border: bool) -> Vec<Point> {
    let (w, h) = (cfg.width as f64, cfg.height as f64);
    let margin = 4.0 * d;
    let (mut p, mut heading) = if from_border {
        // Enter through one of the four sides, heading inwards within ±50°.
        let side = rng.next_u64() % 4;
        let t = rng.range(0.15, 0.85);
        let spread = rng.range(-0.9, 0.9);
        match side {
            0 => (Point::new(0.0, t * (h - 1.0)), spread),
            1 => (Point::new(w - 1.0, t * (h - 1.0)), std::f64::consts::PI + spread),
            2 => (Point::new(t * (w - 1.0), 0.0), std::f64::consts::FRAC_PI_2 + spread),
            _ => (Point::new(t * (w - 1.0), h - 1.0), -std::f64::consts::FRAC_PI_2 + spread),
        }
    } else {
        (
            Point::new(rng.range(margin, w - margin), rng.range(margin, h - margin)),
            rng.range(0.0, std::f64::consts::TAU),
        )
    };
    // Gentle bends: curvature as a few sinusoids of the arc length, radius rarely under 8 D.
    let terms: Vec<(f64, f64, f64)> = (0..3)
        .map(|k| {
            let wavelength = rng.range(15.0, 60.0) * d / (k as f64 + 1.0);
            (
                rng.range(-1.0, 1.0) / (8.0 * d) / (k as f64 + 1.0),
                std::f64::consts::TAU / wavelength,
                rng.range(0.0, 6.3),
            )
        })
        .collect();
    let mut turns = Vec::new();
    let draws = |rng: &mut Rng, mean: f64| -> usize {
        // Poisson by inversion: a few events at most.
        let (mut k, mut p, l) = (0, rng.uniform(), (-mean).exp());
        while p > l && k < 4 {
            p *= rng.uniform();
            k += 1;
        }
        k
    };
    for (count, full) in [(draws(rng, cfg.loops), true), (draws(rng, cfg.u_turns), false)] {
        for _ in 0..count {
            let radius = rng.range(MIN_TURN_RADIUS_D, 2.5 * MIN_TURN_RADIUS_D) * d;
            // A loop crosses itself at 17–70° (an α, `loop_turn`); a U-turn turns half a
            // turn, give or take.
            let angle = if full { loop_turn(rng) } else { std::f64::consts::PI * rng.range(0.9, 1.1) };
            let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            turns.push(Turn { at: rng.range(0.15, 0.85) * length, angle: sign * angle, arc: angle * radius });
        }
    }
    // One turn at a time: two overlapping would bend the cable tighter than it bends.
    turns.sort_by(|a, b| a.at.total_cmp(&b.at));
    let mut free_from = 0.0f64;
    for t in &mut turns {
        t.at = t.at.max(free_from);
        free_from = t.at + t.arc + 2.0 * d;
    }
    let steer = 1.0 / (MIN_TURN_RADIUS_D * 1.5 * d);
    let mut pts = vec![p];
    let mut s = 0.0;
    while s < length {
        let mut kappa: f64 = terms.iter().map(|(a, om, ph)| a * (om * s + ph).sin()).sum();
        for t in &turns {
            if (t.at..t.at + t.arc).contains(&s) {
                kappa += t.angle / t.arc;
            }
        }
        if !from_border {
            // Near an edge and heading out: turn towards the middle of the photo.
            let edge = p.x.min(w - 1.0 - p.x).min(p.y).min(h - 1.0 - p.y);
            if edge < margin * 2.0 {
                let to_mid = (h / 2.0 - p.y).atan2(w / 2.0 - p.x);
                let off = crate::geometry::signed_angle_diff(to_mid, heading);
                if off.abs() > 0.3 {
                    kappa += steer * off.signum() * (1.0 - edge / (margin * 2.0)).clamp(0.0, 1.0) * 2.0;
                }
            }
        }
        heading += kappa * STEP_PX;
        p = Point::new(p.x + STEP_PX * heading.cos(), p.y + STEP_PX * heading.sin());
        pts.push(p);
        s += STEP_PX;
    }
    pts
}

/// Whether `p` lies in the photo.
fn inside(p: Point, w: usize, h: usize) -> bool {
    p.x >= 0.0 && p.y >= 0.0 && p.x <= (w - 1) as f64 && p.y <= (h - 1) as f64
}

/// Proper crossings between two polylines (segments that intersect), counted once each;
/// for one polyline with itself (`same`), segments closer than `skip` along it are neighbours.
fn crossings(a: &[Point], b: &[Point], same: bool, skip: usize) -> usize {
    let cross = |p: Point, q: Point, r: Point| (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    let mut n = 0;
    for i in 0..a.len().saturating_sub(1) {
        let (p1, p2) = (a[i], a[i + 1]);
        let from = if same { i + skip } else { 0 };
        for j in from..b.len().saturating_sub(1) {
            let (q1, q2) = (b[j], b[j + 1]);
            let (d1, d2) = (cross(q1, q2, p1), cross(q1, q2, p2));
            let (d3, d4) = (cross(p1, p2, q1), cross(p1, p2, q2));
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                n += 1;
            }
        }
    }
    n
}

/// Renders a free-cable scene. Errors name the offending setting.
pub fn render_free(cfg: &FreeSceneConfig) -> Result<Scene, String> {
    if !(1..=10).contains(&cfg.n_cables) {
        return Err(format!("n_cables must be 1–10, got {}", cfg.n_cables));
    }
    if cfg.width < 64 || cfg.height < 64 || u64::from(cfg.width) * u64::from(cfg.height) > 40_000_000 {
        return Err("width and height must be at least 64 and at most 40 megapixels in all".into());
    }
    if !(4.0..=20.0).contains(&cfg.diameter_px) {
        return Err(format!("diameter_px must be 4–20, got {}", cfg.diameter_px));
    }
    if !(0.0..=0.5).contains(&cfg.diameter_spread) {
        return Err(format!("diameter_spread must be 0–0.5, got {}", cfg.diameter_spread));
    }
    if !(cfg.length_share.0 > 0.0 && cfg.length_share.0 <= cfg.length_share.1 && cfg.length_share.1 <= 10.0) {
        return Err("length_share must be 0 < low ≤ high ≤ 10".into());
    }
    if cfg.mm_per_px.is_nan() || cfg.mm_per_px <= 0.0 {
        return Err("mm_per_px must be positive".into());
    }
    if !(0.0..=1000.0).contains(&cfg.motion_px) {
        return Err(format!("motion_px must be 0–1000 px, got {}", cfg.motion_px));
    }
    if !(0.0..=90.0).contains(&cfg.motion_deg.abs()) {
        return Err(format!("motion_deg must be −90–90°, got {}", cfg.motion_deg));
    }
    if !cfg.motion_phase.is_finite() {
        return Err(format!("motion_phase must be a number, got {}", cfg.motion_phase));
    }
    if let Some(hand) = &cfg.hand {
        hand.check()?;
    }
    let moving = cfg.motion_px > 0.0 || cfg.motion_deg != 0.0;
    let mut rng = Rng::new(cfg.seed ^ 0xF4EE_CAB1);
    let mut motion_rng = Rng::new(cfg.seed ^ 0x30D1_0CAB);
    let (w, h) = (cfg.width as usize, cfg.height as usize);
    let d = cfg.diameter_px;
    let order = shuffled_palette(&cfg.colors, &mut rng)?;
    let palette_size =
        if cfg.repeated_colors { cfg.n_cables.div_ceil(2).clamp(1, 4).min(order.len()) } else { order.len() };

    struct Free {
        pts: Vec<Point>,
        label: &'static str,
        color: [f64; 3],
        radius: f64,
        from_border: bool,
        z_phase: f64,
        z_freq: f64,
    }
    let mut cables = Vec::new();
    for i in 0..cfg.n_cables {
        let (label, color) = PALETTE[order[i % palette_size]];
        let radius = d / 2.0 * (1.0 + rng.range(0.0, cfg.diameter_spread));
        let from_border = rng.uniform() < cfg.from_border;
        let length = rng.range(cfg.length_share.0, cfg.length_share.1) * w.max(h) as f64;
        let pts = free_path(&mut rng, cfg, radius * 2.0, length, from_border);
        let motion = Motion::draw(&mut motion_rng);
        let pts = if moving { motion.apply(cfg, pts, from_border, radius * 2.0) } else { pts };
        cables.push(Free {
            pts,
            label,
            color,
            radius,
            from_border,
            z_phase: rng.range(0.0, 6.3),
            z_freq: std::f64::consts::TAU / (rng.range(60.0, 160.0) * d),
        });
    }
    // Ends hidden under another cable: the cable stops where it is under another one, past
    // 60 % of its run (its tip then lies under that cable). Its height is forced low there.
    let mut hidden_end = vec![false; cables.len()];
    for i in 0..cables.len() {
        if cables.len() < 2 || rng.uniform() >= cfg.hidden_ends {
            continue;
        }
        let others: Vec<Point> = cables
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .flat_map(|(_, c)| c.pts.iter().step_by(4).copied())
            .collect();
        let index = crate::geometry::SegmentIndex::new(&others);
        let n = cables[i].pts.len();
        if let Some(k) =
            (n * 6 / 10..n).find(|&k| inside(cables[i].pts[k], w, h) && index.within(cables[i].pts[k], 0.15 * d))
        {
            cables[i].pts.truncate(k + 1);
            hidden_end[i] = true;
        }
    }

    // Background, clutter, cables.
    let look = SceneConfig {
        background: cfg.background,
        background_rgb: cfg.background_rgb,
        px_per_mm: 1.0 / cfg.mm_per_px,
        ..SceneConfig::default()
    };
    let bg = paint_background(&mut rng, &look, w, h);
    let mut layers = Layers::new(bg.clone(), w, h, 1.0 / cfg.mm_per_px, cfg.shadow_offset_r);
    for _ in 0..cfg.clutter {
        let c = cables[(rng.next_u64() % cables.len() as u64) as usize].color;
        let pts = clutter_stroke(&mut rng, w, h, |r| r.range(3.0, 12.0) * d);
        layers.stamp(&pts, c.map(|v| v * 0.95), &|_| -10.0, 0.0, d / 2.0 * rng.range(0.6, 1.0), true);
    }
    let mut rank: Vec<f64> = (0..cables.len()).map(|i| i as f64).collect();
    for i in (1..rank.len()).rev() {
        rank.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    for (i, c) in cables.iter().enumerate() {
        let (ph, fr, r) = (c.z_phase, c.z_freq, rank[i]);
        let total = (c.pts.len() - 1) as f64 * STEP_PX;
        let hidden = hidden_end[i];
        // Height along the run: its rank in the pile, swinging so that crossings (its own
        // included) change order now and then; a hidden end dives under everything.
        let z = move |s: f64| {
            let base = r + 1.5 * (s * fr + ph).sin();
            if hidden && s > total - 3.0 * d {
                -100.0
            } else {
                base
            }
        };
        layers.stamp(&c.pts, c.color, &z, ph, c.radius, true);
    }

    let gdir = rng.range(0.0, 6.3);
    let mut img: Vec<[f64; 3]> = (0..w * h)
        .map(|i| {
            let seen = layers.composite(i, &bg, cfg.shadow_strength);
            let (x, y) = ((i % w) as f64 / w as f64 - 0.5, (i / w) as f64 / h as f64 - 0.5);
            let light = 1.0 - cfg.lighting_gradient * (0.5 + x * gdir.cos() + y * gdir.sin());
            seen.map(|v| v * light)
        })
        .collect();
    if let Some(hand) = &cfg.hand {
        paint_hand(&mut img, w, h, hand);
    }
    let rgb = expose(img, w, h, cfg.blur_sigma, (cfg.motion_blur_px, cfg.motion_blur_deg), cfg.noise_sigma, &mut rng);

    // Truth: from the start to the end, or to where the cable first leaves the photo. A
    // moved cable may start outside the photo (it came in from the border, or its end was
    // moved out): its truth starts where it comes in.
    let entries: Vec<usize> = cables
        .iter()
        .map(|c| {
            if moving {
                c.pts.iter().position(|&p| inside(p, w, h)).unwrap_or(c.pts.len())
            } else {
                usize::from(c.from_border)
            }
        })
        .collect();
    let truths: Vec<Vec<Point>> = cables
        .iter()
        .zip(&entries)
        .map(|(c, &entry)| c.pts.iter().skip(entry).copied().take_while(|&p| inside(p, w, h)).collect())
        .collect();
    // Reference colours: the median of what clicks on the visible cable would sample.
    let mut samples: std::collections::HashMap<&str, Vec<[u8; 3]>> = std::collections::HashMap::new();
    for (i, c) in cables.iter().enumerate() {
        for q in truths[i].iter().step_by((2.0 * d / STEP_PX) as usize).take(300) {
            let (x, y) = (q.x.round() as usize, q.y.round() as usize);
            let k = y * w + x;
            // Only where this cable is the top layer at its own axis, and no hand is over it.
            if !cfg.hand.is_some_and(|hand| hand.covers(*q))
                && layers.top[k].is_some_and(|(col, _, _)| col.iter().zip(&c.color).all(|(a, b)| (a - b).abs() < 90.0))
            {
                samples.entry(c.label).or_default().push([rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]]);
            }
        }
    }
    let reference = |label: &str| median_color(samples.get(label).map(Vec::as_slice).unwrap_or(&[]));
    let coarse: Vec<Vec<Point>> = truths.iter().map(|t| t.iter().step_by(8).copied().collect()).collect();
    let mut spec_cables = Vec::new();
    let mut truth_cables = Vec::new();
    for (i, c) in cables.iter().enumerate() {
        let id = format!("c{}", i + 1);
        let t = &truths[i];
        if t.len() < 2 {
            return Err(format!("cable {id} has no run inside the photo (seed {})", cfg.seed));
        }
        let dir = (t[(2.0 * d / STEP_PX) as usize % t.len()].y - t[0].y)
            .atan2(t[(2.0 * d / STEP_PX) as usize % t.len()].x - t[0].x);
        let mut spec =
            json!({ "id": id, "label": c.label, "color_rgb": reference(c.label), "start_px": [t[0].x, t[0].y] });
        if rng.uniform() < cfg.start_dir_share {
            spec["start_dir"] = json!([dir.cos(), dir.sin()]);
        }
        if c.from_border || (moving && entries[i] > 0) {
            spec["start_on_border"] = json!(true);
        }
        if cfg.diameter_spread > 0.0 {
            spec["diameter_px"] = json!(c.radius * 2.0);
        }
        spec_cables.push(spec);
        let others: usize =
            (0..cables.len()).filter(|&j| j != i).map(|j| crossings(&coarse[i], &coarse[j], false, 0)).sum();
        let own = crossings(&coarse[i], &coarse[i], true, 3);
        let step = (d / 2.0 / STEP_PX).max(1.0) as usize;
        let mut poly: Vec<[f64; 2]> = t.iter().step_by(step).map(|p| [p.x, p.y]).collect();
        let last = t[t.len() - 1];
        if poly.last() != Some(&[last.x, last.y]) {
            poly.push([last.x, last.y]);
        }
        truth_cables.push(json!({
            "id": id,
            "label": c.label,
            "polyline": poly,
            "length_px": (t.len() - 1) as f64 * STEP_PX,
            "D_px": c.radius * 2.0,
            "crossings": others,
            "self_crossings": own,
            "end_hidden": hidden_end[i],
            "leaves_photo": truths[i].len() + entries[i] < c.pts.len(),
        }));
    }
    let image = format!("free-{}.png", cfg.seed);
    let harness = json!({
        "version": 1,
        "image": image,
        "cable_diameter_px": d,
        "mm_per_px": cfg.mm_per_px,
        "cables": spec_cables,
    });
    let truth = json!({
        "version": 1,
        "image": image,
        "image_size": [w, h],
        "mm_per_px": cfg.mm_per_px,
        "D_px": d,
        "annotation": "synthetic free cables: exact centrelines from the generator",
        "scene": cfg,
        "cables": truth_cables,
    });
    Ok(Scene { width: cfg.width, height: cfg.height, rgb, description: json!({ "harness": harness, "truth": truth }) })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Straight in, a loop of `loop_turn` at constant curvature, straight out.
    fn looped(turn: f64) -> Vec<Point> {
        let (r, mut p, mut h) = (20.0, Point::new(0.0, 100.0), 0.0f64);
        let mut pts = vec![p];
        let steps = [(100.0, 0.0), (turn.abs() * r, turn.signum() / r), (100.0, 0.0)];
        for (arc, kappa) in steps {
            let n = (arc / STEP_PX) as usize;
            for _ in 0..n {
                h += kappa * STEP_PX;
                p = Point::new(p.x + STEP_PX * h.cos(), p.y + STEP_PX * h.sin());
                pts.push(p);
            }
        }
        pts
    }

    #[test]
    fn a_loop_crosses_the_cable_once_where_a_turn_past_a_full_one_would_lie_on_it() {
        let mut rng = Rng::new(5);
        for _ in 0..20 {
            let turn = loop_turn(&mut rng);
            assert_eq!(crossings(&looped(turn), &looped(turn), true, 8), 1, "turn {turn}");
        }
        // The old rule, a full turn and 0.3 rad more: the cable runs over itself.
        assert!(crossings(&looped(std::f64::consts::TAU + 0.3), &looped(std::f64::consts::TAU + 0.3), true, 8) > 1);
    }
}
