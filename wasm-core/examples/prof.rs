use dlo_core::pipeline::{estimate_cable, CableRequest, Cache, EngineSettings};
use dlo_core::segmentation::Frame;
use std::time::Instant;
fn main() {
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("/tmp/dump/meta.json").unwrap()).unwrap();
    let w = meta["width"].as_u64().unwrap() as usize;
    let h = meta["height"].as_u64().unwrap() as usize;
    let rgb = std::fs::read("/tmp/dump/rgb.bin").unwrap();
    let d = std::fs::read("/tmp/dump/dist.bin").unwrap();
    let edge_dist: Vec<f32> = d.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let frame =
        Frame { width: w, height: h, rgb, edge_dist, valid: None, x_min: meta["x_min"].as_u64().unwrap() as usize };
    let settings: EngineSettings = serde_json::from_value(meta["settings"].clone()).unwrap();
    let cables: Vec<CableRequest> = serde_json::from_value(meta["cables"].clone()).unwrap();
    {
        let mut cache = Cache::default();
        for c in &cables {
            let t = Instant::now();
            let e = estimate_cable(&frame, c, &settings, &mut cache);
            eprintln!("{} {:.1} ms iters {}", c.id, t.elapsed().as_secs_f64() * 1e3, e.iterations.len());
        }
    }
    for _ in 0..60 {
        let mut cache = Cache::default();
        let t = Instant::now();
        for c in &cables {
            estimate_cable(&frame, c, &settings, &mut cache);
        }
        eprintln!("total {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    }
}
#[allow(dead_code)]
fn stages() {}
#[allow(dead_code)]
fn per_cable() {}
