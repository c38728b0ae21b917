//! The wasm-bindgen surface: plain arrays and JSON strings in, JSON strings out.
//! The TypeScript driver (web/src/engine/driver.ts) is its only caller.

use crate::pipeline::{estimate_cable_observed, harness_pass, Cache, EngineSettings, HarnessCable, EVIDENCE_NAMES};
use crate::profile::{self, Stage};
use crate::segmentation::Frame;
use wasm_bindgen::prelude::*;

#[wasm_bindgen]
extern "C" {
    /// A JS object with `iteration(problem, action)`, called after every critique iteration.
    pub type IterationSink;
    #[wasm_bindgen(method)]
    fn iteration(this: &IterationSink, problem: &str, action: &str);

    /// The host's clock (browser and Node alike), milliseconds.
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// Starts counting the time spent in each stage of the method (`profile`), from zero.
#[wasm_bindgen]
pub fn start_profile() {
    profile::start(performance_now);
}

/// What each stage took since `start_profile`, as JSON `{ "ms": { stage: ms }, "calls":
/// { stage: n } }`; counting stops.
#[wasm_bindgen]
pub fn take_profile() -> String {
    let took = profile::take();
    let by_stage = |v: fn(&profile::StageTime) -> serde_json::Value| {
        took.iter().map(|t| (t.stage.key().to_string(), v(t))).collect::<serde_json::Map<_, _>>()
    };
    serde_json::json!({ "ms": by_stage(|t| t.ms.into()), "calls": by_stage(|t| t.calls.into()) }).to_string()
}

fn err(msg: impl std::fmt::Display) -> JsError {
    JsError::new(&msg.to_string())
}

/// A decoded photo in the displayed frame.
#[wasm_bindgen]
pub struct DecodedPhoto {
    width: u32,
    height: u32,
    orientation: u8,
    rgb: Vec<u8>,
    irregularity: Option<String>,
}

#[wasm_bindgen]
impl DecodedPhoto {
    #[wasm_bindgen(getter)]
    pub fn width(&self) -> u32 {
        self.width
    }
    #[wasm_bindgen(getter)]
    pub fn height(&self) -> u32 {
        self.height
    }
    /// The EXIF orientation that was applied (1–8).
    #[wasm_bindgen(getter)]
    pub fn orientation(&self) -> u8 {
        self.orientation
    }
    /// Set when the file broke its format's rules in a way that was read past (decode.rs).
    #[wasm_bindgen(getter)]
    pub fn irregularity(&self) -> Option<String> {
        self.irregularity.clone()
    }
    /// Interleaved RGB bytes (moved out; call once).
    pub fn take_rgb(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.rgb)
    }
}

/// Decodes a JPEG, PNG or WebP file with its EXIF orientation applied.
#[wasm_bindgen]
pub fn decode_image(bytes: &[u8]) -> Result<DecodedPhoto, JsError> {
    let d = crate::decode::decode(bytes).map_err(err)?;
    Ok(DecodedPhoto {
        width: d.width,
        height: d.height,
        orientation: d.orientation,
        rgb: d.rgb,
        irregularity: d.irregularity,
    })
}

/// Pipeline options (JSON, `options::PipelineOptions`) with the named changes (a JSON list
/// of `options::Refinement` names) switched off: ablation, `--without a,b`.
#[wasm_bindgen]
pub fn pipeline_without(options_json: &str, names_json: &str) -> Result<String, JsError> {
    crate::requests::pipeline_without(options_json, names_json).map_err(err)
}

/// Pipeline options (JSON) as one switch per change: the result's `refinements` record.
#[wasm_bindgen]
pub fn refinement_flags(options_json: &str) -> Result<String, JsError> {
    crate::requests::refinement_flags(options_json).map_err(err)
}

/// RGB to opaque RGBA for display (one pass in the core, not per pixel in JS).
#[wasm_bindgen]
pub fn rgb_to_rgba(rgb: &[u8]) -> Vec<u8> {
    crate::decode::rgb_to_rgba(rgb)
}

/// `decode::row_brightness_moment` (the driver's `mirror_canonical`).
#[wasm_bindgen]
pub fn row_brightness_moment(rgb: &[u8], width: u32, height: u32) -> f64 {
    crate::decode::row_brightness_moment(rgb, width as usize, height as usize)
}

/// RGB turned clockwise by whole quarter turns (`decode::turn_quarters`).
#[wasm_bindgen]
pub fn turn_quarters(rgb: &[u8], width: u32, height: u32, turns: u8) -> Vec<u8> {
    crate::decode::turn_quarters(rgb, width as usize, height as usize, turns)
}

/// RGBA back to RGB (a worker adopting a photo another one decoded).
#[wasm_bindgen]
pub fn rgba_to_rgb(rgba: &[u8]) -> Vec<u8> {
    crate::decode::rgba_to_rgb(rgba)
}

/// Live mode's free cables followed to this frame (`start_tracking`): the request as
/// `requests::parse_start_requests` reads it, the `FollowedStart`s as JSON, in its order.
#[wasm_bindgen]
pub fn follow_starts(rgb: &[u8], width: u32, height: u32, request_json: &str) -> Result<String, JsError> {
    let (w, h) = (width as usize, height as usize);
    if rgb.len() != w * h * 3 {
        return Err(err(format!("frame: {} bytes is not RGB at {w}×{h}", rgb.len())));
    }
    let (reach_d, cables) = crate::requests::parse_start_requests(request_json, w, h).map_err(err)?;
    let frame = crate::start_tracking::Rgb { width: w, height: h, data: rgb };
    let followed: Vec<_> = cables.iter().map(|c| crate::start_tracking::follow_start(frame, c, reach_d)).collect();
    serde_json::to_string(&followed).map_err(err)
}

/// Encodes RGB as PNG.
#[wasm_bindgen]
pub fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, JsError> {
    crate::decode::encode_png(width, height, rgb).map_err(err)
}

/// Encodes RGB as JPEG (synthetic JPEG scenes, tests).
#[cfg(feature = "synthetic")]
#[wasm_bindgen]
pub fn encode_jpeg(width: u32, height: u32, rgb: &[u8], quality: u8) -> Result<Vec<u8>, JsError> {
    crate::decode::encode_jpeg(width, height, rgb, quality).map_err(err)
}

/// The per-image state: the working-frame photo and its edge distance map, kept
/// across cables so nothing per-image is redone per cable.
#[wasm_bindgen]
pub struct Engine {
    frame: Frame,
    settings: EngineSettings,
    cache: Cache,
    /// Every cable estimated so far, in order, for the harness-level pass.
    harness: Vec<HarnessCable>,
    /// Every free cable estimated so far, for `finish_free_cables`.
    free: Vec<crate::pipeline::CableEstimate>,
}

#[wasm_bindgen]
impl Engine {
    /// `valid` is empty when every pixel comes from the photo.
    #[wasm_bindgen(constructor)]
    pub fn new(
        width: u32,
        height: u32,
        rgb: Vec<u8>,
        edge_dist: Vec<f32>,
        valid: Vec<u8>,
        x_min: u32,
        settings_json: &str,
    ) -> Result<Engine, JsError> {
        let frame = crate::requests::frame_from_parts(width, height, rgb, edge_dist, valid, x_min).map_err(err)?;
        let settings = crate::requests::parse_settings(settings_json).map_err(err)?;
        Ok(Engine { frame, settings, cache: Cache::default(), harness: Vec::new(), free: Vec::new() })
    }

    /// Takes over `donor`'s memo of colour evidence, masks and BWP lines (`pipeline::Cache`)
    /// when both engines hold the same frame under settings that fill it alike: live mode's
    /// second pass over a frame, which differs from the first only in running the critique.
    /// True when taken; the donor keeps an empty memo. The results are those of a fresh one.
    pub fn adopt_cache(&mut self, donor: &mut Engine) -> bool {
        let _stage = profile::enter(Stage::Other);
        if !(self.frame == donor.frame && self.settings.fill_caches_alike(&donor.settings)) {
            return false;
        }
        self.cache = std::mem::take(&mut donor.cache);
        true
    }

    /// Estimates one cable; returns the `CableEstimate` as JSON. `progress`, when given, is
    /// told about each critique iteration as it ends.
    pub fn estimate_cable(&mut self, cable_json: &str, progress: Option<IterationSink>) -> Result<String, JsError> {
        let _stage = profile::enter(Stage::Other);
        let cable = crate::requests::parse_cable_request(cable_json).map_err(err)?;
        crate::requests::check_request_on_frame(&cable, &self.frame).map_err(err)?;
        let mut report = |r: &crate::pipeline::IterationRecord| {
            if let Some(sink) = &progress {
                // The names the result JSON uses ("P1", "A1.1").
                let name =
                    |v: serde_json::Result<String>| v.map(|s| s.trim_matches('"').to_string()).unwrap_or_default();
                let problem = r.problem.map(|p| name(serde_json::to_string(&p))).unwrap_or_default();
                let action = r.action.map(|a| name(serde_json::to_string(&a))).unwrap_or_default();
                sink.iteration(&problem, &action);
            }
        };
        let est = estimate_cable_observed(&self.frame, &cable, &self.settings, &mut self.cache, &mut report);
        let json = serde_json::to_string(&est).map_err(err)?;
        self.harness.push(HarnessCable { request: cable, estimate: Some(est) });
        Ok(json)
    }

    /// Estimates one free cable (issue 16; `pipeline::free`): no connector, the cable
    /// followed from its own start along its tangent.
    pub fn estimate_free_cable(&mut self, cable_json: &str) -> Result<String, JsError> {
        let _stage = profile::enter(Stage::Other);
        let cable = crate::requests::parse_free_cable_request(cable_json, &self.frame).map_err(err)?;
        let est = crate::pipeline::estimate_free_cable(&self.frame, &cable, &self.settings, &mut self.cache);
        let json = serde_json::to_string(&est).map_err(err)?;
        self.free.push(est);
        Ok(json)
    }

    /// The pass over every free cable estimated so far (`pipeline::trim_shared_tails`): the
    /// estimates it changed, by id.
    pub fn finish_free_cables(&mut self) -> Result<String, JsError> {
        let _stage = profile::enter(Stage::Other);
        let cut = crate::pipeline::trim_shared_tails(&mut self.free, self.settings.px_per_d);
        let changed: serde_json::Map<String, serde_json::Value> = self
            .free
            .iter()
            .filter(|e| cut.contains(&e.id))
            .map(|e| Ok((e.id.clone(), serde_json::to_value(e).map_err(err)?)))
            .collect::<Result<_, JsError>>()?;
        serde_json::to_string(&changed).map_err(err)
    }

    /// The harness-level pass over every cable estimated (`pipeline::harness`), once per
    /// photo: `{ "estimated_again": [id], "estimates": { id: estimate }, "shared": [[id, [{ id, length_d }]]] }`,
    /// `estimates` holding the current estimate of each cable estimated again or whose
    /// status the verdict changed.
    pub fn finish_harness(&mut self) -> Result<String, JsError> {
        let _stage = profile::enter(Stage::Other);
        let pass = harness_pass(&self.frame, &self.settings, &mut self.cache, &mut self.harness);
        let estimates: serde_json::Map<String, serde_json::Value> = self
            .harness
            .iter()
            .filter(|c| pass.estimated_again.contains(&c.request.id) || pass.demoted.contains(&c.request.id))
            .filter_map(|c| Some((c.request.id.clone(), serde_json::to_value(c.estimate.as_ref()?).ok()?)))
            .collect();
        let confidence: serde_json::Map<String, serde_json::Value> = pass
            .confidence
            .iter()
            .map(|(id, p, ev)| (id.clone(), serde_json::json!({ "value": p, "evidence": ev.as_array() })))
            .collect();
        let out = serde_json::json!({
            "estimated_again": pass.estimated_again,
            "estimates": estimates,
            "shared": pass.shared,
            "confidence": confidence,
            "evidence_names": EVIDENCE_NAMES,
        });
        serde_json::to_string(&out).map_err(err)
    }
}

/// Renders a synthetic harness photo from a JSON config: its pixels (`rgb`) and its
/// spec and truth (`description_json`).
#[cfg(feature = "synthetic")]
#[wasm_bindgen]
pub fn synthesize(config_json: &str) -> Result<SyntheticScene, JsError> {
    let cfg: crate::synthetic::SceneConfig =
        serde_json::from_str(config_json).map_err(|e| err(format!("scene config: {e}")))?;
    let scene = crate::synthetic::render(&cfg).map_err(err)?;
    Ok(SyntheticScene { scene })
}

/// Renders a synthetic free-cable photo (issue 16) from a JSON config, as [`synthesize`].
#[cfg(feature = "synthetic")]
#[wasm_bindgen]
pub fn synthesize_free(config_json: &str) -> Result<SyntheticScene, JsError> {
    let cfg: crate::synthetic::FreeSceneConfig =
        serde_json::from_str(config_json).map_err(|e| err(format!("free scene config: {e}")))?;
    let scene = crate::synthetic::render_free(&cfg).map_err(err)?;
    Ok(SyntheticScene { scene })
}

#[cfg(feature = "synthetic")]
#[wasm_bindgen]
pub struct SyntheticScene {
    scene: crate::synthetic::Scene,
}

#[cfg(feature = "synthetic")]
#[wasm_bindgen]
impl SyntheticScene {
    #[wasm_bindgen(getter)]
    pub fn width(&self) -> u32 {
        self.scene.width
    }
    #[wasm_bindgen(getter)]
    pub fn height(&self) -> u32 {
        self.scene.height
    }
    pub fn rgb(&self) -> Vec<u8> {
        self.scene.rgb.clone()
    }
    /// `{ "harness": …, "truth": … }` per docs/CONTRACT.md.
    pub fn description_json(&self) -> Result<String, JsError> {
        serde_json::to_string(&self.scene.description).map_err(err)
    }
}
