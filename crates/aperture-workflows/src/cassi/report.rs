//! The spectral section of the architect's report: one call that gathers
//! what the report draws for a `[cassi]` design, at a size that keeps the
//! report fast.
//!
//! - The cube: the ColorChecker chart ([`colorchecker_chart`]: Ohta's
//!   reflectances × D65, maximum 1) at [`REPORT_SIDE`]² pixels (or the
//!   design's size when smaller) and the design's bands, so the numbers are
//!   those of `aperture cassi simulate --chart` + `aperture cassi
//!   reconstruct --truth` on a design whose `rows` and `columns` are that
//!   side.
//! - The snapshot: the design's masks (random masks are drawn at the report
//!   size with the design's fill and seed; a mask file, resolved against the
//!   design file's folder, is read and its top-left corner of the report's
//!   mask size used), its architecture, dispersion, shots, optics and noise;
//!   then accelerated GAP-TV with the library defaults (100 iterations,
//!   weights 0.3 → 0.01, the operator's default Chambolle passes); PSNR /
//!   SSIM / SAM against the chart ([`super::reconstruct`]).
//! - The previews: the chart and the reconstruction rendered to sRGB on one
//!   scale, the chart's maximum, so they compare pixel for pixel.
//! - Spectra at [`REPORT_PATCHES`]' centres (blue, green, red and white
//!   patches), true and reconstructed.
//! - The architect's verdict ([`super::compare::compare`]) over
//!   [`REPORT_LIGHT_E`] × [`REPORT_READ_NOISE_E`] through the same operator
//!   (the comparison draws its own detector noise; the design's `[cassi.noise]`
//!   applies to the snapshot above only).

use super::compare::{compare, CompareResult, CompareSpec};
use super::{operator, reconstruct, simulate, ReconstructSummary, SimulateSummary};
use crate::error::{WorkflowError, WorkflowResult};
use aperture_cassi::colour::{render_srgb, render_srgb_with_peak};
use aperture_cassi::operator::CassiOperator;
use aperture_cassi::recon::{Method, Settings};
use aperture_cassi::synthetic::colorchecker_chart;
use aperture_cassi::Cube;
use aperture_io::cassi::CassiDesign;
use aperture_io::cassi_files::read_design_masks;
use ndarray::{s, Array2, Array3};
use serde::Serialize;

/// Largest side of the report's cube (pixels), for speed.
pub const REPORT_SIDE: usize = 64;
/// Light levels of the report's regime map (electrons per unit radiance
/// over the whole exposure).
pub const REPORT_LIGHT_E: [f64; 3] = [1e2, 1e3, 1e4];
/// Read noise levels of the report's regime map (electrons rms per read).
pub const REPORT_READ_NOISE_E: [f64; 2] = [0.0, 10.0];
/// The chart patches whose spectra are drawn: (name, cell row, cell
/// column) in the 4 × 6 layout of the chart.
pub const REPORT_PATCHES: [(&str, usize, usize); 4] = [
    ("blue", 2, 0),
    ("green", 2, 1),
    ("red", 2, 2),
    ("white", 3, 0),
];

/// True and reconstructed spectrum at one pixel.
#[derive(Debug, Clone, Serialize)]
pub struct PixelSpectrum {
    /// Patch name.
    pub patch: &'static str,
    /// Pixel row.
    pub row: usize,
    /// Pixel column.
    pub col: usize,
    /// The chart's spectrum (cube units).
    pub truth: Vec<f64>,
    /// The reconstruction's spectrum.
    pub reconstructed: Vec<f64>,
}

/// What the report's spectral section draws.
#[derive(Debug, Clone)]
pub struct CassiReport {
    /// The design.
    pub design: CassiDesign,
    /// The simulated snapshot (as `aperture cassi simulate --chart`).
    pub simulation: SimulateSummary,
    /// The reconstruction with its scores (as `aperture cassi reconstruct`).
    pub reconstruction: ReconstructSummary,
    /// sRGB preview of the chart, `(rows, columns, 3)` in `[0, 1]`.
    pub truth_rgb: Array3<f64>,
    /// sRGB preview of the reconstruction, on the chart's scale (normalised
    /// by the chart's maximum, as `truth_rgb` is) so the two compare.
    pub reconstructed_rgb: Array3<f64>,
    /// Spectra at the patches of [`REPORT_PATCHES`].
    pub spectra: Vec<PixelSpectrum>,
    /// The regime map on the noise-free operator.
    pub regime: CompareResult,
}

/// The design at the report's size: `rows`, `columns` at most
/// [`REPORT_SIDE`].
fn at_report_size(d: &CassiDesign) -> CassiDesign {
    let mut small = d.clone();
    small.rows = d.rows.min(REPORT_SIDE);
    small.cols = d.cols.min(REPORT_SIDE);
    small
}

/// The design's mask file at the report's size `small`: each mask's top-left
/// corner of the small design's mask shape (`None` for random masks).
///
/// # Errors
/// An unreadable file, or a mask smaller than the report needs (named
/// `cassi.mask.file`).
fn report_masks(
    design: &CassiDesign,
    small: &CassiDesign,
    bands: usize,
) -> WorkflowResult<Option<Vec<Array2<f64>>>> {
    let Some(masks) = read_design_masks(design)
        .map_err(|e| WorkflowError::invalid("cassi.mask.file", "", e.to_string()))?
    else {
        return Ok(None);
    };
    let (mr, mc) = CassiOperator::mask_shape(
        small.architecture,
        small.rows,
        small.cols,
        bands,
        small.dispersion_px,
    );
    masks
        .into_iter()
        .map(|m| {
            if m.nrows() < mr || m.ncols() < mc {
                return Err(WorkflowError::invalid(
                    "cassi.mask.file",
                    format!("a {}×{} mask", m.nrows(), m.ncols()),
                    format!("the report needs at least {mr}×{mc} (its top-left corner is used)"),
                ));
            }
            Ok(m.slice(s![..mr, ..mc]).to_owned())
        })
        .collect::<WorkflowResult<Vec<_>>>()
        .map(Some)
}

/// The centre pixel of chart cell `(a, b)` of a `rows × cols` chart.
fn cell_centre(rows: usize, cols: usize, a: usize, b: usize) -> (usize, usize) {
    let r = ((2 * a + 1) * rows) / 8;
    let c = ((2 * b + 1) * cols) / 12;
    (r.min(rows - 1), c.min(cols - 1))
}

/// Simulates, reconstructs and compares the chart through `design` at the
/// report's size (see the module doc).
///
/// # Errors
/// A mask file that cannot be read or is too small
/// ([`WorkflowError::InvalidSpec`] naming `cassi.mask.file`), or any error of
/// the simulation, reconstruction or comparison.
pub fn run(design: &CassiDesign) -> WorkflowResult<CassiReport> {
    let d = at_report_size(design);
    let chart = colorchecker_chart(d.rows, d.cols, &d.bands_nm)?;
    let (rows, cols, bands) = chart.dim();
    let user = report_masks(design, &d, bands)?;
    let sim = simulate(&d, &chart, user.as_deref())?;
    let op = operator(&d, rows, cols, bands, sim.masks.clone())?;
    let settings = Settings::new(Method::GapTv);
    let rec = reconstruct(
        &op,
        &sim.measurement,
        &d.bands_nm,
        &settings,
        Some(&chart),
        None,
    )?;
    let spectra = REPORT_PATCHES
        .iter()
        .map(|&(patch, a, b)| {
            let (row, col) = cell_centre(rows, cols, a, b);
            PixelSpectrum {
                patch,
                row,
                col,
                truth: chart.spectrum(row, col),
                reconstructed: rec.cube.spectrum(row, col),
            }
        })
        .collect();
    let regime = compare(
        &op,
        &chart,
        &CompareSpec {
            light_e: REPORT_LIGHT_E.to_vec(),
            read_noise_e: REPORT_READ_NOISE_E.to_vec(),
            ..CompareSpec::default()
        },
    )?;
    Ok(CassiReport {
        design: design.clone(),
        simulation: sim.summary,
        truth_rgb: render_srgb(&chart),
        reconstructed_rgb: render_srgb_with_peak(&rec.cube, chart.max()),
        reconstruction: rec.summary,
        spectra,
        regime,
    })
}

/// The report's cube for `design` (the chart at the report's size), for
/// callers that check the section's numbers.
///
/// # Errors
/// As [`colorchecker_chart`].
pub fn report_chart(design: &CassiDesign) -> WorkflowResult<Cube> {
    let d = at_report_size(design);
    Ok(colorchecker_chart(d.rows, d.cols, &d.bands_nm)?)
}
