//! `aperture validate`: every problem of a design file, or OK. A file with a
//! `[multiaperture]` section is checked as a lenslet-array design, any other
//! as an imaging design (with its optional `[edof]` section and the phase
//! sampling).

use crate::cli::ValidateArgs;
use anyhow::Result;

pub fn run(a: &ValidateArgs) -> Result<()> {
    let (text, _, _) = aperture_io::design::read_text(&a.design)?;
    if aperture_io::lens::is_lens_design(&text) {
        return lens(a);
    }
    if aperture_io::design::any::is_multiaperture(&text) {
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

/// A lens design: the prescription, its first-order data, any warnings.
fn lens(a: &ValidateArgs) -> Result<()> {
    let d = aperture_io::lens::load(&a.design)?;
    let l = &d.lens;
    let fo = aperture_lens::paraxial::first_order(l, l.primary_wavelength_nm)
        .map_err(|e| anyhow::anyhow!("{}: {e}", a.design.display()))?;
    let warnings = aperture_workflows::lens::prescription_warnings(l, &fo);
    for w in &warnings {
        eprintln!("warning: {}: {w}", a.design.display());
    }
    crate::say!(
        "{}: OK (lens: {} surfaces, EFL {:.5} mm, f/{:.4}, {} field(s), {} wavelength(s){})",
        a.design.display(),
        l.surfaces.len(),
        fo.efl_mm,
        fo.f_number,
        l.field_angles_deg.len(),
        l.wavelengths_nm.len(),
        if warnings.is_empty() {
            String::new()
        } else {
            format!(", {} warning(s)", warnings.len())
        }
    );
    Ok(())
}
