//! The system of a design as the summaries print it: units in the key names
//! (nm, mm, µm, cycles/mm), the phase terms by kind.

use aperture_io::design::Design;
use serde::Serialize;

/// One phase term of the pupil.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseTermSummary {
    /// The term's kind (`defocus`, `cubic`, …).
    pub kind: String,
    /// The term's parameters as written by its `Debug` form, at most 200 characters.
    pub term: String,
}

/// The detector of a design.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DetectorSummary {
    /// Pixel pitch, µm.
    pub pixel_pitch_um: f64,
    /// Fill factor (active width over pitch).
    pub fill_factor: f64,
    /// Detector Nyquist 1/(2p), cycles/mm.
    pub nyquist_cyc_per_mm: f64,
}

/// The system of a design, with units in the keys.
#[derive(Debug, Clone, Serialize)]
pub struct DesignSummary {
    /// Name.
    pub name: String,
    /// Wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// Spectral weights.
    pub weights: Vec<f64>,
    /// Reference wavelength, nm.
    pub reference_wavelength_nm: f64,
    /// Focal length F, mm.
    pub focal_length_mm: f64,
    /// Working f-number N = F/D.
    pub f_number: f64,
    /// Pupil width D, mm.
    pub pupil_diameter_mm: f64,
    /// Pupil amplitude shape.
    pub pupil_shape: String,
    /// Phase terms.
    pub phase_terms: Vec<PhaseTermSummary>,
    /// Samples across the pupil.
    pub pupil_samples: usize,
    /// Padding Q.
    pub padding: f64,
    /// Coherent cutoff 1/(λN), cycles/mm.
    pub cutoff_cyc_per_mm: f64,
    /// The detector, if any.
    pub detector: Option<DetectorSummary>,
}

impl DesignSummary {
    /// The summary of `d`.
    pub fn of(d: &Design) -> Self {
        let s = &d.system;
        DesignSummary {
            name: d.name.clone(),
            wavelengths_nm: s.spectrum.wavelengths_m.iter().map(|l| l * 1e9).collect(),
            weights: s.spectrum.weights.clone(),
            reference_wavelength_nm: s.spectrum.reference_m * 1e9,
            focal_length_mm: s.focal_length_m * 1e3,
            f_number: s.f_number,
            pupil_diameter_mm: s.diameter_m() * 1e3,
            pupil_shape: s.pupil.aperture.name().to_string(),
            phase_terms: s
                .pupil
                .phase
                .iter()
                .map(|t| PhaseTermSummary {
                    kind: t.name().to_string(),
                    term: format!("{t:?}").chars().take(200).collect(),
                })
                .collect(),
            pupil_samples: s.sampling.pupil_samples,
            padding: s.sampling.padding,
            cutoff_cyc_per_mm: s.cutoff_cyc_per_m() * 1e-3,
            detector: s.detector.map(|dt| DetectorSummary {
                pixel_pitch_um: dt.pixel_pitch_m * 1e6,
                fill_factor: dt.fill_factor,
                nyquist_cyc_per_mm: dt.nyquist_cyc_per_m() * 1e-3,
            }),
        }
    }
}
