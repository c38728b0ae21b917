//! Synthetic harness photos with exact ground truth (no counterpart in the paper,
//! which judged results by eye). Cables are shaded cylinders leaving a light plastic
//! connector, with colour drift, smooth random bends, a real over/under order at
//! crossings, soft shadows, and optional clutter, occluders, lighting, blur, noise.

use crate::geometry::Point;
use serde_json::json;

mod config;
mod free;
mod hazards;
mod layers;
mod paint;
pub use config::*;
pub use free::*;
use hazards::*;
use layers::*;
pub use paint::Rng;
use paint::*;

#[derive(Debug)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    /// `{ "harness": spec, "truth": truth }` per the contract.
    pub description: serde_json::Value,
}

/// Renders a scene. Errors name the offending setting.
pub fn render(cfg: &SceneConfig) -> Result<Scene, String> {
    if !(2..=24).contains(&cfg.n_cables) {
        return Err(format!("n_cables must be 2–24, got {}", cfg.n_cables));
    }
    if cfg.width < 64 || cfg.height < 64 || u64::from(cfg.width) * u64::from(cfg.height) > 40_000_000 {
        return Err("width and height must be at least 64 and at most 40 megapixels in all".into());
    }
    if !(cfg.px_per_mm > 0.5 && cfg.cable_diameter_mm > 0.1) {
        return Err("px_per_mm and cable_diameter_mm must be positive".into());
    }
    if !(0.0..=0.5).contains(&cfg.diameter_spread) {
        return Err(format!("diameter_spread must be 0–0.5, got {}", cfg.diameter_spread));
    }
    if let Some(hand) = &cfg.hand {
        hand.check()?;
    }
    if cfg.connector_shift_mm.iter().any(|v| !v.is_finite() || v.abs() > 200.0) {
        return Err(format!("connector_shift_mm must be two finite mm within ±200, got {:?}", cfg.connector_shift_mm));
    }
    if !(cfg.connector_turn_deg.is_finite() && cfg.connector_turn_deg.abs() <= 90.0) {
        return Err(format!("connector_turn_deg must be within ±90, got {}", cfg.connector_turn_deg));
    }
    if !(0.0..=1.0).contains(&cfg.free_tails) {
        return Err(format!("free_tails must be 0–1, got {}", cfg.free_tails));
    }
    let mut rng = Rng::new(cfg.seed);
    let (w, h) = (cfg.width as usize, cfg.height as usize);
    let ppm = cfg.px_per_mm;
    let d_mm = cfg.cable_diameter_mm;
    let pitch_mm = d_mm + cfg.gap_mm;
    let width_mm = pitch_mm * (cfg.n_cables + 1) as f64;
    let n_dir = {
        let a = cfg.exit_angle_deg.to_radians();
        (a.cos(), a.sin())
    };
    let v_dir = (-n_dir.1, n_dir.0);
    // Connector midpoint: as far back from the image centre (against the exit direction)
    // as keeps the whole connector block inside the photo, so the cables cross the photo.
    let depth_mm = 6.0;
    let connector_inside = |t: f64| {
        let m = Point::new(w as f64 / 2.0 - n_dir.0 * t, h as f64 / 2.0 - n_dir.1 * t);
        [
            (-depth_mm - 1.0, -width_mm / 2.0 - 2.0),
            (-depth_mm - 1.0, width_mm / 2.0 + 2.0),
            (2.0, -width_mm / 2.0 - 2.0),
            (2.0, width_mm / 2.0 + 2.0),
        ]
        .iter()
        .all(|&(u, v)| {
            let x = m.x + (u * n_dir.0 + v * v_dir.0) * ppm;
            let y = m.y + (u * n_dir.1 + v * v_dir.1) * ppm;
            x >= 0.0 && y >= 0.0 && x <= (w - 1) as f64 && y <= (h - 1) as f64
        })
    };
    let (mut lo, mut hi) = (0.0, (w + h) as f64);
    for _ in 0..40 {
        let t = (lo + hi) / 2.0;
        if connector_inside(t) {
            lo = t;
        } else {
            hi = t;
        }
    }
    let [su, sv] = cfg.connector_shift_mm;
    let mid = Point::new(
        w as f64 / 2.0 - n_dir.0 * lo + (su * n_dir.0 + sv * v_dir.0) * ppm,
        h as f64 / 2.0 - n_dir.1 * lo + (su * n_dir.1 + sv * v_dir.1) * ppm,
    );
    // Turned about its middle, once its place is decided.
    let (n_dir, v_dir) = if cfg.connector_turn_deg == 0.0 {
        (n_dir, v_dir)
    } else {
        let a = (cfg.exit_angle_deg + cfg.connector_turn_deg).to_radians();
        ((a.cos(), a.sin()), (-a.sin(), a.cos()))
    };
    let to_image = |u_mm: f64, v_mm: f64| {
        Point::new(mid.x + (u_mm * n_dir.0 + v_mm * v_dir.0) * ppm, mid.y + (u_mm * n_dir.1 + v_mm * v_dir.1) * ppm)
    };

    // Colours: a small palette when repeats are wanted, else as many distinct ones as possible.
    let order = shuffled_palette(&cfg.colors, &mut rng)?;
    let palette_size = if cfg.repeated_colors { (cfg.n_cables / 2).clamp(3, 6).min(order.len()) } else { order.len() };
    let max_len_mm = (w.max(h) as f64 / ppm * 1.6).min(cfg.length_mm);
    let step_mm = 0.1;
    let fan = rng.range(0.3, 1.6) * cfg.bend.min(1.5);
    let sway = {
        let (a, l, ph) = (rng.range(-8.0, 8.0) * cfg.bend, rng.range(80.0, 200.0), rng.range(0.0, 6.3));
        move |u: f64| a * (std::f64::consts::TAU * u / l + ph).sin() * smoothstep(0.0, 30.0, u)
    };
    let mut paths: Vec<CablePath> = Vec::new();
    let mut leader: Option<(Vec<Point>, usize)> = None;
    // Free tails come from a stream of their own, so that scenes without them stay as they were.
    let mut tails_rng = Rng::new(cfg.seed ^ 0x7A11_5EED);
    let mut tailed: Vec<bool> = Vec::new();
    let in_photo = |path: &[Point]| {
        path.iter()
            .map(|p| to_image(p.x, p.y))
            .take_while(|q| q.x >= 0.0 && q.y >= 0.0 && q.x <= (w - 1) as f64 && q.y <= (h - 1) as f64)
            .count()
    };
    for i in 0..cfg.n_cables {
        let v0 = width_mm / 2.0 - (i + 1) as f64 * pitch_mm; // contract: i/(n+1) from first_corner
        let mut pts = Vec::new();
        let follow = cfg.adjacent && i % 3 != 0 && leader.is_some();
        // Draws only when the option is on, so that scenes without it stay as they were.
        let same_as_before = follow && cfg.same_colour_followers > 0.0 && rng.uniform() < cfg.same_colour_followers;
        let (label, color) = match paths.last() {
            Some(before) if same_as_before => (before.label, before.color),
            _ => PALETTE[order[i % palette_size]],
        };
        if follow {
            // A bundle: follow the leader, sliding from the connector pitch to touching.
            let (lp, li) = leader.as_ref().expect("leader");
            let k = (i - li) as f64;
            // `touching_share`: where the follower parts from its leader, to a lane of its own,
            // as a share of the leader's run inside the photo.
            let part_mm = (cfg.touching_share > 0.0).then(|| cfg.touching_share * in_photo(lp) as f64 * step_mm);
            for (j, p) in lp.iter().enumerate() {
                let s = j as f64 * step_mm;
                let t = smoothstep(0.0, 25.0, s);
                let parted = part_mm.map_or(0.0, |m| smoothstep(m, m + 40.0, s));
                let off = k * (pitch_mm * (1.0 - t) + d_mm * 1.02 * t) + k * parted * 3.0 * pitch_mm;
                // Offset along the leader's normal.
                let q = lp[(j + 1).min(lp.len() - 1)];
                let pp = lp[j.saturating_sub(1)];
                let (tx, ty) = (q.x - pp.x, q.y - pp.y);
                let n = (tx * tx + ty * ty).sqrt().max(1e-9);
                pts.push(Point::new(p.x + ty / n * off, p.y - tx / n * off));
            }
        } else {
            // Lanes: the bundle fans out from the connector and sways as a whole; each
            // cable wanders about its lane, so neighbours cross now and then, as in a
            // real harness (cables lying on top of each other for long are rare).
            let wander = wander_fn(&mut rng, 1.0);
            let n = (max_len_mm / step_mm) as usize;
            let mut prev: Option<Point> = None;
            for j in 0..=n {
                let u = j as f64 * step_mm;
                let lane = v0 * (1.0 + fan * u / 100.0) + sway(u);
                let own = wander(u) * 3.0 * pitch_mm * cfg.bend * smoothstep(0.0, 12.0, u);
                let q = Point::new(u, lane + own);
                // Keep the slope bounded so y(x) stays a function of x.
                let q = match prev {
                    Some(pp) if (q.y - pp.y).abs() > 1.5 * step_mm => {
                        Point::new(u, pp.y + 1.5 * step_mm * (q.y - pp.y).signum())
                    }
                    _ => q,
                };
                pts.push(q);
                prev = Some(q);
            }
            if cfg.adjacent && i % 3 == 0 {
                leader = Some((pts.clone(), i));
            } else if cfg.free_tails > 0.0 && tails_rng.uniform() < cfg.free_tails {
                let from = (in_photo(&pts) as f64 * tails_rng.range(0.25, 0.75)) as usize;
                free_tail(&mut tails_rng, &mut pts, from.max(2), d_mm, step_mm);
                tailed.push(true);
            }
        }
        tailed.resize(i + 1, false);
        paths.push(CablePath {
            points: pts,
            color,
            label,
            z_phase: rng.range(0.0, 6.3),
            // One slow swing over the photo: the layer order changes only between far-apart crossings.
            z_freq: std::f64::consts::TAU / rng.range(300.0, 600.0),
        });
    }

    // Background and layers.
    let bg = paint_background(&mut rng, cfg, w, h);
    let r_px = d_mm * ppm / 2.0;
    let mut layers = Layers::new(bg.clone(), w, h, ppm, cfg.shadow_offset_r);
    // Clutter: strokes of the harness's own colours lying on the background, under the cables.
    for _ in 0..cfg.clutter {
        let c = paths[(rng.next_u64() % paths.len() as u64) as usize].color;
        let pts = clutter_stroke(&mut rng, w, h, |r| r.range(10.0, 40.0) * ppm);
        layers.stamp(&pts, c.map(|v| v * 0.95), &|_| -10.0, 0.0, r_px, true);
    }
    let mut truth_cables = Vec::new();
    let mut spec_cables = Vec::new();
    let img_paths: Vec<Vec<Point>> =
        paths.iter().map(|p| p.points.iter().map(|q| to_image(q.x, q.y)).collect()).collect();
    // A layer order for the bundle, shuffled.
    let mut rank: Vec<f64> = (0..paths.len()).map(|i| i as f64).collect();
    for i in (1..rank.len()).rev() {
        rank.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let rank = &rank;
    // Mixed diameters: each cable up to `diameter_spread` thicker than D (the spec's, the
    // smallest), from a stream of its own so that scenes without it stay as they were.
    let mut spread = Rng::new(cfg.seed ^ 0x0D1A_3E7E);
    let radius: Vec<f64> = (0..paths.len())
        .map(|_| if cfg.diameter_spread > 0.0 { r_px * (1.0 + spread.range(0.0, cfg.diameter_spread)) } else { r_px })
        .collect();
    for (i, p) in paths.iter().enumerate() {
        let (ph, fr) = (p.z_phase, p.z_freq);
        layers.stamp(
            &img_paths[i],
            p.color,
            &move |s: f64| rank[i] + 1.5 * (s * fr / ppm + ph).sin(),
            ph,
            radius[i],
            true,
        );
    }
    // Connector: a light plastic block behind the edge, with a dark slot per cable.
    let mut connector = vec![None; w * h];
    for y in 0..h {
        for x in 0..w {
            let (dx, dy) = (x as f64 - mid.x, y as f64 - mid.y);
            let u = (dx * n_dir.0 + dy * n_dir.1) / ppm;
            let v = (dx * v_dir.0 + dy * v_dir.1) / ppm;
            if (-depth_mm..0.0).contains(&u) && v.abs() <= width_mm / 2.0 + 0.8 {
                let slot = ((v - width_mm / 2.0) / pitch_mm).rem_euclid(1.0);
                let near_slot = (slot.min(1.0 - slot) * pitch_mm) < d_mm * 0.6 && u > -1.2;
                let shade = 0.92 + 0.08 * (u / depth_mm + 1.0);
                connector[y * w + x] =
                    Some(if near_slot { [150.0, 140.0, 128.0] } else { [232.0 * shade, 226.0 * shade, 212.0 * shade] });
            }
        }
    }
    // Occluders over the first millimetres of a run of cables (`hazards::cover_starts`).
    let mut occluder: Vec<Option<Cover>> = vec![None; w * h];
    if cfg.occluded_starts {
        let first = (rng.next_u64() % (cfg.n_cables as u64 / 2).max(1)) as usize;
        let count = (cfg.n_cables / 2).max(2);
        let v_hi = width_mm / 2.0 - (first as f64 + 0.5) * pitch_mm;
        let v_lo = v_hi - count as f64 * pitch_mm;
        let u_hi = rng.range(2.5, 4.0);
        let frame = ConnectorFrame { mid, n_dir, v_dir, ppm };
        cover_starts(cfg, &frame, (v_lo, v_hi), u_hi, w, h, &mut occluder);
    }

    // Compose, light, blur, add noise.
    let gdir = rng.range(0.0, 6.3);
    let mut img: Vec<[f64; 3]> = (0..w * h)
        .map(|i| {
            let base = if let Some(c) = connector[i] {
                c
            } else if let Some(Cover::Opaque(c)) = occluder[i] {
                c
            } else {
                let seen = layers.composite(i, &bg, cfg.shadow_strength);
                match occluder[i] {
                    Some(Cover::Tint(a, c)) => std::array::from_fn(|k| seen[k] * (1.0 - a) + c[k] * a),
                    _ => seen,
                }
            };
            let (x, y) = ((i % w) as f64 / w as f64 - 0.5, (i / w) as f64 / h as f64 - 0.5);
            let light = 1.0 - cfg.lighting_gradient * (0.5 + x * gdir.cos() + y * gdir.sin());
            base.map(|v| v * light)
        })
        .collect();
    if let Some(hand) = &cfg.hand {
        paint_hand(&mut img, w, h, hand);
    }
    let rgb = expose(img, w, h, cfg.blur_sigma, (cfg.motion_blur_px, cfg.motion_blur_deg), cfg.noise_sigma, &mut rng);

    // Reference colours: the median of what an operator's clicks would sample on the
    // cables of each colour, one value per colour as in a harness colour table.
    let mut samples: std::collections::HashMap<&str, Vec<[u8; 3]>> = std::collections::HashMap::new();
    for (i, p) in paths.iter().enumerate() {
        for q in img_paths[i].iter().skip((6.0 / step_mm) as usize).step_by(5).take(200) {
            let (x, y) = (q.x.round() as i64, q.y.round() as i64);
            if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                let k = y as usize * w + x as usize;
                if occluder[k].is_none() && connector[k].is_none() && !cfg.hand.is_some_and(|hand| hand.covers(*q)) {
                    samples.entry(p.label).or_default().push([rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]]);
                }
            }
        }
    }
    let reference = |label: &str| median_color(samples.get(label).map(Vec::as_slice).unwrap_or(&[]));
    for (i, p) in paths.iter().enumerate() {
        let pts = &img_paths[i];
        let color = reference(p.label);
        let id = format!("c{}", i + 1);
        spec_cables.push(json!({ "id": id, "label": p.label, "color_rgb": color, "length_mm": cfg.length_mm }));
        // Truth: from the start until the cable leaves the photo or reaches length_mm.
        let mut poly = Vec::new();
        let mut len_px = 0.0;
        for (j, q) in pts.iter().enumerate().step_by(2) {
            if q.x < 0.0 || q.y < 0.0 || q.x > (w - 1) as f64 || q.y > (h - 1) as f64 {
                break;
            }
            if j > 0 {
                len_px += q.dist(pts[j - 2]);
            }
            if len_px > cfg.length_mm * ppm {
                break;
            }
            poly.push([q.x, q.y]);
        }
        let mut truth = json!({ "id": id, "label": p.label, "polyline": poly, "length_px": len_px });
        if cfg.free_tails > 0.0 {
            truth["free_tail"] = json!(tailed[i]);
        }
        truth_cables.push(truth);
    }
    let mut first = to_image(0.0, width_mm / 2.0);
    let mut second = to_image(0.0, -width_mm / 2.0);
    let mut harness = json!({
        "version": 1,
        "image": format!("synthetic-{}.png", cfg.seed),
        "cable_diameter_mm": d_mm,
    });
    if cfg.from_second_corner {
        std::mem::swap(&mut first, &mut second);
        spec_cables.reverse();
        harness["exit_side"] = json!("left");
    }
    harness["connector"] =
        json!({ "first_corner": [first.x, first.y], "second_corner": [second.x, second.y], "width_mm": width_mm });
    harness["cables"] = json!(spec_cables);
    let truth = json!({
        "version": 1,
        "image": format!("synthetic-{}.png", cfg.seed),
        "image_size": [w, h],
        "mm_per_px": 1.0 / ppm,
        "D_px": d_mm * ppm,
        "annotation": "synthetic: exact centrelines from the generator",
        "scene": cfg,
        "cables": truth_cables,
    });
    Ok(Scene { width: cfg.width, height: cfg.height, rgb, description: json!({ "harness": harness, "truth": truth }) })
}

/// A free tail (issue 16, item 2): from point `from` on, the path (canonical frame, mm, one
/// point every `step_mm`) makes a loop (crossing itself at 17–70°, `loop_turn`) or a U-turn, of radius 3–7.5 D, then runs on with a gentle wander, as long as before.
fn free_tail(rng: &mut Rng, pts: &mut Vec<Point>, from: usize, d_mm: f64, step_mm: f64) {
    if from + 1 >= pts.len() {
        return;
    }
    let n = pts.len() - from;
    let (a, b) = (pts[from - 1], pts[from]);
    let mut heading = (b.y - a.y).atan2(b.x - a.x);
    let full = rng.uniform() < 0.5;
    let angle = if full { loop_turn(rng) } else { std::f64::consts::PI * rng.range(0.9, 1.1) };
    let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
    let arc = angle * rng.range(3.0, 7.5) * d_mm;
    let lead = rng.range(0.0, 5.0) * d_mm;
    let (wa, wl, wp) = (rng.range(-1.0, 1.0) / (20.0 * d_mm), rng.range(30.0, 80.0) * d_mm, rng.range(0.0, 6.3));
    pts.truncate(from + 1);
    let mut p = b;
    for k in 1..n {
        let s = k as f64 * step_mm;
        let mut kappa = wa * (std::f64::consts::TAU * s / wl + wp).sin();
        if (lead..lead + arc).contains(&s) {
            kappa += sign * angle / arc;
        }
        heading += kappa * step_mm;
        p = Point::new(p.x + step_mm * heading.cos(), p.y + step_mm * heading.sin());
        pts.push(p);
    }
}

#[cfg(test)]
mod tests;
