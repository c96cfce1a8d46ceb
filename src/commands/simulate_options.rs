//! `aperture multiaperture simulate`: reads the design, the scene and the
//! depth map, builds the [`SimulateSpec`], calls
//! [`aperture_workflows::tombo::simulate`] (lenslet geometry, parallax,
//! fixed pattern: see [`aperture_workflows::tombo::depth`]) and writes the
//! frames, `shifts.csv`, the truth, the flat field
//! ([`aperture_report::tombo_files`]) and `summary.json`.
//! Everything is checked and computed before the first write.

use crate::cli::SimulateArgs;
use crate::output::{ensure_dir, write_json};
use anyhow::Result;
use aperture_io::scene::{read_depth_npy, read_unit_scene};
use aperture_report::tombo_files::write_capture;
use aperture_workflows::tombo::{
    depth_map, simulate, CaptureRunSummary, CaptureSummary, DepthSpec, FixedPatternSpec,
    FlatFieldFiles, LensletGeometry, SceneCrop, SimulateSpec, Warning,
};
use std::path::Path;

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
    let z = read_depth_npy(path)?;
    let file = path.display().to_string();
    Ok(DepthSpec {
        map: depth_map(&format!("--depth {file}"), z)?,
        file,
        geometry,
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
        .map(FixedPatternSpec::parse)
        .transpose()?;
    let d = aperture_io::multiaperture::load(&a.design)?;
    let depth = match &a.depth {
        Some(p) => Some(read_depth(p, &d, &a.design)?),
        None => None,
    };
    let scene = read_unit_scene(&a.scene, a.color.mode(), "multiaperture simulate")?;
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
    ensure_dir(&a.out)?;
    let clamped = write_capture(&a.out, &cap, a.format, a.write_flat_field)?;
    if clamped > 0 && cap.fixed_pattern.is_some() {
        cap.warnings.push(Warning::Clamped { samples: clamped });
    }
    let summary = serde_json::to_value(CaptureRunSummary {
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
