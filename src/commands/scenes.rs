//! What several commands share about scenes and lenslet arrays: the
//! embedded test image (CC0, `data/images/LICENSES.md`), centre crops, and
//! the TOMBO simulation design of a multiaperture file.

use anyhow::{bail, Result};
use aperture::superres::TomboDesign;
use aperture_io::multiaperture::MultiapertureDesign;
use ndarray::Array2;

pub use aperture::imaging::centre_crop;

/// The embedded camera image (512², luminance in [0, 1]).
pub fn embedded_camera() -> Result<Array2<f64>> {
    Ok(aperture_io::images::embedded_camera()?)
}

/// The reconstruction scale `r = 1/M` of a lenslet array.
///
/// # Errors
/// When `1/M` is not an integer.
pub fn scale_of(d: &MultiapertureDesign) -> Result<usize> {
    let m = d.system.magnification();
    let r = (1.0 / m).round();
    if (1.0 / m - r).abs() > 1e-9 * r || r < 1.0 {
        bail!(
            "{}: multiaperture.magnification = {m}: 1/M must be an integer (the reconstruction scale: the fine grid is 1/M times the sub-image grid), e.g. 0.25 or 0.5",
            d.name
        );
    }
    Ok(r as usize)
}

/// The simulation design of a lenslet array for sub-images of `lowres`:
/// shifts on the 1/n grid, each sub-imager diffraction limited with cutoff
/// Δ cycles per pixel (the cutoff 1/(λN) times the pitch Δ·λN), the file's
/// fill factor and SNR; returns it with its scale.
///
/// # Errors
/// As [`scale_of`] and [`TomboDesign::validate`].
pub fn tombo_design(
    d: &MultiapertureDesign,
    lowres: (usize, usize),
    seed: u64,
) -> Result<(TomboDesign, usize)> {
    let r = scale_of(d)?;
    let sys = &d.system;
    let design = TomboDesign {
        apertures_per_axis: sys.apertures_per_axis(),
        magnification: sys.magnification(),
        lowres,
        cutoff_cyc_per_lowres_px: Some(sys.pixel_pitch_lambda_fnum()),
        fill_factor: sys.fill_factor(),
        snr_db: Some(d.snr_db),
        seed,
    };
    design.validate()?;
    Ok((design, r))
}
