//! The core's entry points as pure functions on plain data: the JSON and buffers the
//! driver sends, parsed and checked, one sentence per failure. `bindings.rs` turns the
//! sentences into JS errors; the fuzz target (`tests/fuzz.rs`) calls these directly.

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
    if let Some((refinement, needs)) = s.refinements.unmet_requirement() {
        return Err(format!("engine settings: the refinement {refinement} needs {needs}"));
    }
    if s.all_starts.iter().flatten().any(|v| !v.is_finite()) {
        return Err("engine settings: every start must be finite".into());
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refinement_without_the_one_it_refines_is_refused() {
        let settings = |refinements: &str| {
            format!(
                r#"{{"px_per_d":4,"px_per_mm":3,"algorithm":"bwp","critique":true,"all_colors":[[1,2,3]],"refinements":{refinements}}}"#
            )
        };
        assert!(parse_settings(&settings(r#"{"local_fit":true,"local_fit_span":true}"#)).is_ok());
        for (on, needs) in crate::params::REQUIRES {
            let err = parse_settings(&settings(&format!(r#"{{"{on}":true}}"#))).map(|_| ()).unwrap_err();
            assert!(err.contains(on) && err.contains(needs), "{err}");
        }
    }
}
