//! The lens design file: a sequential prescription, `[lens]` with its
//! first-order keys and one `[[lens.surface]]` table per surface, in order
//! from the object. Same rules as [`crate::design`]: unknown keys (with the
//! closest known key suggested), wrong types, missing keys and out-of-range
//! values are errors naming the key (`lens.surface[2].radius_mm`) and the
//! line, all reported at once. `inf` is accepted for `radius_mm` (a plane)
//! and `object_distance_mm` (an object at infinity).

use crate::error::{Diagnostic, IoError, Num};
use crate::schema::{table_mut, tables_of, Reader};
use aperture_lens::glass::Material;
use aperture_lens::prescription::{Aim, Lens, LensSpec, Object, SurfaceSpec};
use aperture_lens::LensError;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LensFile {
    /// Optional name.
    pub name: Option<String>,
    /// `[lens]`.
    pub lens: Option<Spanned<LensSection>>,
    /// Optional `[edof]`: the digital-EDOF study with this lens as its
    /// clear lens (`aperture edof LENS.toml`), the keys of an imaging
    /// design's `[edof]`.
    pub edof: Option<crate::edof::EdofSection>,
}

/// `[lens]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LensSection {
    /// Entrance pupil diameter, mm (required).
    pub entrance_pupil_diameter_mm: Option<Spanned<f64>>,
    /// Field angles, degrees (default `[0]`).
    pub field_angles_deg: Option<Spanned<Vec<f64>>>,
    /// Wavelengths, nm (default `[587.5618]`, the d line).
    pub wavelengths_nm: Option<Spanned<Vec<f64>>>,
    /// Primary wavelength, nm (default: the middle one of `wavelengths_nm`).
    pub primary_wavelength_nm: Option<Spanned<f64>>,
    /// Object distance before the first vertex, mm, or `inf` (default).
    pub object_distance_mm: Option<Spanned<f64>>,
    /// Relative weights of `wavelengths_nm` for the polychromatic PSF
    /// (default: equal).
    pub weights: Option<Spanned<Vec<f64>>>,
    /// Chief-ray aiming: `"stop"` (default) or `"paraxial"`.
    pub aim: Option<Spanned<String>>,
    /// `[[lens.surface]]`, in order from the object.
    pub surface: Option<Vec<Spanned<SurfaceSection>>>,
}

/// `[[lens.surface]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSection {
    /// Radius of curvature, mm; `inf` for a plane (required).
    pub radius_mm: Option<Spanned<f64>>,
    /// Conic constant k (default 0, a sphere).
    pub conic: Option<Spanned<f64>>,
    /// Thickness to the next surface, mm; on the last surface the distance
    /// to the image plane (omit it for the paraxial image plane).
    pub thickness_mm: Option<Spanned<f64>>,
    /// The medium after the surface: a glass of the table or `"air"`.
    pub material: Option<Spanned<String>>,
    /// Or a constant refractive index instead of `material`.
    pub index: Option<Spanned<f64>>,
    /// This surface is the aperture stop (exactly one surface).
    pub stop: Option<Spanned<bool>>,
    /// Clear semi-diameter, mm (optional; rays beyond it are clipped).
    pub semi_diameter_mm: Option<Spanned<f64>>,
}

/// A validated lens design.
#[derive(Debug, Clone)]
pub struct LensDesign {
    /// Name.
    pub name: String,
    /// The prescription, ready to trace.
    pub lens: Lens,
    /// One relative weight (> 0) per wavelength of the lens, for the
    /// polychromatic PSF; equal when the file gives none.
    pub weights: Vec<f64>,
    /// The `[edof]` settings, when the file has the section.
    pub edof: Option<crate::edof::EdofSettings>,
}

/// A design file of the imaging kind (`[optics]` + `[pupil]`) or a lens
/// prescription (`[lens]`): what `psf`, `through-focus` and `report` accept.
#[derive(Debug, Clone)]
pub enum ImagingOrLens {
    /// An idealised pupil.
    Imaging(Box<crate::design::Design>),
    /// A traced lens.
    Lens(Box<LensDesign>),
}

/// Reads a design file of either kind, told apart by its `[lens]` section.
///
/// # Errors
/// As [`load`] or [`crate::design::load`].
pub fn load_imaging_or_lens(path: &Path) -> Result<ImagingOrLens, IoError> {
    let (text, base, stem) = crate::design::read_text(path)?;
    let design_error = |problems| IoError::Design {
        path: path.display().to_string(),
        problems,
    };
    if is_lens_design(&text) {
        let d = parse_in(&text, &base, &stem).map_err(design_error)?;
        return Ok(ImagingOrLens::Lens(Box::new(d)));
    }
    let d = crate::design::parse(&text, &base, &stem).map_err(design_error)?;
    Ok(ImagingOrLens::Imaging(Box::new(d)))
}

/// True when `text` holds a `[lens]` section (a lens design).
pub fn is_lens_design(text: &str) -> bool {
    text.lines()
        .any(|l| l.trim() == "[lens]" || l.trim() == "[[lens.surface]]")
}

/// Reads and validates a lens design file.
///
/// # Errors
/// [`IoError::Read`] when unreadable, [`IoError::Design`] with every problem otherwise.
pub fn load(path: &Path) -> Result<LensDesign, IoError> {
    let (text, base, stem) = crate::design::read_text(path)?;
    parse_in(&text, &base, &stem).map_err(|problems| IoError::Design {
        path: path.display().to_string(),
        problems,
    })
}

const HINT: &str =
    " (a lens design has a [lens] section and one [[lens.surface]] per surface; see docs/design-file.md)";

/// Parses and validates lens design text; files its `[edof]` section names
/// are relative to the working directory.
///
/// # Errors
/// Every problem found, in the order of the file's lines.
pub fn parse(text: &str, default_name: &str) -> Result<LensDesign, Vec<Diagnostic>> {
    parse_in(text, Path::new(""), default_name)
}

/// Parses and validates lens design text; `base` resolves the files its
/// `[edof]` section names (the scene).
///
/// # Errors
/// Every problem found, in the order of the file's lines.
pub fn parse_in(
    text: &str,
    base: &Path,
    default_name: &str,
) -> Result<LensDesign, Vec<Diagnostic>> {
    let (mut reader, mut root) = Reader::parse(text, HINT)?;
    if let Some(t) = table_mut(root.get_mut(), "edof") {
        reader.section::<crate::edof::EdofSection>("edof", t);
    }
    if let Some(t) = table_mut(root.get_mut(), "lens") {
        for (k, s) in tables_of(t, "surface") {
            reader.section::<SurfaceSection>(&format!("lens.surface[{}]", k + 1), s);
        }
        reader.section::<LensSection>("lens", t);
    }
    reader.section::<LensFile>("", root.get_mut());
    let raw: Option<LensFile> = reader.finish(root, HINT);
    let mut c = Check {
        text,
        problems: reader.problems,
    };
    let spec = raw.as_ref().and_then(|r| c.lens(r.lens.as_ref()));
    let weights = match (&spec, raw.as_ref().and_then(|r| r.lens.as_ref())) {
        (Some((sp, _)), Some(sec)) => c.weights(sec.get_ref(), sp.wavelengths_nm.len()),
        _ => Vec::new(),
    };
    let mut problems = c.problems;
    let edof = raw
        .as_ref()
        .and_then(|r| r.edof.as_ref())
        .and_then(|section| {
            crate::edof::validate(section, text, base)
                .map_err(|e| problems.extend(e.into_iter().map(Diagnostic::from)))
                .ok()
        });
    let (Some(raw), Some((spec, lines)), true) = (raw, spec, problems.is_empty()) else {
        problems.sort_by_key(|d| d.line.unwrap_or(usize::MAX));
        return Err(problems);
    };
    let lens = Lens::new(&spec).map_err(|e| vec![lines.diagnostic(e)])?;
    Ok(LensDesign {
        name: raw.name.clone().unwrap_or_else(|| default_name.to_string()),
        lens,
        weights,
        edof,
    })
}

/// Lines of the `[lens]` header and of each surface, to place the errors of
/// the prescription's own validation.
struct Lines {
    header: Option<usize>,
    surfaces: Vec<Option<usize>>,
}

impl Lines {
    fn diagnostic(&self, e: LensError) -> Diagnostic {
        let at = |s: usize| self.surfaces.get(s.wrapping_sub(1)).copied().flatten();
        match &e {
            LensError::StopCount { surfaces, .. } => Diagnostic::invalid(
                "lens.surface.stop",
                surfaces.get(1).and_then(|&s| at(s)).or(self.header),
                e.to_string(),
            ),
            LensError::NegativeThicknessInGlass { surface, .. } => Diagnostic::invalid(
                format!("lens.surface[{surface}].thickness_mm"),
                at(*surface),
                e.to_string(),
            ),
            _ => Diagnostic::invalid("lens", self.header, e.to_string()),
        }
    }
}

fn lines_at(lines: &[Option<usize>], i: usize) -> Option<usize> {
    lines.get(i).copied().flatten()
}

struct Check<'a> {
    text: &'a str,
    problems: Vec<Diagnostic>,
}

impl Check<'_> {
    fn line<T>(&self, v: &Spanned<T>) -> Option<usize> {
        Some(crate::schema::line_of(self.text, v.span().start))
    }

    /// `x` must satisfy `ok`; otherwise a problem at its line.
    fn num(&mut self, key: &str, v: &Spanned<f64>, ok: bool, accepted: &str) -> f64 {
        let x = *v.get_ref();
        if !ok {
            let line = self.line(v);
            self.problems.push(Diagnostic::out_of_range(
                key,
                line,
                x,
                accepted,
                format!("{} is out of range: {accepted}", Num(x)),
            ));
        }
        x
    }

    fn list(&mut self, key: &str, v: &Spanned<Vec<f64>>, lo: f64, hi: f64, unit: &str) -> Vec<f64> {
        let xs = v.get_ref().clone();
        let line = self.line(v);
        if xs.is_empty() {
            self.problems.push(Diagnostic::invalid(
                key,
                line,
                "the list is empty: give at least one value",
            ));
        }
        for &x in &xs {
            if !(x.is_finite() && x >= lo && x <= hi) {
                self.problems.push(Diagnostic::out_of_range(
                    key,
                    line,
                    x,
                    format!("{lo}..={hi} {unit}"),
                    format!(
                        "{} is out of range: every value must lie in {lo}..={hi} {unit}",
                        Num(x)
                    ),
                ));
            }
        }
        xs
    }

    /// `lens.weights`: one positive finite weight per wavelength (equal
    /// weights when absent).
    fn weights(&mut self, s: &LensSection, waves: usize) -> Vec<f64> {
        let Some(v) = &s.weights else {
            return vec![1.0; waves];
        };
        let ws = self.list("lens.weights", v, f64::MIN_POSITIVE, 1e12, "");
        if ws.len() != waves {
            let line = self.line(v);
            self.problems.push(Diagnostic::invalid(
                "lens.weights",
                line,
                format!(
                    "{} weights for {waves} wavelengths: give one weight per entry of wavelengths_nm",
                    ws.len()
                ),
            ));
        }
        ws
    }

    /// `[lens]` and its surfaces.
    fn lens(&mut self, section: Option<&Spanned<LensSection>>) -> Option<(LensSpec, Lines)> {
        let Some(sec) = section else {
            self.problems.push(Diagnostic::missing(
                "lens",
                None,
                "missing [lens] section: add [lens] with entrance_pupil_diameter_mm and [[lens.surface]] tables",
            ));
            return None;
        };
        let header = self.line(sec);
        let s = sec.get_ref();
        let epd = match &s.entrance_pupil_diameter_mm {
            Some(v) => {
                let x = *v.get_ref();
                Some(self.num(
                    "lens.entrance_pupil_diameter_mm",
                    v,
                    x.is_finite() && x > 0.0 && x <= 1e6,
                    "0 < EPD <= 1e6 mm",
                ))
            }
            None => {
                self.problems.push(Diagnostic::missing(
                    "lens.entrance_pupil_diameter_mm",
                    header,
                    "add entrance_pupil_diameter_mm = 10",
                ));
                None
            }
        };
        let fields = s.field_angles_deg.as_ref().map_or(vec![0.0], |v| {
            self.list("lens.field_angles_deg", v, -89.0, 89.0, "deg")
        });
        let waves = s.wavelengths_nm.as_ref().map_or(vec![587.5618], |v| {
            self.list("lens.wavelengths_nm", v, 100.0, 20_000.0, "nm")
        });
        let primary = s.primary_wavelength_nm.as_ref().map_or_else(
            || waves.get(waves.len() / 2).copied().unwrap_or(587.5618),
            |v| {
                let x = *v.get_ref();
                self.num(
                    "lens.primary_wavelength_nm",
                    v,
                    x.is_finite() && (100.0..=20_000.0).contains(&x),
                    "100..=20000 nm",
                )
            },
        );
        let object = match &s.object_distance_mm {
            None => Object::Infinite,
            Some(v) if v.get_ref().is_infinite() && *v.get_ref() > 0.0 => Object::Infinite,
            Some(v) => {
                let x = *v.get_ref();
                Object::Finite(self.num(
                    "lens.object_distance_mm",
                    v,
                    x.is_finite() && x > 0.0,
                    "a distance > 0 mm, or inf",
                ))
            }
        };
        let aim = match s
            .aim
            .as_ref()
            .map(|v| (v, v.get_ref().to_ascii_lowercase()))
        {
            None => Aim::Stop,
            Some((_, a)) if a == "stop" => Aim::Stop,
            Some((_, a)) if a == "paraxial" => Aim::Paraxial,
            Some((v, _)) => {
                let line = self.line(v);
                self.problems.push(Diagnostic::invalid(
                    "lens.aim",
                    line,
                    format!(
                        "unknown aim \"{}\": use \"stop\" (the chief ray through the stop centre) or \"paraxial\" (through the paraxial entrance-pupil centre)",
                        v.get_ref()
                    ),
                ));
                Aim::Stop
            }
        };
        let (surfaces, lines) = self.surfaces(s.surface.as_deref().unwrap_or(&[]), header);
        let spec = LensSpec {
            surfaces: surfaces?,
            entrance_pupil_diameter_mm: epd?,
            field_angles_deg: fields,
            wavelengths_nm: waves,
            primary_wavelength_nm: primary,
            object,
            aim,
        };
        Some((
            spec,
            Lines {
                header,
                surfaces: lines,
            },
        ))
    }

    fn surfaces(
        &mut self,
        list: &[Spanned<SurfaceSection>],
        header: Option<usize>,
    ) -> (Option<Vec<SurfaceSpec>>, Vec<Option<usize>>) {
        if list.is_empty() {
            self.problems.push(Diagnostic::missing(
                "lens.surface",
                header,
                "no [[lens.surface]] tables: add one per surface, in order from the object",
            ));
            return (None, Vec::new());
        }
        let lines: Vec<Option<usize>> = list.iter().map(|s| self.line(s)).collect();
        let before = self.problems.len();
        let out: Vec<SurfaceSpec> = list
            .iter()
            .enumerate()
            .map(|(i, s)| self.surface(i + 1, s, i + 1 == list.len()))
            .collect();
        let stops: Vec<usize> = (0..out.len()).filter(|&i| out[i].stop).collect();
        if stops.len() != 1 {
            let at = stops.get(1).map_or(header, |&i| lines_at(&lines, i));
            self.problems.push(Diagnostic::invalid(
                "lens.surface.stop",
                at,
                LensError::StopCount {
                    found: stops.len(),
                    surfaces: stops.iter().map(|i| i + 1).collect(),
                }
                .to_string(),
            ));
        }
        ((self.problems.len() == before).then_some(out), lines)
    }

    fn surface(&mut self, k: usize, sec: &Spanned<SurfaceSection>, last: bool) -> SurfaceSpec {
        let key = |name: &str| format!("lens.surface[{k}].{name}");
        let line = self.line(sec);
        let s = sec.get_ref();
        let radius_mm = match &s.radius_mm {
            Some(v) => {
                let x = *v.get_ref();
                self.num(
                    &key("radius_mm"),
                    v,
                    !x.is_nan() && x != 0.0,
                    "a non-zero radius, or inf for a plane",
                )
            }
            None => {
                self.problems.push(Diagnostic::missing(
                    key("radius_mm"),
                    line,
                    "add radius_mm = 50 (or inf for a plane)",
                ));
                f64::INFINITY
            }
        };
        let conic = s.conic.as_ref().map_or(0.0, |v| {
            let x = *v.get_ref();
            self.num(&key("conic"), v, x.is_finite(), "a finite conic constant")
        });
        let thickness_mm = match &s.thickness_mm {
            Some(v) => Some(self.num(
                &key("thickness_mm"),
                v,
                v.get_ref().abs() <= 1e6,
                "a finite thickness in mm, |t| ≤ 1e6 (1 km)",
            )),
            None if last => None,
            None => {
                self.problems.push(Diagnostic::missing(
                    key("thickness_mm"),
                    line,
                    "add thickness_mm (only the last surface may omit it, for the paraxial image plane)",
                ));
                Some(0.0)
            }
        };
        let material = self.material(k, s, line);
        let semi_diameter_mm = s.semi_diameter_mm.as_ref().map(|v| {
            let x = *v.get_ref();
            self.num(
                &key("semi_diameter_mm"),
                v,
                x.is_finite() && x > 0.0,
                "a semi-diameter > 0 mm",
            )
        });
        if let (Some(t), true) = (thickness_mm, material.is_glass()) {
            if t < 0.0 {
                let at = s.thickness_mm.as_ref().and_then(|v| self.line(v));
                self.problems.push(Diagnostic::invalid(
                    key("thickness_mm"),
                    at,
                    format!(
                        "{t} mm into {} is negative; a glass must have a thickness >= 0",
                        material.name()
                    ),
                ));
            }
        }
        SurfaceSpec {
            radius_mm,
            conic,
            thickness_mm,
            material,
            stop: s.stop.as_ref().is_some_and(|v| *v.get_ref()),
            semi_diameter_mm,
        }
    }

    fn material(&mut self, k: usize, s: &SurfaceSection, line: Option<usize>) -> Material {
        match (&s.material, &s.index) {
            (Some(_), Some(v)) => {
                let at = self.line(v);
                self.problems.push(Diagnostic::invalid(
                    format!("lens.surface[{k}].index"),
                    at,
                    "give either material or index, not both",
                ));
                Material::Air
            }
            (None, Some(v)) => {
                let x = *v.get_ref();
                Material::Index(self.num(
                    &format!("lens.surface[{k}].index"),
                    v,
                    x.is_finite() && (1.0..=5.0).contains(&x),
                    "1..=5",
                ))
            }
            (Some(m), None) => Material::named(m.get_ref(), k).unwrap_or_else(|e| {
                let at = self.line(m);
                self.problems.push(Diagnostic::invalid(
                    format!("lens.surface[{k}].material"),
                    at,
                    e.to_string(),
                ));
                Material::Air
            }),
            (None, None) => {
                self.problems.push(Diagnostic::missing(
                    format!("lens.surface[{k}].material"),
                    line,
                    "add material = \"air\", a glass such as \"N-BK7\", or index = 1.5168",
                ));
                Material::Air
            }
        }
    }
}

#[cfg(test)]
mod tests;
