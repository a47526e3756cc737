//! Portable float map: linear `f32` RGB (or grey), rows bottom-to-top.

use std::io::Write;

use super::{Image, checked_size};

/// Encodes PFM into `writer`: colour (`PF`), little-endian (negative scale), rows bottom-to-top
/// as the format requires.
pub(super) fn write_pfm(image: &Image, writer: &mut impl Write) -> std::io::Result<()> {
    write!(writer, "PF\n{} {}\n-1.0\n", image.width, image.height)?;
    let mut row_bytes = Vec::with_capacity(image.width * 12);
    for row in image.pixels.chunks_exact(image.width).rev() {
        row_bytes.clear();
        for pixel in row {
            for value in pixel {
                row_bytes.extend_from_slice(&value.to_le_bytes());
            }
        }
        writer.write_all(&row_bytes)?;
    }
    Ok(())
}

/// Reads one whitespace-delimited ASCII token of a PFM header, skipping whitespace before it.
fn pfm_token<'a>(bytes: &'a [u8], pos: &mut usize) -> std::result::Result<&'a str, String> {
    while bytes.get(*pos).is_some_and(u8::is_ascii_whitespace) {
        *pos += 1;
    }
    let start = *pos;
    while bytes.get(*pos).is_some_and(|b| !b.is_ascii_whitespace()) {
        *pos += 1;
        if *pos - start > 64 {
            return Err("the header is malformed (a field is too long)".into());
        }
    }
    if start == *pos {
        return Err("the header is truncated".into());
    }
    std::str::from_utf8(&bytes[start..*pos]).map_err(|_| "the header is not ASCII text".into())
}

/// PFM decoding: `PF`/`Pf`, width, height, scale (negative: little-endian), one whitespace byte,
/// then rows bottom-to-top.
pub(super) fn decode_pfm(bytes: &[u8]) -> std::result::Result<Image, String> {
    let channels = match bytes.get(0..2) {
        Some(b"PF") => 3,
        Some(b"Pf") => 1,
        _ => return Err("the file does not start with \"PF\" or \"Pf\"".into()),
    };
    if !bytes.get(2).is_some_and(u8::is_ascii_whitespace) {
        return Err("the file does not start with \"PF\" or \"Pf\" and a line break".into());
    }
    let mut pos = 2;
    let parse_size = |token: &str, what: &str| {
        token
            .parse::<usize>()
            .map_err(|_| format!("the {what} \"{token}\" in the header is not a whole number"))
    };
    let width = parse_size(pfm_token(bytes, &mut pos)?, "width")?;
    let height = parse_size(pfm_token(bytes, &mut pos)?, "height")?;
    let scale_token = pfm_token(bytes, &mut pos)?;
    let scale: f32 = scale_token
        .parse()
        .map_err(|_| format!("the scale \"{scale_token}\" in the header is not a number"))?;
    if scale == 0.0 || !scale.is_finite() {
        return Err(format!(
            "the scale {scale_token} in the header must be a non-zero number (its sign gives the \
             byte order)"
        ));
    }
    let little_endian = scale < 0.0;
    let count = checked_size(width, height)?;
    // One whitespace byte ends the header (the token reader stopped at it, or at the end).
    if bytes.get(pos).is_none() {
        return Err("the file ends after the header, without pixel data".into());
    }
    pos += 1;
    let expected = count * channels * 4;
    let mut data = &bytes[pos..];
    // Tolerate a header written with Windows line ends ("\r\n" after the scale).
    if data.len() == expected + 1 && bytes[pos - 1] == b'\r' && data[0] == b'\n' {
        data = &data[1..];
    }
    if data.len() != expected {
        return Err(format!(
            "the header says {width}x{height} with {channels} channel(s), which is {expected} \
             bytes of pixel data, but the file has {}{}",
            data.len(),
            if data.len() < expected {
                " (truncated?)"
            } else {
                ""
            }
        ));
    }
    let read = |chunk: &[u8]| {
        let b = [chunk[0], chunk[1], chunk[2], chunk[3]];
        if little_endian {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    };
    let mut image = Image::new(width, height);
    let row_bytes = width * channels * 4;
    // File row 0 is the bottom of the picture.
    for (file_row, row) in data.chunks_exact(row_bytes).enumerate() {
        let y = height - 1 - file_row;
        let out = &mut image.pixels[y * width..(y + 1) * width];
        if channels == 3 {
            for (pixel, sample) in out.iter_mut().zip(row.chunks_exact(12)) {
                *pixel = [
                    read(&sample[0..4]),
                    read(&sample[4..8]),
                    read(&sample[8..12]),
                ];
            }
        } else {
            for (pixel, sample) in out.iter_mut().zip(row.chunks_exact(4)) {
                let v = read(sample);
                *pixel = [v, v, v];
            }
        }
    }
    Ok(image)
}
