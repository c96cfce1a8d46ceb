//! The quality of a reconstruction against the truth: RMS error, PSNR and
//! SSIM, with the truth scaled to [0, 1] first.
//!
//! `truth₀₁ = (truth − min)/(max − min)`; `rms_error = √(mean((x − truth₀₁)²))`,
//! `psnr_db = 20·log10(1/rms_error)` (peak 1), and SSIM with data range 1
//! (Wang et al. 2004, the core's [`aperture::restore::ssim`]). The
//! reconstruction itself is not rescaled: an image reconstructed from the
//! sinogram of a truth already in [0, 1] (the Shepp–Logan phantom) is
//! compared as it is, as in scikit-image's examples.

use aperture::restore::{psnr, rmse, ssim};
use aperture::{Error, Result};
use ndarray::Array2;

/// The scores of one reconstruction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quality {
    /// PSNR in dB for a peak of 1.
    pub psnr_db: f64,
    /// Root-mean-square error.
    pub rms_error: f64,
    /// Mean SSIM (data range 1); `None` for images under 11×11.
    pub ssim: Option<f64>,
}

impl Quality {
    /// Scores `image` against `truth` (scaled to [0, 1]).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `truth` for another shape, non-finite
    /// values or a constant truth.
    pub fn of(image: &Array2<f64>, truth: &Array2<f64>) -> Result<Self> {
        if image.dim() != truth.dim() {
            return Err(Error::invalid(
                "truth",
                format!("{:?}", truth.dim()),
                format!(
                    "the truth must have the reconstruction's shape {:?}",
                    image.dim()
                ),
            ));
        }
        crate::geometry::check_finite("truth", truth)?;
        let lo = truth.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = truth.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi <= lo {
            return Err(Error::invalid(
                "truth",
                format!("constant {lo}"),
                "the truth image must not be constant",
            ));
        }
        let scaled = truth.mapv(|v| (v - lo) / (hi - lo));
        let (rows, cols) = image.dim();
        let ssim = if rows >= 11 && cols >= 11 {
            Some(ssim(image, &scaled, 1.0)?)
        } else {
            None
        };
        Ok(Quality {
            psnr_db: psnr(image, &scaled, 1.0)?,
            rms_error: rmse(image, &scaled)?,
            ssim,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psnr_is_the_rms_error_in_decibels_and_the_truth_is_rescaled() {
        let truth = Array2::from_shape_fn((16, 16), |(i, j)| 2.0 + ((i + j) % 3) as f64);
        let scaled = truth.mapv(|v| (v - 2.0) / 2.0);
        let image = scaled.mapv(|v| v + 0.01);
        let q = Quality::of(&image, &truth).unwrap();
        assert!((q.rms_error - 0.01).abs() < 1e-12);
        assert!((q.psnr_db - 40.0).abs() < 1e-9);
        assert!(Quality::of(&image, &Array2::ones((16, 16))).is_err());
        assert!(Quality::of(&image, &Array2::zeros((8, 16))).is_err());
    }
}
