//! The film: the in-memory image the pixel loop writes, linear RGB pixels and operations on
//! them. Encoding it into files is [`crate::io::image_file`]'s job.

use std::path::Path;

use crate::error::{Error, Result};

/// A linear-light RGB image, row-major from the top-left, radiance in W/(m²·sr) per channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height` pixels, row by row from the top-left.
    pub pixels: Vec<[f32; 3]>,
}

impl Image {
    /// A black image.
    ///
    /// # Panics
    /// If `width * height` overflows `usize` (a programming error: sizes from files are checked
    /// before they get here).
    pub fn new(width: usize, height: usize) -> Image {
        let count = width
            .checked_mul(height)
            .expect("image size overflows usize");
        Image {
            width,
            height,
            pixels: vec![[0.0; 3]; count],
        }
    }

    /// Index of pixel (x, y), checking both coordinates: an `x` past the row end must not
    /// silently address a pixel of the next row.
    fn index(&self, x: usize, y: usize) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) is outside the {}x{} image",
            self.width,
            self.height
        );
        y * self.width + x
    }

    /// The pixel at column `x`, row `y` (row 0 is the top).
    ///
    /// # Panics
    /// If (x, y) is outside the image.
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.pixels[self.index(x, y)]
    }

    /// Sets the pixel at column `x`, row `y` (row 0 is the top).
    ///
    /// # Panics
    /// If (x, y) is outside the image.
    pub fn set(&mut self, x: usize, y: usize, rgb: [f32; 3]) {
        let index = self.index(x, y);
        self.pixels[index] = rgb;
    }

    /// Mean of each channel over all pixels, summed in `f64` so that large images do not lose
    /// precision. An empty image has mean zero.
    pub fn mean(&self) -> [f64; 3] {
        if self.pixels.is_empty() {
            return [0.0; 3];
        }
        let mut sum = [0.0f64; 3];
        for p in &self.pixels {
            for c in 0..3 {
                sum[c] += f64::from(p[c]);
            }
        }
        let n = self.pixels.len() as f64;
        [sum[0] / n, sum[1] / n, sum[2] / n]
    }

    /// Checks that the public fields agree, so that encoders never index out of bounds.
    pub(crate) fn check_consistent(&self, path: &Path) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::Image {
                path: path.to_path_buf(),
                message: format!(
                    "cannot write an image of zero size ({}x{}); give a width and height of at \
                     least 1",
                    self.width, self.height
                ),
            });
        }
        if self.width.checked_mul(self.height) != Some(self.pixels.len()) {
            return Err(Error::Image {
                path: path.to_path_buf(),
                message: format!(
                    "the image claims {}x{} pixels but holds {}; this is a bug in the program \
                     that built the image",
                    self.width,
                    self.height,
                    self.pixels.len()
                ),
            });
        }
        Ok(())
    }
}
