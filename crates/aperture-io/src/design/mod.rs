//! The design file: a TOML description of an imaging system.
//!
//! Parsing is in two steps, and both collect *every* problem of the file:
//! the file is read as written ([`crate::schema`]: unknown keys, with the
//! closest known key suggested, and wrong types, each with its line), then
//! [`validate`] checks every range and builds the typed [`System`], one
//! section at a time ([`check`]: optics, pupil, sampling, detector, analysis;
//! [`phase`]: one `[[pupil.phase]]` term per kind). Files referenced by
//! `file = "…"` are resolved relative to the design file's folder. The schema
//! is documented in docs/design-file.md.

pub mod any;
mod check;
pub mod edit;
mod phase;
pub mod template;

use crate::arrays::read_npy2;
use crate::error::{Diagnostic, IoError, Num};
use crate::images::read_gray;
use crate::schema::{table_mut, tables_of, Reader};
use aperture::pupil::Pupil;
use aperture::system::{Sampling, System};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignFile {
    /// Optional name shown in reports.
    pub name: Option<String>,
    /// First-order optics and spectrum (required).
    pub optics: Option<Spanned<OpticsSection>>,
    /// Pupil shape and phase terms (required).
    pub pupil: Option<Spanned<PupilSection>>,
    /// Sampling (defaults: 256 samples, Q = 2).
    pub sampling: Option<SamplingSection>,
    /// Optional detector.
    pub detector: Option<Spanned<DetectorSection>>,
    /// Optional analysis settings.
    pub analysis: Option<AnalysisSection>,
    /// Optional settings of the digital-EDOF study (`aperture edof`).
    pub edof: Option<crate::edof::EdofSection>,
}

/// `[optics]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpticsSection {
    /// One wavelength in nm.
    pub wavelength_nm: Option<Spanned<f64>>,
    /// Several wavelengths in nm.
    pub wavelengths_nm: Option<Spanned<Vec<f64>>>,
    /// Weights of `wavelengths_nm`.
    pub weights: Option<Spanned<Vec<f64>>>,
    /// Wavelength at which phase terms are given (default: weighted mean).
    pub reference_wavelength_nm: Option<Spanned<f64>>,
    /// Focal length in mm (required).
    pub focal_length_mm: Option<Spanned<f64>>,
    /// f-number F/D (required).
    pub f_number: Option<Spanned<f64>>,
}

/// `[pupil]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PupilSection {
    /// circle | annulus | square | rectangle | mask (required).
    pub shape: Option<Spanned<String>>,
    /// Annulus obscuration ratio.
    pub obscuration: Option<Spanned<f64>>,
    /// Rectangle height / width.
    pub aspect: Option<Spanned<f64>>,
    /// Mask file (PNG or .npy).
    pub file: Option<Spanned<String>>,
    /// Phase terms, summed.
    #[serde(default)]
    pub phase: Vec<Spanned<PhaseSection>>,
}

/// One `[[pupil.phase]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseSection {
    /// defocus | tilt | cubic | log_asphere | zernike | map | radial (required).
    pub kind: Option<Spanned<String>>,
    /// Defocus W20, waves.
    pub w20_waves: Option<Spanned<f64>>,
    /// Tilt along x, waves at the edge.
    pub x_waves: Option<Spanned<f64>>,
    /// Tilt along y, waves at the edge.
    pub y_waves: Option<Spanned<f64>>,
    /// Cubic α, waves at the edge.
    pub alpha_waves: Option<Spanned<f64>>,
    /// Generalised cubic β, waves.
    pub beta_waves: Option<Spanned<f64>>,
    /// Log-asphere a, waves.
    pub a: Option<Spanned<f64>>,
    /// Log-asphere b.
    pub b: Option<Spanned<f64>>,
    /// Zernike Noll index.
    pub noll: Option<Spanned<i64>>,
    /// Zernike RMS, waves.
    pub rms_waves: Option<Spanned<f64>>,
    /// Phase map file (.npy, waves).
    pub file: Option<Spanned<String>>,
    /// Radial profile: list of [ρ, waves] pairs.
    pub profile: Option<Spanned<Vec<[f64; 2]>>>,
}

/// `[sampling]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingSection {
    /// Samples across the pupil.
    pub pupil_samples: Option<Spanned<i64>>,
    /// Zero-padding factor Q.
    pub padding: Option<Spanned<f64>>,
    /// FFT precision of PSF, MTF and through focus: "f64" (default) or "f32".
    pub precision: Option<Spanned<String>>,
}

/// `[detector]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorSection {
    /// Pixel pitch, µm (required).
    pub pixel_pitch_um: Option<Spanned<f64>>,
    /// Area fill factor (default 1).
    pub fill_factor: Option<Spanned<f64>>,
}

/// `[analysis]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSection {
    /// Frequencies (cycles/mm) reported through focus (default 0.1, 0.25, 0.5 of the cutoff).
    pub mtf_frequencies_cyc_per_mm: Option<Spanned<Vec<f64>>>,
}

/// A validated design: the system and its analysis settings.
#[derive(Debug, Clone)]
pub struct Design {
    /// Name (file stem when not given).
    pub name: String,
    /// The system.
    pub system: System,
    /// Frequencies for through-focus MTF, cycles/metre.
    pub mtf_frequencies_cyc_per_m: Vec<f64>,
    /// The `[edof]` settings, when the file has the section.
    pub edof: Option<crate::edof::EdofSettings>,
}

/// Default samples across the pupil.
pub const DEFAULT_PUPIL_SAMPLES: usize = 256;
/// Default padding Q.
pub const DEFAULT_PADDING: f64 = 2.0;

/// Reads and validates a design file.
///
/// # Errors
/// [`IoError::Read`] when the file cannot be read, [`IoError::Design`] with
/// every problem found otherwise.
pub fn load(path: &Path) -> Result<Design, IoError> {
    let (text, base, stem) = read_text(path)?;
    parse(&text, &base, &stem).map_err(|problems| IoError::Design {
        path: path.display().to_string(),
        problems,
    })
}

/// The text of a design file, the folder its `file = …` references are
/// relative to, and its stem (the default name).
///
/// # Errors
/// [`IoError::Read`] when the file cannot be read.
pub fn read_text(path: &Path) -> Result<(String, PathBuf, String), IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "design".into());
    Ok((text, base, stem))
}

/// What a parse error adds: where the schema is written down.
const SCHEMA_HINT: &str = " (see the README's design-file schema)";

/// Parses and validates design text; `base` resolves referenced files.
///
/// # Errors
/// Every problem found (unknown keys, wrong types, missing keys, values out
/// of range, unreadable files), in the order of the file's lines.
pub fn parse(text: &str, base: &Path, default_name: &str) -> Result<Design, Vec<Diagnostic>> {
    let (mut reader, mut root) = Reader::parse(text, SCHEMA_HINT)?;
    check_tree(&mut reader, root.get_mut());
    let raw: Option<DesignFile> = reader.finish(root, SCHEMA_HINT);
    let result = match raw {
        Some(raw) => validate_after(&raw, text, base, default_name, reader.problems),
        None => Err(reader.problems),
    };
    result.map_err(|mut p| {
        p.sort_by_key(|d| d.line.unwrap_or(usize::MAX));
        p
    })
}

/// The schema pass over the spanned tree: every section, nested ones first.
fn check_tree(r: &mut Reader<'_>, root: &mut toml::de::DeTable<'_>) {
    if let Some(t) = table_mut(root, "optics") {
        r.section::<OpticsSection>("optics", t);
    }
    if let Some(pupil) = table_mut(root, "pupil") {
        for (k, t) in tables_of(pupil, "phase") {
            r.section::<PhaseSection>(&format!("pupil.phase[{k}]"), t);
        }
        r.section::<PupilSection>("pupil", pupil);
    }
    if let Some(t) = table_mut(root, "sampling") {
        r.section::<SamplingSection>("sampling", t);
    }
    if let Some(t) = table_mut(root, "detector") {
        r.section::<DetectorSection>("detector", t);
    }
    if let Some(t) = table_mut(root, "analysis") {
        r.section::<AnalysisSection>("analysis", t);
    }
    if let Some(t) = table_mut(root, "edof") {
        r.section::<crate::edof::EdofSection>("edof", t);
    }
    r.section::<DesignFile>("", root);
}

/// Checks every range of a parsed file and builds the [`Design`].
///
/// # Errors
/// Every problem found, each with key, line and fix.
pub fn validate(
    raw: &DesignFile,
    text: &str,
    base: &Path,
    default_name: &str,
) -> Result<Design, Vec<Diagnostic>> {
    validate_after(raw, text, base, default_name, Vec::new())
}

/// [`validate`], continuing the list of problems `earlier` (from the schema
/// pass: a key reported there is not reported missing again).
fn validate_after(
    raw: &DesignFile,
    text: &str,
    base: &Path,
    default_name: &str,
    earlier: Vec<Diagnostic>,
) -> Result<Design, Vec<Diagnostic>> {
    let mut c = Ctx {
        text,
        problems: earlier,
    };
    let optics = c.optics(raw.optics.as_ref());
    let pupil = match &raw.pupil {
        Some(p) => Pupil {
            aperture: c.aperture(p, base),
            phase: phase::terms(&mut c, p.get_ref(), base),
        },
        None => {
            c.missing(
                "pupil",
                None,
                "missing [pupil] section: add [pupil] with shape = \"circle\"",
            );
            Pupil {
                aperture: aperture::pupil::Aperture::Circle,
                phase: Vec::new(),
            }
        }
    };
    let (pupil_samples, padding, precision) = c.sampling(raw.sampling.as_ref());
    let detector = raw.detector.as_ref().map(|d| c.detector(d));
    let freqs = c.analysis(raw.analysis.as_ref(), &optics);
    let system = System {
        spectrum: optics.spectrum,
        focal_length_m: optics.focal_length_m,
        f_number: optics.f_number,
        pupil,
        sampling: Sampling {
            pupil_samples,
            padding,
            precision,
        },
        detector,
    };
    if c.problems.is_empty() {
        if let Err(e) = system.validate() {
            c.problems
                .push(Diagnostic::invalid("(design)", None, e.to_string()));
        }
    }
    let edof = raw.edof.as_ref().and_then(|section| {
        crate::edof::validate(section, text, base)
            .map_err(|problems| {
                c.problems
                    .extend(problems.into_iter().map(Diagnostic::from))
            })
            .ok()
    });
    if c.problems.is_empty() {
        Ok(Design {
            name: raw.name.clone().unwrap_or_else(|| default_name.to_string()),
            system,
            mtf_frequencies_cyc_per_m: freqs,
            edof,
        })
    } else {
        Err(c.problems)
    }
}

/// Reads a map (mask or phase) from `.npy` or an image file.
fn read_map(base: &Path, file: &str) -> Result<ndarray::Array2<f64>, IoError> {
    let path: PathBuf = if Path::new(file).is_absolute() {
        PathBuf::from(file)
    } else {
        base.join(file)
    };
    let is_npy = path
        .extension()
        .map(|e| e.eq_ignore_ascii_case("npy"))
        .unwrap_or(false);
    let data = if is_npy {
        read_npy2(&path)?
    } else {
        read_gray(&path)?
    };
    if data.nrows() < 2 || data.ncols() < 2 {
        return Err(IoError::Read {
            path: path.display().to_string(),
            reason: format!(
                "a map must be at least 2×2, got {}×{}",
                data.nrows(),
                data.ncols()
            ),
        });
    }
    Ok(data)
}

/// The problems found so far, and the text their lines are counted in.
struct Ctx<'a> {
    text: &'a str,
    problems: Vec<Diagnostic>,
}

impl Ctx<'_> {
    fn line(&self, span: std::ops::Range<usize>) -> usize {
        crate::schema::line_of(self.text, span.start)
    }
    fn at<T>(&self, v: &Spanned<T>) -> Option<usize> {
        Some(self.line(v.span()))
    }
    fn push(&mut self, d: Diagnostic) {
        self.problems.push(d);
    }
    /// A value not accepted, at the line of `at`.
    fn invalid<T>(&mut self, key: &str, at: &Spanned<T>, message: String) {
        let line = self.at(at);
        self.push(Diagnostic::invalid(key, line, message));
    }
    /// A required key that is absent, unless the schema pass already
    /// reported it (a wrong type, or an unknown key that suggested it).
    fn missing(&mut self, key: &str, line: Option<usize>, fix: &str) {
        let (section, name) = key.rsplit_once('.').unwrap_or(("", key));
        let known = self.problems.iter().any(|p| {
            p.key == key
                || (p.suggestion() == Some(name)
                    && p.key.rsplit_once('.').map_or("", |(s, _)| s) == section)
        });
        if !known {
            self.push(Diagnostic::missing(key, line, fix));
        }
    }
    /// A required number in `lo..=hi` (`unit` names its unit): the bounds
    /// of the physical models, so an absurd value is refused by name before
    /// it underflows to a NaN downstream.
    fn within(&mut self, key: &str, v: &Spanned<f64>, lo: f64, hi: f64, unit: &str) -> f64 {
        let x = *v.get_ref();
        self.range(
            key,
            v,
            (lo..=hi).contains(&x),
            &format!("{lo:e} to {hi:e} {unit}"),
        )
    }
    fn finite(&mut self, key: &str, v: &Spanned<f64>) -> f64 {
        let x = *v.get_ref();
        if !x.is_finite() {
            let line = self.at(v);
            self.push(Diagnostic::out_of_range(
                key,
                line,
                x,
                "a finite number",
                format!("{x} must be a finite number"),
            ));
        }
        x
    }
    fn range(&mut self, key: &str, v: &Spanned<f64>, ok: bool, accepted: &str) -> f64 {
        let x = *v.get_ref();
        if !ok || !x.is_finite() {
            let line = self.at(v);
            self.push(Diagnostic::out_of_range(
                key,
                line,
                x,
                accepted,
                format!("{} is out of range: {accepted}", Num(x)),
            ));
        }
        x
    }
}
