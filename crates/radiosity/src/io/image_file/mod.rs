//! Reading and writing rendered images.
//!
//! The renderer works in linear light (radiance per channel), so the in-memory [`Image`] is linear
//! `f32` RGB. What ends up on disk depends on the extension:
//!
//! - `.exr` (OpenEXR) and `.pfm` (portable float map) keep the linear values exactly, for
//!   comparisons against references and for further processing;
//! - `.png` is for looking at: the values are scaled by the exposure, clamped and encoded with the
//!   sRGB transfer curve to 8 bits, since that is what image viewers expect.
//!
//! Reading accepts the same formats plus Radiance `.hdr`, so that reference renders from other
//! programs can be loaded for comparison. Every decoder treats the file as untrusted: a truncated
//! or malformed file gives an [`Error::Image`] naming the file, never a panic, and sizes in headers
//! are checked before anything is allocated for them.

mod exr;
mod hdr;
mod pfm;
mod png;

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::atomic::{write_atomically, write_error};

// The film is the renderer's; this module reads and writes it.
pub use crate::render::film::Image;
pub use png::{linear_to_srgb, srgb_to_linear, tone_map_srgb8};

/// Largest image (in pixels) that the readers accept: 2^28 pixels, e.g. 16384 x 16384, which
/// needs 3 GiB as `f32` RGB. Guards against headers that claim absurd sizes.
const MAX_PIXELS: usize = 1 << 28;

/// Exposure in stops that images are written with unless one is asked for: none, the
/// radiance as it is (only PNG applies it; see [`write_image`]).
pub const DEFAULT_EXPOSURE: f32 = 0.0;

/// Image encodings, chosen by file extension: a format's name ([`ImageFormat::NAMES`]) is
/// its extension, and `.pic` is also Radiance HDR.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG: tone-mapped, sRGB, 8 bits per channel. Read back as linear.
    Png,
    /// OpenEXR: linear `f32` RGB.
    Exr,
    /// Portable float map: linear `f32` RGB, bottom-to-top rows.
    Pfm,
    /// Radiance RGBE (`.hdr`, `.pic`): read only, for reference images from other renderers.
    Hdr,
}

crate::error::names!(ImageFormat, "image format", {
    Png => "png",
    Exr => "exr",
    Pfm => "pfm",
    Hdr => "hdr",
});

impl ImageFormat {
    /// The format's full name, for messages ("OpenEXR"); [`ImageFormat::name`] is its
    /// extension.
    pub fn long_name(self) -> &'static str {
        match self {
            ImageFormat::Png => "PNG",
            ImageFormat::Exr => "OpenEXR",
            ImageFormat::Pfm => "PFM",
            ImageFormat::Hdr => "Radiance HDR",
        }
    }
}

/// The format for `path`, from its extension (case-insensitive).
///
/// Unknown or missing extensions are an [`Error::InvalidOption`], since the extension is the only
/// way the user chooses the output format.
pub fn format_from_path(path: &Path) -> Result<ImageFormat> {
    let Some(extension) = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
    else {
        return Err(Error::InvalidOption {
            problem: format!(
                "{}: the image file name has no extension, so the format is unknown",
                path.display()
            ),
            fix: "end the file name in .png (tone-mapped 8-bit), .exr or .pfm (linear float)"
                .into(),
        });
    };
    match extension.as_str() {
        // Radiance's other extension, which is no format's name.
        "pic" => Ok(ImageFormat::Hdr),
        other => other.parse().map_err(|_| Error::InvalidOption {
            problem: format!("{}: unknown image extension \".{other}\"", path.display()),
            fix: "use .png (tone-mapped 8-bit), .exr or .pfm (linear float); .hdr is also \
                  accepted for reading"
                .into(),
        }),
    }
}

/// Encodes `image` in `format` into memory, byte for byte what [`write_image`] writes to a
/// file of that format (for standard output); `name` names the output in errors.
pub fn encode_image(
    name: &Path,
    format: ImageFormat,
    image: &Image,
    exposure: f32,
) -> Result<Vec<u8>> {
    image.check_consistent(name)?;
    match format {
        ImageFormat::Png => png::encode_png(name, image, exposure),
        ImageFormat::Exr => {
            if i32::try_from(image.width).is_err() || i32::try_from(image.height).is_err() {
                return Err(too_large_to_write(name, image, format));
            }
            let mut bytes = std::io::Cursor::new(Vec::new());
            exr::write_exr(name, image, &mut bytes)?;
            Ok(bytes.into_inner())
        }
        ImageFormat::Pfm => {
            let mut bytes = Vec::new();
            pfm::write_pfm(image, &mut bytes)
                .map_err(|e| write_error(name, "writing the image", e))?;
            Ok(bytes)
        }
        ImageFormat::Hdr => Err(Error::InvalidOption {
            problem: format!(
                "{}: Radiance HDR can be read but not written",
                name.display()
            ),
            fix: "write exr or pfm for linear output (or png for viewing)".into(),
        }),
    }
}

/// Writes `image` to `path` in the format given by the extension:
/// PNG (tone-mapped sRGB 8-bit RGB, exposure applied), OpenEXR (linear `f32` RGB, exposure NOT
/// applied, ZIP compressed, lossless) or PFM (linear `f32`, exposure not applied).
///
/// The exposure only affects PNG because the float formats are for measurement: scaling them
/// would make them disagree with the simulation. The file is written atomically (see
/// [`crate::io::atomic`]), so a failed write leaves no partial image behind.
pub fn write_image(path: &Path, image: &Image, exposure: f32) -> Result<()> {
    let format = format_from_path(path)?;
    image.check_consistent(path)?;
    const ACTION: &str = "writing the image";
    match format {
        ImageFormat::Png => png::write_png(path, image, exposure, ACTION),
        ImageFormat::Exr => {
            // OpenEXR stores sizes as i32.
            if i32::try_from(image.width).is_err() || i32::try_from(image.height).is_err() {
                return Err(too_large_to_write(path, image, format));
            }
            write_atomically(path, ACTION, |writer| exr::write_exr(path, image, writer))
        }
        ImageFormat::Pfm => write_atomically(path, ACTION, |writer| {
            pfm::write_pfm(image, writer).map_err(|e| write_error(path, ACTION, e))
        }),
        ImageFormat::Hdr => Err(Error::InvalidOption {
            problem: format!(
                "{}: Radiance HDR can be read but not written",
                path.display()
            ),
            fix: "write .exr or .pfm for linear output (or .png for viewing)".into(),
        }),
    }
}

fn too_large_to_write(path: &Path, image: &Image, format: ImageFormat) -> Error {
    Error::Image {
        path: path.to_path_buf(),
        message: format!(
            "a {}x{} image is too large for {}; render a smaller image",
            image.width,
            image.height,
            format.long_name()
        ),
    }
}

/// Reads an image into linear RGB, the format chosen by the extension:
///
/// - OpenEXR: the first layer with R, G and B channels (any of `f16`, `f32`, `u32`), placed in
///   the display window (pixels of the data window outside it are dropped, display pixels
///   without data are black);
/// - PFM: colour `PF` and grey `Pf` (grey is copied to all three channels), either endianness;
///   the scale's magnitude is ignored, as most writers put 1 there;
/// - PNG: 8 or 16 bits, any colour type (grey is copied, alpha is ignored), decoded from sRGB to
///   linear; gamma or colour-profile chunks are ignored;
/// - Radiance HDR: `32-bit_rle_rgbe` pixels, flat or run-length encoded, any orientation without
///   transposition; divided by the header's `EXPOSURE` to give the original radiance. The
///   header is read here, the pixels by the `image` crate's decoder.
///
/// Missing or unreadable files are [`Error::Io`]; files that cannot be decoded are
/// [`Error::Image`], both naming the file.
pub fn read_image(path: &Path) -> Result<Image> {
    let format = format_from_path(path)?;
    let bytes = super::input::read_regular_file(path).map_err(|source| {
        let fix = match source.kind() {
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::OutOfMemory => {
                super::input::fix_for(&source).unwrap_or("check the path")
            }
            std::io::ErrorKind::NotFound => "check the path: no file exists there",
            std::io::ErrorKind::PermissionDenied => "check that the file is readable",
            std::io::ErrorKind::IsADirectory => "give the path of an image file, not a directory",
            _ => "check the path and that the file is readable",
        };
        Error::Io {
            path: path.to_path_buf(),
            action: "reading the image",
            fix,
            source,
        }
    })?;
    let decoded = match format {
        ImageFormat::Png => png::decode_png(&bytes),
        ImageFormat::Exr => exr::decode_exr(&bytes),
        ImageFormat::Pfm => pfm::decode_pfm(&bytes),
        ImageFormat::Hdr => hdr::decode_hdr(&bytes),
    };
    decoded.map_err(|problem| {
        let hint = match sniff(&bytes) {
            Some(actual) if actual != format => format!(
                " The content looks like {} instead: rename the file to match.",
                actual.long_name()
            ),
            _ => format!(
                " Check that it is a complete {} file (not truncated); re-export it if needed.",
                format.long_name()
            ),
        };
        Error::Image {
            path: path.to_path_buf(),
            message: format!("cannot read as {}: {problem}.{hint}", format.long_name()),
        }
    })
}

/// Guesses the format from the first bytes, for a better message when the extension lies.
fn sniff(bytes: &[u8]) -> Option<ImageFormat> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some(ImageFormat::Png)
    } else if bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
        Some(ImageFormat::Exr)
    } else if bytes.starts_with(b"PF") || bytes.starts_with(b"Pf") {
        Some(ImageFormat::Pfm)
    } else if bytes.starts_with(b"#?") {
        Some(ImageFormat::Hdr)
    } else {
        None
    }
}

/// Checks a size from a file header and returns the pixel count.
fn checked_size(width: usize, height: usize) -> std::result::Result<usize, String> {
    if width == 0 || height == 0 {
        return Err(format!("the image has zero size ({width}x{height})"));
    }
    match width.checked_mul(height) {
        Some(n) if n <= MAX_PIXELS => Ok(n),
        _ => Err(format!(
            "the header claims {width}x{height} pixels, more than the {MAX_PIXELS} this program \
             reads"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A fresh, empty directory for one test (tests run in parallel).
    fn scratch_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "radiosity-image-test-{}-{}",
            name,
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create the test directory");
        dir
    }

    /// A small image with varied values, including some outside [0, 1].
    fn test_image(width: usize, height: usize) -> Image {
        let mut image = Image::new(width, height);
        for y in 0..height {
            for x in 0..width {
                let t = (y * width + x) as f32;
                image.set(
                    x,
                    y,
                    [
                        x as f32 / width as f32 * 1.3,
                        (t * 0.618_034).fract() * 0.9 + 1e-4,
                        ((t * 0.37).sin() * 2.0).abs() * 0.7,
                    ],
                );
            }
        }
        image
    }

    #[test]
    fn image_accessors_and_mean() {
        let mut image = Image::new(3, 2);
        assert_eq!(image.pixels.len(), 6);
        assert_eq!(image.get(2, 1), [0.0; 3]);
        image.set(2, 1, [6.0, 12.0, 18.0]);
        assert_eq!(image.get(2, 1), [6.0, 12.0, 18.0]);
        assert_eq!(image.pixels[5], [6.0, 12.0, 18.0]);
        assert_eq!(image.mean(), [1.0, 2.0, 3.0]);
        assert_eq!(Image::new(0, 5).mean(), [0.0; 3]);
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn get_past_the_row_end_panics() {
        Image::new(3, 2).get(3, 0);
    }

    #[test]
    fn format_by_extension() {
        let f = |p: &str| format_from_path(Path::new(p));
        assert_eq!(f("a/b.png").ok(), Some(ImageFormat::Png));
        assert_eq!(f("B.PNG").ok(), Some(ImageFormat::Png));
        assert_eq!(f("x.Exr").ok(), Some(ImageFormat::Exr));
        assert_eq!(f("x.pfm").ok(), Some(ImageFormat::Pfm));
        assert_eq!(f("x.hdr").ok(), Some(ImageFormat::Hdr));
        assert_eq!(f("x.PIC").ok(), Some(ImageFormat::Hdr));
        // Each format's name is its extension.
        for format in ImageFormat::ALL {
            let path = format!("x.{format}");
            assert_eq!(f(&path).ok(), Some(*format), "{path}");
        }
    }

    #[test]
    fn the_format_names_round_trip_and_an_unknown_one_lists_them() {
        crate::error::names_round_trip(ImageFormat::ALL, ImageFormat::NAMES);
        assert_eq!(
            "tiff".parse::<ImageFormat>().unwrap_err().to_string(),
            "unknown image format \"tiff\"; use one of: png, exr, pfm, hdr"
        );
    }

    #[test]
    fn unknown_extension_is_an_invalid_option() {
        for name in ["out.jpg", "out", "out.png.bak"] {
            match format_from_path(Path::new(name)) {
                Err(Error::InvalidOption { problem, fix }) => {
                    assert!(problem.contains(name), "{problem}");
                    for ext in [".png", ".exr", ".pfm"] {
                        assert!(fix.contains(ext), "{fix}");
                    }
                }
                other => panic!("{name}: expected InvalidOption, got {other:?}"),
            }
        }
        let dir = scratch_dir("unknown-ext");
        let err = write_image(&dir.join("out.tiff"), &Image::new(1, 1), 0.0)
            .expect_err("unknown extension must fail");
        assert!(matches!(err, Error::InvalidOption { .. }), "{err:?}");
        assert!(std::fs::read_dir(&dir).expect("list").next().is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn srgb_curve_known_points() {
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        // The two segments meet at 0.0031308 -> 0.04045.
        assert!((linear_to_srgb(0.003_130_8) - 0.040_45).abs() < 1e-6);
        assert!((linear_to_srgb(0.003_130_9) - 0.040_45).abs() < 1e-5);
        assert!((linear_to_srgb(0.18) - 0.461_356).abs() < 1e-5);
        for i in 0..=1000 {
            let x = i as f32 / 1000.0;
            assert!((srgb_to_linear(linear_to_srgb(x)) - x).abs() < 1e-5, "{x}");
        }
    }

    #[test]
    fn tone_mapping_known_points() {
        let mut image = Image::new(6, 1);
        image.set(0, 0, [0.0, 1.0, 0.003_130_8]);
        image.set(1, 0, [2.0, -1.0, 0.5]);
        image.set(2, 0, [f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
        image.set(3, 0, [0.25, 0.5, 0.18]);
        image.set(4, 0, [1e30, f32::MAX, f32::MIN_POSITIVE]);
        let bytes = tone_map_srgb8(&image, 0.0);
        assert_eq!(bytes.len(), 18);
        assert_eq!(bytes[0], 0);
        assert_eq!(bytes[1], 255);
        // Linear segment: 12.92 * 0.0031308 * 255 = 10.31.
        assert_eq!(bytes[2], 10);
        // Above 1 clamps to white, below 0 to black.
        assert_eq!(&bytes[3..5], &[255, 0]);
        // 0.5 -> 0.7353569 -> 187.5 -> 188.
        assert_eq!(bytes[5], 188);
        // Non-finite values become black.
        assert_eq!(&bytes[6..9], &[0, 0, 0]);
        // 0.18 -> 0.4613561 -> 117.6 -> 118.
        assert_eq!(bytes[11], 118);
        assert_eq!(&bytes[12..15], &[255, 255, 0]);
        assert_eq!(&bytes[15..18], &[0, 0, 0]);

        // Exposure +1 doubles before the curve: 0.25 -> 0.5 and 0.5 -> 1.0.
        let brighter = tone_map_srgb8(&image, 1.0);
        assert_eq!(brighter[9], bytes[10]);
        assert_eq!(brighter[10], 255);
        assert_eq!(
            brighter[2],
            (linear_to_srgb(2.0 * 0.003_130_8) * 255.0).round() as u8
        );
        // Exposure -1 halves: 1.0 -> 0.5.
        let darker = tone_map_srgb8(&image, -1.0);
        assert_eq!(darker[1], 188);
        // A huge exposure on zero must not turn into NaN-white.
        assert_eq!(tone_map_srgb8(&image, 1000.0)[0], 0);
    }

    #[test]
    fn png_round_trip() {
        let dir = scratch_dir("png");
        let path = dir.join("out.png");
        let mut image = test_image(37, 23);
        image.set(0, 0, [f32::NAN, f32::INFINITY, -2.0]);
        let exposure = 0.5;
        write_image(&path, &image, exposure).expect("write PNG");
        let back = read_image(&path).expect("read PNG");
        assert_eq!((back.width, back.height), (37, 23));
        let mapped = tone_map_srgb8(&image, exposure);
        for (i, pixel) in back.pixels.iter().enumerate() {
            for c in 0..3 {
                let expected = f32::from(mapped[i * 3 + c]) / 255.0;
                let again = linear_to_srgb(pixel[c]);
                assert!(
                    (again - expected).abs() <= 1.0 / 255.0,
                    "pixel {i} channel {c}: {again} vs {expected}"
                );
                assert!((pixel[c] - srgb_to_linear(expected)).abs() < 1e-6);
            }
        }
        assert_eq!(back.get(0, 0), [0.0, 0.0, 0.0]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn png_16_bit_and_grey_are_read() {
        use ::image::ImageEncoder as _;
        let dir = scratch_dir("png16");
        // 16-bit RGB: 2x1, samples chosen to land on exact sRGB values.
        let samples: [u16; 6] = [0, 65535, 32768, 65535, 0, 1000];
        let raw: Vec<u8> = samples.iter().flat_map(|s| s.to_ne_bytes()).collect();
        let mut png = Vec::new();
        ::image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&raw, 2, 1, ::image::ExtendedColorType::Rgb16)
            .expect("encode 16-bit PNG");
        let path = dir.join("sixteen.png");
        std::fs::write(&path, &png).expect("write");
        let image = read_image(&path).expect("read 16-bit PNG");
        assert_eq!((image.width, image.height), (2, 1));
        for (got, &s) in image.pixels.iter().flatten().zip(samples.iter()) {
            let expected = srgb_to_linear(f32::from(s) / 65535.0);
            assert!((got - expected).abs() < 1e-6, "{got} vs {expected}");
        }

        // 8-bit grey with alpha: grey copied to all channels, alpha ignored.
        let mut png = Vec::new();
        ::image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&[255, 10, 0, 255], 2, 1, ::image::ExtendedColorType::La8)
            .expect("encode grey PNG");
        let path = dir.join("grey.png");
        std::fs::write(&path, &png).expect("write");
        let image = read_image(&path).expect("read grey PNG");
        assert_eq!(image.pixels, vec![[1.0; 3], [0.0; 3]]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Bit patterns, so that NaN payloads and signed zeros count too.
    fn bits(image: &Image) -> Vec<[u32; 3]> {
        image.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
    }

    /// Values that a lossy path would change: tiny, huge, negative, non-finite, subnormal.
    fn awkward_image() -> Image {
        let mut image = test_image(19, 11);
        image.set(0, 0, [f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
        image.set(1, 0, [-0.0, f32::MIN_POSITIVE / 8.0, f32::MAX]);
        image.set(2, 0, [-3.5, 1e-30, 123_456.79]);
        image.set(18, 10, [0.1, 0.2, 0.3]);
        image
    }

    #[test]
    fn exr_round_trip_is_bit_exact() {
        let dir = scratch_dir("exr");
        let path = dir.join("out.exr");
        let image = awkward_image();
        // The exposure must not affect linear output.
        write_image(&path, &image, 3.0).expect("write EXR");
        let back = read_image(&path).expect("read EXR");
        assert_eq!((back.width, back.height), (image.width, image.height));
        assert_eq!(bits(&back), bits(&image));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn exr_f16_and_display_window_are_read() {
        use ::exr::prelude::{
            Encoding, Layer, LayerAttributes, SpecificChannels, Vec2, WritableImage as _, f16,
        };
        let dir = scratch_dir("exr16");
        let path = dir.join("half.exr");
        // A 3x2 data window at (1, 1) inside a 4x4 display window at (0, 0).
        let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
            let v = (p.y() * 3 + p.x()) as f32;
            (f16::from_f32(v), f16::from_f32(0.5), f16::from_f32(-v))
        });
        let attributes = LayerAttributes {
            layer_position: Vec2(1, 1),
            ..LayerAttributes::default()
        };
        let layer = Layer::new((3, 2), attributes, Encoding::UNCOMPRESSED, channels);
        let mut file = ::exr::prelude::Image::from_layer(layer);
        file.attributes.display_window.position = Vec2(0, 0);
        file.attributes.display_window.size = Vec2(4, 4);
        file.write().to_file(&path).expect("write test EXR");

        let image = read_image(&path).expect("read f16 EXR");
        assert_eq!((image.width, image.height), (4, 4));
        assert_eq!(image.get(0, 0), [0.0; 3]);
        assert_eq!(image.get(1, 1), [0.0, 0.5, -0.0]);
        assert_eq!(image.get(3, 2), [5.0, 0.5, -5.0]);
        assert_eq!(image.get(3, 3), [0.0; 3]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn exr_without_rgb_names_the_channels() {
        use ::exr::prelude::WritableImage as _;
        use ::exr::prelude::{Encoding, Layer, LayerAttributes, SpecificChannels, Vec2};
        let dir = scratch_dir("exr-y");
        let path = dir.join("luma.exr");
        let channels = SpecificChannels::build()
            .with_channel("Y")
            .with_pixel_fn(|_: Vec2<usize>| (1.0f32,));
        let layer = Layer::new(
            (2, 2),
            LayerAttributes::default(),
            Encoding::UNCOMPRESSED,
            channels,
        );
        ::exr::prelude::Image::from_layer(layer)
            .write()
            .to_file(&path)
            .expect("write test EXR");
        match read_image(&path) {
            Err(Error::Image { message, .. }) => assert!(message.contains("Y"), "{message}"),
            other => panic!("expected Error::Image, got {other:?}"),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn pfm_round_trip_is_bit_exact() {
        let dir = scratch_dir("pfm");
        let path = dir.join("out.pfm");
        let image = awkward_image();
        write_image(&path, &image, -2.0).expect("write PFM");
        let bytes = std::fs::read(&path).expect("read back");
        assert!(bytes.starts_with(b"PF\n19 11\n-1.0\n"));
        assert_eq!(bytes.len(), 14 + 19 * 11 * 12);
        // Bottom row first: the last pixel of the last row sits at the end of the first file row.
        let at = 14 + 18 * 12;
        assert_eq!(&bytes[at..at + 4], &0.1f32.to_le_bytes());
        let back = read_image(&path).expect("read PFM");
        assert_eq!(bits(&back), bits(&image));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn pfm_big_endian_and_grey() {
        let dir = scratch_dir("pfm-be");
        // Grey, big-endian, 2x2: file rows bottom (3, 4) then top (1, 2).
        let mut bytes = b"Pf\n2 2\n1.0\n".to_vec();
        for v in [3.0f32, 4.0, 1.0, 2.0] {
            bytes.extend_from_slice(&v.to_be_bytes());
        }
        let path = dir.join("grey.pfm");
        std::fs::write(&path, &bytes).expect("write");
        let image = read_image(&path).expect("read grey PFM");
        assert_eq!(image.pixels, vec![[1.0; 3], [2.0; 3], [3.0; 3], [4.0; 3]]);

        // Colour, big-endian, Windows line ends.
        let mut bytes = b"PF\r\n1 1\r\n1\r\n".to_vec();
        for v in [0.25f32, 0.5, 0.75] {
            bytes.extend_from_slice(&v.to_be_bytes());
        }
        let path = dir.join("colour.pfm");
        std::fs::write(&path, &bytes).expect("write");
        let image = read_image(&path).expect("read colour PFM");
        assert_eq!(image.pixels, vec![[0.25, 0.5, 0.75]]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A Radiance RGBE scanline with the "new" run-length encoding, from RGBE pixels.
    fn rle_scanline(pixels: &[[u8; 4]]) -> Vec<u8> {
        let width = pixels.len();
        let mut out = vec![2, 2, (width >> 8) as u8, (width & 0xff) as u8];
        for c in 0..4 {
            let values: Vec<u8> = pixels.iter().map(|p| p[c]).collect();
            let mut x = 0;
            while x < width {
                let mut run = 1;
                while x + run < width && run < 127 && values[x + run] == values[x] {
                    run += 1;
                }
                if run >= 3 {
                    out.extend_from_slice(&[128 + run as u8, values[x]]);
                    x += run;
                } else {
                    let n = (width - x).min(128).min(2);
                    out.push(n as u8);
                    out.extend_from_slice(&values[x..x + n]);
                    x += n;
                }
            }
        }
        out
    }

    #[test]
    fn hdr_flat_rle_and_exposure() {
        let dir = scratch_dir("hdr");
        // RGBE (128, 64, 32, 129) = (1.0, 0.5, 0.25); (0, 0, 0, 0) = black.
        let one = [128u8, 64, 32, 129];
        let black = [0u8; 4];
        // Row 0 (first in the file): new RLE, 10 pixels, the last black.
        // Row 1: flat and old RLE (black, one, then "repeat the previous pixel 8 times").
        let mut row0 = vec![one; 10];
        row0[9] = black;
        let file = |resolution: &str| {
            let mut bytes = format!(
                "#?RADIANCE\n# made by a test\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=2\n\n\
                 {resolution}\n"
            )
            .into_bytes();
            bytes.extend(rle_scanline(&row0));
            bytes.extend_from_slice(&black);
            bytes.extend_from_slice(&one);
            bytes.extend_from_slice(&[1, 1, 1, 8]);
            bytes
        };
        let path = dir.join("test.hdr");
        let bytes = file("-Y 2 +X 10");
        std::fs::write(&path, &bytes).expect("write");
        let image = read_image(&path).expect("read HDR");
        assert_eq!((image.width, image.height), (10, 2));
        // EXPOSURE=2: stored values are twice the radiance.
        assert_eq!(image.get(0, 0), [0.5, 0.25, 0.125]);
        assert_eq!(image.get(9, 0), [0.0; 3]);
        assert_eq!(image.get(0, 1), [0.0; 3]);
        assert_eq!(image.get(9, 1), [0.5, 0.25, 0.125]);

        // Bottom-up rows and right-to-left columns are flipped into place.
        std::fs::write(&path, file("+Y 2 -X 10")).expect("write");
        let flipped = read_image(&path).expect("read flipped HDR");
        for y in 0..2 {
            for x in 0..10 {
                assert_eq!(flipped.get(x, y), image.get(9 - x, 1 - y), "({x}, {y})");
            }
        }
        std::fs::write(&path, file("+X 10 -Y 2")).expect("write");
        assert!(matches!(read_image(&path), Err(Error::Image { .. })));

        // Every truncation is an error, never a panic.
        for len in 0..bytes.len() {
            std::fs::write(&path, &bytes[..len]).expect("write");
            assert!(read_image(&path).is_err(), "truncated to {len} bytes");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The decoded values are the RGBE formula evaluated in f64 and rounded once to f32 (what
    /// this reader computed before it used the `image` crate's decoder), for run-length and
    /// flat scanlines, every exponent, and an exposure that is not a power of two.
    #[test]
    fn hdr_pixels_match_the_rgbe_formula() {
        let dir = scratch_dir("hdr-formula");
        let (width, height) = (300usize, 40usize);
        let mut state = 0x2545_f491_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state >> 8) as u8
        };
        let mut rgbe = vec![[0u8; 4]; width * height];
        for (i, p) in rgbe.iter_mut().enumerate() {
            *p = [next(), next(), next(), (i % 256) as u8];
            // Runs, so that the run-length paths are taken.
            if i % 50 > 30 {
                *p = [7, 8, 9, 130];
            }
        }
        // Flat rows (the odd ones) must not start with (2, 2, x, _): it reads as a run-length
        // marker.
        for row in (1..height).step_by(2) {
            if rgbe[row * width][..2] == [2, 2] {
                rgbe[row * width][0] = 3;
            }
        }
        let exposure = 0.7f64;
        for (name, resolution) in [("down.hdr", "-Y 40 +X 300"), ("up.hdr", "+Y 40 -X 300")] {
            let mut bytes = format!(
                "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE={exposure}\n\n{resolution}\n"
            )
            .into_bytes();
            for (row, pixels) in rgbe.chunks_exact(width).enumerate() {
                if row % 2 == 0 {
                    bytes.extend(rle_scanline(pixels));
                } else {
                    bytes.extend(pixels.iter().flatten());
                }
            }
            let path = dir.join(name);
            std::fs::write(&path, &bytes).expect("write");
            let image = read_image(&path).expect("read HDR");
            assert_eq!((image.width, image.height), (width, height));
            let flip = name == "up.hdr";
            for y in 0..height {
                for x in 0..width {
                    let (fx, fy) = if flip {
                        (width - 1 - x, height - 1 - y)
                    } else {
                        (x, y)
                    };
                    let p = rgbe[fy * width + fx];
                    let expected = if p[3] == 0 {
                        [0.0f32; 3]
                    } else {
                        let f = 2f64.powi(i32::from(p[3]) - 136) * (1.0 / exposure);
                        [0, 1, 2].map(|c| (f64::from(p[c]) * f) as f32)
                    };
                    let got = image.get(x, y);
                    assert_eq!(
                        got.map(f32::to_bits),
                        expected.map(f32::to_bits),
                        "{name} ({x}, {y}): {got:?} vs {expected:?}"
                    );
                }
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Old-style run markers (1, 1, 1, n) count in base 256 when consecutive; a long chain of
    /// them must be an error, never an overflow.
    #[test]
    fn hdr_long_chains_of_old_runs_are_an_error() {
        let dir = scratch_dir("hdr-runs");
        let path = dir.join("runs.hdr");
        let mut bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 4\n".to_vec();
        bytes.extend_from_slice(&[9, 9, 9, 130]);
        for _ in 0..12 {
            bytes.extend_from_slice(&[1, 1, 1, 0]);
        }
        std::fs::write(&path, &bytes).expect("write");
        assert!(matches!(read_image(&path), Err(Error::Image { .. })));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn truncated_and_malformed_files_are_errors() {
        let dir = scratch_dir("truncated");
        let image = test_image(16, 9);
        for name in ["t.png", "t.exr", "t.pfm"] {
            let path = dir.join(name);
            write_image(&path, &image, 0.0).expect("write");
            let full = std::fs::read(&path).expect("read back");
            let cut = dir.join(format!("cut-{name}"));
            // Every prefix (the whole file is small): no panic, and an error whenever the
            // decoder cannot have all pixels.
            for len in 0..full.len() {
                std::fs::write(&cut, &full[..len]).expect("write");
                match read_image(&cut) {
                    Err(Error::Image { path, message }) => {
                        assert_eq!(path, cut);
                        assert!(!message.is_empty());
                    }
                    Err(other) => panic!("{name} cut to {len}: unexpected {other:?}"),
                    // PNG may end in optional chunks; EXR's trailer is not needed.
                    Ok(read) => assert!(
                        len > full.len() - 16 && read.pixels.len() == image.pixels.len(),
                        "{name} cut to {len} bytes read as {}x{}",
                        read.width,
                        read.height
                    ),
                }
            }
            // Flipped bytes in the header and body: errors or (for body bytes) other pixels.
            for i in (0..full.len()).step_by(7) {
                let mut corrupt = full.clone();
                corrupt[i] ^= 0xA5;
                std::fs::write(&cut, &corrupt).expect("write");
                let _ = read_image(&cut);
            }
        }
        let cases: [(&str, &[u8]); 8] = [
            ("zero.pfm", b"PF\n0 0\n-1.0\n"),
            ("huge.pfm", b"PF\n4000000000 4000000000\n-1.0\n"),
            ("scale.pfm", b"PF\n1 1\n0\n\0\0\0\0\0\0\0\0\0\0\0\0"),
            ("words.pfm", b"PF\nwide tall\n-1\n"),
            ("garbage.exr", b"this is not an exr file at all"),
            ("garbage.png", b"\x89PNG\r\n\x1a\nnot really"),
            (
                "zero.hdr",
                b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 0\n",
            ),
            ("huge.hdr", b"#?RADIANCE\n\n-Y 99999999 +X 99999999\n"),
        ];
        for (name, bytes) in cases {
            let path = dir.join(name);
            std::fs::write(&path, bytes).expect("write");
            assert!(
                matches!(read_image(&path), Err(Error::Image { .. })),
                "{name} must give Error::Image"
            );
        }
        let empty = dir.join("empty.exr");
        std::fs::write(&empty, b"").expect("write");
        assert!(matches!(read_image(&empty), Err(Error::Image { .. })));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn wrong_extension_is_explained() {
        let dir = scratch_dir("sniff");
        let path = dir.join("really-a-png.exr");
        let png = dir.join("x.png");
        write_image(&png, &test_image(2, 2), 0.0).expect("write");
        std::fs::rename(&png, &path).expect("rename");
        match read_image(&path) {
            Err(Error::Image { message, .. }) => assert!(message.contains("PNG"), "{message}"),
            other => panic!("expected Error::Image, got {other:?}"),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn missing_file_is_an_io_error() {
        let path = Path::new("/nonexistent-radiosity-dir/missing.exr");
        match read_image(path) {
            Err(Error::Io {
                path: p,
                fix,
                action,
                ..
            }) => {
                assert_eq!(p, path);
                assert_eq!(action, "reading the image");
                assert!(fix.contains("check the path"), "{fix}");
            }
            other => panic!("expected Error::Io, got {other:?}"),
        }
    }

    #[test]
    fn invalid_images_are_not_written() {
        let dir = scratch_dir("invalid");
        let path = dir.join("zero.png");
        assert!(matches!(
            write_image(&path, &Image::new(0, 4), 0.0),
            Err(Error::Image { .. })
        ));
        let broken = Image {
            width: 4,
            height: 4,
            pixels: vec![[0.0; 3]; 3],
        };
        assert!(matches!(
            write_image(&dir.join("broken.exr"), &broken, 0.0),
            Err(Error::Image { .. })
        ));
        assert!(matches!(
            write_image(&dir.join("out.hdr"), &Image::new(1, 1), 0.0),
            Err(Error::InvalidOption { .. })
        ));
        assert!(std::fs::read_dir(&dir).expect("list").next().is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn write_to_missing_directory_is_an_io_error() {
        let path = Path::new("/nonexistent-radiosity-dir/out.png");
        match write_image(path, &Image::new(2, 2), 0.0) {
            Err(Error::Io { path: p, .. }) => assert_eq!(p, path),
            other => panic!("expected Error::Io, got {other:?}"),
        }
    }

    #[test]
    fn reference_exr_from_mitsuba() {
        let path = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/reference/cornell_mitsuba_256.exr"
        ));
        let image = read_image(path).expect("read the reference EXR");
        assert_eq!((image.width, image.height), (256, 256));
        let mean = image.mean();
        let expected = [
            0.196_543_142_199_516_3,
            0.127_522_379_159_927_37,
            0.036_428_969_353_437_424,
        ];
        for c in 0..3 {
            assert!(
                (mean[c] - expected[c]).abs() < 1e-4,
                "channel {c}: mean {} vs {}",
                mean[c],
                expected[c]
            );
        }
        assert!(
            image
                .pixels
                .iter()
                .flatten()
                .all(|v| v.is_finite() && *v >= 0.0)
        );
    }
}
