//! Drawing figures for people: an 8-bit image, the viridis colour map, a 3×5 bitmap font and a
//! labelled colour bar.
//!
//! [`crate::tools::compare`]'s difference image and [`crate::tools::grid_image`]'s false-colour
//! grids share these, so that a colour means the same on both and the labels look alike. The
//! label text is the caller's ([`draw_legend`] takes a formatter): percentages for the one,
//! lux (or any unit) for the other.

/// An 8-bit sRGB image for viewing, row-major from the top-left, three bytes per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb8Image {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height * 3` bytes: R, G, B of each pixel, row by row.
    pub data: Vec<u8>,
}

impl Rgb8Image {
    /// An image of one colour.
    pub fn filled(width: usize, height: usize, colour: [u8; 3]) -> Rgb8Image {
        Rgb8Image {
            width,
            height,
            data: colour.repeat(width * height),
        }
    }

    /// The pixel at column `x`, row `y`, or `None` outside the image.
    pub fn get(&self, x: usize, y: usize) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y * self.width + x) * 3;
        Some([self.data[i], self.data[i + 1], self.data[i + 2]])
    }

    /// Sets a pixel; coordinates outside the image are ignored, so that text and ticks near the
    /// border are clipped rather than wrapped onto the next row.
    pub fn set(&mut self, x: usize, y: usize, colour: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = (y * self.width + x) * 3;
            self.data[i..i + 3].copy_from_slice(&colour);
        }
    }

    /// Fills a rectangle, clipped to the image.
    pub fn fill_rect(&mut self, x: usize, y: usize, width: usize, height: usize, colour: [u8; 3]) {
        for yy in y..y.saturating_add(height).min(self.height) {
            for xx in x..x.saturating_add(width).min(self.width) {
                self.set(xx, yy, colour);
            }
        }
    }
}

/// Key colours of matplotlib's *viridis* colour map at 17 equally spaced positions (its
/// published sRGB values), from dark purple (0) to yellow (1).
///
/// Viridis is perceptually uniform (equal steps of value look like equal steps of colour),
/// reads correctly in grey print, and works for the common forms of colour blindness; linear
/// interpolation between 17 keys is indistinguishable from the full 256-entry table.
const VIRIDIS: [[u8; 3]; 17] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x18, 0x6a],
    [0x47, 0x2d, 0x7b],
    [0x42, 0x40, 0x86],
    [0x3b, 0x52, 0x8b],
    [0x33, 0x63, 0x8d],
    [0x2c, 0x72, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x1f, 0xa0, 0x88],
    [0x28, 0xae, 0x80],
    [0x3f, 0xbc, 0x73],
    [0x5e, 0xc9, 0x62],
    [0x84, 0xd4, 0x4b],
    [0xad, 0xdc, 0x30],
    [0xd8, 0xe2, 0x19],
    [0xfd, 0xe7, 0x25],
];

/// The colour map at `t` in [0, 1] (clamped; NaN gives the bottom colour): `colour_map(0.0)`
/// is the colour of the bottom of a scale, `colour_map(1.0)` that of its top and above (for
/// the difference image, no error and [`crate::tools::compare::DIFFERENCE_TOP`]).
pub fn colour_map(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let u = t * (VIRIDIS.len() - 1) as f64;
    // `u` is within [0, 16]; the last key is reached with i = 15, f = 1.
    let i = (u.floor() as usize).min(VIRIDIS.len() - 2);
    let f = u - i as f64;
    std::array::from_fn(|c| {
        let (lo, hi) = (f64::from(VIRIDIS[i][c]), f64::from(VIRIDIS[i + 1][c]));
        (lo + (hi - lo) * f).round() as u8
    })
}

/// Background of the colour-bar panel: black, distinct from the map's dark purple bottom.
pub const PANEL_BACKGROUND: [u8; 3] = [0, 0, 0];
/// Ticks and labels.
pub const PANEL_INK: [u8; 3] = [235, 235, 235];

/// Size of a font pixel for an image `height` pixels tall: the 3×5 digits stay legible when a
/// large image is viewed scaled down.
pub fn legend_scale(height: usize) -> usize {
    (1 + height / 200).min(8)
}

/// Width in pixels of a colour-bar panel for an image `height` pixels tall whose widest label
/// is `label_width` pixels ([`text_width`]): a gap, the bar, tick marks, a gap, the labels and
/// a margin.
pub fn legend_width_for(height: usize, label_width: usize) -> usize {
    // gap 3, bar 6, tick 2, gap 1, the labels, margin 2 (font pixels).
    14 * legend_scale(height) + label_width
}

/// Column of the labels, relative to the panel's left edge, for an image `height` pixels tall.
pub fn label_offset(height: usize) -> usize {
    12 * legend_scale(height)
}

/// The tick marks of a colour bar: the step between them and the values they stand at.
#[derive(Clone, Debug, PartialEq)]
pub struct Ticks {
    /// Spacing of the ticks, in the scale's units.
    pub step: f64,
    /// Decimal places that show `step` exactly (at most 4).
    pub decimals: usize,
    /// The tick values from 0 up to the top (inclusive where the top is a multiple of the
    /// step), ascending.
    pub values: Vec<f64>,
}

/// The ticks of a bar `height` pixels tall running from 0 to `top`: the first of `steps`
/// (ascending) that puts labels at least a label and a gap apart and at most about nine of
/// them on the bar; `top` itself when none does.
pub fn ticks(top: f64, height: usize, steps: impl Iterator<Item = f64>) -> Ticks {
    let s = legend_scale(height);
    let glyph_height = 5 * s;
    let min_spacing = (glyph_height + 2 * s).max(height / 8) as f64;
    let span = height.saturating_sub(1) as f64;
    let mut steps = steps;
    let step = steps
        .find(|&step| span * step / top >= min_spacing)
        .unwrap_or(top);
    let decimals = (0..4)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6
        })
        .unwrap_or(4) as usize;
    let mut values = Vec::new();
    let mut k = 0u32;
    loop {
        let value = f64::from(k) * step;
        if value > top * (1.0 + 1e-9) {
            break;
        }
        values.push(value);
        k += 1;
    }
    Ticks {
        step,
        decimals,
        values,
    }
}

/// Candidate label steps from 10^`lowest` to 5·10^`highest`, ascending: 1, 2, 5 in each
/// decade.
pub fn nice_steps(lowest: i32, highest: i32) -> impl Iterator<Item = f64> {
    (lowest..=highest).flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
}

/// Row of the colour bar that shows the fraction `t` of the scale (1 at the top row).
pub fn bar_row(t: f64, height: usize) -> usize {
    let last = height.saturating_sub(1) as f64;
    ((1.0 - t.clamp(0.0, 1.0)) * last).round() as usize
}

/// Draws a vertical colour bar (0 at the bottom, `top` at the top, over the image's whole
/// height) into the panel that starts at column `x0`, with a tick at each of `ticks` and a
/// label beside it that `label(value, decimals)` writes. A label that would overlap the one
/// below it is left out (only on images a few labels tall); its tick is still drawn.
pub fn draw_legend(
    out: &mut Rgb8Image,
    x0: usize,
    top: f64,
    ticks: &Ticks,
    label: &dyn Fn(f64, usize) -> String,
) {
    let height = out.height;
    let s = legend_scale(height);
    let bar_x = x0 + 3 * s;
    let bar_width = 6 * s;
    for y in 0..height {
        let t = if height > 1 {
            (height - 1 - y) as f64 / (height - 1) as f64
        } else {
            1.0
        };
        out.fill_rect(bar_x, y, bar_width, 1, colour_map(t));
    }

    let glyph_height = 5 * s;
    let tick_x = bar_x + bar_width;
    let label_x = x0 + label_offset(height);
    // Rows taken by labels drawn so far.
    let mut taken: Vec<(usize, usize)> = Vec::new();
    for &value in &ticks.values {
        let row = bar_row(value / top, height);
        let tick_y = row.saturating_sub(s / 2);
        out.fill_rect(tick_x, tick_y, 2 * s, s, PANEL_INK);
        let label_y = row
            .saturating_sub(glyph_height / 2)
            .min(height.saturating_sub(glyph_height));
        let rows = (label_y, label_y + glyph_height);
        if taken.iter().any(|&(a, b)| rows.0 < b && a < rows.1) {
            continue;
        }
        taken.push(rows);
        draw_text(out, label_x, label_y, &label(value, ticks.decimals), s);
    }
}

/// A glyph of the built-in font: its width in font pixels and five rows, most significant bit
/// on the left. Digits, `%`, `.`, `-`, `/`, space, and the letters of common units (`lx`,
/// `klx`, `cd/m2`, `W/m2`).
pub fn glyph(c: char) -> Option<(usize, [u8; 5])> {
    let rows = match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b001, 0b001, 0b001],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '%' => [0b101, 0b001, 0b010, 0b100, 0b101],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '/' => [0b001, 0b001, 0b010, 0b100, 0b100],
        'c' => [0b000, 0b111, 0b100, 0b100, 0b111],
        'd' => [0b001, 0b001, 0b111, 0b101, 0b111],
        'k' => [0b100, 0b101, 0b110, 0b101, 0b101],
        'x' => [0b000, 0b101, 0b010, 0b010, 0b101],
        // Narrow and wide glyphs: an `l` as wide as a digit reads as a `1`; `m` and `W` need
        // three strokes.
        'l' => return Some((2, [0b10, 0b10, 0b10, 0b10, 0b11])),
        'm' => return Some((5, [0b00000, 0b11110, 0b10101, 0b10101, 0b10101])),
        'W' => return Some((5, [0b10001, 0b10001, 0b10101, 0b10101, 0b01010])),
        '.' => return Some((1, [0, 0, 0, 0, 1])),
        ' ' => return Some((1, [0; 5])),
        _ => return None,
    };
    Some((3, rows))
}

/// Width in image pixels of `text` drawn with font pixels of `s` image pixels, the gap after
/// each glyph included (what [`draw_text`] advances by).
pub fn text_width(text: &str, s: usize) -> usize {
    text.chars()
        .filter_map(glyph)
        .map(|(width, _)| (width + 1) * s)
        .sum()
}

/// Draws `text` in [`PANEL_INK`] with its top-left corner at (x, y), each font pixel `s × s`
/// image pixels, one font pixel between glyphs. Characters without a glyph are skipped.
pub fn draw_text(out: &mut Rgb8Image, x: usize, y: usize, text: &str, s: usize) {
    let mut cursor = x;
    for c in text.chars() {
        let Some((width, rows)) = glyph(c) else {
            continue;
        };
        for (r, bits) in rows.iter().enumerate() {
            for column in 0..width {
                if bits >> (width - 1 - column) & 1 == 1 {
                    out.fill_rect(cursor + column * s, y + r * s, s, s, PANEL_INK);
                }
            }
        }
        cursor += (width + 1) * s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_fit_their_widths() {
        // A glyph's rows must not use bits beyond its width, or draw_text would lose them.
        for c in "0123456789%-/cdklxmW. ".chars() {
            let (width, rows) = glyph(c).expect("a glyph");
            assert!(rows.iter().all(|r| u32::from(*r) < 1 << width), "{c:?}");
        }
        assert_eq!(glyph('?'), None);
        assert_eq!(text_width("50.0%", 1), 4 + 4 + 2 + 4 + 4);
        assert_eq!(text_width("1 lx", 2), 2 * (4 + 2 + 3 + 4));
    }

    #[test]
    fn ticks_run_from_zero_to_the_top() {
        // 256 rows, top 50: the first step at least 32 rows apart is 10 (50 labels 255 rows).
        let t = ticks(50.0, 256, nice_steps(-2, 5));
        assert_eq!(t.step, 10.0);
        assert_eq!(t.decimals, 0);
        assert_eq!(t.values, [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]);
        // No candidate fits a 3-row bar (7 rows apart are needed): the top alone.
        let t = ticks(0.3, 3, nice_steps(-2, -2));
        assert_eq!(t.step, 0.3);
        assert_eq!(t.values, [0.0, 0.3]);
    }

    #[test]
    fn difference_image_is_byte_identical_to_before_the_move() {
        // FNV-1a hashes of `compare::difference_image` for these inputs, recorded with the
        // code as it was before the image, colour map, font and legend moved here (commit
        // f900870): the move and the generalised labels must not change a byte. The sizes
        // cover font pixels 1 to 8, a label skipped for lack of room, and tops whose labels
        // need 0 to 3 decimals.
        use crate::io::image_file::Image;
        let cases = [
            (16, 8, 0.5, (50, 0xb763_229c_1132_a843_u64)),
            (40, 256, 0.5, (108, 0x9b2e_c4b9_6b7e_9dc7)),
            (3, 1, 0.5, (37, 0xf84e_52a0_9fda_ad9c)),
            (7, 700, 0.37, (143, 0x3785_9150_5c1b_6eae)),
            (50, 90, 0.002, (84, 0x7aab_8a9e_8a7d_ce46)),
            (20, 1500, 3.0, (292, 0x0f98_73c7_c305_8798)),
        ];
        for (w, h, top, (width, expected)) in cases {
            let mut a = Image::new(w, h);
            let mut b = Image::new(w, h);
            for y in 0..h {
                for x in 0..w {
                    let v = ((x * 7 + y * 13) % 17) as f32 / 17.0;
                    b.set(x, y, [0.5, 0.4, 0.3]);
                    a.set(x, y, [0.5 + v * 0.2, 0.4, 0.3 - v * 0.1]);
                }
            }
            let d = crate::tools::compare::difference_image(&a, &b, top).expect("difference");
            let hash = d.data.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &byte| {
                (h ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3)
            });
            assert_eq!((d.width, hash), (width, expected), "{w}×{h}, top {top}");
        }
    }

    #[test]
    fn fill_rect_clips_at_the_border() {
        let mut image = Rgb8Image::filled(4, 3, [1, 2, 3]);
        image.fill_rect(2, 1, 10, 10, [9, 9, 9]);
        assert_eq!(image.get(3, 2), Some([9, 9, 9]));
        assert_eq!(image.get(1, 2), Some([1, 2, 3]));
        assert_eq!(image.data.len(), 36);
    }
}
