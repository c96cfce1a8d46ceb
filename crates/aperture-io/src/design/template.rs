//! The starting design file of `aperture init`: every section of the
//! imaging schema with its units, defaults and ranges in comments, named as
//! the user asks. The template is checked by a test to parse as a valid
//! design, so a new user's first file always validates.

use crate::error::{Diagnostic, IoError};
use std::path::Path;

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

/// The design file text of the template named `name` (its `name = …` and
/// the file stem `NAME.toml`): letters, digits, `_` and `-` only.
///
/// # Errors
/// [`IoError::Input`] (field `NAME`) for an empty name or another
/// character; [`IoError::Design`] if the template failed to parse (a broken
/// template, which the tests rule out).
pub fn template(name: &str) -> Result<String, IoError> {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(IoError::input(
            "NAME",
            name,
            format!(
                "invalid name {name:?}: use letters, digits, '_' and '-' (the file is NAME.toml)"
            ),
        ));
    }
    let text = TEMPLATE.replace("NAME", name);
    super::parse(&text, Path::new("."), name).map_err(|problems: Vec<Diagnostic>| {
        IoError::Design {
            path: "internal: the template".into(),
            problems,
        }
    })?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_is_a_valid_design_of_the_name_given() {
        let text = template("my_lens-2").unwrap();
        assert!(text.contains("name = \"my_lens-2\""));
        let d = crate::design::parse(&text, Path::new("."), "x").unwrap();
        assert_eq!(d.name, "my_lens-2");
    }

    #[test]
    fn names_outside_the_file_name_alphabet_are_refused() {
        for bad in ["", "a b", "../x", "é"] {
            let e = template(bad).unwrap_err();
            assert!(
                matches!(&e, IoError::Input { field, value, .. } if field == "NAME" && value == bad)
            );
            assert_eq!(
                e.to_string(),
                format!("invalid name {bad:?}: use letters, digits, '_' and '-' (the file is NAME.toml)")
            );
        }
    }
}
