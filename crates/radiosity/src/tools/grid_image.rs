//! A false-colour picture of a scalar grid (illuminance in lux on a work plane, say), with a
//! labelled colour bar and isolines at the bar's tick values.
//!
//! Cells are drawn **blocky**: each cell is a square of one colour, so the picture shows the
//! values the calculation produced and no interpolated detail it did not. The isolines are
//! interpolated, though: they are traced by marching squares over the cell *centres* with
//! linear interpolation along the edges between centres, so they run where the linear
//! interpolant of the grid crosses the level (between the centres of the outer cells and the
//! image edge there is nothing to interpolate, and no line).

use crate::error::{Error, Result};
use crate::tools::legend::{
    self, PANEL_BACKGROUND, Rgb8Image, colour_map, label_offset, legend_scale, legend_width_for,
    text_width,
};

/// The largest image side [`grid_image`] draws, pixels: far beyond any screen, and it keeps a
/// mistaken cell size from asking for gigabytes.
pub const MAX_IMAGE_SIDE: usize = 8192;

/// Isoline ink over the light half of the colour map.
pub const DARK_INK: [u8; 3] = [16, 16, 16];
/// Isoline ink over the dark half of the colour map.
pub const LIGHT_INK: [u8; 3] = [255, 255, 255];

/// Tops of the scale a grid may get, per decade: close enough together that the colours use at
/// least three quarters of the map (8 → 10 is the widest gap), and each a multiple of a
/// 1-2-5 step so that the top is a tick.
const NICE_TOPS: [f64; 9] = [1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0];

/// A regular grid of values (row-major, `nx` columns by `ny` rows, row 0 at the TOP of the
/// image), e.g. illuminance in lux, as a false-colour image.
///
/// Each cell is a square block of `cell_px` pixels (blocky, see the module documentation)
/// coloured by [`colour_map`]`(value / top)`, where `top` is [`nice_top`] of the largest
/// value. Isolines (marching squares on the cell centres) are drawn at the colour bar's tick
/// values strictly between 0 and `top`, in [`DARK_INK`] where the map is light at that level
/// and [`LIGHT_INK`] where it is dark. On the right, a colour bar from 0 to `top` is labelled
/// with the tick values followed by `unit` (e.g. `"lx"`; characters the built-in font lacks
/// are left out, see [`legend::glyph`]). NaN cells (points outside the surface) are drawn in
/// the background colour and isolines skip them.
///
/// The image is `nx · cell_px` plus the colour bar's width by `ny · cell_px` pixels.
///
/// Errors ([`Error::InvalidOption`]): `nx`, `ny` or `cell_px` of 0, a `values` whose length is
/// not `nx · ny`, an image side over [`MAX_IMAGE_SIDE`], a negative or infinite value.
pub fn grid_image(
    values: &[f64],
    nx: usize,
    ny: usize,
    cell_px: usize,
    unit: &str,
) -> Result<Rgb8Image> {
    check(values, nx, ny, cell_px)?;
    let (map_width, height) = (nx * cell_px, ny * cell_px);
    let max = values
        .iter()
        .copied()
        .filter(|v| !v.is_nan())
        .fold(0.0, f64::max);
    let top = nice_top(max);
    // Steps 10⁻⁶ to 5·10⁹: any illuminance from starlight to the sun. Only steps that divide
    // the top, so that the top label is the top itself.
    let divides = |step: &f64| {
        let n = top / step;
        (n - n.round()).abs() < 1e-9 * n.max(1.0)
    };
    let ticks = legend::ticks(top, height, legend::nice_steps(-6, 9).filter(divides));
    let label = |value: f64, decimals: usize| {
        if unit.is_empty() {
            format!("{value:.decimals$}")
        } else {
            format!("{value:.decimals$} {unit}")
        }
    };
    let s = legend_scale(height);
    let widest = ticks
        .values
        .iter()
        .map(|&v| text_width(&label(v, ticks.decimals), s))
        .max()
        .unwrap_or(0);
    let width = map_width + legend_width_for(height, widest);
    if width > MAX_IMAGE_SIDE {
        return Err(too_large(width, height));
    }

    let mut out = Rgb8Image::filled(width, height, PANEL_BACKGROUND);
    for (i, &v) in values.iter().enumerate() {
        if v.is_nan() {
            continue;
        }
        let (x, y) = (i % nx, i / nx);
        out.fill_rect(
            x * cell_px,
            y * cell_px,
            cell_px,
            cell_px,
            colour_map(v / top),
        );
    }
    let thickness = 1 + cell_px / 16;
    for &level in &ticks.values {
        if level <= 0.0 || level >= top {
            continue;
        }
        let ink = ink_for(colour_map(level / top));
        for (a, b) in isoline(values, nx, ny, level) {
            let to_pixels =
                |p: (f64, f64)| ((p.0 + 0.5) * cell_px as f64, (p.1 + 0.5) * cell_px as f64);
            draw_segment(
                &mut out,
                map_width,
                to_pixels(a),
                to_pixels(b),
                thickness,
                ink,
            );
        }
    }
    legend::draw_legend(&mut out, map_width, top, &ticks, &label);
    debug_assert!(label_offset(height) + widest <= width - map_width);
    Ok(out)
}

/// The smallest of 1, 1.5, 2, 2.5, 3, 4, 5, 6, 8 times a power of ten that is at least `max`;
/// 1 for a `max` that is not positive and finite (an all-dark or all-NaN grid).
pub fn nice_top(max: f64) -> f64 {
    if !(max.is_finite() && max > 0.0) {
        return 1.0;
    }
    let decade = max.log10().floor() as i32;
    // One decade below and above as well: log10 may round either way at a power of ten.
    (decade - 1..=decade + 1)
        .flat_map(|e| NICE_TOPS.map(|m| m * 10f64.powi(e)))
        .find(|&top| top >= max)
        .unwrap_or(10f64.powi(decade + 2))
}

fn check(values: &[f64], nx: usize, ny: usize, cell_px: usize) -> Result<()> {
    if nx == 0 || ny == 0 || cell_px == 0 {
        return Err(Error::InvalidOption {
            problem: format!("a grid of {nx}×{ny} cells of {cell_px} pixels draws nothing"),
            fix: "give at least one column, one row and a cell size of at least 1 pixel".into(),
        });
    }
    if nx.checked_mul(ny) != Some(values.len()) {
        return Err(Error::InvalidOption {
            problem: format!(
                "a grid of {nx} columns by {ny} rows needs {} values, not {}",
                nx.saturating_mul(ny),
                values.len()
            ),
            fix: "give one value per cell, row by row from the top (NaN for a cell off the \
                  surface)"
                .into(),
        });
    }
    let side = |n: usize| n.checked_mul(cell_px).filter(|&px| px <= MAX_IMAGE_SIDE);
    let (Some(_), Some(_)) = (side(nx), side(ny)) else {
        return Err(too_large(
            nx.saturating_mul(cell_px),
            ny.saturating_mul(cell_px),
        ));
    };
    if let Some((i, v)) = values
        .iter()
        .enumerate()
        .find(|(_, v)| v.is_infinite() || **v < 0.0)
    {
        return Err(Error::InvalidOption {
            problem: format!(
                "the value of cell (column {}, row {}) is {v}; a false-colour map needs \
                 finite values of 0 or more",
                i % nx,
                i / nx
            ),
            fix: "fix the calculation that produced it, or mark a cell that has no value with \
                  NaN"
            .into(),
        });
    }
    Ok(())
}

fn too_large(width: usize, height: usize) -> Error {
    Error::InvalidOption {
        problem: format!(
            "the image would be {width}×{height} pixels, more than {MAX_IMAGE_SIDE} on a side"
        ),
        fix: "give a smaller cell size in pixels, or a coarser grid".into(),
    }
}

/// [`DARK_INK`] over a light colour, [`LIGHT_INK`] over a dark one, by the colour's Rec. 709
/// luma. Viridis crosses the threshold near its middle (teal), where both inks show.
fn ink_for(colour: [u8; 3]) -> [u8; 3] {
    let luma = 0.2126 * f64::from(colour[0])
        + 0.7152 * f64::from(colour[1])
        + 0.0722 * f64::from(colour[2]);
    if luma > 115.0 { DARK_INK } else { LIGHT_INK }
}

/// Segments of the isoline at `level`, in cell coordinates (column, row) of the cell centres,
/// by marching squares: each square of four neighbouring centres, none NaN, that the level
/// crosses gets one segment, or two at a saddle (four crossings), which the mean of the four
/// corners resolves: corners on the other side of the level from the mean are cut off.
fn isoline(values: &[f64], nx: usize, ny: usize, level: f64) -> Vec<((f64, f64), (f64, f64))> {
    let mut segments = Vec::new();
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            // Corners counter-clockwise on screen from the top-left: (i, j), (i, j+1),
            // (i+1, j+1), (i+1, j); each edge k joins corner k and k+1.
            let corners = [(i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j)];
            let v = corners.map(|(x, y)| values[y * nx + x]);
            if v.iter().any(|v| v.is_nan()) {
                continue;
            }
            let above = v.map(|v| v >= level);
            if above.iter().all(|&a| a) || above.iter().all(|&a| !a) {
                continue;
            }
            let crossing = |k: usize| -> (f64, f64) {
                let (a, b) = (k, (k + 1) % 4);
                let t = (level - v[a]) / (v[b] - v[a]);
                let (pa, pb) = (corners[a], corners[b]);
                (
                    pa.0 as f64 + t * (pb.0 as f64 - pa.0 as f64),
                    pa.1 as f64 + t * (pb.1 as f64 - pa.1 as f64),
                )
            };
            let crossed: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
            if crossed.len() == 2 {
                segments.push((crossing(crossed[0]), crossing(crossed[1])));
            } else {
                let centre_above = v.iter().sum::<f64>() / 4.0 >= level;
                // Cut off each corner unlike the centre: the edges before and after it.
                for (k, &corner_above) in above.iter().enumerate() {
                    if corner_above != centre_above {
                        segments.push((crossing((k + 3) % 4), crossing(k)));
                    }
                }
            }
        }
    }
    segments
}

/// Draws the segment from `a` to `b` (pixel coordinates) as squares of `thickness` pixels at
/// sample points no more than half a pixel apart, clipped to the map (columns below
/// `map_width`).
fn draw_segment(
    out: &mut Rgb8Image,
    map_width: usize,
    a: (f64, f64),
    b: (f64, f64),
    thickness: usize,
    ink: [u8; 3],
) {
    let length = (b.0 - a.0).abs().max((b.1 - a.1).abs());
    let samples = (2.0 * length).ceil() as usize + 1;
    let back = (thickness - 1) / 2;
    for n in 0..=samples {
        let t = n as f64 / samples as f64;
        let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        // Points are never negative (cell centres are at half a cell and more).
        let (px, py) = (
            (x.floor() as usize).saturating_sub(back),
            (y.floor() as usize).saturating_sub(back),
        );
        let w = thickness.min(map_width.saturating_sub(px));
        out.fill_rect(px, py, w, thickness, ink);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::legend::{PANEL_INK, bar_row, draw_text, glyph};
    use std::collections::BTreeSet;

    /// A ramp in x: cell (i, j) holds 100 i + 50, so a level of 100 k lies half way between
    /// the centres of columns k − 1 and k.
    fn ramp(nx: usize, ny: usize) -> Vec<f64> {
        (0..nx * ny)
            .map(|i| 100.0 * (i % nx) as f64 + 50.0)
            .collect()
    }

    #[test]
    fn nice_tops() {
        assert_eq!(nice_top(950.0), 1000.0);
        assert_eq!(nice_top(1000.0), 1000.0);
        assert_eq!(nice_top(1001.0), 1500.0);
        assert_eq!(nice_top(7.2), 8.0);
        assert_eq!(nice_top(0.031), 0.04);
        assert_eq!(nice_top(0.0), 1.0);
        assert_eq!(nice_top(f64::NAN), 1.0);
        for max in [0.37, 3.0, 42.0, 612.0, 12_345.0, 99_999.0] {
            let top = nice_top(max);
            assert!(top >= max && top < 1.34 * max, "{max} → {top}");
        }
    }

    #[test]
    fn isoline_passes_between_cells_either_side_of_a_tick_and_nowhere_else() {
        let (nx, ny, cell) = (10, 4, 10);
        let values = ramp(nx, ny);
        let image = grid_image(&values, nx, ny, cell, "lx").expect("image");
        // Max 950 → top 1000; 40 rows want labels 7 rows apart: step 200 (1000/200 = 5).
        let ticks = legend::ticks(1000.0, 40, legend::nice_steps(-6, 9));
        assert_eq!(ticks.step, 200.0);
        // Every map pixel that is not its cell's colour is isoline ink.
        let mut columns = BTreeSet::new();
        for y in 0..ny * cell {
            for x in 0..nx * cell {
                let cell_colour = colour_map(values[(y / cell) * nx + x / cell] / 1000.0);
                let pixel = image.get(x, y).expect("inside");
                if pixel != cell_colour {
                    assert!(
                        pixel == DARK_INK || pixel == LIGHT_INK,
                        "({x}, {y}): {pixel:?}"
                    );
                    columns.insert(x);
                    // The lines join the centres of the top and bottom rows: rows 5 to 35.
                    assert!((5..=35).contains(&y), "ink at ({x}, {y})");
                }
            }
        }
        // Levels 200, 400, 600, 800 lie half way between columns 1|2, 3|4, 5|6, 7|8, i.e. on
        // the block boundaries at x = 20, 40, 60, 80 (1 px thick for 10 px cells).
        assert_eq!(columns.into_iter().collect::<Vec<_>>(), [20, 40, 60, 80]);
        for x in [20, 40, 60, 80] {
            assert!((5..=35).all(|y| image.get(x, y) != image.get(x - 1, y)));
        }
        // Light ink over the dark levels (200, 400), dark ink over the light ones.
        assert_eq!(image.get(20, 20), Some(LIGHT_INK));
        assert_eq!(image.get(80, 20), Some(DARK_INK));
    }

    #[test]
    fn the_legends_top_label_is_the_nice_top() {
        // 200 rows (font pixel 2), ramp max 950 → top 1000: the label at the top of the bar
        // reads "1000 lx". Drawn alone at the same place, the text must give the same pixels.
        let (nx, ny, cell) = (10, 20, 10);
        let image = grid_image(&ramp(nx, ny), nx, ny, cell, "lx").expect("image");
        let height = ny * cell;
        let s = legend_scale(height);
        let x0 = nx * cell + label_offset(height);
        let label_y = bar_row(1.0, height).saturating_sub(5 * s / 2);
        let mut expected = Rgb8Image::filled(image.width, image.height, PANEL_BACKGROUND);
        draw_text(&mut expected, x0, label_y, "1000 lx", s);
        for y in label_y..label_y + 5 * s {
            for x in x0..image.width {
                let ink = expected.get(x, y) == Some(PANEL_INK);
                assert_eq!(image.get(x, y) == Some(PANEL_INK), ink, "({x}, {y})");
            }
        }
        // And the text fits: the panel ends after the widest label and its margin.
        assert_eq!(image.width, nx * cell + 14 * s + text_width("1000 lx", s));
        assert!(glyph('l').is_some() && glyph('x').is_some());
    }

    #[test]
    fn nan_cells_are_background_and_skipped_by_isolines() {
        let (nx, ny, cell) = (6, 6, 8);
        let mut values = ramp(nx, ny);
        // A hole of four cells in the middle, crossed by the 200 and 400 isolines' columns.
        for (i, j) in [(2, 2), (3, 2), (2, 3), (3, 3)] {
            values[j * nx + i] = f64::NAN;
        }
        let image = grid_image(&values, nx, ny, cell, "lx").expect("image");
        for (i, j) in [(2, 2), (3, 2), (2, 3), (3, 3)] {
            for y in j * cell..(j + 1) * cell {
                for x in i * cell..(i + 1) * cell {
                    assert_eq!(image.get(x, y), Some(PANEL_BACKGROUND), "({x}, {y})");
                }
            }
        }
        // The isoline at 200 (x = 16) still runs above and below the hole, but stops at the
        // last square of finite centres: from row 0's centre (y 4) to row 1's (y 12), and from
        // row 4's (y 36) to row 5's (y 44).
        let ink = |x: usize, y: usize| matches!(image.get(x, y), Some(c) if c == DARK_INK || c == LIGHT_INK);
        assert!(ink(16, 4) && ink(16, 12) && ink(16, 36) && ink(16, 44));
        assert!((13..36).all(|y| !ink(16, y)));
    }

    #[test]
    fn saddles_are_resolved_by_the_mean() {
        // 2×2 centres: high on one diagonal, low on the other; the mean 50 is above the level
        // 40, so the high corners join through the middle and the two low corners, (1, 0)
        // and (0, 1), are each cut off by a segment of their own.
        let values = [100.0, 0.0, 0.0, 100.0];
        let segments = isoline(&values, 2, 2, 40.0);
        assert_eq!(segments.len(), 2);
        for (a, b) in segments {
            // Each segment stays within the cut-off corner's half of the square.
            let mid = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
            let near_low =
                (mid.0 - 1.0).abs() + mid.1.abs() < 1.0 || mid.0.abs() + (mid.1 - 1.0).abs() < 1.0;
            assert!(near_low, "{a:?}–{b:?}");
        }
    }

    #[test]
    fn bad_grids_are_refused() {
        let too_few = grid_image(&[1.0; 5], 3, 2, 4, "lx").expect_err("size mismatch");
        assert!(matches!(too_few, Error::InvalidOption { .. }));
        assert!(too_few.to_string().contains("needs 6 values"), "{too_few}");
        for (nx, ny, cell) in [(0, 2, 4), (3, 0, 4), (3, 2, 0)] {
            let err = grid_image(&[], nx, ny, cell, "lx").expect_err("zero size");
            assert!(matches!(err, Error::InvalidOption { .. }));
        }
        let err = grid_image(&[1.0; 4], 2, 2, 5000, "lx").expect_err("too large");
        assert!(err.to_string().contains("8192"), "{err}");
        let err = grid_image(&[1.0; 4], 2, 2, usize::MAX / 2, "lx").expect_err("overflow");
        assert!(matches!(err, Error::InvalidOption { .. }));
        // The legend is counted too: a map 8190 wide plus the bar is too wide.
        let err = grid_image(&[1.0; 2], 2, 1, 4095, "lx").expect_err("too wide");
        assert!(err.to_string().contains("8192"), "{err}");
        for bad in [-1.0, f64::INFINITY, f64::NEG_INFINITY] {
            let err = grid_image(&[1.0, bad, 2.0, 3.0], 2, 2, 4, "lx").expect_err("bad value");
            assert!(err.to_string().contains("column 1, row 0"), "{err}");
        }
        // NaN everywhere is allowed: all background, scale 0 to 1.
        let image = grid_image(&[f64::NAN; 4], 2, 2, 4, "lx").expect("all NaN");
        assert_eq!(image.get(0, 0), Some(PANEL_BACKGROUND));
    }

    /// A window-lit room's work plane: bright near the window wall at the top, falling off with
    /// distance, a pillar cut out as NaN.
    fn example() -> Rgb8Image {
        let (nx, ny) = (40, 30);
        let values: Vec<f64> = (0..nx * ny)
            .map(|i| {
                let (x, y) = ((i % nx) as f64 + 0.5, (i / nx) as f64 + 0.5);
                if (26.0..31.0).contains(&x) && (12.0..17.0).contains(&y) {
                    return f64::NAN;
                }
                let window = 1800.0 / (1.0 + 0.02 * y * y) * (1.0 - ((x - 20.0) / 30.0).powi(2));
                window + 120.0
            })
            .collect();
        grid_image(&values, nx, ny, 16, "lx").expect("image")
    }

    #[test]
    fn example_has_both_inks_and_the_expected_size() {
        // Max ≈ 1911 lx → top 2000; 480 rows (font pixel 3) → ticks every 500 lx, isolines at
        // 500 (over dark blue: light ink), 1000 and 1500 (over teal and green: dark ink).
        let image = example();
        assert_eq!(image.height, 480);
        assert_eq!(image.width, 640 + 14 * 3 + text_width("2000 lx", 3));
        let has = |colour| image.data.chunks_exact(3).any(|p| p == colour);
        assert!(has(&DARK_INK[..]) && has(&LIGHT_INK[..]));
    }

    /// Writes the example to the temporary directory to look at (legibility of the legend
    /// and the isolines is judged by eye): `cargo test -p radiosity --lib example_png --
    /// --ignored`.
    #[test]
    #[ignore = "writes a figure to the temporary directory for a person to look at"]
    fn example_png() {
        let path = std::env::temp_dir().join("radiosity-grid-image-example.png");
        crate::tools::compare::write_png(&path, &example()).expect("write the example");
        assert!(path.exists());
    }
}
