//! The architect's verdict: one CASSI snapshot against a push-broom slit
//! scan and a filter wheel, at equal total exposure and with the same
//! detector noise.
//!
//! Light model: a voxel of radiance `f` (cube units, maximum 1) yields
//! `N·f·t` photo-electrons in exposure time `t` (`N` = `light_e`, electrons
//! per unit radiance for the whole exposure `t = 1`); each detector read adds
//! Gaussian read noise `σ_r` electrons; shot noise is Poisson; no clipping
//! or quantisation (an ideal, linear detector).
//! - Snapshot (CASSI): one frame of exposure 1; the detector pixel `(i, j)`
//!   collects `N·(Φf)[i, j]`; the cube is recovered by accelerated GAP-TV
//!   from `y/N`.
//! - Push-broom: `columns` frames of exposure `1/columns`, each recording
//!   one column's full spectrum, so every voxel is read once with
//!   `N·f/columns` electrons; estimate `counts·columns/N`.
//! - Filter wheel: `bands` frames of exposure `1/bands`, each recording
//!   one band at every pixel (an ideal filter, transmission 1 in its band);
//!   estimate `counts·bands/N`.
//!
//! Scanning needs no reconstruction and has no multiplexing; the snapshot
//! gathers light for the whole exposure but loses the closed half of the
//! mask and must unmix `L` bands from one frame. Where read noise dominates
//! (few electrons per read), one read per detector pixel favours the
//! snapshot; where shot noise dominates, direct measurement wins.

use crate::error::{WorkflowError, WorkflowResult};
use aperture_cassi::metrics::{psnr_db, sam_deg};
use aperture_cassi::operator::CassiOperator;
use aperture_cassi::recon::{reconstruct, Method, Settings};
use aperture_cassi::{Cube, Planes};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Poisson, StandardNormal};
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
}

impl Default for CompareSpec {
    fn default() -> Self {
        CompareSpec {
            light_e: vec![1e2, 1e3, 1e4, 1e5],
            read_noise_e: vec![0.0, 3.0, 10.0, 30.0],
            iterations: 100,
            seed: 7,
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
    /// Push-broom slit scan.
    pub pushbroom: ArchScore,
    /// Filter wheel.
    pub filter_wheel: ArchScore,
    /// The architecture with the highest PSNR.
    pub winner: &'static str,
}

/// The regime map.
#[derive(Debug, Clone, Serialize)]
pub struct CompareResult {
    /// Cube shape `[rows, columns, bands]`.
    pub cube_shape: [usize; 3],
    /// Every cell, light level major.
    pub cells: Vec<CompareCell>,
}

fn expose(signal: &[f64], electrons: f64, read_e: f64, rng: &mut StdRng) -> Vec<f64> {
    signal
        .iter()
        .map(|s| {
            let lam = (s * electrons).max(0.0);
            let shot = if lam > 0.0 {
                Poisson::new(lam).map(|p| p.sample(rng)).unwrap_or(lam)
            } else {
                0.0
            };
            let z: f64 = StandardNormal.sample(rng);
            (shot + read_e * z) / electrons
        })
        .collect()
}

fn scores(x: &Planes, truth: &Planes) -> WorkflowResult<ArchScore> {
    Ok(ArchScore {
        psnr_db: psnr_db(x, truth)?,
        sam_deg: sam_deg(x, truth)?,
    })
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
    let settings = Settings::new(Method::GapTv).iterations(spec.iterations);
    let mut cells = Vec::new();
    for (a, &light) in spec.light_e.iter().enumerate() {
        for (b, &read) in spec.read_noise_e.iter().enumerate() {
            let mut rng = StdRng::seed_from_u64(spec.seed ^ ((a as u64) << 32 | b as u64));
            let mut ys = y.clone();
            ys.data = expose(&y.data, light, read, &mut rng);
            let (xs, _) = reconstruct(op, &ys, &settings, None)?;
            let mut pb = truth.clone();
            pb.data = expose(&truth.data, light / cols as f64, read, &mut rng);
            let mut fw = truth.clone();
            fw.data = expose(&truth.data, light / bands as f64, read, &mut rng);
            let (snapshot, pushbroom, filter_wheel) = (
                scores(&xs, &truth)?,
                scores(&pb, &truth)?,
                scores(&fw, &truth)?,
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
                winner,
            });
        }
    }
    Ok(CompareResult {
        cube_shape: [rows, cols, bands],
        cells,
    })
}
