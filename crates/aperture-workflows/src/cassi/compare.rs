//! The architect's verdict: one CASSI snapshot against a push-broom slit
//! scan and a filter wheel, at equal total exposure and with the same
//! detector noise model.
//!
//! Light model: a voxel of radiance `f` (cube units, maximum 1) yields
//! `N·f·t` photo-electrons in exposure time `t` (`N` = `light_e`, photons
//! per voxel at full scale over the whole exposure `t = 1`).
//!
//! Detector (the same for all three, the core's [`NoiseModel`]): Poisson
//! shot noise, Gaussian read noise `σ_r` electrons per read, clipping at the
//! full well and an ADC of `bits` bits (default 16). The full well is the
//! snapshot's brightest detector pixel, `N·max(Φf)` electrons, so the
//! snapshot never clips and the scans (fewer electrons per read) use the
//! lower part of the same well and ADC.
//! - Snapshot (CASSI): one frame of exposure 1; detector pixel `(i, j)`
//!   collects `N·(Φf)[i, j]`; the cube is recovered by accelerated GAP-TV
//!   (the design's operator, blur included) from the frame over `N`.
//! - Push-broom: `columns` frames of exposure `1/columns`, each recording
//!   one column's full spectrum, so every voxel is read once with
//!   `N·f/columns` electrons; the scan *is* the cube, `counts·columns/N`.
//! - Filter wheel: `bands` frames of exposure `1/bands`, each recording one
//!   band at every pixel (an ideal filter, transmission 1 in its band); the
//!   cube is `counts·bands/N`.
//!
//! Both scans are then denoised band by band with the same TV denoiser as
//! the snapshot (5 Chambolle passes, its count for d ≥ 2) at the weight `w = σ̂`, the noise
//! standard deviation the detector model predicts for the scan's mean level
//! `m̄` (cube units): `σ̂ = √(m̄·e + σ_r²)/e`, `e` the electrons per unit
//! radiance per read (`N/columns` or `N/bands`). The rule is fixed, not tuned
//! on the truth; the raw scans' scores are reported too.
//!
//! Scanning needs no reconstruction and has no multiplexing; the snapshot
//! gathers light for the whole exposure but loses the closed half of the
//! mask and must unmix `L` bands from one frame. Where read noise dominates
//! (few electrons per read), one read per detector pixel favours the
//! snapshot; where shot noise dominates, direct measurement wins.

use crate::error::{WorkflowError, WorkflowResult};
use aperture::noise::{InputUnits, NoiseModel};
use aperture_cassi::metrics::{psnr_db, sam_deg};
use aperture_cassi::operator::CassiOperator;
use aperture_cassi::recon::{reconstruct, Method, Settings};
use aperture_cassi::tv::{denoise_planes, TvWorkspace, DEFAULT_TV_TOLERANCE};
use aperture_cassi::{Cube, Planes};
use ndarray::Array2;
use serde::Serialize;

/// The comparison grid.
#[derive(Debug, Clone)]
pub struct CompareSpec {
    /// Light levels `N`, electrons per unit radiance over the whole exposure.
    pub light_e: Vec<f64>,
    /// Read noise levels, electrons rms per read.
    pub read_noise_e: Vec<f64>,
    /// GAP-TV iterations of the snapshot.
    pub iterations: usize,
    /// Seed of the noise draws.
    pub seed: u64,
    /// ADC bits of the detector (default 16).
    pub bits: u32,
}

impl Default for CompareSpec {
    fn default() -> Self {
        CompareSpec {
            light_e: vec![1e2, 1e3, 1e4, 1e5],
            read_noise_e: vec![0.0, 3.0, 10.0, 30.0],
            iterations: 100,
            seed: 7,
            bits: 16,
        }
    }
}

/// One architecture's scores in one cell.
#[derive(Debug, Clone, Serialize)]
pub struct ArchScore {
    /// Mean per-band PSNR (peak 1), dB.
    pub psnr_db: f64,
    /// Mean spectral angle, degrees.
    pub sam_deg: f64,
}

/// One cell of the regime map.
#[derive(Debug, Clone, Serialize)]
pub struct CompareCell {
    /// Light level, electrons per unit radiance.
    pub light_e: f64,
    /// Read noise, electrons rms.
    pub read_noise_e: f64,
    /// CASSI snapshot + GAP-TV.
    pub snapshot: ArchScore,
    /// Push-broom slit scan, TV-denoised (see the module doc).
    pub pushbroom: ArchScore,
    /// Filter wheel, TV-denoised.
    pub filter_wheel: ArchScore,
    /// Push-broom scan as read (no denoising).
    pub pushbroom_raw: ArchScore,
    /// Filter wheel as read.
    pub filter_wheel_raw: ArchScore,
    /// The architecture with the highest PSNR.
    pub winner: &'static str,
}

/// The regime map.
#[derive(Debug, Clone, Serialize)]
pub struct CompareResult {
    /// Cube shape `[rows, columns, bands]`.
    pub cube_shape: [usize; 3],
    /// Full well of the detector at each light level (electrons), the
    /// snapshot's brightest pixel.
    pub full_well_e: Vec<f64>,
    /// ADC bits.
    pub bits: u32,
    /// Every cell, light level major.
    pub cells: Vec<CompareCell>,
}

/// One exposure of `signal` (cube units) at `electrons` per unit radiance
/// through `model`; returns the estimate in cube units.
fn expose(signal: &Planes, electrons: f64, model: &NoiseModel) -> WorkflowResult<Planes> {
    let mut out = signal.clone();
    let n = signal.plane_len();
    for p in 0..signal.planes {
        let e = Array2::from_shape_fn((signal.rows, signal.cols), |(i, j)| {
            (signal.data[p * n + i * signal.cols + j] * electrons).max(0.0)
        });
        let m = model.with_seed(model.seed.wrapping_add(p as u64 * 7919));
        let frame = m.simulate(&e, InputUnits::Electrons)?;
        let scale = model.full_well_e / electrons;
        for (o, v) in out.data[p * n..(p + 1) * n]
            .iter_mut()
            .zip(frame.normalised.iter())
        {
            *o = v * scale;
        }
    }
    Ok(out)
}

/// The scan denoised at the detector's predicted noise level (module doc).
fn denoise_scan(raw: &Planes, electrons: f64, read_e: f64, ws: &mut TvWorkspace) -> Planes {
    let mean = raw.data.iter().sum::<f64>() / raw.data.len() as f64;
    let sigma = (mean.max(0.0) * electrons + read_e * read_e).sqrt() / electrons;
    let mut out = raw.clone();
    if sigma > 0.0 {
        denoise_planes(raw, &mut out, sigma, 5, DEFAULT_TV_TOLERANCE, ws);
    }
    out
}

fn scores(x: &Planes, truth: &Planes) -> WorkflowResult<ArchScore> {
    Ok(ArchScore {
        psnr_db: psnr_db(x, truth)?,
        sam_deg: sam_deg(x, truth)?,
    })
}

/// Runs the comparison for a CASSI `design` on `cube`: checks that the cube
/// fits the design, builds the snapshot's masks (the design's, or the
/// user's `user_masks`) and operator, then [`compare`]s.
///
/// # Errors
/// [`WorkflowError::Io`] for a cube that does not fit the design;
/// [`WorkflowError::InvalidSpec`] for `iterations` = 0 (`--iterations`);
/// as [`super::design_masks`], [`super::operator`] and [`compare`].
pub fn compare_design(
    design: &aperture_io::cassi::CassiDesign,
    cube: &Cube,
    user_masks: Option<&[Array2<f64>]>,
    spec: &CompareSpec,
) -> WorkflowResult<CompareResult> {
    let (rows, cols, bands) = cube.dim();
    design.check_cube("cube", rows, cols, bands)?;
    let masks = super::design_masks(design, rows, cols, bands, user_masks)?;
    let op = super::operator(design, rows, cols, bands, masks)?;
    if spec.iterations == 0 {
        return Err(WorkflowError::invalid("--iterations", 0, "give at least 1"));
    }
    compare(&op, cube, spec)
}

/// Runs the comparison of `op` (the snapshot) on `cube`.
///
/// # Errors
/// [`WorkflowError::InvalidSpec`] for empty or non-positive grids; core errors.
pub fn compare(
    op: &CassiOperator,
    cube: &Cube,
    spec: &CompareSpec,
) -> WorkflowResult<CompareResult> {
    if spec.light_e.is_empty() || spec.light_e.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(WorkflowError::invalid(
            "--light-e",
            format!("{:?}", spec.light_e),
            "give positive electrons per unit radiance, e.g. 100,1000,10000",
        ));
    }
    if spec.read_noise_e.is_empty()
        || spec
            .read_noise_e
            .iter()
            .any(|v| !(v.is_finite() && *v >= 0.0))
    {
        return Err(WorkflowError::invalid(
            "--read-noise-e",
            format!("{:?}", spec.read_noise_e),
            "give read noise levels >= 0 electrons, e.g. 0,3,10",
        ));
    }
    let truth = cube.to_planes();
    let (rows, cols, bands) = cube.dim();
    let y = op.forward(&truth)?;
    let peak = y.data.iter().cloned().fold(0.0f64, f64::max);
    let settings = Settings::new(Method::GapTv).iterations(spec.iterations);
    let mut ws = TvWorkspace::default();
    let mut cells = Vec::new();
    let mut wells = Vec::new();
    for (a, &light) in spec.light_e.iter().enumerate() {
        let full_well = (light * peak).max(1.0);
        wells.push(full_well);
        for (b, &read) in spec.read_noise_e.iter().enumerate() {
            let seed = spec.seed ^ ((a as u64) << 32 | (b as u64) << 16);
            let model = |k: u64| NoiseModel::new(full_well, read, spec.bits, seed.wrapping_add(k));
            let ys = expose(&y, light, &model(0)?)?;
            let (xs, _) = reconstruct(op, &ys, &settings, None)?;
            let (e_pb, e_fw) = (light / cols as f64, light / bands as f64);
            let pb = expose(&truth, e_pb, &model(1 << 40)?)?;
            let fw = expose(&truth, e_fw, &model(2 << 40)?)?;
            let pb_d = denoise_scan(&pb, e_pb, read, &mut ws);
            let fw_d = denoise_scan(&fw, e_fw, read, &mut ws);
            let (snapshot, pushbroom, filter_wheel) = (
                scores(&xs, &truth)?,
                scores(&pb_d, &truth)?,
                scores(&fw_d, &truth)?,
            );
            let best = snapshot
                .psnr_db
                .max(pushbroom.psnr_db)
                .max(filter_wheel.psnr_db);
            let winner = if best == snapshot.psnr_db {
                "snapshot"
            } else if best == filter_wheel.psnr_db {
                "filter-wheel"
            } else {
                "push-broom"
            };
            cells.push(CompareCell {
                light_e: light,
                read_noise_e: read,
                snapshot,
                pushbroom,
                filter_wheel,
                pushbroom_raw: scores(&pb, &truth)?,
                filter_wheel_raw: scores(&fw, &truth)?,
                winner,
            });
        }
    }
    Ok(CompareResult {
        cube_shape: [rows, cols, bands],
        full_well_e: wells,
        bits: spec.bits,
        cells,
    })
}
