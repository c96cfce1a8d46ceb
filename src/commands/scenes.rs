//! What several commands share about scenes and lenslet arrays: the
//! embedded test image (CC0, `data/images/LICENSES.md`), centre crops, and
//! the TOMBO simulation design of a multiaperture file.

use anyhow::Result;
use aperture::superres::TomboDesign;
use aperture_io::multiaperture::MultiapertureDesign;
use ndarray::Array2;

pub use aperture::imaging::centre_crop;

/// The embedded camera image (512², luminance in [0, 1]).
pub fn embedded_camera() -> Result<Array2<f64>> {
    Ok(aperture_io::images::embedded_camera()?)
}

/// The reconstruction scale `r = 1/M` of a lenslet array
/// ([`aperture_workflows::tombo::scale_of`]).
pub fn scale_of(d: &MultiapertureDesign) -> Result<usize> {
    Ok(aperture_workflows::tombo::scale_of(d)?)
}

/// The simulation design of a lenslet array for sub-images of `lowres`
/// ([`aperture_workflows::tombo::design_for`]).
pub fn tombo_design(
    d: &MultiapertureDesign,
    lowres: (usize, usize),
    seed: u64,
) -> Result<(TomboDesign, usize)> {
    Ok(aperture_workflows::tombo::design_for(d, lowres, seed)?)
}
