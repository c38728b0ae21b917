//! Fuzz targets (bolero) for what reads untrusted bytes: the photo decoder and the core's
//! JSON entry points. Under `cargo test` bolero draws random inputs, `DLO_FUZZ_CASES` of
//! them per target (default 3 000, what CI runs); the benchmark run outside CI is
//!
//!     DLO_FUZZ_CASES=1000000 cargo test --release -p dlo-core --test fuzz -- --nocapture
//!
//! Inputs are mutations of valid seeds (bytes flipped, files cut), so most reach deep into
//! the decoders and the estimation instead of failing at the first magic number. Each
//! target prints its counts: cases, refused, accepted, and silent successes (a file cut
//! inside its picture data that decoded anyway), which must be zero. A panic anywhere
//! fails the run with the seed that reproduces it (`BOLERO_RANDOM_SEED`).

use dlo_core::decode::{decode, encode_jpeg, encode_png, MAX_PIXELS};
use dlo_core::pipeline::{estimate_cable_observed, Cache};
use dlo_core::requests::{check_request_on_frame, frame_from_parts, parse_cable_request, parse_settings};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::OnceLock;
use std::time::Instant;

fn cases() -> usize {
    std::env::var("DLO_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2_000)
}

#[derive(Default)]
struct Counts {
    cases: AtomicU64,
    refused: AtomicU64,
    accepted: AtomicU64,
    silent: AtomicU64,
    slowest_us: AtomicU64,
}

impl Counts {
    fn time<T>(&self, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let out = f();
        self.slowest_us.fetch_max(t.elapsed().as_micros() as u64, Relaxed);
        self.cases.fetch_add(1, Relaxed);
        out
    }
    fn report(&self, target: &str, started: Instant) {
        let g = |a: &AtomicU64| a.load(Relaxed);
        println!(
            "fuzz {target}: {} cases in {:.1} s, {} refused, {} accepted, {} silent successes on invalid input, slowest case {:.1} ms",
            g(&self.cases),
            started.elapsed().as_secs_f64(),
            g(&self.refused),
            g(&self.accepted),
            g(&self.silent),
            g(&self.slowest_us) as f64 / 1000.0
        );
    }
}

/// Seed photos: baseline JPEG (colour and greyscale), PNG, lossless WebP. With each, how
/// many bytes at its end may be cut with the picture still whole (JPEG's EOI; PNG's IEND).
fn seeds() -> &'static Vec<(Vec<u8>, usize)> {
    static SEEDS: OnceLock<Vec<(Vec<u8>, usize)>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let (w, h) = (40u32, 24u32);
        let rgb: Vec<u8> =
            (0..w * h).flat_map(|i| [(i % w * 6) as u8, (i / w * 9) as u8, (i * 29 % 256) as u8]).collect();
        let gray: Vec<u8> = rgb.chunks(3).map(|p| p[0] / 2 + p[1] / 2).collect();
        let mut gray_jpeg = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut gray_jpeg, 80)
            .encode(&gray, w, h, image::ExtendedColorType::L8)
            .unwrap();
        let mut webp = Vec::new();
        image::codecs::webp::WebPEncoder::new_lossless(&mut webp)
            .encode(&rgb, w, h, image::ExtendedColorType::Rgb8)
            .unwrap();
        vec![
            (encode_jpeg(w, h, &rgb, 85).unwrap(), 2),
            (gray_jpeg, 2),
            (encode_png(w, h, &rgb).unwrap(), 12),
            (webp, 0),
        ]
    })
}

#[test]
fn fuzz_decoder() {
    let counts = Counts::default();
    let started = Instant::now();
    bolero::check!().with_type::<(u8, Vec<(u16, u8)>, Option<u16>)>().with_iterations(cases()).for_each(
        |(which, flips, cut)| {
            let (seed, whole_tail) = &seeds()[usize::from(*which) % seeds().len()];
            let mut bytes = seed.clone();
            for &(at, xor) in flips.iter().take(3) {
                let i = usize::from(at) * bytes.len() / 65_536;
                bytes[i] ^= xor;
            }
            let cut_at = cut.map(|c| usize::from(c) * bytes.len() / 65_536);
            if let Some(n) = cut_at {
                bytes.truncate(n);
            }
            match counts.time(|| decode(&bytes)) {
                Err(message) => {
                    assert!(!message.is_empty());
                    counts.refused.fetch_add(1, Relaxed);
                }
                Ok(img) => {
                    assert_eq!(img.rgb.len(), img.width as usize * img.height as usize * 3);
                    assert!(u64::from(img.width) * u64::from(img.height) <= MAX_PIXELS);
                    counts.accepted.fetch_add(1, Relaxed);
                    // A file cut before the end of its picture data must never decode.
                    let cut_inside = cut_at.is_some_and(|n| n + whole_tail < seed.len());
                    if cut_inside && flips.iter().take(3).all(|&(_, x)| x == 0) {
                        counts.silent.fetch_add(1, Relaxed);
                    }
                }
            }
        },
    );
    counts.report("decoder", started);
    assert_eq!(counts.silent.load(Relaxed), 0, "a truncated photo decoded without an error");
}

/// Valid JSON the driver sends, for the string mutations to start from.
const SETTINGS: &str = r#"{"px_per_d":4,"px_per_mm":3.03,"algorithm":"bwp","critique":true,"all_colors":[[200,30,30],[30,30,200]],"debug":false,"initial":null}"#;
const REQUEST: &str =
    r#"{"id":"c1","color":[200,30,30],"start":[3,20],"length_px":null,"seed":1,"avoid":[[[3,31],[60,31]]]}"#;
const TOKENS: [&str; 12] =
    ["1e308", "-1", "0", "null", "1e-308", "4294967296", "\"x\"", "[]", "{}", "-0", "NaN", "9007199254740993"];

/// Applies `ops` to `text`: (kind, position, value) replace a number, delete or insert a byte.
fn mutate(text: &str, ops: &[(u8, u16, u8)]) -> String {
    let mut s = text.as_bytes().to_vec();
    for &(kind, at, v) in ops.iter().take(2) {
        if s.is_empty() {
            break;
        }
        let i = usize::from(at) * s.len() / 65_536;
        match kind % 4 {
            0 => {
                // The number token around i, replaced by an extreme one.
                let is_num = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e';
                if let Some(start) = (0..=i).rev().find(|&k| is_num(s[k])) {
                    let (mut a, mut b) = (start, start);
                    while a > 0 && is_num(s[a - 1]) {
                        a -= 1;
                    }
                    while b < s.len() && is_num(s[b]) {
                        b += 1;
                    }
                    s.splice(a..b, TOKENS[usize::from(v) % TOKENS.len()].bytes());
                }
            }
            1 => {
                s.remove(i);
            }
            2 => s.insert(i, v),
            _ => s.insert(i, b"{}[],:\"0-"[usize::from(v) % 9]),
        }
    }
    String::from_utf8_lossy(&s).into_owned()
}

/// An 80×40 working frame with one red cable along y = 20 (edges 2 px either side).
fn frame() -> dlo_core::segmentation::Frame {
    let (w, h) = (80u32, 40u32);
    let mut rgb = vec![90u8; (w * h * 3) as usize];
    let mut edge = vec![0f32; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if (18..=22).contains(&y) {
                rgb[3 * i..3 * i + 3].copy_from_slice(&[200, 30, 30]);
            }
            edge[i] = (y as f32 - 17.5).abs().min((y as f32 - 22.5).abs());
        }
    }
    frame_from_parts(w, h, rgb, edge, Vec::new(), 2).unwrap()
}

#[test]
fn fuzz_core_json_entry_points() {
    let counts = Counts::default();
    let started = Instant::now();
    let frame = frame();
    bolero::check!().with_type::<(bool, Vec<(u8, u16, u8)>, Vec<(u8, u16, u8)>)>().with_iterations(cases()).for_each(
        |(paper, settings_ops, request_ops)| {
            let mut settings_json = mutate(SETTINGS, settings_ops);
            if *paper {
                settings_json = settings_json.replace("true}}", "false}}").replace(":true", ":false");
            }
            let request_json = mutate(REQUEST, request_ops);
            let parsed = counts.time(|| {
                let s = parse_settings(&settings_json)?;
                let c = parse_cable_request(&request_json)?;
                check_request_on_frame(&c, &frame)?;
                let est = estimate_cable_observed(&frame, &c, &s, &mut Cache::default(), &mut |_| {});
                Ok::<_, String>(est)
            });
            match parsed {
                Err(message) => {
                    assert!(!message.is_empty());
                    counts.refused.fetch_add(1, Relaxed);
                }
                Ok(est) => {
                    assert!(est.polyline.iter().flatten().all(|v| v.is_finite()), "{settings_json} {request_json}");
                    counts.accepted.fetch_add(1, Relaxed);
                }
            }
        },
    );
    counts.report("core JSON entry points", started);
}
