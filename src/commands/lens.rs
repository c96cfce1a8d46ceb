//! `aperture lens` and `aperture lens-scale`: a traced lens
//! ([`aperture_workflows::lens`]) and the lens-scale law
//! ([`aperture_workflows::lens_scale`]); this file writes the outputs.

use super::print_warnings;
use crate::cli::{LensArgs, LensScaleArgs};
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::Result;
use aperture_workflows::lens::LensSpec;
use aperture_workflows::lens_scale::LensScaleSpec;

pub fn run(a: &LensArgs) -> Result<()> {
    let design = aperture_io::lens::load(&a.design)?;
    let lens = design.lens.clone();
    let r = aperture_workflows::lens::run(&LensSpec {
        design,
        rays: a.rays,
        sampling: a.sampling,
        opd_samples: a.opd_samples,
        padding: 2.0,
    })?;
    let figures = aperture_report::lens_plots::lens_figures(&r, &lens)?;
    let summary = serde_json::to_value(&r.summary)?;
    ensure_dir(&a.out)?;
    aperture_io::arrays::write_npy2(&a.out.join("opd.npy"), &r.opd_waves)?;
    let psf_files = match &r.psf {
        Some(psf) => {
            aperture_io::arrays::write_npy2(&a.out.join("psf.npy"), &psf.data)?;
            write_text(&a.out.join("mtf.csv"), &r.mtf_csv())?;
            " psf.npy, mtf.csv,"
        }
        None => {
            // no PSF this run: an earlier run's files must not pass for this one's
            aperture_io::atomic::remove_stale(&a.out, &["psf.npy", "mtf.csv"])?;
            ""
        }
    };
    for (name, svg) in &figures {
        write_text(&a.out.join(name), svg)?;
    }
    write_json(&a.out.join("summary.json"), &summary)?;
    print_warnings(&r.summary.warnings);
    if a.json {
        crate::say!("{summary}");
        return Ok(());
    }
    let s = &r.summary;
    crate::say!("design      {}", s.name);
    crate::say!(
        "EFL         {:.5} mm   BFL {:.5} mm   f/{:.4}",
        s.efl_mm,
        s.bfl_mm,
        s.f_number
    );
    let t = &s.seidel.total;
    crate::say!(
        "Seidel (mm) S1 {:.5}  S2 {:.5}  S3 {:.5}  S4 {:.5}  S5 {:.5}",
        t.S1,
        t.S2,
        t.S3,
        t.S4,
        t.S5
    );
    crate::say!("Airy radius {:.3} µm", s.airy_radius_um);
    for p in &s.spots {
        crate::say!(
            "spot  {:>6.2}°  {:>7.2} nm   RMS {:>8.3} µm   GEO {:>8.3} µm   RMS/chief {:>8.3} µm   ({} rays)",
            p.field_deg, p.wavelength_nm, p.rms_um, p.geo_um, p.rms_chief_um, p.rays
        );
    }
    crate::say!(
        "OPD         {:.4} waves RMS at {}°, Strehl {:.4} (PSF {})",
        s.opd.rms_waves,
        s.opd.field_deg,
        s.opd.strehl,
        s.opd
            .psf_strehl
            .map_or("— not resolved, see the warning".to_string(), |v| format!(
                "{v:.4}"
            ))
    );
    crate::say!(
        "wrote summary.json, opd.npy,{psf_files} spots.svg, ray_fans.svg, layout.svg to {}",
        a.out.display()
    );
    Ok(())
}

pub fn scale(a: &LensScaleArgs) -> Result<()> {
    let design = aperture_io::lens::load(&a.design)?;
    let r = aperture_workflows::lens_scale::run(&LensScaleSpec {
        design,
        scales: a.scales.clone(),
        f_numbers: a.f_numbers.clone(),
        field_deg: a.field_deg,
        rays: a.rays,
        opd_samples: 64,
    })?;
    let summary = serde_json::to_value(&r)?;
    if let Some(out) = &a.out {
        let svg = aperture_report::lens_plots::lens_scale_svg(&r)?;
        ensure_dir(out)?;
        write_text(&out.join("lens_scale.svg"), &svg)?;
        write_text(&out.join("lens_scale.csv"), &r.csv())?;
        write_json(&out.join("summary.json"), &summary)?;
    }
    print_warnings(&r.unresolved());
    if a.json {
        crate::say!("{summary}");
        return Ok(());
    }
    crate::say!("  scale  f-number   RMS best (µm)   Airy (µm)   Strehl");
    for row in &r.rows {
        crate::say!(
            "{:>7.3}  {:>8.3}  {:>14.4}  {:>10.4}  {:>7}",
            row.scale,
            row.f_number,
            row.rms_best_um,
            row.airy_radius_um,
            row.strehl.map_or("—".to_string(), |v| format!("{v:.4}"))
        );
    }
    for c in &r.crossover {
        match c.f_number_star {
            Some(n) => crate::say!("scale {:>7.3}: N* = {n:.4}", c.scale),
            None => crate::say!(
                "scale {:>7.3}: N* not bracketed by the f-numbers given",
                c.scale
            ),
        }
    }
    match r.exponent {
        Some(p) => crate::say!("N* ∝ s^{p:.4}  (Lohmann: 1/3; third-order spherical: 1/4)"),
        None => crate::say!("exponent: fewer than two crossovers"),
    }
    Ok(())
}
