//! The core's entry points as pure functions on plain data: the JSON and buffers the
//! driver sends, parsed and checked, one sentence per failure. `bindings.rs` turns the
//! sentences into JS errors; the fuzz target (`tests/fuzz.rs`) calls these directly.

use crate::options::{PipelineOptions, Refinement};
use crate::pipeline::{CableRequest, EngineSettings};
use crate::segmentation::Frame;

/// The per-image frame from its buffers; `valid` is empty when every pixel is from the photo.
pub fn frame_from_parts(
    width: u32,
    height: u32,
    rgb: Vec<u8>,
    edge_dist: Vec<f32>,
    valid: Vec<u8>,
    x_min: u32,
) -> Result<Frame, String> {
    let (w, h) = (width as usize, height as usize);
    if w < 2 || h < 2 {
        return Err(format!("the working image is {w}×{h} px, too small to analyse"));
    }
    let n = w.checked_mul(h).ok_or("the working image size overflows")?;
    if rgb.len() != n.saturating_mul(3) || edge_dist.len() != n || !(valid.is_empty() || valid.len() == n) {
        return Err("engine input buffers do not match the image size".into());
    }
    let valid = (!valid.is_empty()).then(|| valid.iter().map(|&v| v != 0).collect());
    Ok(Frame { width: w, height: h, rgb, edge_dist, valid, x_min: (x_min as usize).min(w - 1) })
}

/// Engine settings from JSON, with every number the estimation divides by or loops over checked.
pub fn parse_settings(json: &str) -> Result<EngineSettings, String> {
    let s: EngineSettings = serde_json::from_str(json).map_err(|e| format!("engine settings: {e}"))?;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(positive(s.px_per_d) && s.px_per_d <= 64.0 && positive(s.px_per_mm)) {
        return Err("engine settings: px_per_d must be in (0, 64] and px_per_mm positive".into());
    }
    if let Some(p) = &s.initial {
        let all = [p.thr1, p.thr2, p.thr3, p.ws_depth, p.ws_half_height];
        if all.iter().any(|&v| !positive(v) || v > 1e4) || p.mpc_max > 100_000 || p.mp_max > 100_000 {
            return Err("engine settings: initial parameters must be positive and finite".into());
        }
    }
    Ok(s)
}

/// One cable's request from JSON: its start and every curve to avoid finite.
pub fn parse_cable_request(json: &str) -> Result<CableRequest, String> {
    let c: CableRequest = serde_json::from_str(json).map_err(|e| format!("cable request: {e}"))?;
    if !(c.start[0].is_finite() && c.start[1].is_finite()) {
        return Err(format!("cable {}: start point is not finite", c.id));
    }
    if c.length_px.is_some_and(|l| !(l.is_finite() && l > 0.0)) {
        return Err(format!("cable {}: length must be positive and finite", c.id));
    }
    if c.avoid.iter().flatten().flatten().any(|v| !v.is_finite()) {
        return Err(format!("cable {}: curves to avoid must be finite", c.id));
    }
    if c.via.iter().flatten().any(|v| !v.is_finite()) {
        return Err(format!("cable {}: via points must be finite", c.id));
    }
    // The harness model follows a cable away from the connector (+x): each via point must lie
    // beyond the one before it.
    let mut x = c.start[0];
    for (k, v) in c.via.iter().enumerate() {
        if v[0] <= x {
            return Err(format!(
                "cable {}: via point {k} is not farther from the connector than the point before it",
                c.id
            ));
        }
        x = v[0];
    }
    Ok(c)
}

/// A request's start must lie on the frame: the driver plans the working frame to hold
/// every start (`preprocess.ts`, `planFrame`), so one off it is a caller's error, and
/// propagating from it would run the arithmetic far outside the image (the fuzz target
/// found a start at x = 1e308 giving a curve of infinities).
pub fn check_request_on_frame(c: &CableRequest, frame: &Frame) -> Result<(), String> {
    let [x, y] = c.start;
    let (w, h) = (frame.width as f64, frame.height as f64);
    if !(x >= -1.0 && y >= -1.0 && x <= w && y <= h) {
        return Err(format!("cable {}: start ({x}, {y}) is off the {w}×{h} working frame", c.id));
    }
    if let Some(v) = c.via.iter().find(|v| !(v[0] >= -1.0 && v[1] >= -1.0 && v[0] <= w && v[1] <= h)) {
        return Err(format!("cable {}: via point ({}, {}) is off the {w}×{h} working frame", c.id, v[0], v[1]));
    }
    Ok(())
}

/// A free cable's request (issue 16), checked as [`parse_cable_request`] and on `frame`: a
/// finite start on the frame, a start direction of unit length, a positive length.
pub fn parse_free_cable_request(json: &str, frame: &Frame) -> Result<crate::pipeline::FreeCableRequest, String> {
    let c: crate::pipeline::FreeCableRequest =
        serde_json::from_str(json).map_err(|e| format!("free cable request: {e}"))?;
    let [x, y] = c.start;
    let (w, h) = (frame.width as f64, frame.height as f64);
    if !(x.is_finite() && y.is_finite() && x >= -1.0 && y >= -1.0 && x <= w && y <= h) {
        return Err(format!("cable {}: start ({x}, {y}) is off the {w}×{h} working frame", c.id));
    }
    if let Some([dx, dy]) = c.start_dir {
        if !(dx.is_finite() && dy.is_finite() && (dx.hypot(dy) - 1.0).abs() < 1e-3) {
            return Err(format!("cable {}: start_dir must be a unit vector", c.id));
        }
    }
    if c.length_px.is_some_and(|l| !(l.is_finite() && l > 0.0)) {
        return Err(format!("cable {}: length must be positive and finite", c.id));
    }
    Ok(c)
}

/// Live mode's free cables to follow on a `width`×`height` photo (`start_tracking`): `{
/// "reach_d": R, "cables": [StartRequest] }`. Every coordinate finite and within a few photo
/// sizes of it, every diameter positive and at most the photo's larger side, the reach
/// between 0 and 10 diameters: the box the matching measures stays about the head's size.
pub fn parse_start_requests(
    json: &str,
    width: usize,
    height: usize,
) -> Result<(f64, Vec<crate::start_tracking::StartRequest>), String> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Request {
        reach_d: f64,
        cables: Vec<crate::start_tracking::StartRequest>,
    }
    let r: Request = serde_json::from_str(json).map_err(|e| format!("start tracking request: {e}"))?;
    if !(r.reach_d.is_finite() && (0.0..=10.0).contains(&r.reach_d)) {
        return Err(format!("start tracking request: reach_d must be between 0 and 10, got {}", r.reach_d));
    }
    let side = width.max(height) as f64;
    let bound = 4.0 * side;
    for c in &r.cables {
        if !(c.diameter_px.is_finite() && c.diameter_px > 0.0 && c.diameter_px <= side) {
            return Err(format!(
                "cable {}: diameter_px must be positive and at most {side}, got {}",
                c.id, c.diameter_px
            ));
        }
        let points = std::iter::once(&c.start).chain(c.head.iter()).chain(c.curve.iter().flatten());
        if let Some(p) = points.into_iter().find(|p| !p.iter().all(|v| v.is_finite() && v.abs() <= bound)) {
            return Err(format!(
                "cable {}: point ({:?}, {:?}) is not within {bound} px of the photo",
                c.id, p[0], p[1]
            ));
        }
    }
    Ok((r.reach_d, r.cables))
}

/// `options` with the changes named in `names` (a JSON list) switched off.
pub fn pipeline_without(options: &str, names: &str) -> Result<String, String> {
    let o: PipelineOptions = serde_json::from_str(options).map_err(|e| format!("pipeline options: {e}"))?;
    let names: Vec<String> = serde_json::from_str(names).map_err(|e| format!("without: {e}"))?;
    let changes = names
        .iter()
        .map(|n| {
            Refinement::from_name(n).ok_or_else(|| {
                let known: Vec<String> = Refinement::ALL.iter().map(|r| r.name()).collect();
                format!("without: \"{n}\" is not a refinement (known: {})", known.join(", "))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    serde_json::to_string(&o.without(&changes)).map_err(|e| e.to_string())
}

/// `options` as one switch per change (`options::refinement_flags`).
pub fn refinement_flags(options: &str) -> Result<String, String> {
    let o: PipelineOptions = serde_json::from_str(options).map_err(|e| format!("pipeline options: {e}"))?;
    serde_json::to_string(&crate::options::refinement_flags(&o)).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SETTINGS: &str = r#"{"px_per_d":4,"px_per_mm":3,"algorithm":"bwp","critique":true,"all_colors":[[1,2,3]]"#;

    #[test]
    fn settings_take_the_best_pipeline_unless_told_and_refuse_unknown_fields() {
        assert_eq!(parse_settings(&format!("{SETTINGS}}}")).unwrap().pipeline, PipelineOptions::best());
        let paper = serde_json::to_string(&PipelineOptions::paper()).unwrap();
        assert_eq!(
            parse_settings(&format!(r#"{SETTINGS},"pipeline":{paper}}}"#)).unwrap().pipeline,
            PipelineOptions::paper()
        );
        // The boolean switches of before are not silently ignored.
        let err = parse_settings(&format!(r#"{SETTINGS},"refinements":{{"local_fit":true}}}}"#)).unwrap_err();
        assert!(err.contains("refinements"), "{err}");
    }

    #[test]
    fn without_names_the_unknown_change() {
        let best = serde_json::to_string(&PipelineOptions::best()).unwrap();
        let out = pipeline_without(&best, r#"["deep_shadows"]"#).unwrap();
        let o: PipelineOptions = serde_json::from_str(&out).unwrap();
        assert_eq!(o.segmentation.shading, crate::options::Shading::Rays);
        let err = pipeline_without(&best, r#"["deep_shadow"]"#).unwrap_err();
        assert!(err.contains("\"deep_shadow\" is not a refinement") && err.contains("deep_shadows"), "{err}");
    }
}
