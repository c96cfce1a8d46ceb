//! `aperture edof`: the digital-EDOF study of a design file. The study is
//! [`aperture_workflows::edof`]; this file reads the design, the scene and
//! the depth map, runs it and writes `summary.json`, the CSV tables and the
//! images.

use crate::cli::EdofArgs;
use crate::output::{ensure_dir, sig, write_json, write_text};
use anyhow::Result;
use aperture::imaging::depth::DepthMap;
use aperture_io::edof::EdofSettings;
use aperture_io::images::{write_png16, ColorMode};
use aperture_io::lens::ImagingOrLens;
use aperture_workflows::edof::{
    crop_depth, crop_scene, study_sample_m, study_settings, EdofSpec, EdofStudy, EdofSummary,
    Target,
};
use aperture_workflows::psf::with_precision;
use aperture_workflows::Progress;
use ndarray::Array2;
use std::path::Path;

/// A progress bar as the workflows' [`Progress`].
pub(crate) struct Bar<'a>(pub &'a indicatif::ProgressBar);

impl Progress for Bar<'_> {
    fn stage(&self, message: &str, total: u64) {
        self.0.set_message(message.to_string());
        self.0.set_length(total);
        self.0.set_position(0);
    }
    fn advance(&self, steps: u64) {
        self.0.inc(steps);
    }
}

/// The scene and the shape of the image it was cropped from: an image
/// (centre-cropped to `scene_size`) or a generated target.
fn scene_and_source_dim(
    settings: &EdofSettings,
    sample_m: f64,
    color: ColorMode,
) -> Result<(Array2<f64>, (usize, usize))> {
    if let Some(path) = &settings.scene {
        let img = aperture_io::images::read_channel(path, color, "edof")?;
        let crop = crop_scene(&img, settings.scene_size, &path.display().to_string())?;
        return Ok((crop, img.dim()));
    }
    let target: Target = settings.target.parse()?;
    let t = target.render(settings.scene_size.unwrap_or(256), sample_m)?;
    let dim = t.dim();
    Ok((t, dim))
}

/// The scene: an image (centre-cropped to `scene_size`) or a generated target.
pub fn load_scene(settings: &EdofSettings, sample_m: f64, color: ColorMode) -> Result<Array2<f64>> {
    Ok(scene_and_source_dim(settings, sample_m, color)?.0)
}

/// The depth map of `--depth`, checked against the scene image's shape
/// and cropped as the scene was.
fn load_depth(path: &Path, full: (usize, usize), scene: &Array2<f64>) -> Result<DepthMap> {
    let z = aperture_io::arrays::read_npy2(path)?;
    Ok(crop_depth(
        &z,
        &path.display().to_string(),
        full,
        scene.dim(),
    )?)
}

/// Writes the study's files into `out`: the tables, `images/` (the scene
/// and the image pairs of [`EdofStudy::image_pairs`]) and `summary.json`.
pub fn write_outputs(out: &Path, r: &EdofStudy, summary: &serde_json::Value) -> Result<()> {
    ensure_dir(out)?;
    for (name, text) in r.csv_files() {
        write_text(&out.join(name), &text)?;
    }
    let img = out.join("images");
    ensure_dir(&img)?;
    write_png16(&img.join("scene.png"), &r.frame.scene, 0.0, 1.0)?;
    for (base, measured, restored) in r.image_pairs() {
        write_png16(
            &img.join(format!("{base}_measured.png")),
            measured,
            0.0,
            1.0,
        )?;
        write_png16(
            &img.join(format!("{base}_restored.png")),
            restored,
            0.0,
            1.0,
        )?;
    }
    write_json(&out.join("summary.json"), summary)?;
    Ok(())
}

/// The console report of a study.
fn print_summary(r: &EdofStudy, s: &EdofSummary) -> Result<()> {
    let f = &r.frame;
    let lens = f.camera.lens;
    crate::say!(
        "EDOF study of {}: range {:.4}–{:.4} m (W20 {:+.2} … {:+.2} waves), focus {} m, {} distances",
        s.design,
        f.near_m,
        f.far_m,
        lens.w20_waves(f.near_m),
        lens.w20_waves(f.far_m),
        lens.focus_m,
        f.distances_m.len()
    );
    for d in &s.designs {
        crate::say!(
            "  {:<12} f/{:<6} worst PSNR {:>6.2} dB  SSIM {:.3}  {}",
            d.name,
            sig(d.f_number),
            sig(d.worst_psnr_db),
            sig(d.worst_ssim),
            serde_json::to_value(&d.parameters)?
        );
    }
    crate::say!("gains (dB): {}", serde_json::to_value(&s.gain_db)?);
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

pub(crate) fn progress_bar(quiet: bool) -> indicatif::ProgressBar {
    let pb = if quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(1)
    };
    pb.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb
}

/// `aperture edof`.
pub fn run(a: &EdofArgs, quiet: bool) -> Result<()> {
    // a lens prescription is the study's clear lens (aperture_workflows::edof::StudyOptics)
    let loaded = aperture_io::lens::load_imaging_or_lens(&a.design)?;
    let (design, lens) = match with_precision(loaded, a.precision.as_deref())? {
        ImagingOrLens::Imaging(d) => (*d, None),
        ImagingOrLens::Lens(l) => (aperture_workflows::edof::lens_camera_design(&l)?, Some(*l)),
    };
    let settings = study_settings(design.edof.as_ref(), a.scene.as_deref(), a.target);
    let sample_m = study_sample_m(&design.system)?;
    let color = ColorMode::from_name(&a.color)?;
    let (scene, full) = scene_and_source_dim(&settings, sample_m, color)?;
    let depth = match &a.depth {
        Some(p) => Some(load_depth(p, full, &scene)?),
        None => None,
    };
    let pb = progress_bar(quiet);
    let spec = match lens {
        Some(l) => EdofSpec::for_lens(l, settings, scene, depth)?,
        None => EdofSpec::new(design, settings, scene, depth)?,
    };
    let r = aperture_workflows::edof::run(&spec, &Bar(&pb))?;
    pb.finish_and_clear();
    let summary = r.summary();
    let json = serde_json::to_value(&summary)?;
    write_outputs(&a.out, &r, &json)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print_summary(&r, &summary)?;
        crate::say!("wrote {}", a.out.join("summary.json").display());
    }
    Ok(())
}
