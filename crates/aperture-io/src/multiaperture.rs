//! The multiaperture design file: a TOMBO-style array of K = n² sub-imagers
//! at relative magnification M, analysed against the single full-size
//! aperture with the same pixels (Brady §10.4). Same rules as
//! [`crate::design`]: unknown keys, wrong types and out-of-range values are
//! errors naming the key and the line, all reported at once.

use crate::error::{IoError, Problem};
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
    pub multiaperture: MultiapertureSection,
    /// Optional `[camera]`: the physical reference lens, for the
    /// depth-of-field comparison (Brady eq. 10.3), and the lenslet spacing
    /// for the parallax of `multiaperture simulate --depth`.
    pub camera: Option<CameraSection>,
}

/// `[camera]`: the full-size reference lens in physical units.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Focal length F of the reference (single) aperture, mm.
    pub focal_length_mm: Spanned<f64>,
    /// f-number N (shared by the sub-imagers).
    pub f_number: Spanned<f64>,
    /// Wavelength, nm.
    pub wavelength_nm: Spanned<f64>,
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
    /// Sub-imagers per axis n (K = n²).
    pub apertures_per_axis: Spanned<i64>,
    /// Relative magnification M of each sub-imager, (0, 1].
    pub magnification: Spanned<f64>,
    /// Pixel pitch Δ in units of λ·f/#.
    pub pixel_pitch_lambda_fnum: Spanned<f64>,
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

fn line(text: &str, at: std::ops::Range<usize>) -> usize {
    text[..at.start.min(text.len())].matches('\n').count() + 1
}

/// Reads and validates a multiaperture design file.
///
/// # Errors
/// [`IoError::Read`] when unreadable, [`IoError::Design`] with every problem otherwise.
pub fn load(path: &Path) -> Result<MultiapertureDesign, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::Read {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "multiaperture".into());
    parse(&text, &stem).map_err(|problems| IoError::Design {
        path: path.display().to_string(),
        problems,
    })
}

/// Parses and validates multiaperture design text.
///
/// # Errors
/// Every problem found.
pub fn parse(text: &str, default_name: &str) -> Result<MultiapertureDesign, Vec<Problem>> {
    let raw: MultiapertureFile = toml::from_str(text).map_err(|e| {
        vec![Problem {
            key: "(file)".into(),
            line: e.span().map(|s| line(text, s)),
            message: e.message().trim().to_string()
                + " (a multiaperture design has one [multiaperture] section; see the README)",
        }]
    })?;
    let s = &raw.multiaperture;
    let mut problems = Vec::new();
    let mut bad = |key: &str, span: std::ops::Range<usize>, message: String| {
        problems.push(Problem {
            key: format!("multiaperture.{key}"),
            line: Some(line(text, span)),
            message,
        });
    };
    let n = *s.apertures_per_axis.get_ref();
    if !(1..=1024).contains(&n) {
        bad(
            "apertures_per_axis",
            s.apertures_per_axis.span(),
            format!("{n} is out of range: 1..=1024 sub-imagers per axis"),
        );
    }
    let m = *s.magnification.get_ref();
    if !(m.is_finite() && m > 0.0 && m <= 1.0) {
        bad(
            "magnification",
            s.magnification.span(),
            format!(
                "{m} is out of range: 0 < M <= 1 (sub-imager focal length over the reference's)"
            ),
        );
    }
    let d = *s.pixel_pitch_lambda_fnum.get_ref();
    if !(d.is_finite() && d > 0.0 && d <= 1e4) {
        bad(
            "pixel_pitch_lambda_fnum",
            s.pixel_pitch_lambda_fnum.span(),
            format!("{d} is out of range: 0 < Δ <= 10000 (pixel pitch in units of λ·f/#)"),
        );
    }
    let ff = s
        .fill_factor
        .as_ref()
        .map(|v| (*v.get_ref(), v.span()))
        .unwrap_or((1.0, 0..0));
    if !(ff.0 > 0.0 && ff.0 <= 1.0) {
        bad(
            "fill_factor",
            ff.1,
            format!(
                "{} is out of range: 0 < fill_factor <= 1 (area fraction)",
                ff.0
            ),
        );
    }
    let snr = s
        .snr_db
        .as_ref()
        .map(|v| (*v.get_ref(), v.span()))
        .unwrap_or((40.0, 0..0));
    if !(snr.0.is_finite() && (-20.0..=120.0).contains(&snr.0)) {
        bad(
            "snr_db",
            snr.1,
            format!("{} is out of range: -20..=120 dB", snr.0),
        );
    }
    let c = s
        .light_collection
        .as_ref()
        .map(|v| (*v.get_ref(), v.span()));
    if let Some((cv, sp)) = &c {
        if !(cv.is_finite() && *cv > 0.0) {
            bad(
                "light_collection",
                sp.clone(),
                format!("{cv} must be a positive finite number (default K·M²)"),
            );
        }
    }
    let samples = s
        .frequency_samples
        .as_ref()
        .map(|v| (*v.get_ref(), v.span()))
        .unwrap_or((4001, 0..0));
    if !(16..=1_000_000).contains(&samples.0) {
        bad(
            "frequency_samples",
            samples.1,
            format!("{} is out of range: 16..=1000000", samples.0),
        );
    }
    let camera = raw.camera.as_ref().and_then(|c| {
        let mut ok = true;
        let mut get = |key: &str, v: &Spanned<f64>, lo: f64, hi: f64, unit: &str| {
            let x = *v.get_ref();
            if !(x.is_finite() && x >= lo && x <= hi) {
                problems.push(Problem {
                    key: format!("camera.{key}"),
                    line: Some(line(text, v.span())),
                    message: format!("{x} is out of range: {lo}..={hi} {unit}"),
                });
                ok = false;
            }
            x
        };
        let f = get("focal_length_mm", &c.focal_length_mm, 1e-3, 1e5, "mm");
        let n = get("f_number", &c.f_number, 0.5, 1000.0, "");
        let lam = get("wavelength_nm", &c.wavelength_nm, 10.0, 1e5, "nm");
        let coc = c
            .coc_pixels
            .as_ref()
            .map_or(2.0, |v| get("coc_pixels", v, 0.1, 1000.0, "pixels"));
        let near = c
            .near_object_m
            .as_ref()
            .map(|v| get("near_object_m", v, 1e-3, 1e9, "m"));
        let lens_pitch = c
            .lens_pitch_mm
            .as_ref()
            .map(|v| get("lens_pitch_mm", v, 1e-4, 1e5, "mm"));
        ok.then_some(Camera {
            focal_length_m: f * 1e-3,
            f_number: n,
            wavelength_m: lam * 1e-9,
            coc_pixels: coc,
            near_object_m: near,
            lens_pitch_m: lens_pitch.map(|p| p * 1e-3),
        })
    });
    if !problems.is_empty() {
        return Err(problems);
    }
    let system = MultiApertureSystem::new(n as usize, m, d)
        .and_then(|sys| sys.with_fill_factor(ff.0))
        .and_then(|sys| sys.with_light_collection(c.map(|v| v.0)))
        .map_err(|e| {
            vec![Problem {
                key: "multiaperture".into(),
                line: None,
                message: e.to_string(),
            }]
        })?;
    Ok(MultiapertureDesign {
        name: raw.name.clone().unwrap_or_else(|| default_name.to_string()),
        system,
        snr_db: snr.0,
        samples: samples.0 as usize,
        camera,
    })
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
