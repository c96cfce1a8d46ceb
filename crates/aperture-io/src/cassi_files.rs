//! The files of a CASSI acquisition folder (what `aperture cassi simulate`
//! writes and `reconstruct` reads): `design.toml`, `mask.npy` (2-D for one
//! shot, `(shots, rows, columns)` otherwise), `measurement.npy` (likewise),
//! and the inputs of `simulate`: a design's user mask file and an RGB scene.

use crate::cassi::{CassiDesign, MaskSpec};
use crate::error::IoError;
use ndarray::{Array2, Array3};
use std::path::Path;

/// The user masks of a design with `[cassi.mask] kind = "file"` (a `.npy`
/// with one plane per shot, or a grayscale image), `None` otherwise.
///
/// # Errors
/// [`IoError::Read`] for an unreadable mask file.
pub fn read_design_masks(design: &CassiDesign) -> Result<Option<Vec<Array2<f64>>>, IoError> {
    let MaskSpec::File(path) = &design.mask else {
        return Ok(None);
    };
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    let masks = if is_npy {
        crate::arrays::read_npy_planes(path)?
    } else {
        vec![crate::images::read_gray(path)?]
    };
    Ok(Some(masks))
}

/// An RGB image as `(rows, columns, 3)` sRGB values in [0, 1] (a grayscale
/// image repeats its channel). Integer images are scaled to [0, 1] by their
/// type's maximum; a float image must already be in [0, 1] (it is not
/// clamped: a 0–255 float array would turn white without a word).
///
/// # Errors
/// [`IoError::Read`] for an unreadable image or a sample outside [0, 1].
pub fn read_rgb(path: &Path) -> Result<Array3<f64>, IoError> {
    let img = crate::images::read_image(path, crate::images::ColorMode::PerChannel)?;
    let ch = &img.channels;
    for (c, plane) in ch.iter().enumerate() {
        if let Some(((i, j), v)) = plane
            .indexed_iter()
            .find(|(_, v)| !(0.0..=1.0).contains(*v))
        {
            return Err(IoError::Read {
                path: path.display().to_string(),
                reason: format!(
                    "sample (row {i}, column {j}, channel {c}) = {v} is outside [0, 1]; \
                     scale the scene to [0, 1] (sRGB-encoded)"
                ),
            });
        }
    }
    let (h, w) = img.dim();
    Ok(Array3::from_shape_fn((h, w, 3), |(i, j, c)| {
        ch[c.min(ch.len() - 1)][[i, j]]
    }))
}

/// A simulated (or measured) acquisition as read from its folder.
#[derive(Debug, Clone)]
pub struct Acquisition {
    /// The design (`design.toml`).
    pub design: CassiDesign,
    /// The masks, one per shot (`mask.npy`).
    pub masks: Vec<Array2<f64>>,
    /// The measurement, one plane per shot (`measurement.npy`).
    pub measurement: Vec<Array2<f64>>,
}

/// Reads `design.toml`, `mask.npy` and `measurement.npy` from `dir`.
///
/// # Errors
/// [`IoError`] naming the file that is missing or unreadable.
pub fn read_acquisition(dir: &Path) -> Result<Acquisition, IoError> {
    Ok(Acquisition {
        design: crate::cassi::load(&dir.join("design.toml"))?,
        masks: crate::arrays::read_npy_planes(&dir.join("mask.npy"))?,
        measurement: crate::arrays::read_npy_planes(&dir.join("measurement.npy"))?,
    })
}
