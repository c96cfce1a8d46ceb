//! `aperture through-focus`: PSF stack, Strehl and MTF against defocus
//! ([`aperture_workflows::through_focus`]); this file picks the plane flag
//! and writes the outputs.

use super::print_warnings;
use crate::cli::ThroughFocusArgs;
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::{bail, Context, Result};
use aperture_io::lens::ImagingOrLens;
use aperture_workflows::psf::with_precision;
use aperture_workflows::through_focus::{through_focus, Planes, Range, ThroughFocusSpec};

pub fn run(a: &ThroughFocusArgs, max_memory_gb: f64) -> Result<()> {
    let pupil =
        aperture_workflows::lens_imaging::LensPupilSpec::of_flags(a.field_deg, a.opd_samples);
    let loaded = aperture_io::lens::load_imaging_or_lens(&a.design)?;
    let (design, lens) = match with_precision(loaded, a.precision.as_deref())? {
        ImagingOrLens::Imaging(design) => (*design, None),
        ImagingOrLens::Lens(lens) => (
            aperture_workflows::lens_imaging::imaging_design(&lens, &pupil)?,
            Some(lens),
        ),
    };
    let planes = match (&a.w20, &a.dz_um) {
        (Some(s), None) => Planes::W20Waves(Range::parse("--w20", s)?),
        (None, Some(s)) => Planes::ImageShiftUm(Range::parse("--dz-um", s)?),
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
