//! `aperture multiaperture simulate`: reads the design, the scene and the
//! depth map, builds the [`SimulateSpec`], calls
//! [`aperture_workflows::tombo::simulate`] (lenslet geometry, parallax,
//! fixed pattern: see [`aperture_workflows::tombo::depth`]) and writes the
//! frames, `shifts.csv`, the truth, the flat field and `summary.json`.
//! Everything is checked and computed before the first write.

use crate::cli::{FrameFormat, SimulateArgs};
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::{bail, Context, Result};
use aperture_workflows::tombo::{
    depth_map, simulate, Capture, CaptureSummary, DepthSpec, FixedPatternSpec, FlatFieldFiles,
    LensletGeometry, SimulateSpec, Warning,
};
use ndarray::{Array2, Array3};
use serde::Serialize;
use std::path::Path;

/// `summary.json` of `multiaperture simulate`: the capture's numbers with
/// the command's own fields.
#[derive(Serialize)]
struct Summary<'a> {
    design: &'a str,
    #[serde(flatten)]
    capture: &'a CaptureSummary,
    scene_crop: SceneCrop,
    frame_format: FrameFormat,
    samples_clamped_to_0_1: usize,
    warnings: &'a [Warning],
}

/// Where the scene was cropped.
#[derive(Serialize)]
struct SceneCrop {
    source: String,
    offset: [usize; 2],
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

/// Reads `--depth` (a 2D float `.npy` of object distances in metres) and
/// checks it against the one depth rule: `> 0`, `inf` = the sky. (Before,
/// `simulate` refused `inf`; the EDOF study and the capture now share the
/// rule of `aperture::imaging::depth::DepthMap`.)
fn read_depth(
    path: &Path,
    d: &aperture_io::multiaperture::MultiapertureDesign,
    design: &Path,
) -> Result<DepthSpec> {
    let geometry = LensletGeometry::of(d, &design.display().to_string())?;
    if !path.is_file() {
        bail!(
            "--depth {}: no such file; give the path of a .npy depth map (2D float, object distances in metres, one per scene pixel)",
            path.display()
        );
    }
    let z = aperture_io::arrays::read_npy2(path).with_context(|| {
        format!(
            "--depth {}: give a 2D float64/float32 .npy array of object distances in metres, one per scene pixel (numpy: np.save(\"depth.npy\", z.astype(np.float64)))",
            path.display()
        )
    })?;
    let file = path.display().to_string();
    Ok(DepthSpec {
        map: depth_map(&format!("--depth {file}"), z)?,
        file,
        geometry,
    })
}

/// Writes the frames, shifts.csv, the truth and (with `--write-flat-field`)
/// the flat field; returns the samples outside [0, 1] in the frames.
fn write_capture(a: &SimulateArgs, cap: &Capture) -> Result<usize> {
    let ext = match a.format {
        FrameFormat::Tiff32 => "tiff",
        FrameFormat::Png16 => "png",
    };
    ensure_dir(&a.out)?;
    let mut shifts_csv = String::from("frame,file,dx_px,dy_px\n");
    let mut clamped = 0usize;
    for (k, (f, sh)) in cap.frames.iter().zip(&cap.shifts).enumerate() {
        let name = format!("frame_{k:02}.{ext}");
        clamped += f.iter().filter(|v| !(0.0..=1.0).contains(*v)).count();
        write_frame(&a.out.join(&name), f, a.format)?;
        shifts_csv.push_str(&format!("{k},{name},{:.9},{:.9}\n", sh.dx_px, sh.dy_px));
    }
    write_text(&a.out.join("shifts.csv"), &shifts_csv)?;
    aperture_io::images::write_png(
        &a.out.join("truth.png"),
        &cap.truth,
        aperture_io::images::IntDepth::Sixteen,
        0.0,
        1.0,
    )?;
    aperture_io::images::write_tiff_f32(&a.out.join("truth.tiff"), &cap.truth)?;
    if let (Some(p), true) = (&cap.fixed_pattern, a.write_flat_field) {
        aperture_io::arrays::write_npy3(&a.out.join("gain.npy"), &stack(&p.gain))?;
        aperture_io::arrays::write_npy3(&a.out.join("offset.npy"), &stack(&p.offset))?;
    }
    Ok(if a.format == FrameFormat::Tiff32 {
        0
    } else {
        clamped
    })
}

/// The console lines of `multiaperture simulate`.
fn print_capture(a: &SimulateArgs, snr_db: f64, s: &CaptureSummary) {
    crate::say!(
        "{} frames of {}×{} (scale {}, cutoff {:.3} cycles/pixel, {} dB, σ = {:.3e}) written to {}",
        s.frames,
        s.lowres[0],
        s.lowres[1],
        s.scale,
        s.optical_cutoff_cyc_per_lowres_px.unwrap_or(0.0),
        snr_db,
        s.noise_sigma,
        a.out.display()
    );
    if let Some(z) = &s.depth {
        crate::say!(
            "depth {} … {} m in {} layer(s): parallax spread {:.3} px; shifts.csv for the reference distance {} m",
            crate::output::sig(z.near_m),
            crate::output::sig(z.far_m),
            z.layers,
            crate::output::sig(z.parallax_spread_px),
            crate::output::sig(z.reference_m)
        );
    }
    if let Some(p) = &s.fixed_pattern {
        crate::say!(
            "fixed pattern: gain std {}, offset std {}{}",
            p.gain_std,
            p.offset_std,
            if a.write_flat_field {
                " (flat field in gain.npy, offset.npy)"
            } else {
                ""
            }
        );
    }
}

/// `aperture multiaperture simulate`: with `--depth`, each lenslet sees the
/// scene with its parallax; with `--fixed-pattern`, a per-pixel gain and
/// offset is applied to the frames. Every input is checked and everything
/// computed before the first write.
pub fn simulate_cmd(a: &SimulateArgs) -> Result<()> {
    let fixed_pattern = a
        .fixed_pattern
        .as_deref()
        .map(parse_fixed_pattern)
        .transpose()?;
    let d = aperture_io::multiaperture::load(&a.design)?;
    let depth = match &a.depth {
        Some(p) => Some(read_depth(p, &d, &a.design)?),
        None => None,
    };
    let scene = read_scene(a)?;
    let mut cap = simulate(&SimulateSpec {
        design: &d,
        scene,
        depth,
        fixed_pattern,
        seed: a.seed,
    })?;
    if let (Some(f), true) = (cap.summary.fixed_pattern.as_mut(), a.write_flat_field) {
        f.flat_field = Some(FlatFieldFiles::NPY);
    }
    let clamped = write_capture(a, &cap)?;
    if clamped > 0 && cap.fixed_pattern.is_some() {
        cap.warnings.push(Warning::Clamped { samples: clamped });
    }
    let summary = serde_json::to_value(Summary {
        design: &d.name,
        capture: &cap.summary,
        scene_crop: SceneCrop {
            source: a.scene.display().to_string(),
            offset: [cap.crop_offset.0, cap.crop_offset.1],
        },
        frame_format: a.format,
        samples_clamped_to_0_1: clamped,
        warnings: &cap.warnings,
    })?;
    write_json(&a.out.join("summary.json"), &summary)?;
    for w in &cap.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_capture(a, d.snr_db, &cap.summary);
    }
    Ok(())
}

/// Parses `--fixed-pattern`.
///
/// # Errors
/// Anything but two finite numbers ≥ 0 separated by a comma.
fn parse_fixed_pattern(text: &str) -> Result<FixedPatternSpec> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [g, o] = parts[..] else {
        bail!(
            "--fixed-pattern {text}: give two numbers GAIN_STD,OFFSET_STD, e.g. --fixed-pattern 0.01,0.002 (gain std as a fraction, offset std in full-scale units)"
        );
    };
    let num = |name: &str, s: &str| -> Result<f64> {
        let v: f64 = s.parse().map_err(|_| {
            anyhow::anyhow!(
                "--fixed-pattern {text}: {name} = {s:?} is not a number; give GAIN_STD,OFFSET_STD, e.g. 0.01,0.002"
            )
        })?;
        if !(v.is_finite() && v >= 0.0) {
            bail!(
                "--fixed-pattern {text}: {name} = {v} must be a finite standard deviation ≥ 0, e.g. 0.01,0.002 (0 turns that part off)"
            );
        }
        Ok(v)
    };
    Ok(FixedPatternSpec {
        gain_std: num("GAIN_STD", g)?,
        offset_std: num("OFFSET_STD", o)?,
    })
}

/// The maps stacked as `(frames, rows, columns)` (numpy: `gain[k]` is frame k's map).
fn stack(maps: &[Array2<f64>]) -> Array3<f64> {
    let (k, (r, c)) = (maps.len(), maps.first().map_or((0, 0), |m| m.dim()));
    Array3::from_shape_fn((k, r, c), |(f, i, j)| maps[f][[i, j]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_pattern_flag_parses_two_non_negative_numbers() {
        let s = parse_fixed_pattern("0.01, 0.002").unwrap();
        assert_eq!((s.gain_std, s.offset_std), (0.01, 0.002));
        for bad in [
            "0.01",
            "0.01,0.002,1",
            "-0.01,0",
            "0,-1e-3",
            "nan,0",
            "0,inf",
            "a,b",
            "",
        ] {
            let e = parse_fixed_pattern(bad).unwrap_err().to_string();
            assert!(e.starts_with("--fixed-pattern"), "{bad}: {e}");
        }
    }

    #[test]
    fn stacking_keeps_frame_order() {
        let maps = vec![
            Array2::from_elem((2, 3), 1.0),
            Array2::from_elem((2, 3), 2.0),
        ];
        let s = stack(&maps);
        assert_eq!(s.dim(), (2, 2, 3));
        assert_eq!(s[[1, 1, 2]], 2.0);
        assert_eq!(s[[0, 0, 0]], 1.0);
    }
}
