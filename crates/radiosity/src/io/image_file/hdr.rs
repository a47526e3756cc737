//! Radiance HDR (RGBE), read only: the header here, the pixels by the `image` crate.

use std::io::{Cursor, Read as _};

use super::{Image, checked_size};

/// Longest Radiance HDR header we read before deciding the file is not one (real headers are a
/// few hundred bytes).
const MAX_HDR_HEADER: usize = 1 << 16;

/// The next `\n`-terminated line of a Radiance header, without the terminator.
fn hdr_line<'a>(bytes: &'a [u8], pos: &mut usize) -> std::result::Result<&'a [u8], String> {
    let rest = bytes.get(*pos..).unwrap_or_default();
    let Some(end) = rest.iter().position(|&b| b == b'\n') else {
        return Err("the header is truncated".into());
    };
    *pos += end + 1;
    if *pos > MAX_HDR_HEADER {
        return Err("the header is too long (no empty line ends it)".into());
    }
    let line = &rest[..end];
    Ok(line.strip_suffix(b"\r").unwrap_or(line))
}

/// Radiance HDR decoding.
pub(super) fn decode_hdr(bytes: &[u8]) -> std::result::Result<Image, String> {
    if !bytes.starts_with(b"#?") {
        return Err("the file does not start with \"#?\" (like #?RADIANCE)".into());
    }
    let mut pos = 0;
    hdr_line(bytes, &mut pos)?;
    let mut exposure = 1.0f64;
    loop {
        let line = hdr_line(bytes, &mut pos)?;
        if line.is_empty() {
            break;
        }
        let text = String::from_utf8_lossy(line);
        let text = text.trim();
        if let Some(format) = text.strip_prefix("FORMAT=") {
            match format.trim() {
                "32-bit_rle_rgbe" => {}
                "32-bit_rle_xyze" => {
                    return Err("the pixels are CIE XYZ (32-bit_rle_xyze), only RGB is \
                                supported; convert the file to RGB"
                        .into());
                }
                other => return Err(format!("unknown pixel format \"{other}\"")),
            }
        } else if let Some(value) = text.strip_prefix("EXPOSURE=") {
            // Several EXPOSURE lines multiply; each says the pixels were scaled by that much.
            match value.trim().parse::<f64>() {
                Ok(e) if e.is_finite() && e > 0.0 => exposure *= e,
                _ => {
                    return Err(format!(
                        "the header line \"{text}\" has an invalid exposure"
                    ));
                }
            }
        }
        // Other lines (comments, SOFTWARE=, PRIMARIES=, ...) do not change the values we read;
        // the primaries are assumed to be the renderer's RGB.
    }
    let resolution = String::from_utf8_lossy(hdr_line(bytes, &mut pos)?).into_owned();
    let fields: Vec<&str> = resolution.split_whitespace().collect();
    let [y_dir, height, x_dir, width] = fields[..] else {
        return Err(format!(
            "the resolution line \"{resolution}\" is not like \"-Y 512 +X 768\""
        ));
    };
    let parse = |s: &str| {
        s.parse::<usize>()
            .map_err(|_| format!("the resolution line \"{resolution}\" has a bad size \"{s}\""))
    };
    let (height, width) = (parse(height)?, parse(width)?);
    let top_down = match y_dir {
        "-Y" => true,
        "+Y" => false,
        "-X" | "+X" => {
            return Err("the image is stored transposed (X before Y), which is not \
                        supported; convert it to the standard -Y +X orientation"
                .into());
        }
        _ => return Err(format!("the resolution line \"{resolution}\" is malformed")),
    };
    let left_right = match x_dir {
        "+X" => true,
        "-X" => false,
        _ => return Err(format!("the resolution line \"{resolution}\" is malformed")),
    };
    let count = checked_size(width, height)?;

    // The pixels are decoded by the `image` crate. Its decoder reads only the standard
    // orientation and folds EXPOSURE into f32, so the header above is ours (orientation, the
    // exposure in f64, messages that say what to do) and the decoder is handed a plain header
    // for the same size, followed by the file's pixel data.
    let plain_header = format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n");
    let data = bytes.get(pos..).unwrap_or_default();
    let reader = Cursor::new(plain_header.into_bytes()).chain(data);
    let decoder = ::image::codecs::hdr::HdrDecoder::new(reader)
        .map_err(|e| format!("the pixel data cannot be decoded ({e})"))?;
    // The decoder writes RGB f32 samples in native byte order, which is the layout of
    // `[f32; 3]` pixels: decode straight into the image, with no second buffer.
    let mut pixels = vec![[0.0f32; 3]; count];
    {
        use ::image::ImageDecoder as _;
        if decoder.color_type() != ::image::ColorType::Rgb32F
            || decoder.total_bytes() != (count * 12) as u64
        {
            return Err("the decoder would return pixels that are not RGB floats".into());
        }
        // The crate's old-style run-length decoder multiplies run lengths without checking
        // (image 0.25.10, `rl_mult *= 256` for each consecutive run marker): where overflow
        // checks are on (debug and test builds), a chain of eight markers panics instead of
        // failing. Release builds wrap and then fail at the end of the data. Files are
        // untrusted, so a panic in the decoder is turned into the error it should have been.
        let target = bytemuck::cast_slice_mut(&mut pixels);
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| decoder.read_image(target)))
            .map_err(|_| "the run-length encoded pixel data is malformed".to_string())?
            .map_err(|e| format!("the pixel data cannot be decoded ({e})"))?;
    }
    // The decoder's values are the exact RGBE values (c · 2^(e−136), representable in f32), so
    // scaling them in f64 and rounding once gives the same result as converting in f64 directly.
    if exposure != 1.0 {
        let scale = 1.0 / exposure;
        for value in pixels.iter_mut().flatten() {
            *value = (f64::from(*value) * scale) as f32;
        }
    }
    if !left_right {
        for row in pixels.chunks_exact_mut(width) {
            row.reverse();
        }
    }
    if !top_down {
        for y in 0..height / 2 {
            let (upper, lower) = pixels.split_at_mut((height - 1 - y) * width);
            upper[y * width..(y + 1) * width].swap_with_slice(&mut lower[..width]);
        }
    }
    Ok(Image {
        width,
        height,
        pixels,
    })
}
