//! Comparing a render with a reference image: the numbers behind `radiosity compare`.
//!
//! Users validate the engine against their own renderer, so the measures here are the ones that
//! survive a change of exposure convention and of image size: errors *relative to the
//! reference's mean*, never to each pixel's own value (a per-pixel ratio explodes in shadows and
//! on black background, where a path tracer's noise is largest and tells nothing about bias).
//!
//! Throughout, `A` is the image under test and `B` the reference; `N = width · height`; sums run
//! over all pixels `p` and, where said, over the channels `c ∈ {r, g, b}`:
//!
//! - **relative MAE** of channel `c` = `(1/N Σ_p |A_pc − B_pc|) / (1/N Σ_p B_pc)`; **overall** =
//!   the sum over channels of the numerators divided by the sum over channels of the
//!   denominators, which is the same statistic taken over all `3N` samples with the channels
//!   pooled, so that each channel weighs in proportion to its mean;
//! - **relative RMSE** of channel `c` = `sqrt(1/N Σ_p (A_pc − B_pc)²) / (1/N Σ_p B_pc)`;
//!   **overall** = the same over all `3N` samples pooled:
//!   `sqrt(1/(3N) Σ_pc (A_pc − B_pc)²) / (1/(3N) Σ_pc B_pc)`. (Both overall values reduce to the
//!   per-channel value when the three channels agree.)
//! - **tiles**: the image cut into `tile × tile` blocks from the top-left, the partial blocks at
//!   the right and bottom edges included; see [`Tile`] for the error of one and the ranking.
//!
//! A channel whose reference mean is not positive (a black channel) has no relative error: it is
//! `None` (`null` in JSON). The overall values exist as long as the reference is not black in
//! every channel; a reference that is black everywhere is an error, since nothing can be
//! relative to it.
//!
//! Nothing here prints: the command-line program formats a [`Comparison`] as text or JSON.

use std::cmp::Ordering;
use std::path::Path;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::io::atomic::{write_atomically, write_error};
use crate::io::image_file::Image;
#[cfg(test)]
use crate::tools::legend::PANEL_INK;
use crate::tools::legend::{self, PANEL_BACKGROUND, legend_scale};

// The image type and the colour map moved to [`crate::tools::legend`]; they stay reachable
// here, where callers first found them.
pub use crate::tools::legend::{Rgb8Image, colour_map};

/// Tile size in pixels of the worst-tiles list, unless another is asked for (`radiosity
/// compare --tile`).
pub const DEFAULT_TILE: usize = 4;

/// How many of the worst tiles are listed, unless another count is asked for (`radiosity
/// compare --worst`).
pub const DEFAULT_WORST: usize = 5;

/// Rec. 709 / sRGB luminance weights of linear R, G, B, used for the tiles' mean luminance.
pub const LUMINANCE: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// The relative error at which the difference image reaches the top of its colour map: 0.5,
/// i.e. 50 % of the reference's mean (summed over channels).
///
/// A fixed scale rather than a percentile of the image, so that two difference images (before
/// and after a change to the engine) can be compared by eye: the same colour means the same
/// error. Larger errors are clipped to the top colour.
pub const DIFFERENCE_TOP: f64 = 0.5;

/// The figures of one comparison of `A` (under test) with `B` (reference); see the module
/// documentation for the exact definitions.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// Width of both images, pixels.
    pub width: usize,
    /// Height of both images, pixels.
    pub height: usize,
    /// The tile size in pixels that [`Comparison::worst_tiles`] were cut with.
    pub tile_size: usize,
    /// Relative mean absolute error per channel (r, g, b), as a fraction (0.01 = 1 %); `None`
    /// for a channel whose reference mean is not positive.
    pub relative_mae: [Option<f64>; 3],
    /// Sum over channels of mean |A − B| divided by the sum over channels of mean B.
    pub relative_mae_overall: f64,
    /// Relative root-mean-square error per channel, as a fraction; `None` for a black channel.
    pub relative_rmse: [Option<f64>; 3],
    /// RMSE over all samples of all channels, divided by the mean of all samples of B.
    pub relative_rmse_overall: f64,
    /// Mean of each channel of A (linear radiance).
    pub mean_a: [f64; 3],
    /// Mean of each channel of B (linear radiance).
    pub mean_b: [f64; 3],
    /// The tiles that differ most, worst first; at most the `worst` asked for, and only tiles
    /// that differ at all (identical images list none).
    pub worst_tiles: Vec<Tile>,
}

/// One `tile × tile` block of the image (smaller at the right and bottom edges).
///
/// Its error is **per-channel summed**, like the overall MAE: `relative_error` =
/// `Σ_c mean_tile |A − B|_c / Σ_c mean_tile B_c`. Summing rather than weighting by luminance
/// keeps a tile's figure on the same footing as the overall one, and does not hide an error in
/// the blue channel (luminance weight 0.07) of a blue-lit scene.
///
/// Ranking, worst first: tiles with a positive reference sum by `relative_error`, larger
/// first; then the tiles whose reference is black (`Σ_c mean_tile B_c ≤ 0`, so `relative_error`
/// is `None`) by `absolute_error`, larger first. Black-reference tiles come last because their
/// relative error is infinite for any difference at all: listed first, a slight bleed of a
/// pixel filter onto black background would push every real error out of the list. (Their
/// differences still count in the overall MAE and RMSE, and show in the difference image.)
/// Ties go to the larger absolute error, then to the tile nearer the top-left, so the list is
/// deterministic. Tiles with no difference at all are not listed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Tile {
    /// Column of the tile's top-left pixel.
    pub x: usize,
    /// Row of the tile's top-left pixel (row 0 is the top).
    pub y: usize,
    /// The tile's width in pixels (smaller than the tile size at the right edge).
    pub width: usize,
    /// The tile's height in pixels (smaller than the tile size at the bottom edge).
    pub height: usize,
    /// `Σ_c mean |A − B|_c / Σ_c mean B_c` over the tile, as a fraction; `None` where the
    /// reference is black over the tile.
    pub relative_error: Option<f64>,
    /// `Σ_c mean |A − B|_c` over the tile (radiance, summed over channels).
    pub absolute_error: f64,
    /// Mean luminance ([`LUMINANCE`]) of A over the tile.
    pub mean_a_luminance: f64,
    /// Mean luminance of B over the tile.
    pub mean_b_luminance: f64,
}

/// Per-channel sums over a set of pixels, in `f64` so that large images keep their precision.
#[derive(Clone, Copy, Default)]
struct Sums {
    abs: [f64; 3],
    sq: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
}

impl Sums {
    fn add(&mut self, other: &Sums) {
        for c in 0..3 {
            self.abs[c] += other.abs[c];
            self.sq[c] += other.sq[c];
            self.a[c] += other.a[c];
            self.b[c] += other.b[c];
        }
    }
}

/// Compares `a` (the image under test) with `b` (the reference).
///
/// `tile` is the side of the blocks of [`Comparison::worst_tiles`], `worst` how many of them to
/// keep. Errors ([`Error::InvalidOption`]): different sizes, an empty image, a non-finite pixel
/// (naming the image and the pixel: an average over NaN is meaningless, and hiding it would hide
/// a renderer bug), a tile size of 0, or a reference that is black in every channel.
pub fn compare(a: &Image, b: &Image, tile: usize, worst: usize) -> Result<Comparison> {
    if tile == 0 {
        return Err(Error::InvalidOption {
            problem: "a tile size of 0 pixels cuts the image into nothing".into(),
            fix: "give a tile size of at least 1 pixel".into(),
        });
    }
    check_pair(a, b)?;
    let width = a.width;
    let n = (a.width * a.height) as f64;
    // A tile larger than the image is the whole image (and keeps width × tile from overflowing).
    let tile = tile.min(a.width.max(a.height));

    // Bands of `tile` rows, processed in parallel; each keeps only its own worst tiles, so
    // memory stays bounded even for `--tile 1` on a huge image. Merging in band order keeps the
    // sums (and so the printed digits) independent of the number of threads.
    let band = width * tile;
    let bands: Vec<(Sums, Vec<Tile>)> = a
        .pixels
        .par_chunks(band)
        .zip(b.pixels.par_chunks(band))
        .enumerate()
        .map(|(index, (rows_a, rows_b))| band_stats(rows_a, rows_b, width, tile, index, worst))
        .collect();
    let mut sums = Sums::default();
    let mut tiles = Vec::new();
    for (band_sums, band_tiles) in &bands {
        sums.add(band_sums);
        tiles.extend_from_slice(band_tiles);
    }
    keep_worst(&mut tiles, worst);

    let mean_a = sums.a.map(|s| s / n);
    let mean_b = sums.b.map(|s| s / n);
    let total_b: f64 = sums.b.iter().sum();
    if total_b <= 0.0 {
        return Err(black_reference());
    }
    let per_channel = |numerator: [f64; 3]| -> [Option<f64>; 3] {
        std::array::from_fn(|c| (sums.b[c] > 0.0).then(|| numerator[c] / mean_b[c]))
    };
    let mae = per_channel(sums.abs.map(|s| s / n));
    let rmse = per_channel(sums.sq.map(|s| (s / n).sqrt()));
    let total_abs: f64 = sums.abs.iter().sum();
    let total_sq: f64 = sums.sq.iter().sum();
    Ok(Comparison {
        width: a.width,
        height: a.height,
        tile_size: tile,
        relative_mae: mae,
        // The N's cancel: Σ_c Σ_p |A−B| / Σ_c Σ_p B.
        relative_mae_overall: total_abs / total_b,
        relative_rmse: rmse,
        relative_rmse_overall: (total_sq / (3.0 * n)).sqrt() / (total_b / (3.0 * n)),
        mean_a,
        mean_b,
        worst_tiles: tiles,
    })
}

/// Sums and tiles of one band of `tile` rows (fewer in the last band), band number `index`.
fn band_stats(
    rows_a: &[[f32; 3]],
    rows_b: &[[f32; 3]],
    width: usize,
    tile: usize,
    index: usize,
    worst: usize,
) -> (Sums, Vec<Tile>) {
    let tiles_across = width.div_ceil(tile);
    let mut tile_sums = vec![Sums::default(); tiles_across];
    let mut sums = Sums::default();
    for (row_a, row_b) in rows_a.chunks_exact(width).zip(rows_b.chunks_exact(width)) {
        for (x, (pa, pb)) in row_a.iter().zip(row_b).enumerate() {
            let t = &mut tile_sums[x / tile];
            for c in 0..3 {
                let (va, vb) = (f64::from(pa[c]), f64::from(pb[c]));
                let d = va - vb;
                t.abs[c] += d.abs();
                t.sq[c] += d * d;
                t.a[c] += va;
                t.b[c] += vb;
            }
        }
    }
    let band_height = rows_a.len() / width;
    let mut tiles = Vec::new();
    for (column, t) in tile_sums.iter().enumerate() {
        sums.add(t);
        let x = column * tile;
        let tile_width = tile.min(width - x);
        let count = (tile_width * band_height) as f64;
        let abs: f64 = t.abs.iter().sum();
        if abs == 0.0 {
            continue;
        }
        let b_sum: f64 = t.b.iter().sum();
        let luminance = |s: [f64; 3]| (0..3).map(|c| LUMINANCE[c] * s[c]).sum::<f64>() / count;
        tiles.push(Tile {
            x,
            y: index * tile,
            width: tile_width,
            height: band_height,
            relative_error: (b_sum > 0.0).then(|| abs / b_sum),
            absolute_error: abs / count,
            mean_a_luminance: luminance(t.a),
            mean_b_luminance: luminance(t.b),
        });
    }
    keep_worst(&mut tiles, worst);
    (sums, tiles)
}

/// The ranking of [`Tile`]: `Less` means `p` is worse than `q` (comes first).
fn rank(p: &Tile, q: &Tile) -> Ordering {
    let by_error = match (p.relative_error, q.relative_error) {
        (Some(ep), Some(eq)) => eq.total_cmp(&ep),
        (Some(_), None) => Ordering::Less,
        (None, Some(_)) => Ordering::Greater,
        (None, None) => Ordering::Equal,
    };
    by_error
        .then_with(|| q.absolute_error.total_cmp(&p.absolute_error))
        .then_with(|| (p.y, p.x).cmp(&(q.y, q.x)))
}

/// Sorts `tiles` worst first and keeps the first `worst`.
fn keep_worst(tiles: &mut Vec<Tile>, worst: usize) {
    if worst == 0 {
        tiles.clear();
        return;
    }
    if tiles.len() > worst {
        tiles.select_nth_unstable_by(worst - 1, rank);
        tiles.truncate(worst);
    }
    tiles.sort_by(rank);
}

/// Which image a message is about.
#[derive(Clone, Copy)]
enum Role {
    A,
    B,
}

impl Role {
    fn describe(self) -> &'static str {
        match self {
            Role::A => "image A (the image under test)",
            Role::B => "image B (the reference)",
        }
    }
}

/// Checks that both images are well-formed, of one size, and finite everywhere.
fn check_pair(a: &Image, b: &Image) -> Result<()> {
    check_image(a, Role::A)?;
    check_image(b, Role::B)?;
    if (a.width, a.height) != (b.width, b.height) {
        return Err(Error::InvalidOption {
            problem: format!(
                "the images differ in size: A is {}×{} pixels, B (the reference) is {}×{}",
                a.width, a.height, b.width, b.height
            ),
            fix: format!(
                "render A at the reference's size ({}×{}), with the same camera, and compare \
                 again",
                b.width, b.height
            ),
        });
    }
    Ok(())
}

fn check_image(image: &Image, role: Role) -> Result<()> {
    if image.width == 0 || image.height == 0 {
        return Err(Error::InvalidOption {
            problem: format!(
                "{} is empty ({}×{} pixels)",
                role.describe(),
                image.width,
                image.height
            ),
            fix: "give an image of at least 1×1 pixels".into(),
        });
    }
    if image.width.checked_mul(image.height) != Some(image.pixels.len()) {
        return Err(Error::InvalidOption {
            problem: format!(
                "{} claims {}×{} pixels but holds {}",
                role.describe(),
                image.width,
                image.height,
                image.pixels.len()
            ),
            fix: "this is a bug in the program that built the image; report it".into(),
        });
    }
    for (index, pixel) in image.pixels.iter().enumerate() {
        for (c, value) in pixel.iter().enumerate() {
            if !value.is_finite() {
                return Err(Error::InvalidOption {
                    problem: format!(
                        "{} has a non-finite value ({value}) at pixel (x {}, y {}), channel {}",
                        role.describe(),
                        index % image.width,
                        index / image.width,
                        ["r", "g", "b"][c]
                    ),
                    fix: "fix the renderer that wrote it, or replace NaN and infinite pixels \
                          before comparing: any mean over them is meaningless"
                        .into(),
                });
            }
        }
    }
    Ok(())
}

fn black_reference() -> Error {
    Error::InvalidOption {
        problem: "image B (the reference) is black: its mean is 0 in every channel, so no error \
                  can be relative to it"
            .into(),
        fix: "check that the reference render is the second image and that it is not empty".into(),
    }
}

// ---------------------------------------------------------------------------------------------
// Difference image
// ---------------------------------------------------------------------------------------------

/// Width in pixels of the colour-bar panel that [`difference_image`] adds on the right of an
/// image `height` pixels tall: a gap, the bar, tick marks and room for five-character labels.
pub fn legend_width(height: usize) -> usize {
    // gap 3, bar 6, tick 2, gap 1, five glyph cells of 4, margin 2 (font pixels).
    34 * legend_scale(height)
}

/// The false-colour difference image of `a` against the reference `b`, with a colour bar.
///
/// Each pixel shows `e = Σ_c |A − B|_c / Σ_c mean(B)_c`: the pixel's absolute error summed over
/// channels, relative to the reference's *image* mean (summed over channels), not to the pixel's
/// own value, so that dark regions are not exaggerated (the same normalisation as the relative
/// MAE, whose value is the mean of `e`). `e` is mapped linearly from 0 to `top` (e.g.
/// [`DIFFERENCE_TOP`]) through [`colour_map`]; larger values get the top colour.
///
/// On the right, [`legend_width`] pixels hold a vertical colour bar (0 at the bottom, `top` at
/// the top) with ticks and percentage labels drawn in a built-in 3×5 bitmap font. The result
/// is `a.width + legend_width(a.height)` by `a.height` pixels.
///
/// Errors as [`compare`] (sizes, non-finite pixels, a black reference), and a `top` that is
/// not a positive finite number.
pub fn difference_image(a: &Image, b: &Image, top: f64) -> Result<Rgb8Image> {
    if !(top.is_finite() && top > 0.0) {
        return Err(Error::InvalidOption {
            problem: format!("the difference image's scale top must be positive, not {top}"),
            fix: format!("give a positive relative error, e.g. {DIFFERENCE_TOP} for 50 %"),
        });
    }
    check_pair(a, b)?;
    let mean_b: f64 = b.mean().iter().sum();
    if mean_b <= 0.0 {
        return Err(black_reference());
    }
    let (width, height) = (a.width, a.height);
    let mut out = Rgb8Image::filled(width + legend_width(height), height, PANEL_BACKGROUND);
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            let (pa, pb) = (a.pixels[i], b.pixels[i]);
            let abs: f64 = (0..3)
                .map(|c| (f64::from(pa[c]) - f64::from(pb[c])).abs())
                .sum();
            out.set(x, y, colour_map(abs / mean_b / top));
        }
    }
    draw_legend(&mut out, width, top);
    Ok(out)
}

/// Draws the colour bar, ticks and percentage labels into the panel that starts at column
/// `x0`: the scale runs from 0 to `top` (a fraction), labelled in percent.
fn draw_legend(out: &mut Rgb8Image, x0: usize, top: f64) {
    let top_percent = top * 100.0;
    // Steps 0.01 % to 5·10⁵ %: labels as fine as the scale needs, never finer than 0.01 %.
    let ticks = legend::ticks(top_percent, out.height, legend::nice_steps(-2, 5));
    legend::draw_legend(out, x0, top_percent, &ticks, &|value, decimals| {
        format!("{value:.decimals$}%")
    });
}

/// Checks that `path` names a PNG file, so that a wrong name fails before any work is done.
pub fn check_png_path(path: &Path) -> Result<()> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        Ok(())
    } else {
        Err(Error::InvalidOption {
            problem: format!(
                "{}: the difference image is written as PNG only",
                path.display()
            ),
            fix: "give a file name that ends in .png".into(),
        })
    }
}

/// Writes `image` to `path` as an 8-bit RGB PNG, atomically (see [`crate::io::atomic`]): a
/// failed write leaves no partial file behind. The extension must be `.png`.
pub fn write_png(path: &Path, image: &Rgb8Image) -> Result<()> {
    check_png_path(path)?;
    let size = (u32::try_from(image.width), u32::try_from(image.height));
    let (Ok(width), Ok(height)) = size else {
        return Err(Error::Image {
            path: path.to_path_buf(),
            message: format!(
                "a {}×{} image is too large for PNG",
                image.width, image.height
            ),
        });
    };
    if image
        .width
        .checked_mul(image.height)
        .and_then(|n| n.checked_mul(3))
        != Some(image.data.len())
    {
        return Err(Error::Image {
            path: path.to_path_buf(),
            message: "the image's size and its data disagree; this is a bug, report it".into(),
        });
    }
    const ACTION: &str = "writing the difference image";
    write_atomically(path, ACTION, |writer| {
        use ::image::ImageEncoder as _;
        ::image::codecs::png::PngEncoder::new(&mut *writer)
            .write_image(&image.data, width, height, ::image::ExtendedColorType::Rgb8)
            .map_err(|e| match e {
                ::image::ImageError::IoError(io) => write_error(path, ACTION, io),
                other => Error::Image {
                    path: path.to_path_buf(),
                    message: format!("could not encode the PNG: {other}"),
                },
            })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(width: usize, height: usize, rgb: [f32; 3]) -> Image {
        Image {
            width,
            height,
            pixels: vec![rgb; width * height],
        }
    }

    fn close(x: f64, y: f64) -> bool {
        (x - y).abs() <= 1e-12 * y.abs().max(1.0)
    }

    #[test]
    fn identical_images_have_no_error_and_no_tiles() {
        let b = constant(7, 5, [0.2, 0.3, 0.4]);
        let c = compare(&b, &b, 4, 5).expect("compare");
        assert_eq!(c.relative_mae, [Some(0.0); 3]);
        assert_eq!(c.relative_mae_overall, 0.0);
        assert_eq!(c.relative_rmse_overall, 0.0);
        assert!(c.worst_tiles.is_empty());
    }

    #[test]
    fn per_channel_and_pooled_definitions() {
        // B varies over the image; A = B × (1.1, 0.95, 1): MAE per channel is exactly the
        // factor's offset whatever B is, the overall weighs channels by their means.
        let (w, h) = (9, 6);
        let mut b = Image::new(w, h);
        let mut a = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let v = 0.1 + 0.05 * (x + 2 * y) as f32;
                let pb = [v, 0.5 * v, 0.25 * v];
                b.set(x, y, pb);
                a.set(
                    x,
                    y,
                    [
                        (f64::from(pb[0]) * 1.1) as f32,
                        (f64::from(pb[1]) * 0.95) as f32,
                        pb[2],
                    ],
                );
            }
        }
        let c = compare(&a, &b, 4, 100).expect("compare");
        let mae = c.relative_mae.map(|m| m.expect("defined"));
        assert!((mae[0] - 0.1).abs() < 1e-6, "{mae:?}");
        assert!((mae[1] - 0.05).abs() < 1e-6, "{mae:?}");
        assert_eq!(mae[2], 0.0);
        let expected = (0.1 * c.mean_b[0] + 0.05 * c.mean_b[1]) / c.mean_b.iter().sum::<f64>();
        assert!((c.relative_mae_overall - expected).abs() < 1e-6);
        // Tiles: 3 across (4, 4, 1 wide), 2 down (4, 2 tall), all differ.
        assert_eq!(c.worst_tiles.len(), 6);
        let mut sizes: Vec<_> = c
            .worst_tiles
            .iter()
            .map(|t| (t.x, t.y, t.width, t.height))
            .collect();
        sizes.sort();
        assert_eq!(
            sizes,
            [
                (0, 0, 4, 4),
                (0, 4, 4, 2),
                (4, 0, 4, 4),
                (4, 4, 4, 2),
                (8, 0, 1, 4),
                (8, 4, 1, 2)
            ]
        );
    }

    #[test]
    fn black_channel_is_none_and_black_reference_is_an_error() {
        let b = constant(4, 4, [0.5, 0.0, 0.5]);
        let a = constant(4, 4, [0.5, 0.1, 0.5]);
        let c = compare(&a, &b, 2, 3).expect("compare");
        assert_eq!(c.relative_mae[1], None);
        assert_eq!(c.relative_rmse[1], None);
        // 0.1 in f32 is 0.1 to 1.5e-9.
        assert!((c.relative_mae_overall - 0.1).abs() < 1e-8);
        let json = serde_json::to_value(&c).expect("serialise");
        assert!(json["relative_mae"][1].is_null(), "{json}");

        let black = constant(4, 4, [0.0; 3]);
        let err = compare(&a, &black, 2, 3).expect_err("black reference");
        assert!(err.to_string().contains("black"), "{err}");
    }

    #[test]
    fn black_reference_tiles_rank_after_the_others() {
        let (w, h) = (8, 4);
        let mut b = constant(w, h, [0.5; 3]);
        for y in 0..4 {
            for x in 4..8 {
                b.set(x, y, [0.0; 3]);
            }
        }
        let mut a = b.clone();
        a.set(5, 1, [10.0; 3]); // large absolute error on black
        a.set(1, 1, [0.49; 3]); // small relative error on grey
        let c = compare(&a, &b, 4, 5).expect("compare");
        assert_eq!(c.worst_tiles.len(), 2);
        assert_eq!((c.worst_tiles[0].x, c.worst_tiles[0].y), (0, 0));
        assert!(c.worst_tiles[0].relative_error.is_some());
        assert_eq!((c.worst_tiles[1].x, c.worst_tiles[1].y), (4, 0));
        assert_eq!(c.worst_tiles[1].relative_error, None);
        assert!(close(c.worst_tiles[1].absolute_error, 30.0 / 16.0));
    }

    #[test]
    fn worst_keeps_the_worst_in_order_across_bands() {
        let (w, h) = (8, 8);
        let b = constant(w, h, [1.0; 3]);
        let mut a = b.clone();
        // One pixel per 2×2 tile, errors increasing with the tile number.
        for ty in 0..4 {
            for tx in 0..4 {
                let k = (ty * 4 + tx + 1) as f32;
                a.set(2 * tx, 2 * ty, [1.0 + k / 100.0; 3]);
            }
        }
        let c = compare(&a, &b, 2, 3).expect("compare");
        let got: Vec<_> = c.worst_tiles.iter().map(|t| (t.x, t.y)).collect();
        assert_eq!(got, [(6, 6), (4, 6), (2, 6)]);
        assert!(
            compare(&a, &b, 2, 0)
                .expect("compare")
                .worst_tiles
                .is_empty()
        );
    }

    #[test]
    fn errors_name_sizes_and_pixels() {
        let a = constant(4, 3, [1.0; 3]);
        let b = constant(5, 3, [1.0; 3]);
        let err = compare(&a, &b, 4, 5).expect_err("size").to_string();
        assert!(err.contains("4×3") && err.contains("5×3"), "{err}");
        assert!(err.contains("reference's size"), "{err}");

        let mut bad = constant(4, 3, [1.0; 3]);
        bad.set(2, 1, [1.0, f32::NAN, 1.0]);
        let err = compare(&a, &bad, 4, 5).expect_err("NaN").to_string();
        assert!(err.contains("image B"), "{err}");
        assert!(
            err.contains("(x 2, y 1)") && err.contains("channel g"),
            "{err}"
        );
        let err = compare(&bad, &a, 4, 5).expect_err("NaN").to_string();
        assert!(err.contains("image A"), "{err}");

        assert!(compare(&a, &a, 0, 5).is_err());
    }

    #[test]
    fn colour_map_ends_and_monotone_brightness() {
        assert_eq!(colour_map(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(colour_map(1.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(colour_map(7.0), colour_map(1.0));
        assert_eq!(colour_map(-1.0), colour_map(0.0));
        assert_eq!(colour_map(f64::NAN), colour_map(0.0));
        // Viridis gets lighter all the way: the green channel rises monotonically.
        let greens: Vec<u8> = (0..=100)
            .map(|i| colour_map(f64::from(i) / 100.0)[1])
            .collect();
        assert!(greens.windows(2).all(|w| w[0] <= w[1]), "{greens:?}");
    }

    #[test]
    fn difference_image_layout_and_colours() {
        for &(w, h) in &[(16, 8), (40, 256), (3, 1)] {
            let b = constant(w, h, [0.5; 3]);
            let mut a = b.clone();
            a.set(0, 0, [0.0; 3]);
            let d = difference_image(&a, &b, DIFFERENCE_TOP).expect("difference");
            assert_eq!((d.width, d.height), (w + legend_width(h), h));
            assert_eq!(d.data.len(), d.width * d.height * 3);
            assert_eq!(d.get(0, 0), Some(colour_map(1.0)));
            assert_eq!(d.get(w - 1, h - 1), Some(colour_map(0.0)));
            // The bar: top colour at the top row, bottom colour at the bottom row.
            let bar_x = w + 3 * legend_scale(h);
            assert_eq!(d.get(bar_x, 0), Some(colour_map(1.0)));
            if h > 1 {
                assert_eq!(d.get(bar_x, h - 1), Some(colour_map(0.0)));
            }
            // Some ink in the label column.
            if h >= 8 {
                let ink = (w + 12 * legend_scale(h)..d.width)
                    .flat_map(|x| (0..h).map(move |y| (x, y)))
                    .any(|(x, y)| d.get(x, y) == Some(PANEL_INK));
                assert!(ink, "no labels drawn for {w}×{h}");
            }
        }
        let b = constant(2, 2, [0.5; 3]);
        assert!(difference_image(&b, &b, 0.0).is_err());
    }

    #[test]
    fn labels_of_the_default_scale() {
        // 256 rows, top 50 %: labels every 10 %.
        let b = constant(4, 256, [0.5; 3]);
        let d = difference_image(&b, &b, DIFFERENCE_TOP).expect("difference");
        let s = legend_scale(256);
        let label_x = 4 + 3 * s + 6 * s + 3 * s;
        // Rows with ink in the label area: six groups (0, 10, ..., 50 %).
        let inked: Vec<bool> = (0..256)
            .map(|y| (label_x..d.width).any(|x| d.get(x, y) == Some(PANEL_INK)))
            .collect();
        let groups = inked.windows(2).filter(|w| !w[0] && w[1]).count() + usize::from(inked[0]);
        assert_eq!(groups, 6);
    }

    #[test]
    fn png_paths_and_round_trip() {
        assert!(check_png_path(Path::new("d.PNG")).is_ok());
        assert!(check_png_path(Path::new("d.jpg")).is_err());
        assert!(check_png_path(Path::new("d")).is_err());
        let dir =
            std::env::temp_dir().join(format!("radiosity-compare-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the test directory");
        let path = dir.join("d.png");
        let image = Rgb8Image {
            width: 3,
            height: 2,
            data: (0..18).map(|v| v * 10).collect(),
        };
        write_png(&path, &image).expect("write");
        let back = ::image::open(&path).expect("read back").into_rgb8();
        assert_eq!(back.as_raw(), &image.data);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
