//! Range checks of the CASSI design file (see [`crate::cassi`]).

use crate::cassi::{BandsSpec, CassiDesign, CassiFile, MaskSpec, NoiseSpec, MAX_BANDS};
use crate::error::Diagnostic;
use aperture::noise::NoiseModel;
use aperture_cassi::operator::Architecture;
use std::path::Path;
use toml::Spanned;

pub(crate) struct Check<'a> {
    text: &'a str,
    pub(crate) problems: Vec<Diagnostic>,
}

impl<'a> Check<'a> {
    pub(crate) fn new(text: &'a str, problems: Vec<Diagnostic>) -> Self {
        Check { text, problems }
    }

    fn line<T>(&self, v: &Spanned<T>) -> Option<usize> {
        Some(crate::schema::line_of(self.text, v.span().start))
    }

    fn range<T>(
        &mut self,
        key: &str,
        at: &Spanned<T>,
        value: impl std::fmt::Display,
        accepted: &str,
        why: &str,
    ) {
        let line = self.line(at);
        self.problems.push(Diagnostic::out_of_range(
            key,
            line,
            &value,
            accepted,
            format!("{value} is out of range: {accepted} ({why})"),
        ));
    }

    fn int(
        &mut self,
        key: &str,
        v: &Option<Spanned<i64>>,
        default: i64,
        lo: i64,
        hi: i64,
        why: &str,
    ) -> usize {
        let Some(s) = v else { return default as usize };
        let n = *s.get_ref();
        if !(lo..=hi).contains(&n) {
            self.range(key, s, n, &format!("{lo}..={hi}"), why);
            return default as usize;
        }
        n as usize
    }

    fn bands(&mut self, v: &Spanned<BandsSpec>) -> Option<Vec<f64>> {
        let line = self.line(v);
        let result = match v.get_ref() {
            BandsSpec::Range { start, stop, count } => {
                if !(count.fract() == 0.0 && (1.0..=MAX_BANDS as f64).contains(count)) {
                    self.range(
                        "cassi.bands_nm.count",
                        v,
                        count,
                        &format!("a whole number 1..={MAX_BANDS}"),
                        "number of bands",
                    );
                    return None;
                }
                aperture_cassi::cube::linspace_bands(*start, *stop, *count as usize)
            }
            BandsSpec::Other(other) => {
                self.problems.push(Diagnostic::invalid(
                    "cassi.bands_nm",
                    line,
                    format!(
                        "{other} is not a band list: give {{ start = 450, stop = 650, count = 28 }} \
                         (centres in nm, ends included) or a list of centres in nm"
                    ),
                ));
                return None;
            }
            BandsSpec::List(list) => {
                if list.len() > MAX_BANDS {
                    self.range(
                        "cassi.bands_nm",
                        v,
                        list.len(),
                        &format!("1..={MAX_BANDS} bands"),
                        "number of bands",
                    );
                    return None;
                }
                aperture_cassi::cube::check_bands(list).map(|_| list.clone())
            }
        };
        match result {
            Ok(b) => Some(b),
            Err(e) => {
                self.problems
                    .push(Diagnostic::invalid("cassi.bands_nm", line, e.to_string()));
                None
            }
        }
    }

    fn architecture(&mut self, v: &Option<Spanned<String>>) -> Architecture {
        let Some(s) = v else {
            return Architecture::SingleDisperser;
        };
        match s.get_ref().as_str() {
            "single-disperser" | "sd" | "sd-cassi" => Architecture::SingleDisperser,
            "dual-disperser" | "dd" | "dd-cassi" => Architecture::DualDisperser,
            other => {
                let line = self.line(s);
                self.problems.push(Diagnostic::invalid(
                    "cassi.architecture",
                    line,
                    format!("{other:?} is not an architecture: use \"single-disperser\" or \"dual-disperser\""),
                ));
                Architecture::SingleDisperser
            }
        }
    }

    fn mask(&mut self, sec: Option<&Spanned<crate::cassi::MaskSection>>, base: &Path) -> MaskSpec {
        let Some(sec) = sec else {
            return MaskSpec::Random { fill: 0.5, seed: 1 };
        };
        let m = sec.get_ref();
        let kind = m
            .kind
            .as_ref()
            .map(|k| k.get_ref().as_str())
            .unwrap_or(if m.file.is_some() { "file" } else { "random" });
        match kind {
            "random" => {
                let fill = m.fill.as_ref().map_or(0.5, |f| {
                    let v = *f.get_ref();
                    if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                        self.range(
                            "cassi.mask.fill",
                            f,
                            v,
                            "0 < fill <= 1",
                            "fraction of open mask pixels",
                        );
                    }
                    v
                });
                let seed =
                    self.int("cassi.mask.seed", &m.seed, 1, 0, i64::MAX, "random seed") as u64;
                MaskSpec::Random { fill, seed }
            }
            "file" => match &m.file {
                Some(f) => MaskSpec::File(base.join(f.get_ref())),
                None => {
                    let line = self.line(sec);
                    self.problems.push(Diagnostic::missing(
                        "cassi.mask.file",
                        line,
                        "kind = \"file\" needs file = \"mask.npy\" (or a PNG)",
                    ));
                    MaskSpec::Random { fill: 0.5, seed: 1 }
                }
            },
            other => {
                let line = m.kind.as_ref().and_then(|k| self.line(k));
                self.problems.push(Diagnostic::invalid(
                    "cassi.mask.kind",
                    line,
                    format!("{other:?} is not a mask kind: use \"random\" or \"file\""),
                ));
                MaskSpec::Random { fill: 0.5, seed: 1 }
            }
        }
    }

    fn noise(&mut self, sec: Option<&Spanned<crate::cassi::NoiseSection>>) -> NoiseSpec {
        let Some(sec) = sec else {
            return NoiseSpec::None;
        };
        let n = sec.get_ref();
        let seed = self.int("cassi.noise.seed", &n.seed, 7, 0, i64::MAX, "random seed") as u64;
        if let (Some(s), Some(_)) = (&n.snr_db, &n.full_well_e) {
            let line = self.line(s);
            self.problems.push(Diagnostic::invalid("cassi.noise.snr_db", line, "give either snr_db or the photon model (full_well_e, read_noise_e, bits), not both"));
        }
        if let Some(s) = &n.snr_db {
            let v = *s.get_ref();
            if !(v.is_finite() && (-20.0..=200.0).contains(&v)) {
                self.range(
                    "cassi.noise.snr_db",
                    s,
                    v,
                    "-20..=200 dB",
                    "signal-to-noise ratio",
                );
            }
            return NoiseSpec::Snr { snr_db: v, seed };
        }
        let Some(fw) = &n.full_well_e else {
            return NoiseSpec::None;
        };
        let read = n.read_noise_e.as_ref().map_or(0.0, |v| *v.get_ref());
        let bits = self.int("cassi.noise.bits", &n.bits, 12, 1, 32, "ADC bit depth") as u32;
        let full_scale = n.full_scale.as_ref().map_or(0.8, |f| {
            let v = *f.get_ref();
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                self.range(
                    "cassi.noise.full_scale",
                    f,
                    v,
                    "0 < full_scale <= 1",
                    "peak signal over the full well",
                );
            }
            v
        });
        match NoiseModel::new(*fw.get_ref(), read, bits, seed) {
            Ok(model) => NoiseSpec::Detector { model, full_scale },
            Err(e) => {
                let line = self.line(fw);
                self.problems
                    .push(Diagnostic::invalid("cassi.noise", line, e.to_string()));
                NoiseSpec::None
            }
        }
    }

    fn optics(
        &mut self,
        sec: Option<&Spanned<crate::cassi::OpticsSection>>,
    ) -> Option<aperture_cassi::blur::OpticsSpec> {
        let sec = sec?;
        let o = sec.get_ref();
        let header = self.line(sec);
        let req = |c: &mut Self, key: &str, v: &Option<Spanned<f64>>, eg: &str| match v {
            Some(x) => Some(*x.get_ref()),
            None => {
                c.problems.push(Diagnostic::missing(
                    key,
                    header,
                    format!("[cassi.optics] needs {eg}"),
                ));
                None
            }
        };
        let f_number = req(self, "cassi.optics.f_number", &o.f_number, "f_number = 4");
        let pitch = req(
            self,
            "cassi.optics.pixel_pitch_um",
            &o.pixel_pitch_um,
            "pixel_pitch_um = 5",
        );
        let val = |v: &Option<Spanned<f64>>, d: f64| v.as_ref().map_or(d, |x| *x.get_ref());
        let kernel_px = self.int(
            "cassi.optics.kernel_px",
            &o.kernel_px,
            0,
            0,
            49,
            "odd kernel width in pixels, 0 for automatic",
        );
        let spec = aperture_cassi::blur::OpticsSpec {
            f_number: f_number?,
            pixel_pitch_um: pitch?,
            defocus_waves: val(&o.defocus_waves, 0.0),
            spherical_rms_waves: val(&o.spherical_rms_waves, 0.0),
            reference_nm: val(&o.reference_nm, 550.0),
            kernel_px,
        };
        if let Err(e) = spec.validate() {
            self.problems.push(Diagnostic::invalid(
                "cassi.optics",
                header,
                format!("cassi.{e}"),
            ));
            return None;
        }
        Some(spec)
    }

    pub(crate) fn design(
        &mut self,
        raw: &CassiFile,
        default_name: &str,
        base: &Path,
    ) -> Option<CassiDesign> {
        let Some(sec) = raw.cassi.as_ref() else {
            self.problems.push(Diagnostic::missing("cassi", None, "missing [cassi] section: add [cassi] with bands_nm = { start = 450, stop = 650, count = 28 }"));
            return None;
        };
        let header = self.line(sec);
        let s = sec.get_ref();
        let bands = match &s.bands_nm {
            Some(b) => self.bands(b),
            None => {
                self.problems.push(Diagnostic::missing("cassi.bands_nm", header, "add bands_nm = { start = 450, stop = 650, count = 28 } (or a list of centres in nm)"));
                None
            }
        };
        let architecture = self.architecture(&s.architecture);
        let dispersion_px = self.int(
            "cassi.dispersion_px_per_band",
            &s.dispersion_px_per_band,
            2,
            1,
            64,
            "whole detector pixels per band, >= 1 (a negative dispersion mirrors the cube: flip it instead)",
        );
        let shots = self.int("cassi.shots", &s.shots, 1, 1, 64, "one mask per shot");
        let rows = self.int(
            "cassi.rows",
            &s.rows,
            256,
            8,
            8192,
            "rows of the synthetic cubes",
        );
        let cols = self.int(
            "cassi.columns",
            &s.columns,
            256,
            12,
            8192,
            "columns of the synthetic cubes",
        );
        let detector_columns = s.detector_columns.as_ref().map(|_| {
            self.int(
                "cassi.detector_columns",
                &s.detector_columns,
                1,
                1,
                1 << 20,
                "detector width in pixels",
            )
        });
        let mask = self.mask(s.mask.as_ref(), base);
        let noise = self.noise(s.noise.as_ref());
        let optics = self.optics(s.optics.as_ref());
        let bands_nm = bands?;
        let design = CassiDesign {
            name: raw.name.clone().unwrap_or_else(|| default_name.to_string()),
            architecture,
            bands_nm,
            dispersion_px,
            shots,
            rows,
            cols,
            detector_columns,
            mask,
            noise,
            optics,
        };
        if let Err(e) = design.check_cube("design", rows, cols, design.bands_nm.len()) {
            let line = s.detector_columns.as_ref().and_then(|d| self.line(d));
            self.problems.push(Diagnostic::invalid(
                "cassi.detector_columns",
                line,
                e.to_string(),
            ));
        }
        Some(design)
    }
}

#[cfg(test)]
mod tests {
    use crate::cassi::{parse, MaskSpec, NoiseSpec};
    use std::path::Path;

    #[test]
    fn a_full_design_parses_and_bad_keys_are_named() {
        let text = "[cassi]\narchitecture = \"dual-disperser\"\nbands_nm = { start = 450, stop = 650, count = 28 }\ndispersion_px_per_band = 1\n[cassi.mask]\nfill = 0.4\nseed = 3\n[cassi.noise]\nsnr_db = 30\n";
        let d = parse(text, "x", Path::new(".")).unwrap();
        assert_eq!(d.bands_nm.len(), 28);
        assert_eq!(d.dispersion_px, 1);
        assert_eq!(d.mask, MaskSpec::Random { fill: 0.4, seed: 3 });
        assert!(matches!(d.noise, NoiseSpec::Snr { snr_db, .. } if snr_db == 30.0));
        let list = parse("[cassi]\nbands_nm = [500, 550, 600]\n", "x", Path::new(".")).unwrap();
        assert_eq!(list.bands_nm, vec![500.0, 550.0, 600.0]);
        let bad = parse("[cassi]\nbands_nm = [500, 550]\ndispersion_px_per_band = -2\n[cassi.mask]\nfil = 0.5\n", "x", Path::new(".")).unwrap_err();
        let text_all: Vec<String> = bad.iter().map(|d| d.to_string()).collect();
        assert!(
            text_all
                .iter()
                .any(|t| t.contains("line 3: cassi.dispersion_px_per_band")),
            "{text_all:?}"
        );
        assert!(
            text_all.iter().any(|t| t.contains("did you mean `fill`")),
            "{text_all:?}"
        );
        let wide = parse("[cassi]\nbands_nm = { start = 450, stop = 650, count = 100 }\ndetector_columns = 300\n", "x", Path::new(".")).unwrap_err();
        assert!(
            wide[0].to_string().contains("cassi.detector_columns"),
            "{:?}",
            wide
        );
        let optics = parse("[cassi]\nbands_nm = [500, 600]\n[cassi.optics]\nf_number = 4\npixel_pitch_um = 5\ndefocus_waves = 0.5\n", "x", Path::new(".")).unwrap();
        let o = optics.optics.unwrap();
        assert_eq!(
            (
                o.f_number,
                o.pixel_pitch_um,
                o.defocus_waves,
                o.reference_nm
            ),
            (4.0, 5.0, 0.5, 550.0)
        );
        let bad_optics = parse(
            "[cassi]\nbands_nm = [500, 600]\n[cassi.optics]\nf_number = -4\n",
            "x",
            Path::new("."),
        )
        .unwrap_err();
        let all: Vec<String> = bad_optics.iter().map(|d| d.to_string()).collect();
        assert!(
            all.iter()
                .any(|t| t.contains("cassi.optics.pixel_pitch_um")),
            "{all:?}"
        );
        assert!(parse("[cassi]\n", "x", Path::new(".")).unwrap_err()[0]
            .to_string()
            .contains("cassi.bands_nm"));
    }
}
