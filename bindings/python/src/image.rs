//! Images as numpy arrays: (height, width, 3) float32 radiance in W/(m²·sr).

use crate::errors::{invalid_option, py_err};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use radiosity::io::image_file::{
    DEFAULT_EXPOSURE, Image, read_image as core_read, tone_map_srgb8, write_image as core_write,
};
use std::path::PathBuf;

fn to_image(py: Python<'_>, array: &PyReadonlyArray3<'_, f32>) -> PyResult<Image> {
    let shape = array.shape();
    let (height, width, channels) = (shape[0], shape[1], shape[2]);
    if channels != 3 || width == 0 || height == 0 {
        return Err(invalid_option(
            py,
            format!("an image of shape ({height}, {width}, {channels}) was given"),
            "give an array of shape (height, width, 3) with height and width of at least 1",
        ));
    }
    let view = array.as_array();
    let mut image = Image::new(width, height);
    for ((y, x, c), value) in view.indexed_iter() {
        image.pixels[y * width + x][c] = *value;
    }
    Ok(image)
}

/// Writes an image by extension: `.png` (tone-mapped sRGB, `exposure` in stops), `.exr` or
/// `.pfm` (linear float radiance; exposure not applied).
#[pyfunction]
#[pyo3(signature = (path, image, exposure = DEFAULT_EXPOSURE))]
pub fn write_image(
    py: Python<'_>,
    path: PathBuf,
    image: PyReadonlyArray3<'_, f32>,
    exposure: f32,
) -> PyResult<()> {
    let image = to_image(py, &image)?;
    py.detach(|| core_write(&path, &image, exposure))
        .map_err(py_err(py))
}

/// Reads an image (EXR, PFM, HDR, PNG) as linear radiance, shape (height, width, 3), float32.
#[pyfunction]
pub fn read_image<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let image = py.detach(|| core_read(&path)).map_err(py_err(py))?;
    let flat: Vec<f32> = image.pixels.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([image.height, image.width, 3])
}

/// PNG bytes of the image, tone-mapped as `write_image` does (for Jupyter's `_repr_png_`).
#[pyfunction]
#[pyo3(signature = (image, exposure = DEFAULT_EXPOSURE))]
pub fn encode_png<'py>(
    py: Python<'py>,
    image: PyReadonlyArray3<'_, f32>,
    exposure: f32,
) -> PyResult<Bound<'py, PyBytes>> {
    let image = to_image(py, &image)?;
    let (width, height) = match (u32::try_from(image.width), u32::try_from(image.height)) {
        (Ok(w), Ok(h)) => (w, h),
        _ => {
            return Err(invalid_option(
                py,
                format!(
                    "an image of {}×{} pixels is too large for PNG",
                    image.width, image.height
                ),
                "write it as .exr instead",
            ));
        }
    };
    let rgb = tone_map_srgb8(&image, exposure);
    let mut bytes = Vec::new();
    {
        use ::image::ImageEncoder as _;
        ::image::codecs::png::PngEncoder::new(&mut bytes)
            .write_image(&rgb, width, height, ::image::ExtendedColorType::Rgb8)
            .map_err(|e| {
                invalid_option(
                    py,
                    format!("the PNG could not be encoded: {e}"),
                    "check the image",
                )
            })?;
    }
    Ok(PyBytes::new(py, &bytes))
}
