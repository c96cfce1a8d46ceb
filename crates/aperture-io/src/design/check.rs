//! The range checks of the design file's sections, one method per section:
//! `[optics]` (spectrum, focal length, f-number), `[pupil]` (the aperture
//! shape), `[sampling]`, `[detector]` and `[analysis]`. Each records its
//! problems in the shared [`Ctx`] and returns a usable stand-in value when a
//! key is bad, so that the sections after it are still checked.

use super::{
    read_map, AnalysisSection, Ctx, DetectorSection, OpticsSection, PupilSection, SamplingSection,
    DEFAULT_PADDING, DEFAULT_PUPIL_SAMPLES,
};
use crate::error::{Diagnostic, Num};
use aperture::detector::Detector;
use aperture::fft::Precision;
use aperture::pupil::{Aperture, SampledMap};
use aperture::system::Spectrum;
use std::path::Path;
use toml::Spanned;

/// Wavelengths the design file accepts, nm: EUV (13.5 nm) to THz (1 mm) with
/// room on both sides; the scalar model's limits are the user's to judge,
/// but a value outside these is a unit slip.
const WAVELENGTH_NM: std::ops::RangeInclusive<f64> = 1.0..=1e7;
/// [`WAVELENGTH_NM`] as the errors state it.
const WAVELENGTH_RANGE: &str = "1 to 1e7 nm (1 nm to 10 mm)";

/// The checked `[optics]`, SI units.
pub(super) struct Optics {
    /// Wavelengths, weights and the reference wavelength.
    pub spectrum: Spectrum,
    /// Focal length (m).
    pub focal_length_m: f64,
    /// f-number.
    pub f_number: f64,
}

impl Ctx<'_> {
    /// A wavelength in nm within [`WAVELENGTH_NM`].
    fn wavelength_nm(&mut self, key: &str, v: &Spanned<f64>) -> f64 {
        let ok = WAVELENGTH_NM.contains(v.get_ref());
        self.range(key, v, ok, WAVELENGTH_RANGE)
    }

    /// `[optics]`: one of `wavelength_nm` / `wavelengths_nm` (+ `weights`),
    /// `reference_wavelength_nm`, `focal_length_mm`, `f_number`.
    pub(super) fn optics(&mut self, section: Option<&Spanned<OpticsSection>>) -> Optics {
        let Some(s) = section else {
            self.missing(
                "optics",
                None,
                "missing [optics] section: add [optics] with wavelength_nm, focal_length_mm and f_number",
            );
            return Optics {
                spectrum: Spectrum::mono(550e-9),
                focal_length_m: 0.05,
                f_number: 2.0,
            };
        };
        let o = s.get_ref();
        let header = self.at(s);
        let mut spectrum = self.spectrum(o, header);
        if let Some(r) = &o.reference_wavelength_nm {
            spectrum.reference_m = self.wavelength_nm("optics.reference_wavelength_nm", r) * 1e-9;
        }
        let required = |c: &mut Self, key: &str, v: &Option<Spanned<f64>>, fix: &str| match v {
            Some(v) => c.within(&format!("optics.{key}"), v, 1e-3, 1e7, "mm (1 µm to 10 km)"),
            None => {
                c.missing(&format!("optics.{key}"), header, fix);
                f64::NAN
            }
        };
        let focal_length_m = required(
            self,
            "focal_length_mm",
            &o.focal_length_mm,
            "missing focal length: add focal_length_mm = 50",
        ) * 1e-3;
        // N = F/D ≥ 0.5: in air the image-space NA = 1/(2N) cannot exceed 1
        // (and the scalar model is already optimistic well before that)
        let f_number = match &o.f_number {
            Some(v) => self.range(
                "optics.f_number",
                v,
                (0.5..=1e4).contains(v.get_ref()),
                "0.5 to 10000 (N ≥ 0.5: NA = 1/(2N) ≤ 1 in air)",
            ),
            None => required(
                self,
                "f_number",
                &None,
                "missing f-number: add f_number = 2.8",
            ),
        };
        Optics {
            spectrum,
            focal_length_m,
            f_number,
        }
    }

    /// The spectrum of `[optics]`: one wavelength, or several with weights.
    fn spectrum(&mut self, o: &OpticsSection, header: Option<usize>) -> Spectrum {
        match (&o.wavelength_nm, &o.wavelengths_nm) {
            (Some(w), None) => {
                if let Some(ws) = &o.weights {
                    self.invalid(
                        "optics.weights",
                        ws,
                        "weights go with wavelengths_nm, not wavelength_nm".into(),
                    );
                }
                Spectrum::mono(self.wavelength_nm("optics.wavelength_nm", w) * 1e-9)
            }
            (None, Some(ws)) => self.weighted_spectrum(ws, o.weights.as_ref()),
            (Some(w), Some(_)) => {
                self.invalid(
                    "optics.wavelength_nm",
                    w,
                    "give either wavelength_nm or wavelengths_nm, not both".into(),
                );
                Spectrum::mono(550e-9)
            }
            (None, None) => {
                let line = o.focal_length_mm.as_ref().map_or(header, |f| self.at(f));
                self.missing(
                    "optics.wavelength_nm",
                    line,
                    "missing wavelength: add wavelength_nm = 550 (or wavelengths_nm = [...])",
                );
                Spectrum::mono(550e-9)
            }
        }
    }

    /// `wavelengths_nm` with its optional `weights` (default all 1).
    fn weighted_spectrum(
        &mut self,
        ws: &Spanned<Vec<f64>>,
        weights: Option<&Spanned<Vec<f64>>>,
    ) -> Spectrum {
        let lam: Vec<f64> = ws.get_ref().clone();
        if lam.is_empty() {
            self.invalid(
                "optics.wavelengths_nm",
                ws,
                "is empty: give at least one wavelength in nm".into(),
            );
        }
        for l in &lam {
            if !(WAVELENGTH_NM.contains(l)) {
                let line = self.at(ws);
                self.push(Diagnostic::out_of_range(
                    "optics.wavelengths_nm",
                    line,
                    l,
                    WAVELENGTH_RANGE,
                    format!(
                        "{} is out of range: every wavelength in {WAVELENGTH_RANGE}",
                        Num(*l)
                    ),
                ));
            }
        }
        let weights = match weights {
            Some(wt) => {
                if wt.get_ref().len() != lam.len() {
                    self.invalid(
                        "optics.weights",
                        wt,
                        format!(
                            "{} weights for {} wavelengths: give one weight per wavelength",
                            wt.get_ref().len(),
                            lam.len()
                        ),
                    );
                }
                for v in wt.get_ref() {
                    if !(v.is_finite() && *v > 0.0) {
                        let line = self.at(wt);
                        self.push(Diagnostic::out_of_range(
                            "optics.weights",
                            line,
                            v,
                            "positive finite weights",
                            format!("{v} must be a positive finite weight"),
                        ));
                    }
                }
                wt.get_ref().clone()
            }
            None => vec![1.0; lam.len()],
        };
        let lam_m: Vec<f64> = lam.iter().map(|l| l * 1e-9).collect();
        if weights.len() == lam_m.len() && !lam_m.is_empty() {
            Spectrum::weighted(lam_m, weights)
        } else {
            Spectrum::mono(550e-9)
        }
    }

    /// `[pupil]`'s shape and the key each shape needs.
    pub(super) fn aperture(&mut self, section: &Spanned<PupilSection>, base: &Path) -> Aperture {
        let p = section.get_ref();
        let Some(shape) = &p.shape else {
            let line = self.at(section);
            self.missing(
                "pupil.shape",
                line,
                "missing shape: add shape = \"circle\" (or annulus, square, rectangle, mask)",
            );
            return Aperture::Circle;
        };
        match shape.get_ref().as_str() {
            "circle" => Aperture::Circle,
            "square" => Aperture::Square,
            "annulus" => match &p.obscuration {
                Some(e) => {
                    let v = *e.get_ref();
                    Aperture::Annulus {
                        obscuration: self.range(
                            "pupil.obscuration",
                            e,
                            (0.0..1.0).contains(&v),
                            "0 <= obscuration < 1 (inner / outer radius)",
                        ),
                    }
                }
                None => {
                    let line = self.at(shape);
                    self.missing(
                        "pupil.obscuration",
                        line,
                        "an annulus needs obscuration = 0.3 (inner / outer radius, in [0, 1))",
                    );
                    Aperture::Circle
                }
            },
            "rectangle" => match &p.aspect {
                Some(a) => {
                    let v = *a.get_ref();
                    Aperture::Rectangle {
                        aspect: self.range(
                            "pupil.aspect",
                            a,
                            v > 0.0 && v <= 1.0,
                            "0 < aspect <= 1 (height / width)",
                        ),
                    }
                }
                None => {
                    let line = self.at(shape);
                    self.missing(
                        "pupil.aspect",
                        line,
                        "a rectangle needs aspect = height / width in (0, 1]",
                    );
                    Aperture::Square
                }
            },
            "mask" => self.mask(shape, p.file.as_ref(), base),
            other => {
                self.invalid(
                    "pupil.shape",
                    shape,
                    format!(
                        "\"{other}\" is not a shape: use circle, annulus, square, rectangle or mask"
                    ),
                );
                Aperture::Circle
            }
        }
    }

    /// `shape = "mask"`: the transmission map of `file`, values in [0, 1].
    fn mask(
        &mut self,
        shape: &Spanned<String>,
        file: Option<&Spanned<String>>,
        base: &Path,
    ) -> Aperture {
        let Some(f) = file else {
            let line = self.at(shape);
            self.missing(
                "pupil.file",
                line,
                "a mask needs file = \"mask.png\" (or .npy), values 0..1",
            );
            return Aperture::Circle;
        };
        match read_map(base, f.get_ref()) {
            Ok(data) => {
                if data.iter().any(|v| !v.is_finite() || *v < 0.0 || *v > 1.0) {
                    self.invalid("pupil.file", f, "the mask holds values outside [0, 1] or non-finite ones; transmissions must be in [0, 1] (PNG: 0..255 or 0..65535 maps to 0..1)".into());
                } else if data.iter().all(|v| *v == 0.0) {
                    self.invalid(
                        "pupil.file",
                        f,
                        "the mask transmits nothing (all zeros)".into(),
                    );
                }
                Aperture::Mask(SampledMap { data })
            }
            Err(e) => {
                self.invalid("pupil.file", f, e.to_string());
                Aperture::Circle
            }
        }
    }

    /// `[sampling]`: samples across the pupil, the padding Q and the FFT precision.
    pub(super) fn sampling(
        &mut self,
        section: Option<&SamplingSection>,
    ) -> (usize, f64, Precision) {
        let (mut n, mut q) = (DEFAULT_PUPIL_SAMPLES, DEFAULT_PADDING);
        let mut precision = Precision::F64;
        let Some(s) = section else {
            return (n, q, precision);
        };
        if let Some(ps) = &s.pupil_samples {
            let v = *ps.get_ref();
            if !(8..=16384).contains(&v) {
                let line = self.at(ps);
                self.push(Diagnostic::out_of_range(
                    "sampling.pupil_samples",
                    line,
                    v,
                    "8 <= pupil_samples <= 16384",
                    format!(
                        "{v} is out of range: 8 <= pupil_samples <= 16384 (256 is a good start)"
                    ),
                ));
            } else {
                n = v as usize;
            }
        }
        if let Some(pd) = &s.padding {
            let v = *pd.get_ref();
            q = self.range(
                "sampling.padding",
                pd,
                (1.0..=64.0).contains(&v),
                "1 <= padding (Q) <= 64; Q >= 2 Nyquist-samples the PSF",
            );
        }
        if let Some(p) = &s.precision {
            let v = p.get_ref();
            match Precision::parse(v) {
                Some(parsed) => precision = parsed,
                None => self.invalid(
                    "sampling.precision",
                    p,
                    format!(
                        "precision = \"{v}\" is not a precision: use \"f64\" (default) or \"f32\""
                    ),
                ),
            }
        }
        (n, q, precision)
    }

    /// `[detector]`: pixel pitch and fill factor.
    pub(super) fn detector(&mut self, section: &Spanned<DetectorSection>) -> Detector {
        let d = section.get_ref();
        let pitch = match &d.pixel_pitch_um {
            Some(p) => self.within("detector.pixel_pitch_um", p, 1e-3, 1e5, "µm") * 1e-6,
            None => {
                let line = self.at(section);
                self.missing(
                    "detector.pixel_pitch_um",
                    line,
                    "a [detector] needs pixel_pitch_um = 3.45",
                );
                f64::NAN
            }
        };
        let ff = match &d.fill_factor {
            Some(f) => {
                let v = *f.get_ref();
                self.range(
                    "detector.fill_factor",
                    f,
                    v > 0.0 && v <= 1.0,
                    "0 < fill_factor <= 1 (area fraction)",
                )
            }
            None => 1.0,
        };
        Detector {
            pixel_pitch_m: pitch,
            fill_factor: ff,
        }
    }

    /// `[analysis]`: the through-focus MTF frequencies (cycles/m); default
    /// 0.1, 0.25 and 0.5 of the incoherent cutoff 1/(λ·N).
    pub(super) fn analysis(
        &mut self,
        section: Option<&AnalysisSection>,
        optics: &Optics,
    ) -> Vec<f64> {
        let cutoff = 1.0 / (optics.spectrum.reference_m * optics.f_number);
        let defaults = vec![0.1 * cutoff, 0.25 * cutoff, 0.5 * cutoff];
        let Some(fs) = section.and_then(|a| a.mtf_frequencies_cyc_per_mm.as_ref()) else {
            return defaults;
        };
        let mut freqs = Vec::new();
        for f in fs.get_ref() {
            if !(f.is_finite() && *f >= 0.0) {
                let line = self.at(fs);
                self.push(Diagnostic::out_of_range(
                    "analysis.mtf_frequencies_cyc_per_mm",
                    line,
                    f,
                    "finite frequencies >= 0 in cycles/mm",
                    format!("{f} must be a finite frequency >= 0 in cycles/mm"),
                ));
            } else {
                freqs.push(f * 1e3);
            }
        }
        freqs
    }
}
