//! The architect's report's own EDOF study: restored quality against object
//! distance for each design, with one mid-range Wiener filter per design (the
//! digital-EDOF premise), beside the clear lens stopped down to cover the
//! same range geometrically (C = Airy diameter at the design f-number). Whether
//! coding beats stopping down depends on the light level (Cossairt, Gupta &
//! Nayar, IEEE TIP 2013). Built on `aperture::edof::study`.

use crate::{WorkflowError, WorkflowResult};
use aperture::dof::object_distance_for_w20_m;
use aperture::edof::study::{
    restored_quality, stopped_down_f_number, stopped_down_quality, worst_case, DetectorPixel,
    QualityRow, StudyCamera,
};
use aperture::imaging::formation::FocusedLens;
use aperture::imaging::targets::siemens_star;
use aperture::noise::NoiseModel;
use aperture::pupil::Pupil;
use aperture_io::design::Design;

/// Focus distance of the study (m); the object range spans W20 = +2 … −2 waves about it.
pub const FOCUS_M: f64 = 2.0;
/// Scene side (samples).
pub const SCENE: usize = 128;
/// Full well (e⁻), read noise (e⁻), bits, seed.
pub const NOISE: (f64, f64, u32, u64) = (20_000.0, 3.0, 12, 1);

/// Why a design's curve was not computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CurveSkipped {
    /// The study is monochromatic.
    #[error("polychromatic designs are not in the study yet")]
    Polychromatic,
    /// The design does not share the first design's scene grid.
    #[error("the study compares designs on one scene grid: same f-number, wavelength and pixels (detector, or padding without one) as the first design")]
    DifferentGrid,
    /// The study itself failed.
    #[error(transparent)]
    Failed(#[from] WorkflowError),
}

/// One design's curve, or why it was not computed.
#[derive(Debug)]
pub struct EdofCurve {
    /// Design name (or `clear stopped to f/N`).
    pub name: String,
    /// Restored quality at each distance.
    pub rows: Result<Vec<QualityRow>, CurveSkipped>,
}

impl EdofCurve {
    /// Worst PSNR and SSIM of the curve.
    pub fn worst(&self) -> Option<(f64, f64)> {
        self.rows.as_ref().ok().and_then(|r| worst_case(r))
    }
}

/// The whole study.
#[derive(Debug)]
pub struct EdofStudy {
    /// The curves, the designs' first, then the stopped-down clear lens.
    pub curves: Vec<EdofCurve>,
    /// f-number of the stopped-down clear lens, when one covers the range.
    pub stopped_f_number: Option<f64>,
    /// Pupil samples of the study.
    pub pupil_samples: usize,
    /// How a pixel of the study samples the image, in words.
    pub pixel_note: String,
}

/// The pixel model of `c` in words, for the page.
fn pixel_note(c: &StudyCamera) -> String {
    let p_um = c.sample_m() * 1e6;
    match c.pixel {
        DetectorPixel::Point => format!("pixel = a point sample of the optical image every {p_um:.3} µm (λN/Q; no [detector])"),
        DetectorPixel::Box { fill_factor } => format!("pixel = the design's {p_um:.3} µm detector pixel (fill factor {fill_factor}): the optical image integrated over its active area and sampled at the pixel centres, so detail beyond the pixel Nyquist aliases as on the sensor"),
    }
}

fn camera(d: &Design) -> WorkflowResult<StudyCamera> {
    let s = &d.system;
    let lens = FocusedLens::new(
        s.focal_length_m,
        s.f_number,
        FOCUS_M,
        s.spectrum.reference_m,
    );
    let noise = NoiseModel::new(NOISE.0, NOISE.1, NOISE.2, NOISE.3)?;
    let (padding, pixel) = crate::edof::study_pixels(s)?;
    let samples = s.sampling.pupil_samples.clamp(128, 256);
    Ok(StudyCamera::new(lens, samples, padding, noise)
        .with_pixel(pixel)
        .with_precision(s.sampling.precision))
}

/// Runs the study on the designs (monochromatic ones; the first sets the scene grid).
///
/// # Errors
/// No design, or the first design's camera or scene refused by the core.
pub fn run(designs: &[Design]) -> WorkflowResult<EdofStudy> {
    let first = designs
        .first()
        .ok_or_else(|| WorkflowError::invalid("designs", 0, "give at least one design"))?;
    let cam0 = camera(first)?;
    let s0 = &first.system;
    let lam = s0.spectrum.reference_m;
    let distances: Vec<f64> = (0..9)
        .filter_map(|k| {
            let w20 = 2.0 - 0.5 * k as f64;
            object_distance_for_w20_m(s0.focal_length_m, s0.f_number, FOCUS_M, w20 * lam)
        })
        .collect();
    let dx = cam0.sample_m();
    let scene = siemens_star(SCENE, dx, 32, 0.45 * SCENE as f64 * dx, 4)?.data;
    let mut curves = Vec::new();
    for d in designs {
        let rows = if !d.system.spectrum.is_mono() {
            Err(CurveSkipped::Polychromatic)
        } else if (d.system.f_number - s0.f_number).abs() > 1e-12
            || d.system.spectrum.reference_m != lam
            || camera(d).map(|c| (c.padding, c.pixel)).ok() != Some((cam0.padding, cam0.pixel))
        {
            Err(CurveSkipped::DifferentGrid)
        } else {
            camera(d)
                .and_then(|c| {
                    Ok(restored_quality(
                        &c,
                        &d.system.pupil,
                        &scene,
                        &distances,
                        FOCUS_M,
                    )?)
                })
                .map_err(CurveSkipped::from)
        };
        curves.push(EdofCurve {
            name: d.name.clone(),
            rows,
        });
    }
    // the clear lens stopped down until its geometric depth of field covers the range (C = Airy diameter at the design f-number)
    let (near, far) = (
        distances.iter().cloned().fold(f64::INFINITY, f64::min),
        distances.iter().cloned().fold(0.0, f64::max),
    );
    let coc = 2.0 * aperture::analytic::J1_FIRST_ZERO / std::f64::consts::PI * lam * s0.f_number;
    let stopped = stopped_down_f_number(&cam0, near, far, coc).ok();
    if let Some(n) = stopped {
        let rows = stopped_down_quality(&cam0, &Pupil::circle(), n, &scene, &distances, FOCUS_M)
            .map_err(|e| CurveSkipped::Failed(e.into()));
        curves.push(EdofCurve {
            name: format!("clear stopped to f/{n:.1}"),
            rows,
        });
    }
    Ok(EdofStudy {
        curves,
        stopped_f_number: stopped,
        pupil_samples: cam0.pupil_samples,
        pixel_note: pixel_note(&cam0),
    })
}
