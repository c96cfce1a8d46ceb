//! `aperture cassi simulate|reconstruct|compare`: coded aperture snapshot
//! spectral imaging. Flags → inputs (`aperture_io::cube`,
//! `aperture_io::cassi_files`) → the workflows (`aperture_workflows::cassi`)
//! → the file sets (`aperture_report::cassi_files`, everything built and
//! checked before the first file is written) → a printed summary.

use anyhow::Result;
use aperture_cassi::recon::{Method, Settings};
use aperture_cassi::tv::TvPrecision;
use aperture_cassi::Cube;
use aperture_io::cassi::CassiDesign;
use aperture_io::cassi_files::{read_acquisition, read_design_masks, read_rgb};
use aperture_io::cube::{parse_bands_arg, read_cube_opts, CubeFormat, ReadOptions};
use aperture_report::cassi_files::{CompareFiles, ReconstructionFiles, SimulationFiles};
use aperture_workflows::cassi;
use aperture_workflows::cassi::compare::{compare_design, CompareSpec};
use clap::{Args, Subcommand, ValueEnum};
use std::path::PathBuf;

/// `aperture cassi …`.
#[derive(Debug, Subcommand)]
pub enum CassiCommand {
    /// Simulate a CASSI snapshot of a cube, an RGB scene or the ColorChecker chart.
    ///
    /// Example: aperture cassi simulate examples/cassi.toml --chart --out cassi-sim
    Simulate(SimulateArgs),
    /// Reconstruct the cube from a simulated (or measured) acquisition folder.
    ///
    /// Example: aperture cassi reconstruct cassi-sim --truth cassi-sim/truth.npy
    Reconstruct(ReconstructArgs),
    /// The architect's verdict: snapshot vs push-broom vs filter wheel at equal
    /// exposure over light level and read noise.
    ///
    /// Example: aperture cassi compare examples/cassi.toml --chart --out cassi-cmp
    Compare(CompareArgs),
}

/// The cube source (exactly one).
#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
pub struct Source {
    /// A cube file: .npy (rows, columns, bands) with its NAME.json sidecar, a
    /// multi-page .tiff, an ENVI .hdr, a MATLAB .mat (-v6/-v7) or a folder of PNGs.
    #[arg(long)]
    pub cube: Option<PathBuf>,
    /// An RGB image: each pixel a non-negative mix of the 24 ColorChecker spectra.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The synthetic ColorChecker chart.
    #[arg(long)]
    pub chart: bool,
}

/// A cube file format for `truth` / `cube`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CubeFormatArg {
    /// NAME.npy (float64) + NAME.json with the band centres.
    Npy,
    /// NAME.tiff: one float32 page per band, band centres in the page descriptions.
    Tiff,
    /// NAME.hdr + NAME.img: ENVI, band-sequential float32, `wavelength` in nm.
    Envi,
}

fn cube_formats(args: &[CubeFormatArg]) -> Vec<CubeFormat> {
    let mut out: Vec<CubeFormat> = Vec::new();
    for a in args {
        let f = match a {
            CubeFormatArg::Npy => CubeFormat::Npy,
            CubeFormatArg::Tiff => CubeFormat::Tiff,
            CubeFormatArg::Envi => CubeFormat::Envi,
        };
        if !out.contains(&f) {
            out.push(f);
        }
    }
    out
}

/// `aperture cassi simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// CASSI design file (TOML with a [cassi] section).
    pub design: PathBuf,
    #[command(flatten)]
    pub source: Source,
    /// Band centres START:STOP:COUNT in nm (ends included), overriding the cube's sidecar.
    #[arg(long)]
    pub bands_nm: Option<String>,
    /// The cube variable of a --cube .mat file (default: its only 3-D variable).
    #[arg(long)]
    pub mat_var: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "cassi-sim")]
    pub out: PathBuf,
    /// Format(s) of truth: npy, tiff, envi, or a list (npy,tiff,envi).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = vec![CubeFormatArg::Npy])]
    pub cube_format: Vec<CubeFormatArg>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Reconstruction method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Accelerated GAP-TV.
    GapTv,
    /// Two-step IST with TV.
    Twist,
    /// ADMM-TV.
    AdmmTv,
}

/// Sample type of the TV denoiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PrecisionArg {
    /// f64 throughout.
    F64,
    /// The TV denoiser in f32 (about twice as fast; PSNR within 0.01 dB).
    F32,
}

/// `aperture cassi reconstruct`.
#[derive(Debug, Args)]
pub struct ReconstructArgs {
    /// The folder written by `cassi simulate` (design.toml, mask.npy, measurement.npy).
    pub dir: PathBuf,
    /// Method.
    #[arg(long, value_enum, default_value_t = MethodArg::GapTv)]
    pub method: MethodArg,
    /// Iterations (default 100).
    #[arg(long, default_value_t = 100)]
    pub iterations: usize,
    /// Sample type of the TV denoiser.
    #[arg(long, value_enum, default_value_t = PrecisionArg::F64)]
    pub precision: PrecisionArg,
    /// The true cube (.npy with sidecar, .tiff, ENVI .hdr, .mat, a PNG folder), for PSNR / SSIM / SAM.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// The cube variable of a --truth .mat file (default: its only 3-D variable).
    #[arg(long)]
    pub mat_var: Option<String>,
    /// Output folder (default: the input folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Format(s) of cube: npy, tiff, envi, or a list (npy,tiff,envi).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = vec![CubeFormatArg::Npy])]
    pub cube_format: Vec<CubeFormatArg>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `aperture cassi compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// CASSI design file.
    pub design: PathBuf,
    #[command(flatten)]
    pub source: Source,
    /// Band centres START:STOP:COUNT in nm, overriding the cube's sidecar.
    #[arg(long)]
    pub bands_nm: Option<String>,
    /// The cube variable of a --cube .mat file (default: its only 3-D variable).
    #[arg(long)]
    pub mat_var: Option<String>,
    /// Light levels: electrons per unit radiance over the whole exposure.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1e2, 1e3, 1e4, 1e5], allow_hyphen_values = true)]
    pub light_e: Vec<f64>,
    /// Read noise levels, electrons rms.
    #[arg(long, value_delimiter = ',', default_values_t = vec![0.0, 3.0, 10.0, 30.0], allow_hyphen_values = true)]
    pub read_noise_e: Vec<f64>,
    /// GAP-TV iterations of the snapshot.
    #[arg(long, default_value_t = 100)]
    pub iterations: usize,
    /// Output folder.
    #[arg(long, default_value = "cassi-compare")]
    pub out: PathBuf,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs a `cassi` subcommand.
pub fn run(c: &CassiCommand) -> Result<()> {
    match c {
        CassiCommand::Simulate(a) => simulate(a),
        CassiCommand::Reconstruct(a) => reconstruct_cmd(a),
        CassiCommand::Compare(a) => compare_cmd(a),
    }
}

fn load_cube(
    design: &CassiDesign,
    source: &Source,
    bands_arg: &Option<String>,
    mat_var: &Option<String>,
) -> Result<Cube> {
    let bands = bands_arg.as_deref().map(parse_bands_arg).transpose()?;
    if let Some(p) = &source.cube {
        let opts = ReadOptions {
            bands_nm: bands.as_deref(),
            fallback_nm: None,
            mat_var: mat_var.as_deref(),
        };
        return Ok(read_cube_opts(p, &opts)?);
    }
    let bands = bands.unwrap_or_else(|| design.bands_nm.clone());
    let rgb = match &source.scene {
        Some(path) => Some(read_rgb(path)?),
        None => None,
    };
    Ok(cassi::synthetic_cube(
        design,
        rgb.as_ref().map(|a| a.view()),
        &bands,
    )?)
}

fn simulate(a: &SimulateArgs) -> Result<()> {
    let design = aperture_io::cassi::load(&a.design)?;
    let cube = load_cube(&design, &a.source, &a.bands_nm, &a.mat_var)?;
    let user = read_design_masks(&design)?;
    let sim = cassi::simulate(&design, &cube, user.as_deref())?;
    let design_text = std::fs::read_to_string(&a.design)?;
    let files = SimulationFiles::new(&sim, &cube, &design_text)?;
    let truth_files = files.write(&a.out, &cube_formats(&a.cube_format))?;
    let summary = &files.summary;
    if a.json {
        crate::say!("{summary}");
    } else {
        crate::say!(
            "{}: {}×{}×{} cube → {} shot(s) of {}×{} ({} px/band, {}); spectral rank {}",
            design.name,
            summary["cube_shape"][0],
            summary["cube_shape"][1],
            summary["cube_shape"][2],
            summary["shots"],
            summary["detector_shape"][0],
            summary["detector_shape"][1],
            design.dispersion_px,
            summary["architecture"],
            summary["spectral_rank"]
        );
        crate::say!(
            "wrote measurement.npy/.tiff, mask.npy, {}, truth_rgb.png, summary.json to {}",
            truth_files.join(", "),
            a.out.display()
        );
    }
    Ok(())
}

fn reconstruct_cmd(a: &ReconstructArgs) -> Result<()> {
    let acq = read_acquisition(&a.dir)?;
    let truth = a
        .truth
        .as_ref()
        .map(|p| {
            let opts = ReadOptions {
                bands_nm: None,
                fallback_nm: Some(&acq.design.bands_nm),
                mat_var: a.mat_var.as_deref(),
            };
            read_cube_opts(p, &opts)
        })
        .transpose()?;
    let method = match a.method {
        MethodArg::GapTv => Method::GapTv,
        MethodArg::Twist => Method::Twist,
        MethodArg::AdmmTv => Method::AdmmTv,
    };
    let mut settings = Settings::new(method).iterations(a.iterations);
    settings.tv_precision = match a.precision {
        PrecisionArg::F64 => TvPrecision::F64,
        PrecisionArg::F32 => TvPrecision::F32,
    };
    let rec = cassi::reconstruct_acquisition(
        &acq.design,
        acq.masks,
        &acq.measurement,
        &settings,
        truth.as_ref(),
    )?;
    let files = ReconstructionFiles::new(&rec, truth.as_ref())?;
    let out = a.out.clone().unwrap_or_else(|| a.dir.clone());
    let cube_files = files.write(&out, &cube_formats(&a.cube_format))?;
    if a.json {
        crate::say!("{}", files.summary);
        return Ok(());
    }
    let (rows, cols, bands) = rec.cube.dim();
    crate::say!(
        "{} on {}×{}×{}: {} iterations in {:.2} s",
        rec.summary.method,
        rows,
        cols,
        bands,
        rec.summary.iterations,
        rec.summary.seconds
    );
    if let Some(s) = &rec.summary.scores {
        crate::say!(
            "PSNR {:.2} dB, SSIM {:.3}, SAM {:.2}° (baseline {:.2} dB)",
            s.psnr_db,
            s.ssim,
            s.sam_deg,
            s.baseline_psnr_db
        );
    }
    crate::say!(
        "wrote {}, rgb.png, bands.png, spectra.svg, summary.json to {}",
        cube_files.join(", "),
        out.display()
    );
    Ok(())
}

fn compare_cmd(a: &CompareArgs) -> Result<()> {
    let design = aperture_io::cassi::load(&a.design)?;
    let cube = load_cube(&design, &a.source, &a.bands_nm, &a.mat_var)?;
    let user = read_design_masks(&design)?;
    let spec = CompareSpec {
        light_e: a.light_e.clone(),
        read_noise_e: a.read_noise_e.clone(),
        iterations: a.iterations,
        seed: 7,
        bits: 16,
    };
    let result = compare_design(&design, &cube, user.as_deref(), &spec)?;
    let files = CompareFiles::new(&result)?;
    files.write(&a.out)?;
    if a.json {
        crate::say!("{}", files.summary);
    } else {
        crate::say!("{}", files.csv.trim_end());
        crate::say!(
            "wrote regime.csv, regime.svg, summary.json to {}",
            a.out.display()
        );
    }
    Ok(())
}
