//! Photo decoding (JPEG, PNG, WebP) with the EXIF orientation applied, so every
//! coordinate is in the displayed frame (../shared/CONTRACT.md). The browser and the
//! command line both decode here, so they see the same pixels.

use image::{DynamicImage, ImageDecoder, ImageReader, Limits};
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

/// Decodes `bytes`; errors are one readable sentence.
pub fn decode(bytes: &[u8]) -> Result<DecodedImage, String> {
    if bytes.is_empty() {
        return Err("the image file is empty".into());
    }
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read the image: {e}"))?;
    if reader.format().is_none() {
        return Err("not an image this app reads (JPEG, PNG or WebP expected)".into());
    }
    let mut decoder = reader.into_decoder().map_err(|e| format!("corrupt or unsupported image: {e}"))?;
    let (w, h) = decoder.dimensions();
    if u64::from(w) * u64::from(h) > MAX_PIXELS {
        return Err(format!(
            "the image is {w}×{h} = {:.0} megapixels; the limit is {} megapixels",
            (u64::from(w) * u64::from(h)) as f64 / 1e6,
            MAX_PIXELS / 1_000_000
        ));
    }
    let mut limits = Limits::default();
    limits.max_alloc = Some(MAX_PIXELS * 8);
    decoder.set_limits(limits).map_err(|e| format!("cannot decode: {e}"))?;
    let orientation = decoder.orientation().unwrap_or(image::metadata::Orientation::NoTransforms);
    let mut img = DynamicImage::from_decoder(decoder).map_err(|e| format!("corrupt image: {e}"))?;
    img.apply_orientation(orientation);
    let rgb = img.into_rgb8();
    Ok(DecodedImage {
        width: rgb.width(),
        height: rgb.height(),
        rgb: rgb.into_raw(),
        orientation: orientation_code(orientation),
    })
}

/// Encodes RGB as PNG (the synthetic generator's output).
/// Interleaved RGB to opaque RGBA (what a canvas `ImageData` holds).
pub fn rgb_to_rgba(rgb: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(rgb.len() / 3 * 4);
    for px in rgb.chunks_exact(3) {
        out.extend_from_slice(&[px[0], px[1], px[2], 255]);
    }
    out
}

pub fn encode_png(width: u32, height: u32, rgb: &[u8]) -> Result<Vec<u8>, String> {
    let img = image::RgbImage::from_raw(width, height, rgb.to_vec()).ok_or("RGB buffer does not match the size")?;
    let mut out = Vec::new();
    img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Png).map_err(|e| e.to_string())?;
    Ok(out)
}

/// Encodes RGB as JPEG at `quality` (1–100).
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

    #[test]
    fn rejects_garbage_with_a_sentence() {
        assert!(decode(b"").unwrap_err().contains("empty"));
        assert!(decode(b"hello world, not an image").unwrap_err().contains("JPEG, PNG or WebP"));
        let png = encode_png(4, 4, &[0; 48]).unwrap();
        let err = decode(&png[..png.len() / 2]).unwrap_err();
        assert!(err.contains("corrupt"), "{err}");
    }
}
