//! `aperture through-focus`: PSF stack, Strehl and MTF against defocus
//! ([`aperture_workflows::through_focus`]); this file parses the plane range
//! and writes the outputs.

use super::print_warnings;
use crate::cli::ThroughFocusArgs;
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::{bail, Context, Result};
use aperture_io::lens::ImagingOrLens;
use aperture_workflows::through_focus::{through_focus, Planes, Range, ThroughFocusSpec};

/// Parses `START:STOP:COUNT`.
pub fn parse_range(flag: &str, s: &str) -> Result<Range> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad = || format!("invalid {flag} = {s}: expected START:STOP:COUNT, e.g. {flag} -2:2:41");
    if parts.len() != 3 {
        bail!(bad());
    }
    let start: f64 = parts[0].trim().parse().with_context(bad)?;
    let stop: f64 = parts[1].trim().parse().with_context(bad)?;
    let count: usize = parts[2].trim().parse().with_context(bad)?;
    if !start.is_finite() || !stop.is_finite() {
        bail!("invalid {flag} = {s}: START and STOP must be finite");
    }
    if count == 0 || count > 10_000 {
        bail!("invalid {flag} = {s}: COUNT must be between 1 and 10000");
    }
    Ok(Range { start, stop, count })
}

/// Sets the FFT precision of `system` from `--precision` (when given).
pub fn apply_precision(system: &mut aperture::system::System, flag: Option<&str>) -> Result<()> {
    if let Some(s) = flag {
        system.sampling.precision = aperture::fft::Precision::parse(s).with_context(|| {
            format!("invalid --precision {s}: use --precision f64 (default) or --precision f32")
        })?;
    }
    Ok(())
}

/// The error of `--precision` with a lens design (its traced path runs in f64).
pub fn lens_precision_unsupported<T>() -> Result<T> {
    bail!(
        "--precision is for imaging designs ([optics] + [pupil]); a lens design ([lens]) runs in f64: drop --precision"
    )
}

pub fn run(a: &ThroughFocusArgs, max_memory_gb: f64) -> Result<()> {
    let pupil = super::lens::lens_pupil(a.field_deg, a.opd_samples);
    let (design, lens) = match aperture_io::lens::load_imaging_or_lens(&a.design)? {
        ImagingOrLens::Imaging(mut design) => {
            apply_precision(&mut design.system, a.precision.as_deref())?;
            (*design, None)
        }
        ImagingOrLens::Lens(_) if a.precision.is_some() => lens_precision_unsupported()?,
        ImagingOrLens::Lens(lens) => (
            aperture_workflows::lens_imaging::imaging_design(&lens, &pupil)?,
            Some(lens),
        ),
    };
    let planes = match (&a.w20, &a.dz_um) {
        (Some(s), None) => Planes::W20Waves(parse_range("--w20", s)?),
        (None, Some(s)) => Planes::ImageShiftUm(parse_range("--dz-um", s)?),
        _ => bail!(
            "give the planes with --w20 START:STOP:COUNT (waves) or --dz-um START:STOP:COUNT (µm)"
        ),
    };
    let w20_waves = planes.w20_waves(&design);
    let r = match lens {
        Some(l) => aperture_workflows::lens_imaging::lens_focus_stack(
            &l,
            &pupil,
            &w20_waves,
            a.monochromatic,
            max_memory_gb,
        )?,
        None => through_focus(&ThroughFocusSpec {
            design,
            w20_waves,
            max_memory_gb,
        })?,
    };
    let csv_text = r.csv();
    let summary = serde_json::to_value(&r.summary)?;
    let m = r.tf.grid.cols;
    let stack = ndarray::Array3::from_shape_vec((r.tf.w20_waves.len(), m, m), r.tf.stack)
        .context("internal: stack shape")?;
    ensure_dir(&a.out)?;
    aperture_io::arrays::write_npy3(&a.out.join("stack.npy"), &stack)?;
    write_text(&a.out.join("through_focus.csv"), &csv_text)?;
    write_json(&a.out.join("summary.json"), &summary)?;
    print_warnings(&r.tf.warnings);
    if a.json {
        crate::say!("{summary}");
    } else {
        crate::say!("{csv_text}");
        crate::say!(
            "wrote stack.npy, through_focus.csv, summary.json to {}",
            a.out.display()
        );
    }
    Ok(())
}
