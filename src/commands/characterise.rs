//! `aperture multiaperture characterise`: reads the design, runs
//! [`aperture_workflows::characterise`] on the embedded camera image and
//! writes H, its singular values, the object and its TSVD reconstruction.

use crate::cli::CharacteriseArgs;
use crate::output::{ensure_dir, write_json, write_text};
use anyhow::Result;
use aperture_workflows::characterise::{run as characterise, CharacteriseSpec};

/// `aperture multiaperture characterise`.
pub fn run(a: &CharacteriseArgs) -> Result<()> {
    let spec = CharacteriseSpec {
        design: aperture_io::multiaperture::load(&a.design)?,
        object_side: a.object,
        drop: a.drop,
        seed: a.seed,
        scene: aperture_io::images::embedded_camera()?,
    };
    let res = characterise(&spec)?;
    ensure_dir(&a.out)?;
    write_text(
        &a.out.join("singular_values.csv"),
        &res.singular_values_csv(),
    )?;
    aperture_io::images::write_npy_f64(&a.out.join("H.npy"), &res.h)?;
    for (name, img) in [("object.png", &res.object), ("tsvd.png", &res.tsvd_image)] {
        aperture_io::images::write_png(
            &a.out.join(name),
            img,
            aperture_io::images::IntDepth::Sixteen,
            0.0,
            1.0,
        )?;
    }
    let summary = serde_json::to_value(&res)?;
    write_json(&a.out.join("summary.json"), &summary)?;
    if a.json {
        crate::say!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    crate::say!("{}", res.report);
    for s in &res.solutions {
        crate::say!(
            "  {:<40} {:>5} terms  relative error {:.4}  PSNR {:.2} dB",
            s.solution,
            s.terms,
            s.relative_error,
            s.psnr_db
        );
    }
    crate::say!("wrote {}", a.out.join("summary.json").display());
    Ok(())
}
