//! The `[edof]` section of a design file: the settings of the digital-EDOF
//! study run by `aperture edof` (after Cossairt, Gupta & Nayar 2013).
//!
//! The lens is the design's own `[optics]` (focal length, f-number,
//! wavelength); the section says where the lens is focused, the object range
//! to cover, the detector noise, the scene, the restoration prior, which
//! designs to compare and the noise-regime sweep. Every key is optional; the
//! defaults are the acceptance case (a range reaching ±2 waves
//! of W20 about a 2 m focus, 20 000 e⁻ full well, 3 e⁻ read noise, 12 bits).
//! Paths are relative to the design file.

use crate::error::{Num, Problem};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// `[edof]` as written.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct EdofSection {
    /// Focus distance of the lens (m); default the harmonic mean of
    /// `near_m` and `far_m` when both are given, else 2 m.
    pub focus_m: Option<Spanned<f64>>,
    /// Near end of the object range (m).
    pub near_m: Option<Spanned<f64>>,
    /// Far end of the object range (m).
    pub far_m: Option<Spanned<f64>>,
    /// Defocus W20 at the ends of the range, waves (the range is
    /// `W20 ∈ [−w, +w]` about the focus); used when `near_m`/`far_m` are not
    /// given; default 2.
    pub w20_range_waves: Option<Spanned<f64>>,
    /// Object distances sampled over the range (default 9).
    pub distances: Option<Spanned<i64>>,
    /// PSNR threshold (dB) of the "range above threshold" figure (default 25).
    pub threshold_db: Option<Spanned<f64>>,
    /// Full well (e⁻) at the design f-number (default 20000).
    pub full_well_e: Option<Spanned<f64>>,
    /// Read noise (e⁻ rms, default 3).
    pub read_noise_e: Option<Spanned<f64>>,
    /// ADC bits (default 12).
    pub bits: Option<Spanned<i64>>,
    /// Noise seed (default 1).
    pub seed: Option<Spanned<i64>>,
    /// Scene image (PNG/TIFF/.npy), relative to the design file.
    pub scene: Option<Spanned<String>>,
    /// Synthetic target when no scene image is given (default `siemens_star`).
    pub target: Option<Spanned<String>>,
    /// Side of the centred square crop of the scene (default: whole image).
    pub scene_size: Option<Spanned<i64>>,
    /// Wiener signal prior: `scene_spectrum` (default) or `power_law`.
    pub prior: Option<Spanned<String>>,
    /// Designs to compare (default `["clear", "stopped", "stopped_optimal",
    /// "cubic", "log_asphere"]`; `design` adds the file's own pupil).
    pub designs: Option<Spanned<Vec<String>>>,
    /// Circle of confusion (µm) that sets the stopped-down f-number
    /// (default the Airy diameter 2.44·λ·N at the design f-number).
    pub coc_um: Option<Spanned<f64>>,
    /// Cubic strength: `[min, max]` waves to search, or one value to fix
    /// (default `[1, 30]`).
    pub cubic_alpha_waves: Option<Spanned<Vec<f64>>>,
    /// Log-asphere designed half-range in waves of W20: `[min, max]` to
    /// search, or one value (default `[0.5, 6]`: with box pixels the best designed half-range can reach twice the object range's).
    pub log_asphere_span_waves: Option<Spanned<Vec<f64>>>,
    /// Candidates per searched parameter (default 9).
    pub optimise_steps: Option<Spanned<i64>>,
    /// Full wells of the noise-regime sweep (e⁻; default 100, 1000, 10000, 100000).
    pub regimes_full_well_e: Option<Spanned<Vec<f64>>>,
    /// Read noises of the sweep (e⁻; default 1, 3, 10, 20).
    pub regimes_read_noise_e: Option<Spanned<Vec<f64>>>,
    /// Re-choose each searched parameter (cubic α, log-asphere range,
    /// stopped f-number) per regime among its grid candidates (default true).
    pub regimes_reoptimise: Option<Spanned<bool>>,
}

/// Where the object range comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EdofRange {
    /// Explicit ends (m); `far_m` may be infinite.
    Distances {
        /// Near end (m).
        near_m: f64,
        /// Far end (m).
        far_m: f64,
    },
    /// `W20 ∈ [−w, +w]` about the focus.
    W20 {
        /// Half-range w (waves).
        waves: f64,
    },
}

/// The validated `[edof]` settings.
#[derive(Debug, Clone, PartialEq)]
pub struct EdofSettings {
    /// Focus distance (m), `None` for the default.
    pub focus_m: Option<f64>,
    /// The object range.
    pub range: EdofRange,
    /// Distances sampled.
    pub distances: usize,
    /// PSNR threshold (dB).
    pub threshold_db: f64,
    /// Full well (e⁻).
    pub full_well_e: f64,
    /// Read noise (e⁻).
    pub read_noise_e: f64,
    /// ADC bits.
    pub bits: u32,
    /// Seed.
    pub seed: u64,
    /// Scene image path, resolved against the design file's folder.
    pub scene: Option<PathBuf>,
    /// Synthetic target name.
    pub target: String,
    /// Crop side.
    pub scene_size: Option<usize>,
    /// `scene_spectrum` or `power_law`.
    pub prior: String,
    /// Design kinds, in order.
    pub designs: Vec<String>,
    /// Circle of confusion (m), `None` for the Airy default.
    pub coc_m: Option<f64>,
    /// Cubic search interval (waves); equal ends fix it.
    pub cubic_alpha_waves: (f64, f64),
    /// Log-asphere half-range interval (waves).
    pub log_asphere_span_waves: (f64, f64),
    /// Candidates per searched parameter.
    pub optimise_steps: usize,
    /// Regime sweep: full wells (e⁻); empty skips the sweep.
    pub regimes_full_well_e: Vec<f64>,
    /// Regime sweep: read noises (e⁻); empty skips the sweep.
    pub regimes_read_noise_e: Vec<f64>,
    /// Re-choose the searched parameters per regime.
    pub regimes_reoptimise: bool,
}

/// The design kinds the study knows.
pub const DESIGN_KINDS: [&str; 6] = [
    "clear",
    "stopped",
    "stopped_optimal",
    "cubic",
    "log_asphere",
    "design",
];

/// Synthetic targets accepted by `target`.
pub const TARGETS: [&str; 4] = ["siemens_star", "slanted_edge", "bars", "points"];

impl Default for EdofSettings {
    fn default() -> Self {
        EdofSettings {
            focus_m: None,
            range: EdofRange::W20 { waves: 2.0 },
            distances: 9,
            threshold_db: 25.0,
            full_well_e: 20_000.0,
            read_noise_e: 3.0,
            bits: 12,
            seed: 1,
            scene: None,
            target: "siemens_star".into(),
            scene_size: None,
            prior: "scene_spectrum".into(),
            designs: [
                "clear",
                "stopped",
                "stopped_optimal",
                "cubic",
                "log_asphere",
            ]
            .map(String::from)
            .to_vec(),
            coc_m: None,
            cubic_alpha_waves: (1.0, 30.0),
            log_asphere_span_waves: (0.5, 6.0),
            optimise_steps: 9,
            regimes_full_well_e: vec![100.0, 1_000.0, 10_000.0, 100_000.0],
            regimes_read_noise_e: vec![1.0, 3.0, 10.0, 20.0],
            regimes_reoptimise: true,
        }
    }
}

struct Check<'a> {
    text: &'a str,
    problems: Vec<Problem>,
}

impl Check<'_> {
    fn bad<T>(&mut self, key: &str, at: &Spanned<T>, message: String) {
        let line = self.text[..at.span().start.min(self.text.len())]
            .matches('\n')
            .count()
            + 1;
        self.problems.push(Problem {
            key: format!("edof.{key}"),
            line: Some(line),
            message,
        });
    }

    fn real(
        &mut self,
        key: &str,
        v: &Option<Spanned<f64>>,
        lo: f64,
        hi: f64,
        unit: &str,
    ) -> Option<f64> {
        let s = v.as_ref()?;
        let x = *s.get_ref();
        if !(x.is_finite() && x >= lo && x <= hi) {
            self.bad(
                key,
                s,
                format!("{} is out of range: {lo}..={hi} {unit}", Num(x)),
            );
            return None;
        }
        Some(x)
    }

    fn int(&mut self, key: &str, v: &Option<Spanned<i64>>, lo: i64, hi: i64) -> Option<i64> {
        let s = v.as_ref()?;
        let x = *s.get_ref();
        if !(lo..=hi).contains(&x) {
            self.bad(key, s, format!("{x} is out of range: {lo}..={hi}"));
            return None;
        }
        Some(x)
    }

    fn interval(
        &mut self,
        key: &str,
        v: &Option<Spanned<Vec<f64>>>,
        lo: f64,
        hi: f64,
    ) -> Option<(f64, f64)> {
        let s = v.as_ref()?;
        let xs = s.get_ref();
        let ok = !xs.is_empty()
            && xs.len() <= 2
            && xs.iter().all(|x| x.is_finite() && *x >= lo && *x <= hi)
            && (xs.len() == 1 || xs[0] <= xs[1]);
        if !ok {
            self.bad(
                key,
                s,
                format!("{xs:?} must be one value or [min, max] with {lo} <= min <= max <= {hi} (waves)"),
            );
            return None;
        }
        Some((xs[0], *xs.last().unwrap_or(&xs[0])))
    }

    fn list(
        &mut self,
        key: &str,
        v: &Option<Spanned<Vec<f64>>>,
        lo: f64,
        hi: f64,
    ) -> Option<Vec<f64>> {
        let s = v.as_ref()?;
        let xs = s.get_ref();
        // an empty list is allowed: it skips the regime sweep
        if xs.len() > 32 || xs.iter().any(|x| !(x.is_finite() && *x >= lo && *x <= hi)) {
            self.bad(
                key,
                s,
                format!("{xs:?} must list at most 32 values in {lo}..={hi} e⁻ (an empty list skips the noise-regime sweep)"),
            );
            return None;
        }
        Some(xs.clone())
    }
}

/// Validates an `[edof]` section; `text` is the whole file (for line
/// numbers) and `base` the folder that relative paths start from.
///
/// # Errors
/// Every problem found, each with its key (`edof.…`), line and fix.
pub fn validate(raw: &EdofSection, text: &str, base: &Path) -> Result<EdofSettings, Vec<Problem>> {
    let mut c = Check {
        text,
        problems: Vec::new(),
    };
    let mut s = EdofSettings {
        focus_m: c.real("focus_m", &raw.focus_m, 1e-3, 1e6, "m"),
        ..Default::default()
    };
    c.range(raw, &mut s);
    c.noise(raw, &mut s);
    c.scene(raw, base, &mut s);
    c.designs(raw, &mut s);
    c.regimes(raw, &mut s);
    if c.problems.is_empty() {
        Ok(s)
    } else {
        Err(c.problems)
    }
}

impl Check<'_> {
    /// The object range: `near_m` and `far_m` (far may be inf), or
    /// `w20_range_waves`, not both.
    fn range(&mut self, raw: &EdofSection, s: &mut EdofSettings) {
        let c = self;
        let near = c.real("near_m", &raw.near_m, 1e-3, 1e6, "m");
        let far = match &raw.far_m {
            Some(v) if v.get_ref().is_infinite() && *v.get_ref() > 0.0 => Some(f64::INFINITY),
            _ => c.real("far_m", &raw.far_m, 1e-3, 1e6, "m (or inf)"),
        };
        match (&raw.near_m, &raw.far_m) {
            (Some(_), Some(fv)) => {
                if let (Some(n), Some(f)) = (near, far) {
                    if f <= n {
                        c.bad("far_m", fv, format!("{f} must be beyond near_m = {n} m"));
                    }
                    s.range = EdofRange::Distances {
                        near_m: n,
                        far_m: f,
                    };
                }
                if let Some(w) = &raw.w20_range_waves {
                    c.bad(
                        "w20_range_waves",
                        w,
                        "give either near_m and far_m or w20_range_waves, not both".into(),
                    );
                }
            }
            (Some(v), None) | (None, Some(v)) => c.bad(
                if raw.near_m.is_some() {
                    "near_m"
                } else {
                    "far_m"
                },
                v,
                "give both near_m and far_m (or neither, and w20_range_waves)".into(),
            ),
            (None, None) => {
                if let Some(w) =
                    c.real("w20_range_waves", &raw.w20_range_waves, 0.05, 50.0, "waves")
                {
                    s.range = EdofRange::W20 { waves: w };
                }
            }
        }
    }

    /// Distances, threshold and the detector noise.
    fn noise(&mut self, raw: &EdofSection, s: &mut EdofSettings) {
        let c = self;
        if let Some(n) = c.int("distances", &raw.distances, 2, 101) {
            s.distances = n as usize;
        }
        if let Some(t) = c.real("threshold_db", &raw.threshold_db, 0.0, 100.0, "dB") {
            s.threshold_db = t;
        }
        if let Some(v) = c.real("full_well_e", &raw.full_well_e, 1.0, 1e9, "e⁻") {
            s.full_well_e = v;
        }
        if let Some(v) = c.real("read_noise_e", &raw.read_noise_e, 0.0, 1e6, "e⁻") {
            s.read_noise_e = v;
        }
        if let Some(v) = c.int("bits", &raw.bits, 1, 24) {
            s.bits = v as u32;
        }
        if let Some(v) = c.int("seed", &raw.seed, 0, i64::MAX) {
            s.seed = v as u64;
        }
    }

    /// The scene: a file (relative to the design file), a target, its size
    /// and the restoration prior.
    fn scene(&mut self, raw: &EdofSection, base: &Path, s: &mut EdofSettings) {
        let c = self;
        if let Some(p) = &raw.scene {
            s.scene = Some(base.join(p.get_ref()));
        }
        if let Some(t) = &raw.target {
            if TARGETS.contains(&t.get_ref().as_str()) {
                s.target = t.get_ref().clone();
            } else {
                c.bad(
                    "target",
                    t,
                    format!(
                        "\"{}\" is not a target: use one of {TARGETS:?}",
                        t.get_ref()
                    ),
                );
            }
        }
        if let Some(n) = c.int("scene_size", &raw.scene_size, 16, 4096) {
            s.scene_size = Some(n as usize);
        }
        if let Some(p) = &raw.prior {
            match p.get_ref().as_str() {
            "scene_spectrum" | "power_law" => s.prior = p.get_ref().clone(),
            other => c.bad(
                "prior",
                p,
                format!("\"{other}\" is not a prior: use \"scene_spectrum\" (measured radial spectrum) or \"power_law\" (fitted 1/f^β)"),
            ),
        }
        }
    }

    /// The compared designs and their searched parameters.
    fn designs(&mut self, raw: &EdofSection, s: &mut EdofSettings) {
        let c = self;
        if let Some(d) = &raw.designs {
            let list = d.get_ref();
            if list.is_empty() {
                c.bad(
                    "designs",
                    d,
                    format!("is empty: list some of {DESIGN_KINDS:?}"),
                );
            }
            for k in list {
                if !DESIGN_KINDS.contains(&k.as_str()) {
                    c.bad(
                        "designs",
                        d,
                        format!("\"{k}\" is not a design kind: use {DESIGN_KINDS:?}"),
                    );
                }
            }
            s.designs = list.clone();
        }
        if let Some(v) = c.real("coc_um", &raw.coc_um, 1e-3, 1e4, "µm") {
            s.coc_m = Some(v * 1e-6);
        }
        if let Some(v) = c.interval("cubic_alpha_waves", &raw.cubic_alpha_waves, 0.0, 200.0) {
            s.cubic_alpha_waves = v;
        }
        if let Some(v) = c.interval(
            "log_asphere_span_waves",
            &raw.log_asphere_span_waves,
            0.05,
            50.0,
        ) {
            s.log_asphere_span_waves = v;
        }
        if let Some(n) = c.int("optimise_steps", &raw.optimise_steps, 1, 64) {
            s.optimise_steps = n as usize;
        }
    }

    /// The noise-regime sweep.
    fn regimes(&mut self, raw: &EdofSection, s: &mut EdofSettings) {
        let c = self;
        if let Some(v) = c.list("regimes_full_well_e", &raw.regimes_full_well_e, 1.0, 1e9) {
            s.regimes_full_well_e = v;
        }
        if let Some(v) = c.list("regimes_read_noise_e", &raw.regimes_read_noise_e, 0.0, 1e6) {
            s.regimes_read_noise_e = v;
        }
        if let Some(b) = &raw.regimes_reoptimise {
            s.regimes_reoptimise = *b.get_ref();
        }
    }
}
