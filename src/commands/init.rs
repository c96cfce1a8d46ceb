//! `aperture init`: a commented example design file to start from.

use crate::cli::InitArgs;
use anyhow::{bail, Result};

/// The template: every section, with units, defaults and ranges in comments.
const TEMPLATE: &str = r#"# aperture design file. Units are in the key names; see the README's
# "Design files" section for every key, its default and its range.
name = "NAME"

[optics]
wavelength_nm = 550          # or: wavelengths_nm = [486, 550, 656] with weights = [1, 2, 1]
focal_length_mm = 50         # > 0
f_number = 2.0               # N = F/D, D the pupil width along x; > 0

[pupil]
shape = "circle"             # circle | annulus (obscuration = 0.3) | square | rectangle (aspect = 0.5) | mask (file = "mask.png")

# Phase terms, zero or more, summed; waves at the reference wavelength, at the pupil edge.
# [[pupil.phase]]
# kind = "defocus"           # W = W20·ρ²
# w20_waves = 0.5
#
# [[pupil.phase]]
# kind = "cubic"             # W = α(x³ + y³) + β(x²y + xy²), x, y ∈ [−1, 1]
# alpha_waves = 14.32
#
# [[pupil.phase]]
# kind = "zernike"           # RMS-normalised, Noll index 1..1000
# noll = 11
# rms_waves = 0.05

[sampling]
pupil_samples = 256          # samples across the pupil (8..16384); raise it if the phase is undersampled
padding = 2                  # Q (1..64): PSF sample = λN/Q; Q >= 2 Nyquist-samples the PSF

[detector]                   # optional: remove the section for optics only
pixel_pitch_um = 2.0
fill_factor = 1.0            # area fraction in (0, 1]

[analysis]                   # optional
mtf_frequencies_cyc_per_mm = [50, 100, 200]
"#;

pub fn run(a: &InitArgs) -> Result<()> {
    if a.name.is_empty()
        || !a
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        bail!(
            "invalid name {:?}: use letters, digits, '_' and '-' (the file is NAME.toml)",
            a.name
        );
    }
    let path = std::path::PathBuf::from(format!("{}.toml", a.name));
    if path.exists() && !a.force {
        bail!("{} exists; pass --force to overwrite it", path.display());
    }
    let text = TEMPLATE.replace("NAME", &a.name);
    // the template must always be a valid design
    aperture_io::design::parse(&text, std::path::Path::new("."), &a.name).map_err(|problems| {
        let list: Vec<String> = problems.iter().map(|p| format!("  {p}")).collect();
        anyhow::anyhow!("internal: the template is invalid:\n{}", list.join("\n"))
    })?;
    crate::output::write_text(&path, &text)?;
    crate::say!(
        "wrote {} (check it with: aperture validate {})",
        path.display(),
        path.display()
    );
    Ok(())
}
