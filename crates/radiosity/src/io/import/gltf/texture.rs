//! Base colour textures: PNG and JPEG decoded to linear RGB.

use std::io::Cursor;

use crate::io::image_file::srgb_to_linear;
use crate::io::import::Texture;

/// Decodes a PNG or JPEG into a linear-light [`Texture`]. The `image` crate's default memory
/// limits (512 MiB) guard against headers that claim absurd sizes.
pub(super) fn decode_texture(bytes: &[u8], source: String) -> std::result::Result<Texture, String> {
    use ::image::DynamicImage as D;
    let reader = ::image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    match reader.format() {
        Some(::image::ImageFormat::Png | ::image::ImageFormat::Jpeg) => {}
        Some(other) => {
            return Err(format!(
                "it is {other:?}, and only PNG and JPEG textures are supported"
            ));
        }
        None => return Err("it is neither a PNG nor a JPEG image".to_owned()),
    }
    // The header's size goes through the memory guard before a pixel is decoded.
    let (width, height) = ::image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .and_then(|r| r.into_dimensions().map_err(std::io::Error::other))
        .map_err(|e| e.to_string())?;
    crate::io::input::check_texture_fits(width.into(), height.into())?;
    let decoded = reader.decode().map_err(|e| e.to_string())?;
    let (width, height) = (decoded.width() as usize, decoded.height() as usize);
    let count = width
        .checked_mul(height)
        .filter(|&n| n > 0)
        .ok_or_else(|| format!("the image has an unusable size ({width}x{height})"))?;
    let sixteen_bits = matches!(
        decoded,
        D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_)
    );
    let pixels: Vec<[f32; 3]> = if sixteen_bits {
        let rgb = decoded.into_rgb16();
        let linear = |v: u16| srgb_to_linear(f32::from(v) / 65535.0);
        rgb.as_raw()
            .chunks_exact(3)
            .map(|s| [linear(s[0]), linear(s[1]), linear(s[2])])
            .collect()
    } else {
        // A table: 256 entries instead of a `powf` per sample.
        let table: Vec<f32> = (0..=255u8)
            .map(|v| srgb_to_linear(f32::from(v) / 255.0))
            .collect();
        let rgb = decoded.into_rgb8();
        rgb.as_raw()
            .chunks_exact(3)
            .map(|s| [s[0], s[1], s[2]].map(|v| table[usize::from(v)]))
            .collect()
    };
    if pixels.len() != count {
        return Err("the decoder returned the wrong number of pixels".to_owned());
    }
    Ok(Texture {
        source,
        width,
        height,
        pixels,
    })
}
