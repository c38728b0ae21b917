//! Photo decoding (JPEG, PNG, WebP) with the EXIF orientation applied, so every
//! coordinate is in the displayed frame (docs/CONTRACT.md). The browser and the
//! command line both decode here, so they see the same pixels.

use image::metadata::Orientation;
use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader, Limits};
use std::io::Cursor;

/// Largest photo accepted, in pixels (a 12 MP phone photo is 12e6; this leaves room).
pub const MAX_PIXELS: u64 = 50_000_000;

#[derive(Debug, Clone)]
pub struct DecodedImage {
    pub width: u32,
    pub height: u32,
    /// Interleaved RGB.
    pub rgb: Vec<u8>,
    /// The EXIF orientation that was applied (1 = none).
    pub orientation: u8,
    /// Set when the file breaks its format's rules in a way a lenient decoder can read
    /// past without losing picture data (e.g. stray bytes between JPEG headers): one
    /// sentence for a notice. Missing or undecodable picture data is an error instead.
    pub irregularity: Option<String>,
}

fn orientation_code(o: image::metadata::Orientation) -> u8 {
    use image::metadata::Orientation::*;
    match o {
        NoTransforms => 1,
        FlipHorizontal => 2,
        Rotate180 => 3,
        FlipVertical => 4,
        Rotate90FlipH => 5,
        Rotate90 => 6,
        Rotate270FlipH => 7,
        Rotate270 => 8,
    }
}

fn check_size(w: u32, h: u32) -> Result<(), String> {
    if w == 0 || h == 0 {
        return Err(format!("the image header says {w}×{h} pixels: there is no picture"));
    }
    if u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(format!(
            "the image is {w}×{h} = {:.0} megapixels; the limit is {} megapixels",
            (u64::from(w) * u64::from(h)) as f64 / 1e6,
            MAX_PIXELS / 1_000_000
        ));
    }
    Ok(())
}

/// Decodes `bytes`; errors are one readable sentence. A file whose picture data ends
/// early or cannot be decoded is refused, never filled in: the image crate's decoders
/// fill what is missing (JPEG with grey, silently), which would be estimated as if real.
pub fn decode(bytes: &[u8]) -> Result<DecodedImage, String> {
    if bytes.is_empty() {
        return Err("the image file is empty".into());
    }
    let mut reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read the image: {e}"))?;
    let format = reader.format().ok_or("not an image this app reads (JPEG, PNG or WebP expected)")?;
    let name = match format {
        ImageFormat::Jpeg => "JPEG",
        ImageFormat::Png => "PNG",
        ImageFormat::WebP => "WebP",
        _ => return Err("not an image this app reads (JPEG, PNG or WebP expected)".into()),
    };
    // The size is checked from the header alone, before any decoder allocates for it (the
    // png crate refuses a huge IHDR with its own "memory limit" while building the decoder).
    if format == ImageFormat::Png && bytes.len() >= 24 && &bytes[12..16] == b"IHDR" {
        let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        check_size(be(16), be(20))?;
    }
    reader.no_limits();
    let mut decoder = reader.into_decoder().map_err(|e| damaged(name, &e.to_string()))?;
    let (w, h) = decoder.dimensions();
    check_size(w, h)?;
    let orientation = decoder.orientation().unwrap_or(Orientation::NoTransforms);
    let (img, irregularity) = if format == ImageFormat::Jpeg {
        drop(decoder);
        decode_jpeg_checked(bytes)?
    } else {
        let mut limits = Limits::default();
        limits.max_alloc = Some(MAX_PIXELS * 8);
        decoder.set_limits(limits).map_err(|e| format!("cannot decode: {e}"))?;
        (DynamicImage::from_decoder(decoder).map_err(|e| damaged(name, &e.to_string()))?, None)
    };
    let mut img = img;
    img.apply_orientation(orientation);
    let rgb = img.into_rgb8();
    Ok(DecodedImage {
        width: rgb.width(),
        height: rgb.height(),
        rgb: rgb.into_raw(),
        orientation: orientation_code(orientation),
        irregularity,
    })
}

/// One sentence for a decoder's error: truncation named as such.
fn damaged(format: &str, err: &str) -> String {
    let lower = err.to_ascii_lowercase();
    let truncated = ["eof", "end of", "premature", "exhausted", "not enough data", "no more data", "truncated"];
    if truncated.iter().any(|t| lower.contains(t)) {
        format!("the {format} file is truncated: its picture data ends before the image is complete ({err})")
    } else {
        format!("the {format} file is corrupt: {err}")
    }
}

/// JPEG through zune-jpeg (the decoder the image crate wraps) in strict mode, which
/// reports picture data that runs out or does not decode instead of painting it grey.
/// A strict failure outside the picture data (a header quirk some cameras write) is read
/// leniently and named in `irregularity`.
fn decode_jpeg_checked(bytes: &[u8]) -> Result<(DynamicImage, Option<String>), String> {
    use zune_jpeg::errors::DecodeErrors;
    let options = |strict: bool| {
        zune_core::options::DecoderOptions::default()
            .set_strict_mode(strict)
            .set_max_width(usize::MAX)
            .set_max_height(usize::MAX)
            .jpeg_set_out_colorspace(zune_core::colorspace::ColorSpace::RGB)
    };
    let run = |strict: bool| -> Result<(Vec<u8>, usize, usize), DecodeErrors> {
        let mut d =
            zune_jpeg::JpegDecoder::new_with_options(zune_core::bytestream::ZCursor::new(bytes), options(strict));
        let px = d.decode()?;
        let info = d.info().ok_or(DecodeErrors::FormatStatic("no image information"))?;
        Ok((px, usize::from(info.width), usize::from(info.height)))
    };
    let to_image = |(px, w, h): (Vec<u8>, usize, usize)| {
        image::RgbImage::from_raw(w as u32, h as u32, px)
            .map(DynamicImage::ImageRgb8)
            .ok_or_else(|| "the JPEG decoder returned a buffer of the wrong size".to_string())
    };
    crate::jpeg_scan::check(bytes)?;
    match run(true) {
        Ok(out) => Ok((to_image(out)?, None)),
        Err(e) => {
            let text = format!("{e:?}").trim_matches('"').to_string();
            let in_picture_data = matches!(
                e,
                DecodeErrors::HuffmanDecode(_)
                    | DecodeErrors::MCUError(_)
                    | DecodeErrors::ExhaustedData
                    | DecodeErrors::IoErrors(_)
            ) || text.contains("Premature end");
            if in_picture_data {
                return Err(damaged("JPEG", &text));
            }
            let lenient = run(false).map_err(|e2| damaged("JPEG", format!("{e2:?}").trim_matches('"')))?;
            Ok((
                to_image(lenient)?,
                Some(format!("the JPEG does not follow the standard ({text}); it was read leniently")),
            ))
        }
    }
}

/// Interleaved RGB of a `width` × `height` photo turned clockwise by `turns` quarter turns: a
/// pixel at (x, y) goes to (height − 1 − y, x) per turn (the driver's `quarter_turn_first`).
pub fn turn_quarters(rgb: &[u8], width: usize, height: usize, turns: u8) -> Vec<u8> {
    let turns = turns % 4;
    if turns == 0 || rgb.len() != width * height * 3 {
        return rgb.to_vec();
    }
    let w2 = if turns % 2 == 1 { height } else { width };
    let mut out = vec![0u8; rgb.len()];
    for y in 0..height {
        for x in 0..width {
            let (x2, y2) = match turns {
                1 => (height - 1 - y, x),
                2 => (width - 1 - x, height - 1 - y),
                _ => (y, width - 1 - x),
            };
            let (i, j) = ((y * width + x) * 3, (y2 * w2 + x2) * 3);
            out[j..j + 3].copy_from_slice(&rgb[i..i + 3]);
        }
    }
    out
}

/// The brightness of a `width` × `height` RGB photo below its middle row less that above it,
/// each pixel's channel sum weighted by its row's signed distance from the middle (in half
/// rows): the driver's `mirror_canonical` tie-break. Integer sums, so flipping the rows negates
/// it exactly.
pub fn row_brightness_moment(rgb: &[u8], width: usize, height: usize) -> f64 {
    if rgb.len() != width * height * 3 {
        return 0.0;
    }
    let moment: i128 = rgb
        .chunks_exact(width * 3)
        .enumerate()
        .map(|(y, row)| row.iter().map(|&v| v as i128).sum::<i128>() * (2 * y as i128 - (height as i128 - 1)))
        .sum();
    moment as f64
}

/// RGBA (a canvas `ImageData`) back to interleaved RGB, alpha dropped.
pub fn rgba_to_rgb(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4).flat_map(|px| [px[0], px[1], px[2]]).collect()
}

/// Interleaved RGB to opaque RGBA (what a canvas `ImageData` holds).
pub fn rgb_to_rgba(rgb: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(rgb.len() / 3 * 4);
    for px in rgb.chunks_exact(3) {
        out.extend_from_slice(&[px[0], px[1], px[2], 255]);
    }
    out
}

/// Encodes RGB as PNG (the synthetic generator's output, overlays).
pub fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let img = image::RgbImage::from_raw(width, height, rgb.to_vec()).ok_or("RGB buffer does not match the size")?;
    let mut out = Vec::new();
    img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Png).map_err(|e| e.to_string())?;
    Ok(out)
}

/// Encodes RGB as JPEG at `quality` (1–100).
#[cfg(any(test, feature = "synthetic"))]
pub fn encode_jpeg(width: u32, height: u32, rgb: &[u8], quality: u8) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, quality.clamp(1, 100));
    image::ImageEncoder::write_image(enc, rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_row_brightness_moment_changes_sign_exactly_when_the_rows_are_flipped() {
        let (w, h) = (5, 4);
        let rgb: Vec<u8> = (0..w * h * 3).map(|i| (i * 37 % 251) as u8).collect();
        let flipped: Vec<u8> = rgb.chunks_exact(w * 3).rev().flatten().copied().collect();
        let m = row_brightness_moment(&rgb, w, h);
        assert!(m != 0.0);
        assert_eq!(row_brightness_moment(&flipped, w, h), -m);
        // A bright bottom row weighs positive.
        let mut bottom = vec![0u8; w * h * 3];
        bottom[(h - 1) * w * 3..].fill(255);
        assert!(row_brightness_moment(&bottom, w, h) > 0.0);
    }

    #[test]
    fn png_round_trip() {
        let rgb: Vec<u8> = (0..2 * 3 * 3).map(|i| i as u8 * 10).collect();
        let png = encode_png(3, 2, &rgb).unwrap();
        let d = decode(&png).unwrap();
        assert_eq!((d.width, d.height, d.orientation), (3, 2, 1));
        assert_eq!(d.rgb, rgb);
    }

    #[test]
    fn rgba_is_rgb_with_opaque_alpha() {
        assert_eq!(rgb_to_rgba(&[1, 2, 3, 4, 5, 6]), vec![1, 2, 3, 255, 4, 5, 6, 255]);
        assert!(rgb_to_rgba(&[]).is_empty());
        assert_eq!(rgba_to_rgb(&rgb_to_rgba(&[1, 2, 3, 4, 5, 6])), vec![1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn refuses_an_absurd_size_before_decoding() {
        // A PNG whose header claims 10 000 × 6 000 pixels (60 MP): refused from the header.
        let mut png = encode_png(4, 4, &[0; 48]).unwrap();
        png[16..20].copy_from_slice(&10_000u32.to_be_bytes());
        png[20..24].copy_from_slice(&6_000u32.to_be_bytes());
        let crc = crc32(&png[12..29]);
        png[29..33].copy_from_slice(&crc.to_be_bytes());
        let err = decode(&png).unwrap_err();
        assert!(err.contains("10000×6000") && err.contains("limit is 50 megapixels"), "{err}");
    }

    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
            }
        }
        !c
    }

    /// A 64×48 picture with detail everywhere, so every MCU carries data.
    fn picture() -> (u32, u32, Vec<u8>) {
        let (w, h) = (64u32, 48u32);
        let rgb = (0..w * h)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                [(x * 4) as u8, (y * 5) as u8, ((x * y) % 251) as u8]
            })
            .collect();
        (w, h, rgb)
    }

    fn webp_lossless(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        image::codecs::webp::WebPEncoder::new_lossless(&mut out)
            .encode(rgb, w, h, image::ExtendedColorType::Rgb8)
            .unwrap();
        out
    }

    #[test]
    fn a_complete_jpeg_decodes_to_the_image_crates_pixels() {
        let (w, h, rgb) = picture();
        let jpeg = encode_jpeg(w, h, &rgb, 85).unwrap();
        let ours = decode(&jpeg).unwrap();
        assert!(ours.irregularity.is_none());
        let theirs = image::load_from_memory(&jpeg).unwrap().into_rgb8();
        assert_eq!((ours.width, ours.height), (w, h));
        assert_eq!(ours.rgb, theirs.into_raw());
    }

    #[test]
    fn the_real_photos_decode_as_the_image_crate_decodes_them() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/real");
        let Ok(entries) = std::fs::read_dir(&dir) else {
            eprintln!("skipped: {} is absent", dir.display());
            return;
        };
        for e in entries.flatten().filter(|e| e.path().extension().is_some_and(|x| x == "jpeg" || x == "jpg")) {
            let bytes = std::fs::read(e.path()).unwrap();
            let ours = decode(&bytes).unwrap();
            let mut decoder =
                ImageReader::new(Cursor::new(&bytes)).with_guessed_format().unwrap().into_decoder().unwrap();
            let orientation = decoder.orientation().unwrap();
            let mut theirs = DynamicImage::from_decoder(decoder).unwrap();
            theirs.apply_orientation(orientation);
            assert!(ours.irregularity.is_none(), "{:?}", e.path());
            let theirs = theirs.into_rgb8().into_raw();
            let differing = ours.rgb.iter().zip(&theirs).filter(|(a, b)| a != b).count();
            assert!(ours.rgb.len() == theirs.len() && differing == 0, "{:?}: {differing} bytes differ", e.path());
        }
    }

    #[test]
    fn truncated_photos_are_refused_in_every_format() {
        let (w, h, rgb) = picture();
        let files = [
            ("JPEG", encode_jpeg(w, h, &rgb, 85).unwrap()),
            ("PNG", encode_png(w, h, &rgb).unwrap()),
            ("WebP", webp_lossless(w, h, &rgb)),
        ];
        for (name, file) in files {
            for share in [0.1, 0.5, 0.9, 0.99] {
                let cut = &file[..(file.len() as f64 * share) as usize];
                let err = decode(cut).map(|_| ()).unwrap_err();
                assert!(err.contains(name) || err.contains("cannot read"), "{name} at {share}: {err}");
                assert!(err.contains("truncated") || err.contains("corrupt"), "{name} at {share}: {err}");
            }
        }
    }

    #[test]
    fn a_jpeg_whose_header_claims_more_rows_than_it_holds_is_refused() {
        let (w, h, rgb) = picture();
        let mut jpeg = encode_jpeg(w, h, &rgb, 85).unwrap();
        // SOF0: FF C0, length (2), precision (1), height (2), width (2).
        let sof = jpeg.windows(2).position(|m| m == [0xFF, 0xC0]).unwrap();
        jpeg[sof + 5..sof + 7].copy_from_slice(&(h as u16 * 20).to_be_bytes());
        let err = decode(&jpeg).map(|_| ()).unwrap_err();
        assert!(err.contains("truncated"), "{err}");
    }

    #[test]
    fn an_absurd_png_header_gets_the_megapixel_message() {
        let mut png = encode_png(4, 4, &[0; 48]).unwrap();
        png[16..20].copy_from_slice(&100_000u32.to_be_bytes());
        png[20..24].copy_from_slice(&100_000u32.to_be_bytes());
        let crc = crc32(&png[12..29]);
        png[29..33].copy_from_slice(&crc.to_be_bytes());
        let err = decode(&png).map(|_| ()).unwrap_err();
        assert!(err.contains("100000×100000") && err.contains("megapixels"), "{err}");
    }

    #[test]
    fn rejects_garbage_with_a_sentence() {
        assert!(decode(b"").unwrap_err().contains("empty"));
        assert!(decode(b"hello world, not an image").unwrap_err().contains("JPEG, PNG or WebP"));
        let png = encode_png(4, 4, &[0; 48]).unwrap();
        let err = decode(&png[..png.len() / 2]).unwrap_err();
        assert!(err.contains("truncated"), "{err}");
    }
}
