//! `aperture multiaperture simulate` (a TOMBO capture of a scene, ready for
//! `superres`) and `aperture superres` (one high-resolution image from
//! several registered low-resolution frames). Models and conventions:
//! [`aperture::superres`] (shifts in low-resolution pixels, +x = columns,
//! a positive shift moves content towards +x; frame 0 is the reference).

pub use super::simulate_options::simulate_cmd;
use crate::cli::SuperresArgs;
use crate::output::{ensure_dir, write_json};
use anyhow::{bail, Context, Result};
use aperture::superres::Shift;
use aperture_io::images::ColorMode;
use aperture_workflows::superres::{
    Channels, ForwardModel, ForwardModelSource, RecordedModel, Shifts, SuperresResult, SuperresSpec,
};
use ndarray::Array2;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The frame files: the paths given, or the images inside a folder given alone.
fn frame_paths(args: &[PathBuf]) -> Result<Vec<PathBuf>> {
    if args.len() == 1 && args[0].is_dir() {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&args[0])
            .with_context(|| format!("cannot list {}", args[0].display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                let name = p
                    .file_name()
                    .map(|n| n.to_string_lossy().to_lowercase())
                    .unwrap_or_default();
                name.starts_with("frame")
                    && [".png", ".tif", ".tiff", ".npy"]
                        .iter()
                        .any(|e| name.ends_with(e))
            })
            .collect();
        v.sort();
        if v.is_empty() {
            bail!(
                "{}: no frame*.png/.tif/.tiff/.npy files in the folder",
                args[0].display()
            );
        }
        return Ok(v);
    }
    Ok(args.to_vec())
}

/// Shifts from a CSV with `dx_px` and `dy_px` columns (a header row), in frame order.
fn read_shifts(path: &Path, frames: usize) -> Result<Vec<Shift>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the shift file {}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(|h| h.trim().to_lowercase())
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(ix), Some(iy)) = (col("dx_px"), col("dy_px")) else {
        bail!(
            "--shifts {}: the header must name the columns dx_px and dy_px (as in the shifts.csv of `multiaperture simulate`)",
            path.display()
        );
    };
    let mut out = Vec::new();
    for (k, l) in lines.enumerate() {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let get = |i: usize| -> Result<f64> {
            let v: f64 = cells.get(i).and_then(|c| c.parse().ok()).with_context(|| {
                format!(
                    "--shifts {}: row {} has no number in column {}",
                    path.display(),
                    k + 2,
                    header[i]
                )
            })?;
            if !v.is_finite() {
                bail!(
                    "--shifts {}: row {}: {v} is not finite",
                    path.display(),
                    k + 2
                );
            }
            Ok(v)
        };
        out.push(Shift::new(get(ix)?, get(iy)?));
    }
    if out.len() != frames {
        bail!(
            "--shifts {}: {} shifts for {frames} frames; give one row per frame, in the frames' order",
            path.display(),
            out.len()
        );
    }
    Ok(out)
}

/// The flat field of `--flat-field GAIN.npy,OFFSET.npy` for `frames` frames
/// of `dim`: per-frame maps, or one map repeated for every frame.
fn read_flat_field(
    spec: &str,
    frames: usize,
    dim: (usize, usize),
) -> Result<aperture::superres::FixedPattern> {
    let parts: Vec<&str> = spec.split(',').map(str::trim).collect();
    let [gain_path, offset_path] = parts[..] else {
        bail!("--flat-field {spec}: give GAIN.npy,OFFSET.npy (two files, comma-separated)");
    };
    let load = |what: &str, path: &str| -> Result<Vec<Array2<f64>>> {
        let planes = aperture_io::arrays::read_npy_planes(std::path::Path::new(path))
            .with_context(|| format!("--flat-field: the {what} map"))?;
        let planes = match planes.len() {
            1 => vec![planes[0].clone(); frames],
            n if n == frames => planes,
            n => bail!("--flat-field: the {what} map {path} has {n} planes for {frames} frames; give one per frame, or one (rows, columns) map for all"),
        };
        if let Some(p) = planes.iter().find(|p| p.dim() != dim) {
            bail!(
                "--flat-field: the {what} map {path} is {}×{}, the frames {}×{}",
                p.nrows(),
                p.ncols(),
                dim.0,
                dim.1
            );
        }
        if let Some(v) = planes.iter().flatten().find(|v| !v.is_finite()) {
            bail!("--flat-field: the {what} map {path} holds {v}; maps must be finite");
        }
        Ok(planes)
    };
    let gain = load("gain", gain_path)?;
    if let Some(v) = gain.iter().flatten().find(|v| **v <= 0.0) {
        bail!("--flat-field: the gain map {gain_path} holds {v}; gains must be positive (1 = nominal)");
    }
    let offset = load("offset", offset_path)?;
    Ok(aperture::superres::FixedPattern { gain, offset })
}

/// The forward model `multiaperture simulate` recorded in `FOLDER/summary.json`,
/// when the frames were given as one folder that holds one.
fn recorded_model(args: &[PathBuf]) -> Result<Option<(PathBuf, RecordedModel)>> {
    if args.len() != 1 || !args[0].is_dir() {
        return Ok(None);
    }
    let p = args[0].join("summary.json");
    if !p.is_file() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?;
    Ok(RecordedModel::from_summary_json(&text).map(|m| (p, m)))
}

/// `summary.json` of `superres`: the run's result with the command's own
/// fields (the frame files, the flags as given, where things came from).
#[derive(Serialize)]
struct Summary<'a> {
    frames: Vec<String>,
    #[serde(flatten)]
    result: &'a SuperresResult,
    noise_sigma_source: &'static str,
    color: crate::color::ColorArg,
    flat_field: Option<&'a str>,
    shifts_source: &'static str,
    forward_model_source: ForwardModelSource,
}

const ESTIMATED_NOISE: &str = "estimated from the frames (aperture::superres::estimate_noise): the mean noise eigenvalue of the frames' covariance across frames (Wax–Kailath MDL), or the Haar-diagonal MAD over the blocks without structure when that is lower or the only one; see noise_estimate";

/// Reads the frames (one channel each) and checks they share one size.
fn read_frames(paths: &[PathBuf], mode: ColorMode) -> Result<Vec<Array2<f64>>> {
    let mut frames = Vec::new();
    for p in paths {
        frames.push(crate::color::read_one(p, mode, "superres")?);
    }
    let dim = frames[0].dim();
    for (p, f) in paths.iter().zip(&frames) {
        if f.dim() != dim {
            bail!(
                "frame {} is {}×{}, but {} is {}×{}: all frames must have one size",
                p.display(),
                f.nrows(),
                f.ncols(),
                paths[0].display(),
                dim.0,
                dim.1
            );
        }
    }
    Ok(frames)
}

/// The library spec of the flags; returns it with where the forward model came from.
fn spec_of(a: &SuperresArgs, paths: &[PathBuf]) -> Result<(SuperresSpec, ForwardModelSource)> {
    let mode = a.color.mode();
    // single-channel frames (the luminance in per-channel mode) for sizes and registration
    let read_mode = match mode {
        ColorMode::PerChannel => ColorMode::Luminance,
        m => m,
    };
    let frames = read_frames(paths, read_mode)?;
    let (k, dim) = (frames.len(), frames[0].dim());
    let recorded = recorded_model(&a.frames)?;
    let (forward, scale, source) = ForwardModel::resolve(
        a.cutoff,
        a.fill_factor,
        a.scale,
        recorded.as_ref().map(|r| r.1),
    );
    if let Some((p, _)) = &recorded {
        eprintln!(
            "forward model: cutoff {}, fill factor {}, scale {scale} ({:?}; from {} unless a flag is given: --cutoff, --fill-factor, --scale)",
            forward
                .cutoff_cyc_per_lowres_px
                .map_or("none".to_string(), |c| format!("{c} cycles per low-resolution pixel")),
            forward.fill_factor,
            source,
            p.display()
        );
    }
    let flat_field = match &a.flat_field {
        Some(spec) => Some(read_flat_field(spec, k, dim)?),
        None => None,
    };
    let shifts = match &a.shifts {
        Some(p) => Shifts::Known(read_shifts(p, k)?),
        None => Shifts::Register(a.register),
    };
    let channels = if mode == ColorMode::PerChannel {
        let per: Result<Vec<_>> = paths
            .iter()
            .map(|p| crate::color::read_all(p, mode))
            .collect();
        Some(Channels {
            frames: per?,
            luminance_weights: aperture_io::images::REC709_WEIGHTS,
        })
    } else {
        None
    };
    let truth = match &a.truth {
        Some(tp) => {
            let t = crate::color::read_one(tp, read_mode, "superres")?;
            if t.dim() != (dim.0 * scale, dim.1 * scale) {
                bail!(
                    "--truth {}: {}×{} but the reconstruction is {}×{} (scale {scale} × {}×{})",
                    tp.display(),
                    t.nrows(),
                    t.ncols(),
                    dim.0 * scale,
                    dim.1 * scale,
                    dim.0,
                    dim.1
                );
            }
            Some(t)
        }
        None => None,
    };
    let (method, lambda_rule) = (a.method, a.lambda_rule);
    let spec = SuperresSpec {
        frames,
        channels,
        scale,
        method,
        shifts,
        forward,
        sigma: a.sigma,
        lambda: a.lambda,
        lambda_rule,
        iterations: a.iterations,
        flat_field,
        truth,
    };
    Ok((spec, source))
}

/// Writes the reconstruction (and the channels of a per-channel run).
fn write_images(out: &Path, res: &SuperresResult) -> Result<()> {
    ensure_dir(out)?;
    let image = &res.image;
    aperture_io::images::write_png(
        &out.join("superres.png"),
        image,
        aperture_io::images::IntDepth::Sixteen,
        0.0,
        1.0,
    )?;
    aperture_io::images::write_tiff_f32(&out.join("superres.tiff"), image)?;
    if let Some(ch) = &res.channels {
        for (c, img) in ch.iter().enumerate() {
            let tag = ["r", "g", "b"].get(c).copied().unwrap_or("c");
            aperture_io::images::write_tiff_f32(&out.join(format!("superres_{tag}.tiff")), img)?;
        }
        if ch.len() == 3 {
            aperture_io::images::write_png_rgb16(
                &out.join("superres_rgb.png"),
                [&ch[0], &ch[1], &ch[2]],
                0.0,
                1.0,
            )?;
        }
    }
    Ok(())
}

/// `aperture superres`.
pub fn superres_cmd(a: &SuperresArgs) -> Result<()> {
    let paths = frame_paths(&a.frames)?;
    if paths.len() < 2 {
        bail!("superres needs at least two frames (got {})", paths.len());
    }
    let (spec, forward_model_source) = spec_of(a, &paths)?;
    let res = aperture_workflows::superres::run(&spec)?;
    if let Some(reg) = &res.registration {
        for &i in &reg.unreliable_frames {
            let g = &reg.frames[i];
            eprintln!(
                "warning: frame {} ({}): registration unreliable ({:?}); its shift ({:+.3}, {:+.3}) px may be wrong",
                i,
                paths[i].display(),
                g.issue,
                g.dx_px,
                g.dy_px
            );
        }
    }
    write_images(&a.out, &res)?;
    let summary = serde_json::to_value(Summary {
        frames: paths.iter().map(|p| p.display().to_string()).collect(),
        result: &res,
        noise_sigma_source: if a.sigma.is_some() {
            "--sigma"
        } else {
            ESTIMATED_NOISE
        },
        color: a.color,
        flat_field: a.flat_field.as_deref(),
        shifts_source: if a.shifts.is_some() {
            "file"
        } else {
            "registration"
        },
        forward_model_source,
    })?;
    write_json(&a.out.join("summary.json"), &summary)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    crate::say!(
        "{} from {} frames of {}×{}: {}×{} ({} iterations, λ = {:.3e}, {:.2} s)",
        res.method,
        paths.len(),
        res.lowres[0],
        res.lowres[1],
        res.output[0],
        res.output[1],
        res.iterations,
        res.lambda,
        res.seconds
    );
    if let (Some(s), Some(t)) = (&res.scores, &a.truth) {
        crate::say!(
            "PSNR {:.2} dB, SSIM {:.4} against {}; aligned bicubic {:.2} dB",
            s.psnr_db,
            s.ssim,
            t.display(),
            s.bicubic_psnr_db
        );
    }
    crate::say!("wrote {}", a.out.join("superres.png").display());
    Ok(())
}
