//! PNG: tone-mapped sRGB 8-bit output (the `image` crate encodes), and decoding back to linear.

use std::io::Cursor;
use std::path::Path;

use super::{Image, ImageFormat, checked_size, too_large_to_write};
use crate::error::{Error, Result};
use crate::io::atomic::{write_atomically, write_error};

/// The sRGB transfer curve (IEC 61966-2-1), linear to encoded, for `x` in [0, 1].
///
/// Values outside [0, 1] follow the same formula (the linear segment below zero); callers that
/// need a display value clamp first.
pub fn linear_to_srgb(x: f32) -> f32 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB transfer curve (IEC 61966-2-1), encoded to linear, for `x` in [0, 1].
pub fn srgb_to_linear(x: f32) -> f32 {
    if x <= 0.040_45 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// Tone mapping for 8-bit output: scale by 2^exposure, clamp to \[0, 1\], sRGB transfer curve
/// (IEC 61966-2-1 piecewise), round to nearest.
///
/// Returns interleaved RGB8, three bytes per pixel. Non-finite values (NaN, infinities: a bug
/// upstream, or a division by a zero area) become 0 rather than white, so they stand out as black
/// specks instead of looking like light.
pub fn tone_map_srgb8(image: &Image, exposure: f32) -> Vec<u8> {
    let scale = exposure.exp2();
    let mut out = Vec::with_capacity(image.pixels.len() * 3);
    for pixel in &image.pixels {
        for &value in pixel {
            out.push(tone_map_value(value, scale));
        }
    }
    out
}

/// One channel of [`tone_map_srgb8`].
pub(super) fn tone_map_value(value: f32, scale: f32) -> u8 {
    if !value.is_finite() {
        return 0;
    }
    let scaled = value * scale;
    // NaN only from 0 * inf (an absurd exposure); treat as black like other non-finite input.
    if scaled.is_nan() {
        return 0;
    }
    let encoded = linear_to_srgb(scaled.clamp(0.0, 1.0));
    // `as` saturates, and `encoded` is within [0, 1] up to rounding anyway.
    (encoded * 255.0).round() as u8
}

/// Writes `image` tone-mapped (see [`tone_map_srgb8`]) as an 8-bit RGB PNG, atomically.
pub(super) fn write_png(
    path: &Path,
    image: &Image,
    exposure: f32,
    action: &'static str,
) -> Result<()> {
    let width = u32::try_from(image.width);
    let height = u32::try_from(image.height);
    let (Ok(width), Ok(height)) = (width, height) else {
        return Err(too_large_to_write(path, image, ImageFormat::Png));
    };
    let bytes = tone_map_srgb8(image, exposure);
    write_atomically(path, action, |writer| {
        use ::image::ImageEncoder as _;
        ::image::codecs::png::PngEncoder::new(&mut *writer)
            .write_image(&bytes, width, height, ::image::ExtendedColorType::Rgb8)
            .map_err(|e| match e {
                ::image::ImageError::IoError(io) => write_error(path, action, io),
                other => Error::Image {
                    path: path.to_path_buf(),
                    message: format!("could not encode the PNG: {other}"),
                },
            })
    })
}

/// Encodes `image` tone-mapped as an 8-bit RGB PNG into memory; `path` names it in errors.
pub(super) fn encode_png(path: &Path, image: &Image, exposure: f32) -> Result<Vec<u8>> {
    let width = u32::try_from(image.width);
    let height = u32::try_from(image.height);
    let (Ok(width), Ok(height)) = (width, height) else {
        return Err(too_large_to_write(path, image, ImageFormat::Png));
    };
    let pixels = tone_map_srgb8(image, exposure);
    let mut bytes = Vec::new();
    use ::image::ImageEncoder as _;
    ::image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(&pixels, width, height, ::image::ExtendedColorType::Rgb8)
        .map_err(|e| Error::Image {
            path: path.to_path_buf(),
            message: format!("could not encode the PNG: {e}"),
        })?;
    Ok(bytes)
}

/// PNG decoding via the `image` crate (which applies its default memory limits).
pub(super) fn decode_png(bytes: &[u8]) -> std::result::Result<Image, String> {
    use ::image::DynamicImage as D;
    let decoded = ::image::ImageReader::with_format(Cursor::new(bytes), ::image::ImageFormat::Png)
        .decode()
        .map_err(|e| e.to_string())?;
    let (width, height) = (decoded.width() as usize, decoded.height() as usize);
    let count = checked_size(width, height)?;
    let mut image = Image::new(width, height);
    let sixteen_bits = matches!(
        decoded,
        D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_)
    );
    if sixteen_bits {
        let rgb = decoded.into_rgb16();
        let samples = rgb.as_raw();
        if samples.len() != count * 3 {
            return Err("the decoder returned the wrong number of samples".into());
        }
        for (pixel, s) in image.pixels.iter_mut().zip(samples.chunks_exact(3)) {
            let linear = |v: u16| srgb_to_linear(f32::from(v) / 65535.0);
            *pixel = [linear(s[0]), linear(s[1]), linear(s[2])];
        }
    } else {
        // A table: 256 entries instead of a `powf` per sample.
        let table: Vec<f32> = (0..=255u8)
            .map(|v| srgb_to_linear(f32::from(v) / 255.0))
            .collect();
        let rgb = decoded.into_rgb8();
        let samples = rgb.as_raw();
        if samples.len() != count * 3 {
            return Err("the decoder returned the wrong number of samples".into());
        }
        for (pixel, s) in image.pixels.iter_mut().zip(samples.chunks_exact(3)) {
            *pixel = [s[0], s[1], s[2]].map(|v| table[usize::from(v)]);
        }
    }
    Ok(image)
}
