//! `aperture psf`: PSF, MTF and metrics of a design
//! ([`aperture_workflows::psf`]); this file writes the outputs.

use super::print_warnings;
use crate::cli::PsfArgs;
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::Result;
use aperture_io::lens::ImagingOrLens;
use aperture_workflows::lens_imaging::lens_psf;
use aperture_workflows::psf::{psf, with_precision, PsfSpec};

pub fn run(a: &PsfArgs, max_memory_gb: f64) -> Result<()> {
    let loaded = aperture_io::lens::load_imaging_or_lens(&a.design)?;
    let (name, r) = match with_precision(loaded, a.precision.as_deref())? {
        ImagingOrLens::Imaging(design) => (
            design.name.clone(),
            psf(&PsfSpec {
                design: *design,
                max_memory_gb,
            })?,
        ),
        ImagingOrLens::Lens(lens) => (
            lens.name.clone(),
            lens_psf(
                &lens,
                &aperture_workflows::lens_imaging::LensPupilSpec::of_flags(
                    a.field_deg,
                    a.opd_samples,
                ),
                max_memory_gb,
            )?,
        ),
    };
    let summary = serde_json::to_value(&r.summary)?;
    ensure_dir(&a.out)?;
    aperture_io::arrays::write_npy2(&a.out.join("psf.npy"), &r.psf.data)?;
    aperture_io::images::write_log_png(&a.out.join("psf.png"), &r.psf.data, 6.0)?;
    write_text(&a.out.join("mtf.csv"), &r.mtf_csv())?;
    write_json(&a.out.join("summary.json"), &summary)?;
    print_warnings(&r.psf.warnings);
    if a.json {
        crate::say!("{summary}");
    } else {
        crate::say!("design          {name}");
        crate::say!("strehl          {:.5}", r.psf.strehl);
        crate::say!(
            "psf sample      {:.4} µm  ({}×{} grid)",
            r.psf.sample_um(),
            r.psf.grid.cols,
            r.psf.grid.rows
        );
        crate::say!("energy in grid  {:.5}", r.psf.energy_in_grid);
        crate::say!("EE80 radius     {:.3} µm", r.summary.ee80_radius_um);
        crate::say!(
            "wrote psf.npy, psf.png, mtf.csv, summary.json to {}",
            a.out.display()
        );
    }
    Ok(())
}
