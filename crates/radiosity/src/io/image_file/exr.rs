//! OpenEXR: linear `f32` RGB, through the `exr` crate.

use std::io::Cursor;
use std::path::Path;

use super::{Image, checked_size};
use crate::error::{Error, Result};
use crate::io::atomic::write_error;

/// Encodes OpenEXR into `writer`: one layer, channels R, G, B as `f32`, ZIP (lossless).
pub(super) fn write_exr(
    path: &Path,
    image: &Image,
    writer: &mut (impl std::io::Write + std::io::Seek),
) -> Result<()> {
    use exr::prelude::{
        Encoding, Layer, LayerAttributes, SpecificChannels, Text, Vec2, WritableImage as _,
    };
    let width = image.width;
    let channels = SpecificChannels::rgb(|position: Vec2<usize>| {
        let [r, g, b] = image.pixels[position.y() * width + position.x()];
        (r, g, b)
    });
    let attributes = LayerAttributes {
        software_name: Some(Text::from("radiosity")),
        ..LayerAttributes::default()
    };
    let layer = Layer::new(
        (image.width, image.height),
        attributes,
        Encoding::SMALL_LOSSLESS,
        channels,
    );
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_buffered(&mut *writer)
        .map_err(|e| match e {
            exr::error::Error::Io(io) => write_error(path, "writing the image", io),
            other => Error::Image {
                path: path.to_path_buf(),
                message: format!("could not encode the OpenEXR image: {other}"),
            },
        })
}

/// OpenEXR decoding via the `exr` crate.
pub(super) fn decode_exr(bytes: &[u8]) -> std::result::Result<Image, String> {
    use exr::prelude::{ReadChannels as _, ReadLayers as _, Vec2};

    // Read the headers first: to check sizes before the pixel buffer is allocated, and to say
    // which channels there are when none of the layers has R, G and B.
    let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false)
        .map_err(|e| e.to_string())?;
    let has = |header: &exr::meta::header::Header, name: &str| {
        header.channels.list.iter().any(|c| c.name == *name)
    };
    let Some(header) = meta
        .headers
        .iter()
        .find(|h| !h.deep && has(h, "R") && has(h, "G") && has(h, "B"))
    else {
        let found: Vec<String> = meta
            .headers
            .iter()
            .flat_map(|h| h.channels.list.iter().map(|c| c.name.to_string()))
            .collect();
        return Err(format!(
            "no layer has R, G and B channels (channels found: {})",
            if found.is_empty() {
                "none".to_string()
            } else {
                found.join(", ")
            }
        ));
    };
    checked_size(header.layer_size.x(), header.layer_size.y())?;
    let display = header.shared_attributes.display_window;
    checked_size(display.size.x(), display.size.y())?;
    check_fits_in_file(header, bytes.len())?;

    let read = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |resolution, _| Image::new(resolution.width(), resolution.height()),
            |image: &mut Image, position: Vec2<usize>, (r, g, b): (f32, f32, f32)| {
                let index = position.y() * image.width + position.x();
                // Defensive: the crate only hands out positions inside the layer.
                if position.x() < image.width
                    && let Some(pixel) = image.pixels.get_mut(index)
                {
                    *pixel = [r, g, b];
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| e.to_string())?;

    let data = read.layer_data.channel_data.pixels;
    let data_origin = read.layer_data.attributes.layer_position;
    let display = read.attributes.display_window;
    if data_origin == display.position
        && data.width == display.size.x()
        && data.height == display.size.y()
    {
        return Ok(data);
    }
    // Place the data window in the display window: the image the user sees.
    checked_size(display.size.x(), display.size.y())?;
    let mut image = Image::new(display.size.x(), display.size.y());
    let offset_x = i64::from(data_origin.x()) - i64::from(display.position.x());
    let offset_y = i64::from(data_origin.y()) - i64::from(display.position.y());
    for y in 0..data.height {
        let Ok(target_y) = usize::try_from(y as i64 + offset_y) else {
            continue;
        };
        if target_y >= image.height {
            continue;
        }
        for x in 0..data.width {
            let Ok(target_x) = usize::try_from(x as i64 + offset_x) else {
                continue;
            };
            if target_x < image.width {
                image.pixels[target_y * image.width + target_x] = data.pixels[y * data.width + x];
            }
        }
    }
    Ok(image)
}

/// At most how many times its stored size a block's pixels can be after decompression by
/// `compression` (`None` for the methods without a small bound).
fn max_expansion(compression: exr::compression::Compression) -> Option<usize> {
    use exr::compression::Compression;
    match compression {
        Compression::Uncompressed => Some(1),
        // A run of at most 128 bytes is stored in 2.
        Compression::RLE => Some(64),
        // Deflate stores a 258-byte match in a few bits: at most about 1032 to 1.
        Compression::ZIP1 | Compression::ZIP16 => Some(1032),
        _ => None,
    }
}

/// Refuses a header that declares more pixel data than its compression can hold in a file of
/// `file_len` bytes, before the `exr` crate allocates for it: a 625-byte file whose data
/// window was 50 million pixels wide made it allocate 2.4 GB (found by fuzzing; see
/// FUZZING.md).
fn check_fits_in_file(
    header: &exr::meta::header::Header,
    file_len: usize,
) -> std::result::Result<(), String> {
    let Some(ratio) = max_expansion(header.compression) else {
        return Ok(());
    };
    // The largest level's pixels as if no channel were subsampled: an upper bound that cannot
    // panic (the crate's `total_pixel_bytes` divides by a channel's sampling, which a corrupt
    // header can make 0, and overflows).
    let pixel_bytes = header
        .layer_size
        .x()
        .saturating_mul(header.layer_size.y())
        .saturating_mul(header.channels.bytes_per_pixel);
    if pixel_bytes / ratio <= file_len {
        return Ok(());
    }
    Err(format!(
        "the header declares {}x{} pixels ({pixel_bytes} bytes), more than its compression \
         ({:?}, at most {ratio} to 1) can store in a file of {file_len} bytes: the file is \
         truncated or its header is corrupt",
        header.layer_size.x(),
        header.layer_size.y(),
        header.compression
    ))
}
