//! The multiaperture design file: a TOMBO-style array of K = n² sub-imagers
//! at relative magnification M, analysed against the single full-size
//! aperture with the same pixels (Brady §10.4). Same rules as
//! [`crate::design`]: unknown keys (with the closest known key suggested),
//! wrong types, missing keys and out-of-range values are errors naming the
//! key and the line, all reported at once.

use crate::error::{Diagnostic, IoError, Num};
use crate::schema::{table_mut, Reader};
use aperture::multiaperture::MultiApertureSystem;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultiapertureFile {
    /// Optional name.
    pub name: Option<String>,
    /// `[multiaperture]`.
    pub multiaperture: Option<Spanned<MultiapertureSection>>,
    /// Optional `[camera]`: the physical reference lens, for the
    /// depth-of-field comparison (Brady eq. 10.3), and the lenslet spacing
    /// for the parallax of `multiaperture simulate --depth`.
    pub camera: Option<Spanned<CameraSection>>,
}

/// `[camera]`: the full-size reference lens in physical units.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Focal length F of the reference (single) aperture, mm (required).
    pub focal_length_mm: Option<Spanned<f64>>,
    /// f-number N (shared by the sub-imagers; required).
    pub f_number: Option<Spanned<f64>>,
    /// Wavelength, nm (required).
    pub wavelength_nm: Option<Spanned<f64>>,
    /// Circle of confusion in pixels (default 2).
    pub coc_pixels: Option<Spanned<f64>>,
    /// A near object distance to compare the blur at (m).
    pub near_object_m: Option<Spanned<f64>>,
    /// Centre-to-centre spacing of neighbouring lenslets, mm (the parallax
    /// baseline of `multiaperture simulate --depth`).
    pub lens_pitch_mm: Option<Spanned<f64>>,
}

/// The validated `[camera]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Focal length F of the reference aperture (m).
    pub focal_length_m: f64,
    /// f-number.
    pub f_number: f64,
    /// Wavelength (m).
    pub wavelength_m: f64,
    /// Circle of confusion in pixels.
    pub coc_pixels: f64,
    /// Near object (m), if given.
    pub near_object_m: Option<f64>,
    /// Lenslet centre-to-centre spacing (m), if given: the baseline between
    /// neighbouring sub-imagers.
    pub lens_pitch_m: Option<f64>,
}

/// `[multiaperture]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultiapertureSection {
    /// Sub-imagers per axis n (K = n²; required).
    pub apertures_per_axis: Option<Spanned<i64>>,
    /// Relative magnification M of each sub-imager, (0, 1] (required).
    pub magnification: Option<Spanned<f64>>,
    /// Pixel pitch Δ in units of λ·f/# (required).
    pub pixel_pitch_lambda_fnum: Option<Spanned<f64>>,
    /// Area fill factor of the pixels (default 1).
    pub fill_factor: Option<Spanned<f64>>,
    /// Signal-to-noise ratio S_f/S_n of the flat spectra, dB (default 40).
    pub snr_db: Option<Spanned<f64>>,
    /// Light-collection factor c of eq. 10.47 (default K·M², equal étendue).
    pub light_collection: Option<Spanned<f64>>,
    /// Frequency samples over [0, 1/(λ f/#)] (default 4001).
    pub frequency_samples: Option<Spanned<i64>>,
}

/// A validated multiaperture design.
#[derive(Debug, Clone)]
pub struct MultiapertureDesign {
    /// Name.
    pub name: String,
    /// The array.
    pub system: MultiApertureSystem,
    /// SNR in dB.
    pub snr_db: f64,
    /// Frequency samples.
    pub samples: usize,
    /// The physical reference lens, when given.
    pub camera: Option<Camera>,
}

/// Reads and validates a multiaperture design file.
///
/// # Errors
/// [`IoError::Read`] when unreadable, [`IoError::Design`] with every problem otherwise.
pub fn load(path: &Path) -> Result<MultiapertureDesign, IoError> {
    let (text, _, stem) = crate::design::read_text(path)?;
    parse(&text, &stem).map_err(|problems| IoError::Design {
        path: path.display().to_string(),
        problems,
    })
}

/// What a parse error adds: the shape of the file.
const HINT: &str = " (a multiaperture design has one [multiaperture] section; see the README)";

/// Parses and validates multiaperture design text.
///
/// # Errors
/// Every problem found, in the order of the file's lines.
pub fn parse(text: &str, default_name: &str) -> Result<MultiapertureDesign, Vec<Diagnostic>> {
    let (mut reader, mut root) = Reader::parse(text, HINT)?;
    if let Some(t) = table_mut(root.get_mut(), "multiaperture") {
        reader.section::<MultiapertureSection>("multiaperture", t);
    }
    if let Some(t) = table_mut(root.get_mut(), "camera") {
        reader.section::<CameraSection>("camera", t);
    }
    reader.section::<MultiapertureFile>("", root.get_mut());
    let raw: Option<MultiapertureFile> = reader.finish(root, HINT);
    let mut c = Check {
        text,
        problems: reader.problems,
    };
    let array = raw.as_ref().and_then(|r| c.array(r.multiaperture.as_ref()));
    let camera = raw
        .as_ref()
        .and_then(|r| r.camera.as_ref())
        .and_then(|s| c.camera(s));
    let mut problems = c.problems;
    let (Some(raw), Some(a), true) = (raw, array, problems.is_empty()) else {
        problems.sort_by_key(|d| d.line.unwrap_or(usize::MAX));
        return Err(problems);
    };
    let system = MultiApertureSystem::new(a.n, a.magnification, a.pitch)
        .and_then(|sys| sys.with_fill_factor(a.fill_factor))
        .and_then(|sys| sys.with_light_collection(a.light_collection))
        .map_err(|e| vec![Diagnostic::invalid("multiaperture", None, e.to_string())])?;
    Ok(MultiapertureDesign {
        name: raw.name.clone().unwrap_or_else(|| default_name.to_string()),
        system,
        snr_db: a.snr_db,
        samples: a.samples,
        camera,
    })
}

/// The checked `[multiaperture]` numbers.
struct Array {
    n: usize,
    magnification: f64,
    pitch: f64,
    fill_factor: f64,
    snr_db: f64,
    light_collection: Option<f64>,
    samples: usize,
}

/// The problems found so far, and the text their lines are counted in.
struct Check<'a> {
    text: &'a str,
    problems: Vec<Diagnostic>,
}

impl Check<'_> {
    fn line<T>(&self, v: &Spanned<T>) -> Option<usize> {
        Some(crate::schema::line_of(self.text, v.span().start))
    }

    /// A value outside `accepted`: `message` is the sentence after the key.
    fn out_of_range<T, V: std::fmt::Display>(
        &mut self,
        key: &str,
        at: &Spanned<T>,
        value: V,
        accepted: &str,
        message: String,
    ) {
        let line = self.line(at);
        self.problems.push(Diagnostic::out_of_range(
            key, line, value, accepted, message,
        ));
    }

    /// A required key of `section` that is absent.
    fn required<'v, T>(
        &mut self,
        key: &str,
        v: &'v Option<Spanned<T>>,
        header: Option<usize>,
        fix: &str,
    ) -> Option<&'v Spanned<T>> {
        if v.is_none()
            && !self
                .problems
                .iter()
                .any(|p| p.key == key || p.suggestion() == key.rsplit('.').next())
        {
            self.problems.push(Diagnostic::missing(key, header, fix));
        }
        v.as_ref()
    }

    /// `[multiaperture]`: n, M, Δ and the optional fill factor, SNR, light
    /// collection and frequency samples.
    fn array(&mut self, section: Option<&Spanned<MultiapertureSection>>) -> Option<Array> {
        let Some(sec) = section else {
            self.problems.push(Diagnostic::missing(
                "multiaperture",
                None,
                "missing [multiaperture] section: add [multiaperture] with apertures_per_axis, magnification and pixel_pitch_lambda_fnum",
            ));
            return None;
        };
        let header = self.line(sec);
        let s = sec.get_ref();
        let n = self.required(
            "multiaperture.apertures_per_axis",
            &s.apertures_per_axis,
            header,
            "add apertures_per_axis = 4 (sub-imagers per axis)",
        );
        let m = self.required(
            "multiaperture.magnification",
            &s.magnification,
            header,
            "add magnification = 0.25 (sub-imager focal length over the reference's)",
        );
        let d = self.required(
            "multiaperture.pixel_pitch_lambda_fnum",
            &s.pixel_pitch_lambda_fnum,
            header,
            "add pixel_pitch_lambda_fnum = 1.5 (pixel pitch in units of λ·f/#)",
        );
        let n = n.map(|v| self.apertures(v));
        let m = m.map(|v| self.magnification(v));
        let d = d.map(|v| self.pitch(v));
        let optional = self.optional(s);
        Some(Array {
            n: n?,
            magnification: m?,
            pitch: d?,
            ..optional
        })
    }

    fn apertures(&mut self, v: &Spanned<i64>) -> usize {
        let n = *v.get_ref();
        if !(1..=1024).contains(&n) {
            self.out_of_range(
                "multiaperture.apertures_per_axis",
                v,
                n,
                "1..=1024",
                format!("{n} is out of range: 1..=1024 sub-imagers per axis"),
            );
        }
        n.max(0) as usize
    }

    fn magnification(&mut self, v: &Spanned<f64>) -> f64 {
        let m = *v.get_ref();
        if !(m.is_finite() && m > 0.0 && m <= 1.0) {
            self.out_of_range(
                "multiaperture.magnification",
                v,
                m,
                "0 < M <= 1",
                format!(
                    "{} is out of range: 0 < M <= 1 (sub-imager focal length over the reference's)",
                    Num(m)
                ),
            );
        }
        m
    }

    fn pitch(&mut self, v: &Spanned<f64>) -> f64 {
        let d = *v.get_ref();
        if !(d.is_finite() && d > 0.0 && d <= 1e4) {
            self.out_of_range(
                "multiaperture.pixel_pitch_lambda_fnum",
                v,
                d,
                "0 < Δ <= 10000",
                format!(
                    "{} is out of range: 0 < Δ <= 10000 (pixel pitch in units of λ·f/#)",
                    Num(d)
                ),
            );
        }
        d
    }

    /// The optional keys of `[multiaperture]`, with their defaults; n, M and Δ
    /// are left at zero for the caller.
    fn optional(&mut self, s: &MultiapertureSection) -> Array {
        let fill_factor = s.fill_factor.as_ref().map_or(1.0, |v| {
            let ff = *v.get_ref();
            if !(ff > 0.0 && ff <= 1.0) {
                self.out_of_range(
                    "multiaperture.fill_factor",
                    v,
                    ff,
                    "0 < fill_factor <= 1",
                    format!(
                        "{} is out of range: 0 < fill_factor <= 1 (area fraction)",
                        Num(ff)
                    ),
                );
            }
            ff
        });
        let snr_db = s.snr_db.as_ref().map_or(40.0, |v| {
            let snr = *v.get_ref();
            if !(snr.is_finite() && (-20.0..=120.0).contains(&snr)) {
                self.out_of_range(
                    "multiaperture.snr_db",
                    v,
                    snr,
                    "-20..=120 dB",
                    format!("{} is out of range: -20..=120 dB", Num(snr)),
                );
            }
            snr
        });
        let light_collection = s.light_collection.as_ref().map(|v| {
            let cv = *v.get_ref();
            if !(cv.is_finite() && cv > 0.0) {
                self.out_of_range(
                    "multiaperture.light_collection",
                    v,
                    cv,
                    "a positive finite number",
                    format!("{cv} must be a positive finite number (default K·M²)"),
                );
            }
            cv
        });
        let samples = s.frequency_samples.as_ref().map_or(4001, |v| {
            let n = *v.get_ref();
            if !(16..=1_000_000).contains(&n) {
                self.out_of_range(
                    "multiaperture.frequency_samples",
                    v,
                    n,
                    "16..=1000000",
                    format!("{n} is out of range: 16..=1000000"),
                );
            }
            n
        });
        Array {
            n: 0,
            magnification: 0.0,
            pitch: 0.0,
            fill_factor,
            snr_db,
            light_collection,
            samples: samples.max(0) as usize,
        }
    }

    /// `[camera]`: the physical reference lens, every number in its range.
    fn camera(&mut self, sec: &Spanned<CameraSection>) -> Option<Camera> {
        let before = self.problems.len();
        let header = self.line(sec);
        let c = sec.get_ref();
        let get = |this: &mut Self, key: &str, v: &Spanned<f64>, lo: f64, hi: f64, unit: &str| {
            let x = *v.get_ref();
            if !(x.is_finite() && x >= lo && x <= hi) {
                let accepted = format!("{lo}..={hi} {unit}");
                this.out_of_range(
                    &format!("camera.{key}"),
                    v,
                    x,
                    accepted.trim_end(),
                    format!("{} is out of range: {accepted}", Num(x)),
                );
            }
            x
        };
        let f = self.required(
            "camera.focal_length_mm",
            &c.focal_length_mm,
            header,
            "add focal_length_mm = 20 (the reference lens)",
        );
        let n = self.required("camera.f_number", &c.f_number, header, "add f_number = 2");
        let lam = self.required(
            "camera.wavelength_nm",
            &c.wavelength_nm,
            header,
            "add wavelength_nm = 550",
        );
        let f = f.map(|v| get(self, "focal_length_mm", v, 1e-3, 1e5, "mm"));
        let n = n.map(|v| get(self, "f_number", v, 0.5, 1000.0, ""));
        let lam = lam.map(|v| get(self, "wavelength_nm", v, 10.0, 1e5, "nm"));
        let coc = c
            .coc_pixels
            .as_ref()
            .map_or(2.0, |v| get(self, "coc_pixels", v, 0.1, 1000.0, "pixels"));
        let near = c
            .near_object_m
            .as_ref()
            .map(|v| get(self, "near_object_m", v, 1e-3, 1e9, "m"));
        let lens_pitch = c
            .lens_pitch_mm
            .as_ref()
            .map(|v| get(self, "lens_pitch_mm", v, 1e-4, 1e5, "mm"));
        (self.problems.len() == before).then_some(Camera {
            focal_length_m: f? * 1e-3,
            f_number: n?,
            wavelength_m: lam? * 1e-9,
            coc_pixels: coc,
            near_object_m: near,
            lens_pitch_m: lens_pitch.map(|p| p * 1e-3),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::parse;

    const BASE: &str = "[multiaperture]\napertures_per_axis = 4\nmagnification = 0.25\npixel_pitch_lambda_fnum = 1.5\n[camera]\nfocal_length_mm = 20\nf_number = 2\nwavelength_nm = 550\n";

    #[test]
    fn lens_pitch_is_optional_and_in_millimetres() {
        let d = parse(BASE, "t").unwrap();
        assert_eq!(d.camera.unwrap().lens_pitch_m, None);
        let d = parse(&format!("{BASE}lens_pitch_mm = 2.5\n"), "t").unwrap();
        let p = d.camera.unwrap().lens_pitch_m.unwrap();
        assert!((p - 2.5e-3).abs() < 1e-15, "{p}");
    }

    #[test]
    fn a_non_positive_lens_pitch_names_the_key_and_line() {
        let e = parse(&format!("{BASE}lens_pitch_mm = 0\n"), "t").unwrap_err();
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].key, "camera.lens_pitch_mm");
        assert_eq!(e[0].line, Some(9));
        assert!(e[0].message.contains("mm"), "{}", e[0].message);
    }
}
