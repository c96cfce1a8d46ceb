//! `aperture multiaperture simulate` (a TOMBO capture of a scene, ready for
//! `superres`) and `aperture superres` (one high-resolution image from
//! several registered low-resolution frames). Models and conventions:
//! [`aperture::superres`] (shifts in low-resolution pixels, +x = columns,
//! a positive shift moves content towards +x; frame 0 is the reference).

use crate::cli::{SimulateArgs, SuperresArgs};
use crate::output::{ensure_dir, sig, write_json, write_text};
use anyhow::{bail, Context, Result};
use aperture::restore::{psnr, ssim};
use aperture::superres::registration::{register_all, Background, Method, PhaseCorrelation};
use aperture::superres::{
    bicubic_upsample, estimate_noise, interpolate_smooth, shift_and_add, shift_condition, simulate,
    simulate::truth, simulate_with_depth, Combine, Lambda, LeastSquares, MultiFrameOperator,
    NoiseEstimate, Optics, Shift, SuperresReport, TomboDesign,
};
use ndarray::Array2;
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

fn write_frame(path: &Path, a: &Array2<f64>, format: &str) -> Result<()> {
    match format {
        "tiff32" => aperture_io::images::write_tiff_f32(path, a)?,
        _ => {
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
    let scene = crate::color::read_one(
        &a.scene,
        crate::color::mode(&a.color)?,
        "multiaperture simulate",
    )?;
    if let Some(((i, j), v)) = scene
        .indexed_iter()
        .find(|(_, v)| !(0.0..=1.0).contains(*v))
    {
        bail!(
            "--scene {}: pixel ({i}, {j}) = {v} is outside [0, 1]; scale the scene to [0, 1]",
            a.scene.display()
        );
    }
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
    if let Some(((k, (i, j)), v)) = cap
        .frames
        .iter()
        .enumerate()
        .flat_map(|(k, f)| f.indexed_iter().map(move |(ij, v)| ((k, ij), *v)))
        .find(|(_, v)| !v.is_finite())
    {
        bail!(
            "frame {k}: pixel ({i}, {j}) = {v} is not finite; check the scene and --fixed-pattern"
        );
    }
    let truth_img = truth(&design, &scene)?;
    let ext = if a.format == "tiff32" { "tiff" } else { "png" };
    // everything computed: now write
    ensure_dir(&a.out)?;
    let mut shifts_csv = String::from("frame,file,dx_px,dy_px\n");
    let mut clamped = 0usize;
    for (k, (f, sh)) in cap.frames.iter().zip(&shifts).enumerate() {
        let name = format!("frame_{k:02}.{ext}");
        clamped += f.iter().filter(|v| !(0.0..=1.0).contains(*v)).count();
        write_frame(&a.out.join(&name), f, &a.format)?;
        shifts_csv.push_str(&format!("{k},{name},{:.9},{:.9}\n", sh.dx_px, sh.dy_px));
    }
    write_text(&a.out.join("shifts.csv"), &shifts_csv)?;
    aperture_io::images::write_png(
        &a.out.join("truth.png"),
        &truth_img,
        aperture_io::images::IntDepth::Sixteen,
        0.0,
        1.0,
    )?;
    aperture_io::images::write_tiff_f32(&a.out.join("truth.tiff"), &truth_img)?;
    if let (Some((_, p)), true) = (&pattern, a.write_flat_field) {
        use super::simulate_options::stack;
        aperture_io::arrays::write_npy3(&a.out.join("gain.npy"), &stack(&p.gain))?;
        aperture_io::arrays::write_npy3(&a.out.join("offset.npy"), &stack(&p.offset))?;
    }
    let clamped = if a.format == "tiff32" { 0 } else { clamped };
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
        if let Some(z) = &depth {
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
        if let Some((spec, _)) = &pattern {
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

/// `aperture superres`.
pub fn superres_cmd(a: &SuperresArgs) -> Result<()> {
    let paths = frame_paths(&a.frames)?;
    if paths.len() < 2 {
        bail!("superres needs at least two frames (got {})", paths.len());
    }
    // single-channel frames (the luminance in per-channel mode) for sizes and registration
    let read_mode = match crate::color::mode(&a.color)? {
        aperture_io::images::ColorMode::PerChannel => aperture_io::images::ColorMode::Luminance,
        m => m,
    };
    let mut frames = Vec::new();
    for p in &paths {
        frames.push(crate::color::read_one(p, read_mode, "superres")?);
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
    let flat_field = match &a.flat_field {
        Some(spec) => Some(read_flat_field(spec, frames.len(), dim)?),
        None => None,
    };
    if let Some(ff) = &flat_field {
        frames = ff.correct(&frames)?;
    }
    let r = a.scale;
    if !(1..=16).contains(&r) {
        bail!("--scale {r}: use an integer from 1 to 16");
    }
    let k = frames.len();
    let regularised = matches!(a.method.as_str(), "tikhonov" | "tv");
    if k < r * r && !regularised {
        bail!(
            "{k} frames cannot fill a scale-{r} grid ({} sub-pixel positions) with --method {}; give at least {} frames, a smaller --scale, or a regularised method (tikhonov, tv)",
            r * r,
            a.method,
            r * r
        );
    }
    // shifts: given, or registered against frame 0
    let mut registration = Value::Null;
    let shifts = match &a.shifts {
        Some(p) => read_shifts(p, k)?,
        None => {
            let method = match a.register.as_str() {
                "phase" => Method::PhaseCorrelation(PhaseCorrelation::default()),
                "com" => Method::CentreOfMass(Background::Minimum),
                other => bail!("--register {other}: use phase (phase correlation, 1/100 px) or com (centre of mass)"),
            };
            let regs = register_all(&frames[0], &frames, method)?;
            let unreliable: Vec<usize> = regs
                .iter()
                .enumerate()
                .filter(|(_, g)| !g.reliable)
                .map(|(i, _)| i)
                .collect();
            for i in &unreliable {
                eprintln!(
                    "warning: frame {} ({}): registration unreliable ({:?}); its shift ({:+.3}, {:+.3}) px may be wrong",
                    i,
                    paths[*i].display(),
                    regs[*i].issue,
                    regs[*i].shift_x_px,
                    regs[*i].shift_y_px
                );
            }
            registration = json!({
                "method": a.register,
                "unreliable_frames": unreliable,
                "frames": regs.iter().map(|g| json!({"dx_px": sig(g.shift_x_px), "dy_px": sig(g.shift_y_px), "peak": sig(g.peak), "reliable": g.reliable})).collect::<Vec<_>>(),
            });
            regs.iter()
                .map(|g| Shift::new(g.shift_x_px, g.shift_y_px))
                .collect()
        }
    };
    let cond = shift_condition(&shifts, r);
    let mode = crate::color::mode(&a.color)?;
    let (image, report, noise, channels) = if mode == aperture_io::images::ColorMode::PerChannel {
        // each channel reconstructed with the shifts found on the luminance
        let mut per = Vec::new();
        for p in &paths {
            per.push(crate::color::read_all(p, mode)?);
        }
        let nch = per[0].len();
        if per.iter().any(|c| c.len() != nch) {
            bail!("--color per-channel: the frames mix gray and colour files");
        }
        let mut out = Vec::new();
        for c in 0..nch {
            let mut fr: Vec<Array2<f64>> = per.iter().map(|f| f[c].clone()).collect();
            if let Some(ff) = &flat_field {
                fr = ff.correct(&fr)?;
            }
            out.push(reconstruct(a, &fr, &shifts, r, cond)?);
        }
        let lum = if nch == 3 {
            let w = aperture_io::images::REC709_WEIGHTS;
            &out[0].0 * w[0] + &out[1].0 * w[1] + &out[2].0 * w[2]
        } else {
            out[0].0.clone()
        };
        let rep = out[0].1.clone();
        let sig0 = out[0].2.clone();
        (
            lum,
            rep,
            sig0,
            Some(out.into_iter().map(|o| o.0).collect::<Vec<_>>()),
        )
    } else {
        let (i, r2, s2) = reconstruct(a, &frames, &shifts, r, cond)?;
        (i, r2, s2, None)
    };
    let (sigma, estimate) = noise;
    if let Some(((i, j), v)) = image.indexed_iter().find(|(_, v)| !v.is_finite()) {
        bail!("the reconstruction has a non-finite pixel ({i}, {j}) = {v} (shift condition {cond:.3e}); check the shifts");
    }
    // scores against the truth, with the bicubic baseline for reference
    let mut scores = Value::Null;
    if let Some(tp) = &a.truth {
        let t = crate::color::read_one(tp, read_mode, "superres")?;
        if t.dim() != image.dim() {
            bail!(
                "--truth {}: {}×{} but the reconstruction is {}×{} (scale {r} × {}×{})",
                tp.display(),
                t.nrows(),
                t.ncols(),
                image.nrows(),
                image.ncols(),
                dim.0,
                dim.1
            );
        }
        let base = bicubic_upsample(&frames[0], shifts[0], r)?;
        let clip = |x: &Array2<f64>| x.mapv(|v| v.clamp(0.0, 1.0));
        let (p, q) = (psnr(&clip(&image), &t, 1.0)?, ssim(&clip(&image), &t, 1.0)?);
        let (pb, qb) = (psnr(&clip(&base), &t, 1.0)?, ssim(&clip(&base), &t, 1.0)?);
        scores = json!({ "psnr_db": sig(p), "ssim": sig(q), "bicubic_psnr_db": sig(pb), "bicubic_ssim": sig(qb), "gain_over_bicubic_db": sig(p - pb), "note": "the reconstruction clipped to [0, 1]; bicubic = aligned Keys upsampling of frame 0" });
    }
    ensure_dir(&a.out)?;
    aperture_io::images::write_png(
        &a.out.join("superres.png"),
        &image,
        aperture_io::images::IntDepth::Sixteen,
        0.0,
        1.0,
    )?;
    aperture_io::images::write_tiff_f32(&a.out.join("superres.tiff"), &image)?;
    if let Some(ch) = &channels {
        for (c, img) in ch.iter().enumerate() {
            let tag = ["r", "g", "b"].get(c).copied().unwrap_or("c");
            aperture_io::images::write_tiff_f32(&a.out.join(format!("superres_{tag}.tiff")), img)?;
        }
        if ch.len() == 3 {
            aperture_io::images::write_png_rgb16(
                &a.out.join("superres_rgb.png"),
                [&ch[0], &ch[1], &ch[2]],
                0.0,
                1.0,
            )?;
        }
    }
    let mut summary = json!({
        "frames": paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "lowres": [dim.0, dim.1],
        "scale": r,
        "output": [image.nrows(), image.ncols()],
        "method": report.method,
        "iterations": report.iterations,
        "residual": sig(report.residual),
        "lambda": sig(report.lambda),
        "lambda_rule": report.lambda_rule,
        "seconds": sig(report.seconds),
        "shift_condition": sig(cond),
        "noise_sigma": sig(sigma),
        "noise_sigma_source": if a.sigma.is_some() { "--sigma" } else { "estimated from the frames (aperture::superres::estimate_noise): the mean noise eigenvalue of the frames' covariance across frames (Wax–Kailath MDL), or the Haar-diagonal MAD over the blocks without structure when that is lower or the only one; see noise_estimate" },
        "noise_estimate": estimate.as_ref().map(|e| json!({
            "used": e.source.as_str(),
            "cross_frame": e.cross_frame.map(sig),
            "noise_dimensions": e.noise_dimensions,
            "group_size": e.group_size,
            "single_frame": sig(e.single_frame),
            "single_frame_blocks": e.single_frame_blocks,
        })),
        "optics": a.cutoff.map(|c| json!({"diffraction_cutoff_cyc_per_lowres_px": c})),
        "fill_factor": a.fill_factor,
        "color": a.color,
        "channels_reconstructed": channels.as_ref().map_or(1, |c| c.len()),
        "flat_field": a.flat_field,
        "shifts": shifts.iter().map(|s| json!([sig(s.dx_px), sig(s.dy_px)])).collect::<Vec<_>>(),
        "shifts_source": if a.shifts.is_some() { "file" } else { "registration" },
        "registration": registration,
    });
    if let Value::Object(m) = &scores {
        for (k2, v) in m {
            summary[k2] = v.clone();
        }
    }
    write_json(&a.out.join("summary.json"), &summary)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        crate::say!(
            "{} from {k} frames of {}×{}: {}×{} ({} iterations, λ = {:.3e}, {:.2} s)",
            report.method,
            dim.0,
            dim.1,
            image.nrows(),
            image.ncols(),
            report.iterations,
            report.lambda,
            report.seconds
        );
        if let Some(p) = summary["psnr_db"].as_f64() {
            crate::say!(
                "PSNR {p:.2} dB, SSIM {:.4} against {}; aligned bicubic {:.2} dB",
                summary["ssim"].as_f64().unwrap_or(f64::NAN),
                a.truth
                    .as_ref()
                    .map(|t| t.display().to_string())
                    .unwrap_or_default(),
                summary["bicubic_psnr_db"].as_f64().unwrap_or(f64::NAN)
            );
        }
        crate::say!("wrote {}", a.out.join("superres.png").display());
    }
    Ok(())
}

fn direct_report(method: &str, t0: std::time::Instant, cond: f64) -> SuperresReport {
    SuperresReport {
        method: method.into(),
        iterations: 0,
        residual: f64::NAN,
        solver_residual: f64::NAN,
        lambda: 0.0,
        lambda_rule: "none (direct method)".into(),
        seconds: t0.elapsed().as_secs_f64(),
        shift_condition: cond,
    }
}

/// The noise σ a reconstruction used, with its estimate (without `--sigma`).
type NoiseUsed = (f64, Option<NoiseEstimate>);

/// One reconstruction of `frames` (one channel) with `shifts`; returns the
/// image, the report and the noise σ used.
fn reconstruct(
    a: &SuperresArgs,
    frames: &[Array2<f64>],
    shifts: &[Shift],
    r: usize,
    cond: f64,
) -> Result<(Array2<f64>, SuperresReport, NoiseUsed)> {
    let dim = frames[0].dim();
    let optics = match a.cutoff {
        Some(c) => vec![Optics::Diffraction {
            cutoff_cyc_per_lowres_px: c,
        }],
        None => vec![Optics::None],
    };
    let (sigma, estimate) = match a.sigma {
        Some(s) => (s, None),
        None => {
            let e = estimate_noise(frames)?;
            (e.sigma, Some(e))
        }
    };
    let needs_sigma = matches!(a.method.as_str(), "tikhonov" | "tv") && a.lambda.is_none();
    if needs_sigma && estimate.is_some() && sigma <= 0.0 {
        bail!("the frames show no noise (estimated σ = 0: noise-free or flat frames), so --lambda-rule {} has no σ to use; give --sigma S or --lambda L", a.lambda_rule);
    }
    let (image, report): (Array2<f64>, SuperresReport) = match a.method.as_str() {
        "tikhonov" | "tv" => {
            let lambda = match (a.lambda, a.lambda_rule.as_str()) {
                (Some(l), _) => Lambda::Fixed(l),
                (None, "discrepancy") => Lambda::Discrepancy { sigma },
                (None, "gradient-prior") => Lambda::GradientPrior { sigma },
                (None, other) => bail!("--lambda-rule {other}: use gradient-prior or discrepancy"),
            };
            let mut ls = if a.method == "tv" {
                LeastSquares::total_variation(lambda)
            } else {
                LeastSquares::tikhonov(lambda)
            };
            if let Some(n) = a.iterations {
                ls.max_iterations = n;
            }
            let mut op = MultiFrameOperator::new(dim, r, a.fill_factor, shifts, &optics)?;
            ls.solve(&mut op, frames)?
        }
        "shift-add" | "median" => {
            let t0 = std::time::Instant::now();
            let comb = if a.method == "median" {
                Combine::Median
            } else {
                Combine::Mean
            };
            let img = shift_and_add(frames, shifts, r, comb)?;
            (img, direct_report(&a.method, t0, cond))
        }
        "interpolate" => interpolate_smooth(frames, shifts, r, 1.0, a.iterations.unwrap_or(200))?,
        "bicubic" => {
            let t0 = std::time::Instant::now();
            let img = bicubic_upsample(&frames[0], shifts[0], r)?;
            (img, direct_report("bicubic", t0, cond))
        }
        other => {
            bail!("--method {other}: use tikhonov, tv, shift-add, median, interpolate or bicubic")
        }
    };
    Ok((image, report, (sigma, estimate)))
}
