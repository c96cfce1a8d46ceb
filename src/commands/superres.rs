//! `aperture multiaperture simulate` (a TOMBO capture of a scene, ready for
//! `superres`) and `aperture superres` (one high-resolution image from
//! several registered low-resolution frames). Models and conventions:
//! [`aperture::superres`] (shifts in low-resolution pixels, +x = columns,
//! a positive shift moves content towards +x; frame 0 is the reference).

use crate::cli::{FrameFormat, LambdaRuleArg, MethodArg, RegisterArg, SimulateArgs, SuperresArgs};
use crate::output::{ensure_dir, sig, write_json, write_text};
use anyhow::{bail, Context, Result};
use aperture::superres::{simulate, simulate::truth, simulate_with_depth, Shift, TomboDesign};
use aperture_io::images::ColorMode;
use aperture_workflows::superres::{
    Channels, ForwardModel, ForwardModelSource, LambdaRule, Method, RecordedModel, Register,
    Shifts, SuperresResult, SuperresSpec,
};
use ndarray::Array2;
use serde::Serialize;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The simulation design for a fine-grid scene of `dim` (sub-images of at least 8²).
fn tombo_design(
    d: &aperture_io::multiaperture::MultiapertureDesign,
    dim: (usize, usize),
    seed: u64,
) -> Result<(TomboDesign, usize)> {
    let r = super::scenes::scale_of(d)?;
    let (lr, lc) = (dim.0 / r, dim.1 / r);
    if lr < 8 || lc < 8 {
        bail!(
            "the scene ({}×{}) gives sub-images of {lr}×{lc} pixels at M = {}; give a scene of at least {}×{} pixels",
            dim.0,
            dim.1,
            d.system.magnification(),
            8 * r,
            8 * r
        );
    }
    super::scenes::tombo_design(d, (lr, lc), seed)
}

fn write_frame(path: &Path, a: &Array2<f64>, format: FrameFormat) -> Result<()> {
    match format {
        FrameFormat::Tiff32 => aperture_io::images::write_tiff_f32(path, a)?,
        FrameFormat::Png16 => {
            aperture_io::images::write_png(
                path,
                a,
                aperture_io::images::IntDepth::Sixteen,
                0.0,
                1.0,
            )?;
        }
    }
    Ok(())
}

/// The scene of `--scene`, checked to lie in [0, 1].
fn read_scene(a: &SimulateArgs) -> Result<Array2<f64>> {
    let scene = crate::color::read_one(&a.scene, a.color.mode(), "multiaperture simulate")?;
    if let Some(((i, j), v)) = scene
        .indexed_iter()
        .find(|(_, v)| !(0.0..=1.0).contains(*v))
    {
        bail!(
            "--scene {}: pixel ({i}, {j}) = {v} is outside [0, 1]; scale the scene to [0, 1]",
            a.scene.display()
        );
    }
    Ok(scene)
}

/// Refuses frames with a non-finite sample (a bad scene or fixed pattern).
fn check_finite(frames: &[Array2<f64>]) -> Result<()> {
    if let Some(((k, (i, j)), v)) = frames
        .iter()
        .enumerate()
        .flat_map(|(k, f)| f.indexed_iter().map(move |(ij, v)| ((k, ij), *v)))
        .find(|(_, v)| !v.is_finite())
    {
        bail!(
            "frame {k}: pixel ({i}, {j}) = {v} is not finite; check the scene and --fixed-pattern"
        );
    }
    Ok(())
}

/// Writes the frames, shifts.csv, the truth and (with `--write-flat-field`)
/// the flat field; returns the samples outside [0, 1] in the frames.
fn write_capture(
    a: &SimulateArgs,
    frames: &[Array2<f64>],
    shifts: &[Shift],
    truth_img: &Array2<f64>,
    pattern: Option<&aperture::superres::FixedPattern>,
) -> Result<usize> {
    let ext = match a.format {
        FrameFormat::Tiff32 => "tiff",
        FrameFormat::Png16 => "png",
    };
    ensure_dir(&a.out)?;
    let mut shifts_csv = String::from("frame,file,dx_px,dy_px\n");
    let mut clamped = 0usize;
    for (k, (f, sh)) in frames.iter().zip(shifts).enumerate() {
        let name = format!("frame_{k:02}.{ext}");
        clamped += f.iter().filter(|v| !(0.0..=1.0).contains(*v)).count();
        write_frame(&a.out.join(&name), f, a.format)?;
        shifts_csv.push_str(&format!("{k},{name},{:.9},{:.9}\n", sh.dx_px, sh.dy_px));
    }
    write_text(&a.out.join("shifts.csv"), &shifts_csv)?;
    aperture_io::images::write_png(
        &a.out.join("truth.png"),
        truth_img,
        aperture_io::images::IntDepth::Sixteen,
        0.0,
        1.0,
    )?;
    aperture_io::images::write_tiff_f32(&a.out.join("truth.tiff"), truth_img)?;
    if let (Some(p), true) = (pattern, a.write_flat_field) {
        use super::simulate_options::stack;
        aperture_io::arrays::write_npy3(&a.out.join("gain.npy"), &stack(&p.gain))?;
        aperture_io::arrays::write_npy3(&a.out.join("offset.npy"), &stack(&p.offset))?;
    }
    Ok(clamped)
}

/// The console lines of `multiaperture simulate`.
#[allow(clippy::too_many_arguments)]
fn print_capture(
    a: &SimulateArgs,
    d: &aperture_io::multiaperture::MultiapertureDesign,
    design: &TomboDesign,
    cap: &aperture::superres::Capture,
    r: usize,
    summary: &Value,
    depth: Option<&super::simulate_options::DepthSetup>,
    pattern: Option<super::simulate_options::FixedPatternSpec>,
) {
    crate::say!(
        "{} frames of {}×{} (scale {r}, cutoff {:.3} cycles/pixel, {} dB, σ = {:.3e}) written to {}",
        cap.frames.len(),
        design.lowres.0,
        design.lowres.1,
        design.cutoff_cyc_per_lowres_px.unwrap_or(0.0),
        d.snr_db,
        cap.noise_sigma,
        a.out.display()
    );
    if let Some(z) = depth {
        crate::say!(
            "depth {} … {} m in {} layer(s): parallax spread {:.3} px; shifts.csv for the reference distance {} m",
            sig(z.near_m),
            sig(z.far_m),
            z.layers,
            summary["depth"]["parallax_spread_px"]
                .as_f64()
                .unwrap_or(f64::NAN),
            sig(z.reference_m)
        );
    }
    if let Some(spec) = pattern {
        crate::say!(
            "fixed pattern: gain std {}, offset std {}{}",
            spec.gain_std,
            spec.offset_std,
            if a.write_flat_field {
                " (flat field in gain.npy, offset.npy)"
            } else {
                ""
            }
        );
    }
}

/// `aperture multiaperture simulate`: with `--depth`, each lenslet sees the
/// scene with its parallax (see [`super::simulate_options`]); with
/// `--fixed-pattern`, a per-pixel gain and offset is applied to the frames.
/// Every input is checked and everything computed before the first write.
pub fn simulate_cmd(a: &SimulateArgs) -> Result<()> {
    let fixed = a
        .fixed_pattern
        .as_deref()
        .map(super::simulate_options::parse_fixed_pattern)
        .transpose()?;
    let d = aperture_io::multiaperture::load(&a.design)?;
    let geometry = match &a.depth {
        Some(_) => Some(super::simulate_options::lenslet_geometry(&d, &a.design)?),
        None => None,
    };
    let scene = read_scene(a)?;
    // centre crop to a multiple of the scale
    let r0 = super::scenes::scale_of(&d)?;
    let full = scene.dim();
    let (scene, (y0, x0)) = super::scenes::centre_crop(&scene, full.0 / r0 * r0, full.1 / r0 * r0);
    let (design, r) = tombo_design(&d, scene.dim(), a.seed)?;
    let depth = match (&a.depth, geometry) {
        (Some(p), Some(g)) => Some(super::simulate_options::load_depth(
            p,
            full,
            scene.dim(),
            g,
            design.apertures_per_axis,
        )?),
        _ => None,
    };
    let mut cap = match &depth {
        Some(z) => simulate_with_depth(&design, &scene, &z.range_m, &z.parallax)?,
        None => simulate(&design, &scene)?,
    };
    // the shifts stated in shifts.csv: at the reference distance with a depth map
    let (shifts, depth_json, mut warnings) = match &depth {
        Some(z) => {
            let (v, w) = z.summary(&cap.shifts)?;
            (z.reference_shifts(&cap.shifts)?, v, w.into_iter().collect())
        }
        None => (cap.shifts.clone(), Value::Null, Vec::new()),
    };
    let pattern = match fixed {
        Some(spec) => {
            let p = super::simulate_options::fixed_pattern(
                spec,
                cap.frames.len(),
                design.lowres,
                a.seed,
            )?;
            cap.frames = p.apply(&cap.frames)?;
            Some((spec, p))
        }
        None => None,
    };
    check_finite(&cap.frames)?;
    let truth_img = truth(&design, &scene)?;
    // everything computed: now write
    let clamped = write_capture(
        a,
        &cap.frames,
        &shifts,
        &truth_img,
        pattern.as_ref().map(|p| &p.1),
    )?;
    let clamped = if a.format == FrameFormat::Tiff32 {
        0
    } else {
        clamped
    };
    if clamped > 0 && pattern.is_some() {
        warnings.push(format!(
            "{clamped} samples outside [0, 1] were clamped in the 16-bit PNG frames (the fixed-pattern offsets push dark pixels below 0); use --format tiff32 to keep them"
        ));
    }
    let summary = json!({
        "design": d.name,
        "frames": cap.frames.len(),
        "apertures_per_axis": design.apertures_per_axis,
        "magnification": design.magnification,
        "scale": r,
        "lowres": [design.lowres.0, design.lowres.1],
        "fine": [truth_img.nrows(), truth_img.ncols()],
        "scene_crop": { "source": a.scene.display().to_string(), "offset": [y0, x0] },
        "optical_cutoff_cyc_per_lowres_px": design.cutoff_cyc_per_lowres_px,
        "fill_factor": design.fill_factor,
        "snr_db": design.snr_db,
        "noise_sigma": sig(cap.noise_sigma),
        "clean_std": sig(cap.clean_std),
        "seed": a.seed,
        "frame_format": a.format,
        "samples_clamped_to_0_1": clamped,
        "shifts_source": if depth.is_some() { "design shifts plus the parallax at depth.reference_m" } else { "design shifts (an object at infinity)" },
        "depth": depth_json,
        "fixed_pattern": pattern.as_ref().map(|(spec, p)| super::simulate_options::fixed_pattern_summary(*spec, p, a.seed, a.write_flat_field)),
        "warnings": warnings,
        "conventions": "shifts of frame k relative to frame 0 in low-resolution pixels, +x = columns, a positive shift moves content towards +x; circular boundaries; box pixels of the given fill factor; Gaussian noise σ = std(clean sub-images)·10^(−SNR/20); truth = the scene on the reconstruction grid (scale × sub-image size)",
    });
    write_json(&a.out.join("summary.json"), &summary)?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_capture(
            a,
            &d,
            &design,
            &cap,
            r,
            &summary,
            depth.as_ref(),
            pattern.as_ref().map(|p| p.0),
        );
    }
    Ok(())
}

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
        None => Shifts::Register(match a.register {
            RegisterArg::Phase => Register::Phase,
            RegisterArg::Com => Register::CentreOfMass,
        }),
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
    let method = match a.method {
        MethodArg::Tikhonov => Method::Tikhonov,
        MethodArg::Tv => Method::Tv,
        MethodArg::ShiftAdd => Method::ShiftAdd,
        MethodArg::Median => Method::Median,
        MethodArg::Interpolate => Method::Interpolate,
        MethodArg::Bicubic => Method::Bicubic,
    };
    let lambda_rule = match a.lambda_rule {
        LambdaRuleArg::GradientPrior => LambdaRule::GradientPrior,
        LambdaRuleArg::Discrepancy => LambdaRule::Discrepancy,
    };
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
