//! The blur of each depth plane from the wave core: the defocus PSF of a
//! lenslet (clear circular pupil of f-number `N`, focal length `f`, focused
//! at `s`) for an object at range `z`, with the defocus
//! `W20 = D²/8·(1/z − 1/s)` (`D = f/N`; [`aperture::dof::w20_m`]),
//! propagated by the MFT on a grid `o` times finer than the pixel
//! ([`aperture::psf::mono_psf_on_grid`]) and integrated over the `o × o`
//! sub-samples of each pixel (box pixels of fill factor 1): the pixel PSF
//! of [`crate::operator::PlaneOptics::PixelPsf`].

use crate::geometry::inverse_range;
use crate::operator::PlaneOptics;
use aperture::error::require_positive;
use aperture::grid::{Grid, Plane};
use aperture::pupil::Pupil;
use aperture::{Error, Result};
use ndarray::Array2;

/// A lenslet's optics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LensletOptics {
    /// Focal length `f` (m).
    pub focal_m: f64,
    /// f-number `N`.
    pub f_number: f64,
    /// Wavelength `λ` (m).
    pub wavelength_m: f64,
    /// Pixel pitch `Δ` (m).
    pub pixel_pitch_m: f64,
    /// Focus distance `s` (m, `+inf` for infinity).
    pub focus_m: f64,
}

/// Sub-samples per pixel and axis of the PSF before pixel integration.
const OVERSAMPLE: usize = 5;
/// Pupil samples across the diameter.
const PUPIL_SAMPLES: usize = 128;

impl LensletOptics {
    /// The pixel PSF (odd `size_px × size_px`, centred, unit sum) of an
    /// object at `range_m`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for non-positive lengths, an even or zero
    /// size, or a range that is not a distance; the core's
    /// [`Error::Undersampled`] when the defocus is too strong for the pupil
    /// sampling.
    pub fn pixel_psf(&self, range_m: f64, size_px: usize) -> Result<Array2<f64>> {
        for (f, v) in [
            ("focal_m", self.focal_m),
            ("f_number", self.f_number),
            ("wavelength_m", self.wavelength_m),
            ("pixel_pitch_m", self.pixel_pitch_m),
        ] {
            require_positive(f, v)?;
        }
        if size_px == 0 || size_px.is_multiple_of(2) {
            return Err(Error::invalid(
                "size_px",
                size_px,
                "must be odd (the PSF is centred on a pixel)",
            ));
        }
        inverse_range("range_m", range_m)?;
        inverse_range("focus_m", self.focus_m)?;
        let d = self.focal_m / self.f_number;
        let w20_waves = aperture::dof::w20_waves(
            self.focal_m,
            self.f_number,
            self.focus_m,
            range_m,
            self.wavelength_m,
        );
        let pupil = Pupil::circle().sample(PUPIL_SAMPLES, d);
        let m = size_px * OVERSAMPLE;
        let grid = Grid::centred(m, self.pixel_pitch_m / OVERSAMPLE as f64, Plane::Image);
        let fine = aperture::psf::mono_psf_on_grid(
            &pupil,
            1.0,
            w20_waves,
            self.wavelength_m,
            self.f_number,
            &grid,
        )?;
        let mut px = Array2::<f64>::zeros((size_px, size_px));
        for ((i, j), v) in fine.indexed_iter() {
            px[[i / OVERSAMPLE, j / OVERSAMPLE]] += v;
        }
        let s = px.sum();
        Ok(px / s)
    }

    /// [`PlaneOptics::PixelPsf`] for each range.
    ///
    /// # Errors
    /// As [`Self::pixel_psf`].
    pub fn planes(&self, ranges_m: &[f64], size_px: usize) -> Result<Vec<PlaneOptics>> {
        ranges_m
            .iter()
            .map(|&z| Ok(PlaneOptics::PixelPsf(self.pixel_psf(z, size_px)?)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn optics() -> LensletOptics {
        LensletOptics {
            focal_m: 5e-3,
            f_number: 2.0,
            wavelength_m: 550e-9,
            pixel_pitch_m: 1.65e-6,
            focus_m: f64::INFINITY,
        }
    }

    /// Second moment of a centred PSF about its centre (px²).
    fn spread(p: &Array2<f64>) -> f64 {
        let c = (p.nrows() / 2) as f64;
        p.indexed_iter()
            .map(|((i, j), v)| v * ((i as f64 - c).powi(2) + (j as f64 - c).powi(2)))
            .sum()
    }

    #[test]
    fn defocus_grows_towards_the_lens_and_vanishes_at_focus() {
        let o = optics();
        let far = o.pixel_psf(f64::INFINITY, 9).unwrap();
        let near = o.pixel_psf(0.2, 9).unwrap();
        assert!((far.sum() - 1.0).abs() < 1e-12);
        // symmetric about the centre
        assert!(
            (far[[4, 3]] - far[[4, 5]]).abs() < 1e-9 && (far[[3, 4]] - far[[5, 4]]).abs() < 1e-9
        );
        assert!(
            spread(&near) > 2.0 * spread(&far),
            "{} vs {}",
            spread(&near),
            spread(&far)
        );
        // in focus at 0.5 m: sharper there than at infinity
        let f = LensletOptics { focus_m: 0.5, ..o };
        assert!(
            spread(&f.pixel_psf(0.5, 9).unwrap()) < spread(&f.pixel_psf(f64::INFINITY, 9).unwrap())
        );
        assert!(o.pixel_psf(0.0, 9).is_err() && o.pixel_psf(1.0, 8).is_err());
    }
}
