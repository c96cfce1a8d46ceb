//! What several commands share about scenes and lenslet arrays: the
//! embedded test image (CC0, `data/images/LICENSES.md`) and centre crops
//! (the TOMBO design of a multiaperture file is
//! [`aperture_workflows::tombo::design_for`]).

use anyhow::Result;
use ndarray::Array2;

pub use aperture::imaging::centre_crop;

/// The embedded camera image (512², luminance in [0, 1]).
pub fn embedded_camera() -> Result<Array2<f64>> {
    Ok(aperture_io::images::embedded_camera()?)
}
