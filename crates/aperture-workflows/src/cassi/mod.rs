//! CASSI workflows: simulate a snapshot, reconstruct a cube, and compare the
//! snapshot with scanning architectures ([`compare`]).
//!
//! - [`simulate`]: design + cube → masks, measurement (noise as the design
//!   says), a typed summary.
//! - [`reconstruct`]: design + masks + measurement → cube, solver report,
//!   scores against a truth cube when one is given.

pub mod compare;
pub mod report;

use crate::error::{WorkflowError, WorkflowResult};
use aperture_cassi::blur::BandBlur;
use aperture_cassi::mask::{bernoulli, check_mask};
use aperture_cassi::metrics::score;
use aperture_cassi::noise::{add_snr_noise, apply_detector};
use aperture_cassi::operator::{Architecture, CassiOperator};
use aperture_cassi::recon::{reconstruct_with, Denoiser, Method, Settings, TvDenoiser};
use aperture_cassi::synthetic::{centre_crop, colorchecker_chart, scene_from_srgb, spectral_rank};
use aperture_cassi::{Cube, Planes};
use aperture_io::cassi::{CassiDesign, MaskSpec, NoiseSpec};
use ndarray::Array2;
use serde::Serialize;

/// The architecture's name in files and summaries.
pub fn architecture_name(a: Architecture) -> &'static str {
    match a {
        Architecture::SingleDisperser => "single-disperser",
        Architecture::DualDisperser => "dual-disperser",
    }
}

/// The masks of a design for a `rows × cols × bands` cube: Bernoulli draws
/// (shot `s` seeded `seed + s`) or the user's masks (one per shot, shape
/// checked, none all zero).
///
/// # Errors
/// [`WorkflowError::Core`] naming `mask.fill` / `mask.file`.
pub fn design_masks(
    design: &CassiDesign,
    rows: usize,
    cols: usize,
    bands: usize,
    user: Option<&[Array2<f64>]>,
) -> WorkflowResult<Vec<Array2<f64>>> {
    let (mr, mc) =
        CassiOperator::mask_shape(design.architecture, rows, cols, bands, design.dispersion_px);
    match (&design.mask, user) {
        (MaskSpec::Random { fill, seed }, _) => (0..design.shots)
            .map(|s| Ok(bernoulli(mr, mc, *fill, seed.wrapping_add(s as u64))?))
            .collect(),
        (MaskSpec::File(path), Some(masks)) => {
            if masks.len() != design.shots {
                return Err(WorkflowError::invalid(
                    "cassi.mask.file",
                    format!("{} ({} masks)", path.display(), masks.len()),
                    format!("give one mask per shot ({} shots)", design.shots),
                ));
            }
            for m in masks {
                check_mask(m, mr, mc)?;
            }
            Ok(masks.to_vec())
        }
        (MaskSpec::File(path), None) => Err(WorkflowError::invalid(
            "cassi.mask.file",
            path.display(),
            "the mask file was not read",
        )),
    }
}

/// What `simulate` reports.
#[derive(Debug, Clone, Serialize)]
pub struct SimulateSummary {
    /// Design name.
    pub design: String,
    /// `"single-disperser"` or `"dual-disperser"`.
    pub architecture: &'static str,
    /// Cube shape `[rows, columns, bands]`.
    pub cube_shape: [usize; 3],
    /// Band centres, nm.
    pub bands_nm: Vec<f64>,
    /// Dispersion in pixels per band.
    pub dispersion_px_per_band: usize,
    /// Shots.
    pub shots: usize,
    /// Detector shape of one shot `[rows, columns]`.
    pub detector_shape: [usize; 2],
    /// Detector pixels per shot that no open mask pixel reaches.
    pub phi_zero_pixels: Vec<usize>,
    /// Open fraction of each mask.
    pub mask_fill: Vec<f64>,
    /// Singular values of the cube above 1 % of the first.
    pub spectral_rank: usize,
    /// The noise: `"none"`, `"snr"` or `"detector"`.
    pub noise: &'static str,
    /// The SNR in dB when given.
    pub snr_db: Option<f64>,
    /// The noise standard deviation added (SNR noise), in cube units.
    pub noise_sigma: Option<f64>,
    /// Width in pixels of the objective's PSF kernels (`[cassi.optics]`), if any.
    pub psf_kernel_px: Option<usize>,
}

/// A simulated acquisition.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The masks, one per shot.
    pub masks: Vec<Array2<f64>>,
    /// The measurement, one plane per shot.
    pub measurement: Planes,
    /// The summary.
    pub summary: SimulateSummary,
}

/// The operator of a design for a cube shape and masks; with
/// `[cassi.optics]` the objective's per-band PSF blur sits before the
/// coding (`Φ·B`, see [`aperture_cassi::blur`]), at the design's band centres.
///
/// # Errors
/// As [`CassiOperator::new`] and [`BandBlur::from_optics`].
pub fn operator(
    design: &CassiDesign,
    rows: usize,
    cols: usize,
    bands: usize,
    masks: Vec<Array2<f64>>,
) -> WorkflowResult<CassiOperator> {
    let op = CassiOperator::new(
        design.architecture,
        design.dispersion_px,
        masks,
        rows,
        cols,
        bands,
    )?;
    match &design.optics {
        Some(spec) => Ok(op.with_blur(BandBlur::from_optics(spec, &design.bands_nm)?)?),
        None => Ok(op),
    }
}

/// Simulates the acquisition of `cube` by `design`.
///
/// # Errors
/// A band count that differs from the design's, a sheared image wider than
/// the detector, bad masks or noise settings.
pub fn simulate(
    design: &CassiDesign,
    cube: &Cube,
    user_masks: Option<&[Array2<f64>]>,
) -> WorkflowResult<Simulation> {
    let (rows, cols, bands) = cube.dim();
    design
        .check_cube("cube", rows, cols, bands)
        .map_err(|e| WorkflowError::invalid("bands_nm", bands, e.to_string()))?;
    let masks = design_masks(design, rows, cols, bands, user_masks)?;
    let op = operator(design, rows, cols, bands, masks.clone())?;
    let mut y = op.forward(&cube.to_planes())?;
    let (noise, snr_db, sigma) = match &design.noise {
        NoiseSpec::None => ("none", None, None),
        NoiseSpec::Snr { snr_db, seed } => (
            "snr",
            Some(*snr_db),
            Some(add_snr_noise(&mut y, *snr_db, *seed)?),
        ),
        NoiseSpec::Detector { model, full_scale } => {
            apply_detector(&mut y, model, *full_scale)?;
            ("detector", None, None)
        }
    };
    let (dr, dc) = op.detector();
    let summary = SimulateSummary {
        design: design.name.clone(),
        architecture: architecture_name(design.architecture),
        cube_shape: [rows, cols, bands],
        bands_nm: cube.bands_nm.clone(),
        dispersion_px_per_band: design.dispersion_px,
        shots: design.shots,
        detector_shape: [dr, dc],
        phi_zero_pixels: (0..op.shots()).map(|s| op.zero_count(s)).collect(),
        mask_fill: masks.iter().map(|m| m.sum() / m.len() as f64).collect(),
        spectral_rank: spectral_rank(cube, 0.01),
        noise,
        snr_db,
        noise_sigma: sigma,
        psf_kernel_px: op.blur().map(|b| 2 * b.half_width() + 1),
    };
    Ok(Simulation {
        masks,
        measurement: y,
        summary,
    })
}

/// Scores of a reconstruction against the truth.
#[derive(Debug, Clone, Serialize)]
pub struct Scores {
    /// Mean per-band PSNR (peak 1), dB.
    pub psnr_db: f64,
    /// Mean per-band SSIM.
    pub ssim: f64,
    /// Mean spectral angle, degrees.
    pub sam_deg: f64,
    /// PSNR of each band, dB.
    pub psnr_per_band_db: Vec<f64>,
    /// PSNR of the baseline `Φᵀ(y/diag(ΦΦᵀ))`, dB.
    pub baseline_psnr_db: f64,
}

/// What `reconstruct` reports.
#[derive(Debug, Clone, Serialize)]
pub struct ReconstructSummary {
    /// `"gap-tv"`, `"admm-tv"` or `"twist"`.
    pub method: &'static str,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the stopping rule ended the run early.
    pub stopped_early: bool,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Final relative residual `‖y − Φx‖/‖y‖`.
    pub residual: Option<f64>,
    /// Objective per iterate.
    pub objective: Vec<f64>,
    /// Band centres, nm.
    pub bands_nm: Vec<f64>,
    /// Scores against the truth, when given (flattened into the summary).
    #[serde(flatten)]
    pub scores: Option<Scores>,
}

/// A reconstruction.
#[derive(Debug, Clone)]
pub struct Reconstruction {
    /// The cube.
    pub cube: Cube,
    /// The summary.
    pub summary: ReconstructSummary,
}

/// The method's name in files and summaries.
pub fn method_name(m: Method) -> &'static str {
    match m {
        Method::GapTv => "gap-tv",
        Method::AdmmTv => "admm-tv",
        Method::Twist => "twist",
    }
}

/// Reconstructs a cube with `bands_nm` from a measurement through `op`;
/// `denoiser` replaces band-wise TV when given.
///
/// # Errors
/// Bad settings, a measurement or truth of the wrong shape, non-finite pixels.
pub fn reconstruct(
    op: &CassiOperator,
    y: &Planes,
    bands_nm: &[f64],
    settings: &Settings,
    truth: Option<&Cube>,
    denoiser: Option<&mut dyn Denoiser>,
) -> WorkflowResult<Reconstruction> {
    let (rows, cols, bands) = op.cube_shape();
    if bands_nm.len() != bands {
        return Err(WorkflowError::invalid(
            "bands_nm",
            bands_nm.len(),
            format!("the operator has {bands} bands"),
        ));
    }
    if let Some(t) = truth {
        if t.dim() != (rows, cols, bands) {
            return Err(WorkflowError::invalid(
                "--truth",
                format!("{:?}", t.dim()),
                format!("the truth cube must be {rows}×{cols}×{bands} like the reconstruction"),
            ));
        }
    }
    let truth_planes = truth.map(Cube::to_planes);
    let mut tv = TvDenoiser::for_settings(settings, op);
    let den: &mut dyn Denoiser = match denoiser {
        Some(d) => d,
        None => &mut tv,
    };
    let (x, report) = reconstruct_with(op, y, settings, den, None)?;
    let scores = match &truth_planes {
        Some(t) => {
            let s = score(&x, t)?;
            let base = aperture_cassi::metrics::psnr_db(&op.baseline(y)?, t)?;
            Some(Scores {
                psnr_db: s.psnr_db,
                ssim: s.ssim,
                sam_deg: s.sam_deg,
                psnr_per_band_db: s.psnr_per_band_db,
                baseline_psnr_db: base,
            })
        }
        None => None,
    };
    let cube = x.to_cube(bands_nm)?;
    Ok(Reconstruction {
        cube,
        summary: ReconstructSummary {
            method: method_name(settings.method),
            iterations: report.iterations,
            stopped_early: report.stopped_early,
            seconds: report.seconds,
            residual: report.residual.last().copied(),
            objective: report.objective,
            bands_nm: bands_nm.to_vec(),
            scores,
        },
    })
}

/// The cube's columns of an acquisition from its mask width: the mask of a
/// single-disperser design is the cube's size, a dual-disperser mask is
/// `d·(L − 1)` columns wider (see [`CassiOperator::mask_shape`]).
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] naming `mask.npy` when a dual-disperser
/// mask is too narrow for the design's bands.
pub fn cube_columns(
    architecture: Architecture,
    mask_cols: usize,
    bands: usize,
    dispersion_px: usize,
) -> WorkflowResult<usize> {
    match architecture {
        Architecture::SingleDisperser => Ok(mask_cols),
        Architecture::DualDisperser => mask_cols
            .checked_sub(dispersion_px * bands.saturating_sub(1))
            .filter(|c| *c > 0)
            .ok_or_else(|| {
                WorkflowError::invalid(
                    "mask.npy",
                    format!("{mask_cols} columns"),
                    format!("a dual-disperser mask for {bands} bands at {dispersion_px} px per band is wider than that; simulate the acquisition with this design"),
                )
            }),
    }
}

/// Reconstructs the cube of an acquisition: the design's operator (with its
/// `[cassi.optics]` blur, if any) for the stored masks, then [`reconstruct`].
///
/// # Errors
/// No mask, a mask too narrow for the design, a measurement of the wrong
/// shape, bad settings; as [`reconstruct`].
pub fn reconstruct_acquisition(
    design: &CassiDesign,
    masks: Vec<Array2<f64>>,
    measurement: &[Array2<f64>],
    settings: &Settings,
    truth: Option<&Cube>,
) -> WorkflowResult<Reconstruction> {
    let y = Planes::from_arrays("measurement", measurement)?;
    let bands = design.bands_nm.len();
    let (rows, mask_cols) = masks
        .first()
        .map(|m| m.dim())
        .ok_or_else(|| WorkflowError::invalid("mask.npy", "no planes", "give one mask per shot"))?;
    let cols = cube_columns(design.architecture, mask_cols, bands, design.dispersion_px)?;
    let op = operator(design, rows, cols, bands, masks)?;
    reconstruct(&op, &y, &design.bands_nm, settings, truth, None)
}

/// A synthetic cube at `bands_nm` for a design: the ColorChecker chart of
/// the design's `rows × columns` (`rgb = None`), or the scene of an sRGB
/// image `(rows, columns, 3)` in [0, 1], centre-cropped to the design's
/// size (or the image's, when smaller).
///
/// # Errors
/// As [`colorchecker_chart`] and [`scene_from_srgb`].
pub fn synthetic_cube(
    design: &CassiDesign,
    rgb: Option<ndarray::ArrayView3<f64>>,
    bands_nm: &[f64],
) -> WorkflowResult<Cube> {
    match rgb {
        None => Ok(colorchecker_chart(design.rows, design.cols, bands_nm)?),
        Some(rgb) => {
            let (h, w, _) = rgb.dim();
            let crop = centre_crop(rgb, design.rows.min(h), design.cols.min(w))?;
            Ok(scene_from_srgb(crop.view(), bands_nm)?)
        }
    }
}
