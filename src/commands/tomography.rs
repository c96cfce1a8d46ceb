//! `aperture tomography radon | reconstruct`: reads the image or sinogram
//! (and the truth) through aperture-io, runs
//! [`aperture_workflows::tomography`], then writes every output atomically.
//! Everything is read and computed before the output folder is touched, so
//! bad input writes nothing.

use crate::output::{ensure_dir, write_json};
use anyhow::Result;
use aperture_io::images::{
    preview_range, read_plane, write_npy_f64, write_png, write_tiff_f32, IntDepth,
};
use aperture_workflows::tomography::{
    radon, reconstruct, AngleGrid, FbpFilter, RadonSpec, ReconstructSpec, TomographyMethod,
};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `aperture tomography`.
#[derive(Debug, Subcommand)]
pub enum TomographyCommand {
    /// Parallel-beam Radon transform of an image (scikit-image's `radon`,
    /// circle=True): writes sinogram.npy (detectors × angles), sinogram.png
    /// and summary.json.
    ///
    /// Example: aperture tomography radon phantom.png --angles-deg 0:180:180 --out tomo
    Radon(RadonArgs),
    /// Reconstruct an image from a sinogram (detectors × angles): filtered
    /// backprojection, SART, SIRT, CGLS or TV; writes reconstruction.npy,
    /// .png, .tiff (float32) and summary.json (with PSNR, RMS error and
    /// SSIM against --truth).
    ///
    /// Example: aperture tomography reconstruct tomo/sinogram.npy --angles-deg 0:180:180 --method sart --iterations 2 --truth phantom.png
    Reconstruct(ReconstructArgs),
}

/// `aperture tomography radon`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct RadonArgs {
    /// The image (PNG, TIFF or a 2D .npy), zero outside its inscribed circle.
    pub image: PathBuf,
    /// Projection angles START:STOP:COUNT in degrees, STOP excluded (e.g. 0:180:180).
    #[arg(long, allow_hyphen_values = true)]
    pub angles_deg: String,
    /// Output folder.
    #[arg(long, default_value = "tomography-out")]
    pub out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `aperture tomography reconstruct`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ReconstructArgs {
    /// The sinogram, a 2D .npy of shape (detectors, angles).
    pub sinogram: PathBuf,
    /// Its angles START:STOP:COUNT in degrees, STOP excluded; COUNT = the sinogram's columns.
    #[arg(long, allow_hyphen_values = true)]
    pub angles_deg: String,
    /// Reconstruction method.
    #[arg(long, value_enum, default_value = "fbp")]
    pub method: TomographyMethod,
    /// FBP filter.
    #[arg(long, value_enum, default_value = "ramp")]
    pub filter: FbpFilter,
    /// Iterations (default: SART 1, SIRT 200, CGLS 20, TV 50; FBP ignores it).
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Clip the estimate at zero.
    #[arg(long)]
    pub non_negative: bool,
    /// The true image (PNG, TIFF or .npy, detectors × detectors), scaled to [0, 1] for the scores.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "tomography-out")]
    pub out: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `aperture tomography …`.
pub fn run(cmd: &TomographyCommand) -> Result<()> {
    match cmd {
        TomographyCommand::Radon(a) => radon_cmd(a),
        TomographyCommand::Reconstruct(a) => reconstruct_cmd(a),
    }
}

fn radon_cmd(a: &RadonArgs) -> Result<()> {
    let angles = AngleGrid::parse("--angles-deg", &a.angles_deg)?;
    let image = read_plane("IMAGE", &a.image)?;
    let res = radon(&RadonSpec { image, angles })?;
    if res.max_abs_outside_circle > 0.0 {
        eprintln!(
            "warning: IMAGE {} is non-zero outside its inscribed circle (up to {:.3e}); the projections see it only at some angles and no reconstruction recovers it",
            a.image.display(),
            res.max_abs_outside_circle
        );
    }
    ensure_dir(&a.out)?;
    write_npy_f64(&a.out.join("sinogram.npy"), &res.sinogram)?;
    let (lo, hi) = preview_range([&res.sinogram]);
    write_png(
        &a.out.join("sinogram.png"),
        &res.sinogram,
        IntDepth::Sixteen,
        lo,
        hi,
    )?;
    let summary = serde_json::to_value(&res)?;
    write_json(&a.out.join("summary.json"), &summary)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        crate::say!(
            "sinogram {} detectors × {} angles in {:.3} s; wrote {}",
            res.detectors,
            res.angles.count,
            res.seconds,
            a.out.join("sinogram.npy").display()
        );
    }
    Ok(())
}

fn reconstruct_cmd(a: &ReconstructArgs) -> Result<()> {
    let angles = AngleGrid::parse("--angles-deg", &a.angles_deg)?;
    let sinogram = read_plane("SINOGRAM", &a.sinogram)?;
    let truth = a
        .truth
        .as_ref()
        .map(|p| read_plane("--truth", p))
        .transpose()?;
    let spec = ReconstructSpec {
        sinogram,
        angles,
        method: a.method,
        filter: a.filter,
        iterations: a.iterations,
        non_negative: a.non_negative,
        truth,
    };
    let res = reconstruct(&spec)?;
    ensure_dir(&a.out)?;
    write_npy_f64(&a.out.join("reconstruction.npy"), &res.image)?;
    write_tiff_f32(&a.out.join("reconstruction.tiff"), &res.image)?;
    // with a truth the preview shares its [0, 1] scale; else the image's range
    let (lo, hi) = if res.psnr_db.is_some() {
        (0.0, 1.0)
    } else {
        preview_range([&res.image])
    };
    write_png(
        &a.out.join("reconstruction.png"),
        &res.image,
        IntDepth::Sixteen,
        lo,
        hi,
    )?;
    let summary = serde_json::to_value(&res)?;
    write_json(&a.out.join("summary.json"), &summary)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    crate::say!(
        "{} ({} iterations) {}×{} in {:.3} s, data residual {:.4}",
        res.method_label(),
        res.iterations,
        res.size,
        res.size,
        res.seconds,
        res.residual
    );
    if let (Some(p), Some(r)) = (res.psnr_db, res.rms_error) {
        let ssim = res.ssim.map_or("n/a".into(), |s| format!("{s:.4}"));
        crate::say!("  against the truth: PSNR {p:.2} dB, RMS error {r:.5}, SSIM {ssim}");
    }
    crate::say!("wrote {}", a.out.join("summary.json").display());
    Ok(())
}
