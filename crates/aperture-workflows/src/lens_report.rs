//! The traced lens of the architect's report ("Real lenses and scale",
//! Brady §10.4.1, Figs. 10.23–10.24): one call that gathers what the
//! report's section draws for a `[lens]` design.
//!
//! - the trace of `aperture lens` with its defaults (uniform grid of
//!   [`REPORT_RAYS`] across the pupil, OPD on [`DEFAULT_OPD_SAMPLES`]²), so
//!   the section's EFL, f-number and spots are those of `aperture lens --json`;
//! - the polychromatic MTF at every field angle ([`crate::lens_imaging::lens_psf`]),
//!   tangential (frequencies along y, the meridional plane that holds the
//!   field) and sagittal (along x), beside the polychromatic diffraction limit
//!   `Σ wᵢ·M(ν λᵢ/λ₀) / Σ wᵢ`, with `M(ν) = (2/π)(arccos ν − ν√(1−ν²))` the
//!   clear circle's MTF and `ν` the frequency in units of the primary
//!   wavelength's cutoff `1/(λ₀N)` (each wavelength's PSF has unit sum in
//!   the core's spectral sum, so its MTF is the weighted mean);
//! - the lens-scale study of `aperture lens-scale` on axis over
//!   [`REPORT_SCALES`] × [`REPORT_F_NUMBERS`] (best-focus RMS spot against
//!   the Airy radius `1.21967·λN`, the crossover `N*` and its fitted exponent
//!   beside Lohmann's 1/3).

use crate::lens::{run as trace_lens, LensResult, LensSpec, PupilSampling};
use crate::lens_imaging::{lens_psf, LensPupilSpec};
use crate::lens_scale::{run as scale_lens, LensScaleResult, LensScaleSpec};
use crate::table::sig;
use crate::WorkflowResult;
use aperture::analytic::circular_mtf;
use aperture_io::lens::LensDesign;
use serde::Serialize;

/// Rays across the pupil diameter of the report's trace (the default of
/// `aperture lens --rays`).
pub const REPORT_RAYS: usize = 128;
/// Scales of the report's lens-scale study.
pub const REPORT_SCALES: [f64; 4] = [0.25, 1.0, 4.0, 16.0];
/// F-numbers of the report's lens-scale study.
pub const REPORT_F_NUMBERS: [f64; 6] = [3.0, 4.5, 7.0, 10.0, 15.0, 22.0];
/// Rays across the pupil of the report's lens-scale study (the default of
/// `aperture lens-scale --rays`).
pub const REPORT_SCALE_RAYS: usize = 128;
/// OPD samples of the report's lens-scale study (as `aperture lens-scale`).
pub const REPORT_SCALE_OPD_SAMPLES: usize = 64;

/// The MTF of the lens at one field angle, tangential and sagittal, with the
/// polychromatic diffraction limit (see the module docs).
#[derive(Debug, Clone, Serialize)]
pub struct FieldMtf {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Frequencies, cycles/mm, from 0 to the primary cutoff `1/(λ₀N)`.
    pub freq_cyc_per_mm: Vec<f64>,
    /// Tangential MTF (frequencies along y).
    pub tangential: Vec<f64>,
    /// Sagittal MTF (frequencies along x).
    pub sagittal: Vec<f64>,
    /// Diffraction-limited polychromatic MTF of the same f-number.
    pub diffraction_limit: Vec<f64>,
    /// Strehl ratio of the polychromatic PSF (peak over the polychromatic
    /// diffraction-limited peak).
    pub strehl: f64,
}

/// What the report's lens section draws.
#[derive(Debug)]
pub struct LensReport {
    /// The design.
    pub design: LensDesign,
    /// The trace of `aperture lens` (defaults).
    pub trace: LensResult,
    /// One MTF per field angle of the lens.
    pub mtf: Vec<FieldMtf>,
    /// The lens-scale study on axis.
    pub scale: LensScaleResult,
}

/// The polychromatic diffraction limit at `nu` (units of the primary cutoff).
fn diffraction_limit(d: &LensDesign, nu: f64) -> f64 {
    let l0 = d.lens.primary_wavelength_nm;
    let total: f64 = d.weights.iter().sum();
    d.lens
        .wavelengths_nm
        .iter()
        .zip(&d.weights)
        .map(|(l, w)| w * circular_mtf(nu * l / l0))
        .sum::<f64>()
        / total
}

/// The MTF of the lens at `field_deg`.
fn field_mtf(d: &LensDesign, field_deg: f64, max_memory_gb: f64) -> WorkflowResult<FieldMtf> {
    let spec = LensPupilSpec {
        field_deg: Some(field_deg),
        ..Default::default()
    };
    let p = lens_psf(d, &spec, max_memory_gb)?;
    let sl = p.mtf.slices();
    let keep: Vec<usize> = (0..sl.freq_norm.len())
        .filter(|&k| sl.freq_norm[k] <= 1.0 + 1e-9)
        .collect();
    let pick = |v: &[f64]| keep.iter().map(|&k| sig(v[k])).collect::<Vec<_>>();
    Ok(FieldMtf {
        field_deg,
        freq_cyc_per_mm: keep
            .iter()
            .map(|&k| sig(sl.freq_cyc_per_m[k] * 1e-3))
            .collect(),
        tangential: pick(&sl.y),
        sagittal: pick(&sl.x),
        diffraction_limit: keep
            .iter()
            .map(|&k| sig(diffraction_limit(d, sl.freq_norm[k])))
            .collect(),
        strehl: sig(p.psf.strehl),
    })
}

/// Traces the lens, its MTF per field and its lens-scale study (see the
/// module docs).
///
/// # Errors
/// The lens's paraxial or tracing errors, an OPD too steep for the pupil
/// sampling, the memory limit, or a scaled lens that cannot be traced.
pub fn run(d: &LensDesign, max_memory_gb: f64) -> WorkflowResult<LensReport> {
    let trace = trace_lens(&LensSpec {
        design: d.clone(),
        rays: REPORT_RAYS,
        sampling: PupilSampling::Uniform,
        opd_samples: None,
        padding: 2.0,
    })?;
    let mtf = d
        .lens
        .field_angles_deg
        .iter()
        .map(|&f| field_mtf(d, f, max_memory_gb))
        .collect::<Result<Vec<_>, _>>()?;
    let scale = scale_lens(&LensScaleSpec {
        design: d.clone(),
        scales: REPORT_SCALES.to_vec(),
        f_numbers: REPORT_F_NUMBERS.to_vec(),
        field_deg: 0.0,
        rays: REPORT_SCALE_RAYS,
        opd_samples: REPORT_SCALE_OPD_SAMPLES,
    })?;
    Ok(LensReport {
        design: d.clone(),
        trace,
        mtf,
        scale,
    })
}
