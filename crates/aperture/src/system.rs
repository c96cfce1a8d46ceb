//! The typed, validated optical system: spectrum, first-order optics, pupil,
//! sampling and (optionally) a detector. Built by the I/O layer from a design
//! file, or directly in code.

use crate::detector::Detector;
use crate::error::{require_positive, Error, Result};
use crate::pupil::Pupil;

/// Wavelengths with relative weights. Phase terms are given in waves at
/// `reference_m`; at another wavelength λ they scale by `reference_m/λ`
/// (a wavefront error fixed in optical path length, dispersion ignored).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Wavelengths in metres.
    pub wavelengths_m: Vec<f64>,
    /// Relative weights (any positive scale).
    pub weights: Vec<f64>,
    /// Reference wavelength of the phase terms and of normalised frequencies.
    pub reference_m: f64,
}

impl Spectrum {
    /// A single wavelength.
    pub fn mono(wavelength_m: f64) -> Self {
        Spectrum {
            wavelengths_m: vec![wavelength_m],
            weights: vec![1.0],
            reference_m: wavelength_m,
        }
    }

    /// Several wavelengths; the reference is the weighted mean wavelength.
    pub fn weighted(wavelengths_m: Vec<f64>, weights: Vec<f64>) -> Self {
        let wsum: f64 = weights.iter().sum();
        let reference_m = wavelengths_m
            .iter()
            .zip(&weights)
            .map(|(l, w)| l * w)
            .sum::<f64>()
            / wsum;
        Spectrum {
            wavelengths_m,
            weights,
            reference_m,
        }
    }

    /// True for one wavelength.
    pub fn is_mono(&self) -> bool {
        self.wavelengths_m.len() == 1
    }

    /// Checks wavelengths and weights.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an empty list, mismatched lengths, or a
    /// non-positive or non-finite wavelength or weight.
    pub fn validate(&self) -> Result<()> {
        if self.wavelengths_m.is_empty() {
            return Err(Error::invalid(
                "optics.wavelengths_nm",
                "[]",
                "give at least one wavelength",
            ));
        }
        if self.weights.len() != self.wavelengths_m.len() {
            return Err(Error::invalid(
                "optics.weights",
                format!(
                    "{} weights for {} wavelengths",
                    self.weights.len(),
                    self.wavelengths_m.len()
                ),
                "give one weight per wavelength",
            ));
        }
        for l in &self.wavelengths_m {
            require_positive("optics.wavelength_nm", l * 1e9)?;
        }
        for w in &self.weights {
            require_positive("optics.weights", *w)?;
        }
        require_positive("optics.reference_wavelength_nm", self.reference_m * 1e9)?;
        Ok(())
    }
}

/// Pupil and image sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Samples across the pupil width.
    pub pupil_samples: usize,
    /// Zero-padding factor Q ≥ 1 (image sample = λN/Q).
    pub padding: f64,
    /// Precision of the FFTs of the PSF, MTF and through focus
    /// (see [`crate::fft::Precision`]; polychromatic MFT sums stay `f64`).
    pub precision: crate::fft::Precision,
}

/// A complete imaging system, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// Wavelengths and weights.
    pub spectrum: Spectrum,
    /// Effective focal length in metres.
    pub focal_length_m: f64,
    /// Working f-number N = F/D (D the pupil width along x).
    pub f_number: f64,
    /// The pupil.
    pub pupil: Pupil,
    /// Sampling.
    pub sampling: Sampling,
    /// Optional detector.
    pub detector: Option<Detector>,
}

impl System {
    /// A monochromatic system with a given pupil and sampling, no detector.
    pub fn new(
        wavelength_m: f64,
        focal_length_m: f64,
        f_number: f64,
        pupil: Pupil,
        pupil_samples: usize,
        padding: f64,
    ) -> Self {
        System {
            spectrum: Spectrum::mono(wavelength_m),
            focal_length_m,
            f_number,
            pupil,
            sampling: Sampling {
                pupil_samples,
                padding,
                precision: crate::fft::Precision::F64,
            },
            detector: None,
        }
    }

    /// Pupil width D = F/N in metres.
    pub fn diameter_m(&self) -> f64 {
        self.focal_length_m / self.f_number
    }

    /// Incoherent cutoff `1/(λ_ref·N)` in cycles per metre.
    pub fn cutoff_cyc_per_m(&self) -> f64 {
        1.0 / (self.spectrum.reference_m * self.f_number)
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for the first parameter out of range.
    pub fn validate(&self) -> Result<()> {
        self.spectrum.validate()?;
        require_positive("optics.focal_length_mm", self.focal_length_m * 1e3)?;
        require_positive("optics.f_number", self.f_number)?;
        if self.sampling.pupil_samples < 8 {
            return Err(Error::invalid(
                "sampling.pupil_samples",
                self.sampling.pupil_samples,
                "must be at least 8 (256 is a good start)",
            ));
        }
        if !(self.sampling.padding.is_finite() && self.sampling.padding >= 1.0) {
            return Err(Error::invalid(
                "sampling.padding",
                self.sampling.padding,
                "Q must be a finite number >= 1 (Q >= 2 Nyquist-samples the PSF)",
            ));
        }
        self.pupil.validate()?;
        if let Some(d) = &self.detector {
            d.validate()?;
        }
        Ok(())
    }
}
