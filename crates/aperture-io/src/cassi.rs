//! The CASSI design file: `[cassi]`, `[cassi.mask]` and `[cassi.noise]`
//! (documented in docs/design-file.md). Same rules as
//! [`crate::multiaperture`]: unknown keys (with the closest known key),
//! wrong types, missing keys and out-of-range values are errors naming the
//! key and the line, all reported at once.

use crate::error::{Diagnostic, IoError};
use crate::schema::{table_mut, Reader};
use aperture::noise::NoiseModel;
use aperture_cassi::operator::Architecture;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Largest band count accepted.
pub const MAX_BANDS: usize = 1024;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CassiFile {
    /// Optional name.
    pub name: Option<String>,
    /// `[cassi]`.
    pub cassi: Option<Spanned<CassiSection>>,
}

/// `bands_nm`: `{start, stop, count}` (ends included) or a list.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum BandsSpec {
    /// `{ start = 450, stop = 650, count = 28 }`.
    Range {
        /// First centre, nm.
        start: f64,
        /// Last centre, nm.
        stop: f64,
        /// Number of bands (a whole number; read as a float so that a
        /// fraction is refused by name, not as an unmatched table).
        count: f64,
    },
    /// An explicit list of centres, nm.
    List(Vec<f64>),
    /// Anything else (a table with a key missing, a string): refused with
    /// the two accepted forms.
    Other(toml::Value),
}

/// `[cassi]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CassiSection {
    /// `"single-disperser"` (default) or `"dual-disperser"`.
    pub architecture: Option<Spanned<String>>,
    /// Band centres (required).
    pub bands_nm: Option<Spanned<BandsSpec>>,
    /// Dispersion in whole pixels per band (default 2).
    pub dispersion_px_per_band: Option<Spanned<i64>>,
    /// Number of shots, one mask each (default 1).
    pub shots: Option<Spanned<i64>>,
    /// Rows of the synthetic cubes (`--chart`, `--scene`; default 256).
    pub rows: Option<Spanned<i64>>,
    /// Columns of the synthetic cubes (default 256).
    pub columns: Option<Spanned<i64>>,
    /// Detector width in pixels, when the sensor is narrower than the
    /// sheared image needs (checked against `columns + d·(L − 1)`).
    pub detector_columns: Option<Spanned<i64>>,
    /// `[cassi.mask]`.
    pub mask: Option<Spanned<MaskSection>>,
    /// `[cassi.noise]`.
    pub noise: Option<Spanned<NoiseSection>>,
    /// `[cassi.optics]`: the objective's per-band PSF blur.
    pub optics: Option<Spanned<OpticsSection>>,
}

/// `[cassi.optics]`: the objective in front of the mask (see
/// [`aperture_cassi::blur`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpticsSection {
    /// Working f-number (required).
    pub f_number: Option<Spanned<f64>>,
    /// Detector (and mask) pixel pitch in µm (required).
    pub pixel_pitch_um: Option<Spanned<f64>>,
    /// Defocus W20 in waves at `reference_nm` (default 0).
    pub defocus_waves: Option<Spanned<f64>>,
    /// Spherical aberration, RMS waves of Zernike Z11 at `reference_nm` (default 0).
    pub spherical_rms_waves: Option<Spanned<f64>>,
    /// Wavelength of the aberration coefficients, nm (default 550).
    pub reference_nm: Option<Spanned<f64>>,
    /// Kernel width in pixels, odd (default: from the blur size).
    pub kernel_px: Option<Spanned<i64>>,
}

/// `[cassi.mask]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaskSection {
    /// `"random"` (default) or `"file"`.
    pub kind: Option<Spanned<String>>,
    /// Open fraction of a random mask (default 0.5).
    pub fill: Option<Spanned<f64>>,
    /// Seed of a random mask (default 1; shot `s` uses `seed + s`).
    pub seed: Option<Spanned<i64>>,
    /// A user mask (`.npy` or PNG), relative to the design file.
    pub file: Option<Spanned<String>>,
}

/// `[cassi.noise]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSection {
    /// Signal-to-noise ratio in dB against the measurement's standard deviation.
    pub snr_db: Option<Spanned<f64>>,
    /// Full well in electrons (the detector photon model instead of `snr_db`).
    pub full_well_e: Option<Spanned<f64>>,
    /// Read noise in electrons rms (photon model; default 0).
    pub read_noise_e: Option<Spanned<f64>>,
    /// ADC bits (photon model; default 12).
    pub bits: Option<Spanned<i64>>,
    /// Peak of the measurement as a fraction of the full well (photon model; default 0.8).
    pub full_scale: Option<Spanned<f64>>,
    /// Seed of the noise draws (default 7).
    pub seed: Option<Spanned<i64>>,
}

/// The mask of a design.
#[derive(Debug, Clone, PartialEq)]
pub enum MaskSpec {
    /// Bernoulli mask: open fraction and seed.
    Random {
        /// Open fraction in (0, 1].
        fill: f64,
        /// Seed of shot 0.
        seed: u64,
    },
    /// A user mask file (resolved against the design file's folder).
    File(PathBuf),
}

/// The noise of a design.
#[derive(Debug, Clone, PartialEq)]
pub enum NoiseSpec {
    /// Noise-free.
    None,
    /// Gaussian at an SNR in dB.
    Snr {
        /// SNR in dB.
        snr_db: f64,
        /// Seed.
        seed: u64,
    },
    /// The detector chain.
    Detector {
        /// Full well, read noise, bits and seed.
        model: NoiseModel,
        /// Peak signal as a fraction of the full well.
        full_scale: f64,
    },
}

/// A validated CASSI design.
#[derive(Debug, Clone, PartialEq)]
pub struct CassiDesign {
    /// Name.
    pub name: String,
    /// Disperser layout.
    pub architecture: Architecture,
    /// Band centres, nm.
    pub bands_nm: Vec<f64>,
    /// Dispersion, pixels per band.
    pub dispersion_px: usize,
    /// Shots.
    pub shots: usize,
    /// Synthetic cube rows.
    pub rows: usize,
    /// Synthetic cube columns.
    pub cols: usize,
    /// Detector width limit, when given.
    pub detector_columns: Option<usize>,
    /// The mask.
    pub mask: MaskSpec,
    /// The noise.
    pub noise: NoiseSpec,
    /// The objective's blur, when `[cassi.optics]` is given.
    pub optics: Option<aperture_cassi::blur::OpticsSpec>,
}

impl CassiDesign {
    /// Checks that a cube of `rows × cols × bands` fits this design.
    ///
    /// # Errors
    /// [`IoError::Read`] naming `bands_nm` (band count) or
    /// `cassi.detector_columns` (the sheared image does not fit).
    pub fn check_cube(
        &self,
        source: &str,
        rows: usize,
        cols: usize,
        bands: usize,
    ) -> Result<(), IoError> {
        let bad = |reason: String| IoError::Read {
            path: source.to_string(),
            reason,
        };
        if bands != self.bands_nm.len() {
            return Err(bad(format!(
                "bands_nm: the cube has {bands} bands but the design's cassi.bands_nm has {}: make them agree",
                self.bands_nm.len()
            )));
        }
        let _ = rows;
        let need = match self.architecture {
            Architecture::SingleDisperser => cols + self.dispersion_px * (bands - 1),
            Architecture::DualDisperser => cols,
        };
        if let Some(limit) = self.detector_columns {
            if need > limit {
                return Err(bad(format!(
                    "cassi.detector_columns: {bands} bands at {} px per band need {need} detector columns, more than the {limit} the detector holds: use fewer bands or less dispersion",
                    self.dispersion_px
                )));
            }
        }
        Ok(())
    }
}

/// True when `text` holds a `[cassi]` table (a CASSI design, as
/// [`crate::lens::is_lens_design`] tells a lens design).
pub fn is_cassi_design(text: &str) -> bool {
    text.lines().any(|l| l.trim() == "[cassi]")
}

/// Reads and validates a CASSI design file.
///
/// # Errors
/// [`IoError::Read`] when unreadable, [`IoError::Design`] with every problem otherwise.
pub fn load(path: &Path) -> Result<CassiDesign, IoError> {
    let (text, base, stem) = crate::design::read_text(path)?;
    parse(&text, &stem, &base).map_err(|problems| IoError::Design {
        path: path.display().to_string(),
        problems,
    })
}

const HINT: &str = " (a CASSI design has a [cassi] section; see docs/design-file.md)";

/// Parses and validates CASSI design text; mask files resolve against `base`.
///
/// # Errors
/// Every problem found, in the order of the file's lines.
pub fn parse(text: &str, default_name: &str, base: &Path) -> Result<CassiDesign, Vec<Diagnostic>> {
    let (mut reader, mut root) = Reader::parse(text, HINT)?;
    if let Some(t) = table_mut(root.get_mut(), "cassi") {
        if let Some(m) = table_mut(t, "mask") {
            reader.section::<MaskSection>("cassi.mask", m);
        }
        if let Some(n) = table_mut(t, "noise") {
            reader.section::<NoiseSection>("cassi.noise", n);
        }
        if let Some(o) = table_mut(t, "optics") {
            reader.section::<OpticsSection>("cassi.optics", o);
        }
        reader.section::<CassiSection>("cassi", t);
    }
    reader.section::<CassiFile>("", root.get_mut());
    let raw: Option<CassiFile> = reader.finish(root, HINT);
    let mut c = super::cassi_check::Check::new(text, reader.problems);
    let design = raw.as_ref().and_then(|r| c.design(r, default_name, base));
    let mut problems = c.problems;
    match (design, problems.is_empty()) {
        (Some(d), true) => Ok(d),
        _ => {
            problems.sort_by_key(|d| d.line.unwrap_or(usize::MAX));
            if problems.is_empty() {
                problems.push(Diagnostic::missing(
                    "cassi",
                    None,
                    "missing [cassi] section: add [cassi] with bands_nm",
                ));
            }
            Err(problems)
        }
    }
}

#[cfg(test)]
mod kind_tests {
    use super::is_cassi_design;

    #[test]
    fn only_cassi_designs_are_told_cassi() {
        let read = |name: &str| {
            let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../examples")
                .join(name);
            std::fs::read_to_string(p).unwrap()
        };
        assert!(is_cassi_design(&read("cassi.toml")));
        for other in ["clear_f2.toml", "cooke_triplet.toml", "tombo.toml"] {
            assert!(!is_cassi_design(&read(other)), "{other}");
        }
    }
}
