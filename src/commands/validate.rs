//! `aperture validate`: every problem of a design file, or OK. A file with a
//! `[multiaperture]` section is checked as a lenslet-array design, any other
//! as an imaging design (with its optional `[edof]` section and the phase
//! sampling).

use crate::cli::ValidateArgs;
use anyhow::Result;

pub fn run(a: &ValidateArgs) -> Result<()> {
    let text = std::fs::read_to_string(&a.design).map_err(|e| aperture_io::IoError::Read {
        path: a.design.display().to_string(),
        reason: e.to_string(),
    })?;
    if text.lines().any(|l| l.trim() == "[multiaperture]") {
        let d = aperture_io::multiaperture::load(&a.design)?;
        let s = &d.system;
        crate::say!(
            "{}: OK (multiaperture: {} × {} lenslets at M = {}, Δ = {} λ·f/#{})",
            a.design.display(),
            s.apertures_per_axis(),
            s.apertures_per_axis(),
            s.magnification(),
            s.pixel_pitch_lambda_fnum(),
            if d.camera.is_some() {
                ", with [camera]"
            } else {
                ""
            }
        );
        return Ok(());
    }
    let d = aperture_io::design::load(&a.design)?;
    aperture::psf::check_system_sampling(&d.system, 0.0)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.design.display()))?;
    let mut study_pixels = String::new();
    if let Some(e) = &d.edof {
        // the pixels `aperture edof` would use (a [detector] pitch it cannot take is refused here too)
        let (q, pixel) = aperture_workflows::edof::study_pixels(&d.system)
            .map_err(|e| anyhow::anyhow!("{}: {e}", a.design.display()))?;
        study_pixels = match pixel {
            aperture::edof::study::DetectorPixel::Point => {
                format!("; edof pixels: point samples, {q} per λN")
            }
            aperture::edof::study::DetectorPixel::Box { fill_factor } => {
                format!("; edof pixels: box, fill factor {fill_factor}, {q:.4} per λN")
            }
        };
        if let Some(scene) = &e.scene {
            if !scene.is_file() {
                anyhow::bail!(
                    "{}: edof.scene = {}: no such file (paths are relative to the design file)",
                    a.design.display(),
                    scene.display()
                );
            }
        }
    }
    crate::say!(
        "{}: OK ({}, {} phase term(s), {} samples, Q = {}{}{})",
        a.design.display(),
        d.system.pupil.aperture.name(),
        d.system.pupil.phase.len(),
        d.system.sampling.pupil_samples,
        d.system.sampling.padding,
        if d.edof.is_some() {
            ", with [edof]"
        } else {
            ""
        },
        study_pixels
    );
    Ok(())
}
