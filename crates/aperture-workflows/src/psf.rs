//! `psf`: the PSF of a design at focus, its MTF (optical slices, and the
//! pixel and system MTF with a detector) and its metrics: Strehl ratio,
//! encircled energy (EE50, EE80), ensquared energy in one pixel. The PSF is
//! unit-sum on the grid `dx_psf = λ·F/(N_pupil·dx_pupil)` (see the core's
//! `psf` module); the MTF is 1 at zero frequency.

use crate::design_summary::DesignSummary;
use crate::table::{header, sig, CsvRow};
use crate::{WorkflowError, WorkflowResult};
use aperture::analytic::J1_FIRST_ZERO;
use aperture::memory;
use aperture::otf::{interpolate, mtf_of_psf_in, Mtf};
use aperture::psf::{system_psf, Psf};
use aperture_io::design::Design;
use serde::Serialize;

/// What to compute: the PSF of `design` at focus.
#[derive(Debug, Clone)]
pub struct PsfSpec {
    /// The validated design.
    pub design: Design,
    /// Refuse when the memory estimate exceeds this many GB.
    pub max_memory_gb: f64,
}

/// The MTF at one of the design's frequencies.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MtfAt {
    /// Frequency, cycles/mm.
    pub freq_cyc_per_mm: f64,
    /// Frequency over the cutoff 1/(λN).
    pub freq_norm: f64,
    /// MTF along x.
    pub mtf_x: f64,
    /// MTF along y.
    pub mtf_y: f64,
    /// Azimuthally averaged MTF.
    pub mtf_radial: f64,
}

/// The numbers of `summary.json` (values rounded to ten significant digits).
#[derive(Debug, Clone, Serialize)]
pub struct PsfSummary {
    /// The system.
    pub design: DesignSummary,
    /// Strehl ratio at focus.
    pub strehl: f64,
    /// PSF sample spacing, µm.
    pub psf_sample_um: f64,
    /// Samples per side of the PSF grid.
    pub grid_size: usize,
    /// Fraction of the pupil energy inside the grid.
    pub energy_in_grid: f64,
    /// First zero of the Airy pattern 1.22·λN, µm.
    pub airy_first_zero_um: f64,
    /// Radius holding 50% of the energy, µm.
    pub ee50_radius_um: f64,
    /// Radius holding 80% of the energy, µm.
    pub ee80_radius_um: f64,
    /// Energy inside one detector pixel centred on the peak (with a detector).
    pub ensquared_energy_pixel: Option<f64>,
    /// The MTF at the design's frequencies.
    pub mtf_at: Vec<MtfAt>,
    /// The off-axis stretch `[s_x, s_y]` (sagittal, tangential) of a traced
    /// lens's PSF: the image laid out on the flat image plane, `[1, 1]` on
    /// axis ([`aperture_lens::bundle::image_stretch`]). Absent for pupil
    /// designs, which are paraxial.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub image_stretch: Option<[f64; 2]>,
    /// Non-fatal sampling problems.
    pub warnings: Vec<String>,
}

/// One row of `mtf.csv`: the optical slices, and with a detector the pixel
/// MTF and the system MTF (optical × pixel).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MtfRow {
    /// Frequency, cycles/mm.
    pub freq_cyc_per_mm: f64,
    /// Frequency over the cutoff.
    pub freq_norm: f64,
    /// Optical MTF along x.
    pub mtf_x: f64,
    /// Optical MTF along y.
    pub mtf_y: f64,
    /// Optical MTF, azimuthal average.
    pub mtf_radial: f64,
    /// Pixel MTF and system MTF along x, y and radial, with a detector.
    pub pixel: Option<PixelMtf>,
}

/// The detector part of an [`MtfRow`].
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PixelMtf {
    /// Pixel MTF |sinc(f·w)|.
    pub pixel_mtf: f64,
    /// System MTF along x.
    pub system_mtf_x: f64,
    /// System MTF along y.
    pub system_mtf_y: f64,
    /// System MTF, radial.
    pub system_mtf_radial: f64,
}

impl CsvRow for MtfRow {
    fn cells(&self) -> Vec<f64> {
        let mut r = vec![
            self.freq_cyc_per_mm,
            self.freq_norm,
            self.mtf_x,
            self.mtf_y,
            self.mtf_radial,
        ];
        if let Some(p) = self.pixel {
            r.extend([
                p.pixel_mtf,
                p.system_mtf_x,
                p.system_mtf_y,
                p.system_mtf_radial,
            ]);
        }
        r
    }
}

/// The PSF, its MTF and the summary of one design.
#[derive(Debug, Clone)]
pub struct PsfResult {
    /// The PSF at focus.
    pub psf: Psf,
    /// Its MTF.
    pub mtf: Mtf,
    /// `summary.json`.
    pub summary: PsfSummary,
    /// The rows of `mtf.csv`.
    pub mtf_rows: Vec<MtfRow>,
}

impl PsfResult {
    /// The header of `mtf.csv` (pixel and system columns with a detector).
    pub fn mtf_header(&self) -> Vec<String> {
        let mut h = header(&[
            "freq_cyc_per_mm",
            "freq_norm",
            "mtf_x",
            "mtf_y",
            "mtf_radial",
        ]);
        if self.mtf_rows.first().is_some_and(|r| r.pixel.is_some()) {
            h.extend(header(&[
                "pixel_mtf",
                "system_mtf_x",
                "system_mtf_y",
                "system_mtf_radial",
            ]));
        }
        h
    }

    /// The text of `mtf.csv`.
    pub fn mtf_csv(&self) -> String {
        crate::table::csv(&self.mtf_header(), &self.mtf_rows)
    }
}

/// Computes the PSF of a design at focus, its MTF and metrics.
///
/// # Errors
/// The memory limit, or undersampling of the pupil phase (core errors).
pub fn psf(spec: &PsfSpec) -> WorkflowResult<PsfResult> {
    let design = &spec.design;
    let sys = &design.system;
    memory::check("the PSF", memory::psf_bytes(sys), spec.max_memory_gb)?;
    let psf = system_psf(sys, 0.0)?;
    Ok(psf_result(design, psf))
}

/// The MTF, metrics and tables of a PSF computed for `design` (its
/// wavelengths, f-number, detector and MTF frequencies), whichever way the
/// PSF was made.
pub fn psf_result(design: &Design, psf: Psf) -> PsfResult {
    let sys = &design.system;
    let mtf = mtf_of_psf_in(&psf, sys.sampling.precision);
    let sl = mtf.slices();
    let lam_n = sys.spectrum.reference_m * sys.f_number;
    let mtf_at = design
        .mtf_frequencies_cyc_per_m
        .iter()
        .map(|f| MtfAt {
            freq_cyc_per_mm: sig(f * 1e-3),
            freq_norm: sig(f / mtf.cutoff_cyc_per_m),
            mtf_x: sig(interpolate(&sl.freq_cyc_per_m, &sl.x, *f)),
            mtf_y: sig(interpolate(&sl.freq_cyc_per_m, &sl.y, *f)),
            mtf_radial: sig(interpolate(&sl.freq_cyc_per_m, &sl.radial, *f)),
        })
        .collect();
    let summary = PsfSummary {
        design: DesignSummary::of(design),
        strehl: sig(psf.strehl),
        psf_sample_um: sig(psf.sample_um()),
        grid_size: psf.grid.cols,
        energy_in_grid: sig(psf.energy_in_grid),
        airy_first_zero_um: sig(J1_FIRST_ZERO / std::f64::consts::PI * lam_n * 1e6),
        ee50_radius_um: sig(psf.encircled_radius(0.5) * 1e6),
        ee80_radius_um: sig(psf.encircled_radius(0.8) * 1e6),
        ensquared_energy_pixel: sys
            .detector
            .map(|d| sig(psf.ensquared_energy(0.5 * d.pixel_pitch_m))),
        mtf_at,
        image_stretch: None,
        warnings: psf.warnings.clone(),
    };
    let mtf_rows = (0..sl.freq_cyc_per_m.len())
        .map(|k| {
            let f = sl.freq_cyc_per_m[k];
            MtfRow {
                freq_cyc_per_mm: f * 1e-3,
                freq_norm: sl.freq_norm[k],
                mtf_x: sl.x[k],
                mtf_y: sl.y[k],
                mtf_radial: sl.radial[k],
                pixel: sys.detector.map(|d| {
                    let p = d.mtf_1d(f);
                    PixelMtf {
                        pixel_mtf: p,
                        system_mtf_x: sl.x[k] * p,
                        system_mtf_y: sl.y[k] * p,
                        system_mtf_radial: sl.radial[k] * p,
                    }
                }),
            }
        })
        .collect();
    PsfResult {
        psf,
        mtf,
        summary,
        mtf_rows,
    }
}

/// A loaded design with the `--precision` override (`f64` or `f32`) applied:
/// an imaging design takes it as its FFT precision (its `[sampling]
/// precision` otherwise); a traced lens runs in f64 and refuses it.
/// `None` leaves the design as loaded.
///
/// # Errors
/// [`WorkflowError::InvalidInput`] naming `--precision` for another name,
/// or for any override of a lens design.
pub fn with_precision(
    design: aperture_io::lens::ImagingOrLens,
    precision: Option<&str>,
) -> WorkflowResult<aperture_io::lens::ImagingOrLens> {
    use aperture_io::lens::ImagingOrLens;
    let Some(name) = precision else {
        return Ok(design);
    };
    let refuse = |message: String| WorkflowError::InvalidInput {
        field: "--precision".into(),
        value: name.into(),
        message,
    };
    match design {
        ImagingOrLens::Imaging(mut d) => {
            d.system.sampling.precision = aperture::fft::Precision::parse(name).ok_or_else(|| {
                refuse(format!("invalid --precision {name}: use --precision f64 (default) or --precision f32"))
            })?;
            Ok(ImagingOrLens::Imaging(d))
        }
        ImagingOrLens::Lens(_) => Err(refuse(
            "--precision is for imaging designs ([optics] + [pupil]); a lens design ([lens]) runs in f64: drop --precision".into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aperture_io::lens::{load_imaging_or_lens, ImagingOrLens};

    fn example(name: &str) -> ImagingOrLens {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples")
            .join(name);
        load_imaging_or_lens(&p).unwrap()
    }

    #[test]
    fn precision_overrides_imaging_designs_only() {
        let ImagingOrLens::Imaging(d) =
            with_precision(example("clear_f2.toml"), Some("f32")).unwrap()
        else {
            panic!("an imaging design stays one");
        };
        assert_eq!(d.system.sampling.precision, aperture::fft::Precision::F32);
        let m = with_precision(example("clear_f2.toml"), Some("f16"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            m,
            "invalid --precision f16: use --precision f64 (default) or --precision f32"
        );
        let m = with_precision(example("cooke_triplet.toml"), Some("f64"))
            .unwrap_err()
            .to_string();
        assert!(m.starts_with("--precision is for imaging designs"), "{m}");
        assert!(with_precision(example("cooke_triplet.toml"), None).is_ok());
    }
}
