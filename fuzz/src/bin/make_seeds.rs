//! Not a fuzz target: writes the small generated seeds that `scripts/fuzz` adds to the
//! repository's own files: images in every format the readers take (PNG, EXR and PFM by the
//! library's own writer; Radiance HDR, which it cannot write, flat and run-length encoded).
//!
//! Usage: `make_seeds TARGET DIR` writes the seeds of TARGET's format into DIR.

use std::path::Path;

use radiosity::io::image_file::{Image, write_image};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, target, dir] = args.as_slice() else {
        eprintln!("usage: make_seeds TARGET DIR");
        std::process::exit(2);
    };
    let dir = Path::new(dir);
    let result = match target.as_str() {
        "png" | "exr" | "pfm" => write_images(dir, target),
        "hdr" => write_hdr(dir),
        _ => Ok(()),
    };
    if let Err(e) = result {
        eprintln!("make_seeds {target}: {e}");
        std::process::exit(1);
    }
}

/// A `width` × `height` image with a ramp in each channel (and one value above 1).
fn ramp(width: usize, height: usize) -> Image {
    let mut image = Image::new(width, height);
    for (i, pixel) in image.pixels.iter_mut().enumerate() {
        let t = i as f32 / (width * height) as f32;
        *pixel = [t, 1.0 - t, 0.25 + 2.0 * t];
    }
    image
}

fn write_images(dir: &Path, extension: &str) -> Result<(), Box<dyn std::error::Error>> {
    for (width, height) in [(1, 1), (3, 2), (8, 4)] {
        let path = dir.join(format!("ramp-{width}x{height}.{extension}"));
        write_image(&path, &ramp(width, height), 0.0)?;
    }
    Ok(())
}

fn write_hdr(dir: &Path) -> Result<(), Box<dyn std::error::Error>> {
    // Flat RGBE pixels, 2 × 2.
    let mut flat = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n-Y 2 +X 2\n".to_vec();
    for pixel in [
        [128u8, 64, 32, 129],
        [255, 0, 0, 128],
        [0, 255, 0, 127],
        [1, 2, 3, 140],
    ] {
        flat.extend_from_slice(&pixel);
    }
    std::fs::write(dir.join("flat-2x2.hdr"), flat)?;
    // New-style run-length encoding (scanlines of 8 to 32767 pixels), 8 × 2: a run and a
    // literal per component.
    let mut rle = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 8\n".to_vec();
    for _ in 0..2 {
        rle.extend_from_slice(&[2, 2, 0, 8]);
        for value in [100u8, 50, 25, 130] {
            rle.extend_from_slice(&[128 + 4, value]);
            rle.extend_from_slice(&[4, value, value / 2, value / 3, value / 4]);
        }
    }
    std::fs::write(dir.join("rle-8x2.hdr"), rle)?;
    Ok(())
}
