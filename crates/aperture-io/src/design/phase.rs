//! The `[[pupil.phase]]` terms: which keys each kind takes, and the checks
//! of each kind (defocus W20, tilt, cubic α/β, log asphere, Zernike by Noll
//! index, a sampled map, a radial profile). A term with a problem is left out
//! of the pupil and its problems are recorded; the other terms are still
//! checked.

use super::{read_map, Ctx, PhaseSection, PupilSection};
use aperture::pupil::{PhaseTerm, SampledMap};
use std::path::Path;
use toml::Spanned;

/// The kinds and the keys each one takes.
const KINDS: [(&str, &[&str]); 7] = [
    ("defocus", &["w20_waves"]),
    ("tilt", &["x_waves", "y_waves"]),
    ("cubic", &["alpha_waves", "beta_waves"]),
    ("log_asphere", &["a", "b"]),
    ("zernike", &["noll", "rms_waves"]),
    ("map", &["file"]),
    ("radial", &["profile"]),
];

/// Every phase term of `[pupil]` that passes its checks, in file order.
pub(super) fn terms(c: &mut Ctx<'_>, p: &PupilSection, base: &Path) -> Vec<PhaseTerm> {
    p.phase
        .iter()
        .enumerate()
        .filter_map(|(k, t)| term(c, t, k, base))
        .collect()
}

/// One `[[pupil.phase]]` entry, number `k`.
fn term(
    c: &mut Ctx<'_>,
    entry: &Spanned<PhaseSection>,
    k: usize,
    base: &Path,
) -> Option<PhaseTerm> {
    let t = entry.get_ref();
    let Some(kind) = &t.kind else {
        let line = c.at(entry);
        c.missing(
            &format!("pupil.phase[{k}].kind"),
            line,
            "a phase term needs kind = \"defocus\" (or tilt, cubic, log_asphere, zernike, map, radial)",
        );
        return None;
    };
    let term = Term { t, k, kind };
    let allowed = match KINDS
        .iter()
        .find(|(name, _)| *name == kind.get_ref().as_str())
    {
        Some((_, keys)) => *keys,
        None => {
            c.invalid(&term.key("kind"), kind, format!("\"{}\" is not a phase kind: use defocus, tilt, cubic, log_asphere, zernike, map or radial", kind.get_ref()));
            return None;
        }
    };
    term.foreign_keys(c, allowed);
    match kind.get_ref().as_str() {
        "defocus" => term
            .need(c, &t.w20_waves, "w20_waves", "0.5")
            .map(|w20_waves| PhaseTerm::Defocus { w20_waves }),
        "tilt" => Some(PhaseTerm::Tilt {
            x_waves: term.opt(c, &t.x_waves, "x_waves"),
            y_waves: term.opt(c, &t.y_waves, "y_waves"),
        }),
        "cubic" => term
            .need(c, &t.alpha_waves, "alpha_waves", "14.32")
            .map(|alpha_waves| PhaseTerm::Cubic {
                alpha_waves,
                beta_waves: term.opt(c, &t.beta_waves, "beta_waves"),
            }),
        "log_asphere" => term.log_asphere(c),
        "zernike" => term.zernike(c),
        "map" => term.map(c, base),
        "radial" => term.radial(c),
        _ => None,
    }
}

/// One entry being checked: its keys are `pupil.phase[k].NAME`.
struct Term<'a> {
    t: &'a PhaseSection,
    k: usize,
    kind: &'a Spanned<String>,
}

impl Term<'_> {
    fn key(&self, name: &str) -> String {
        format!("pupil.phase[{}].{name}", self.k)
    }

    fn kind(&self) -> &str {
        self.kind.get_ref()
    }

    /// Every key present must belong to this kind.
    fn foreign_keys(&self, c: &mut Ctx<'_>, allowed: &[&str]) {
        let t = self.t;
        let present = [
            ("w20_waves", t.w20_waves.as_ref().map(|s| s.span())),
            ("x_waves", t.x_waves.as_ref().map(|s| s.span())),
            ("y_waves", t.y_waves.as_ref().map(|s| s.span())),
            ("alpha_waves", t.alpha_waves.as_ref().map(|s| s.span())),
            ("beta_waves", t.beta_waves.as_ref().map(|s| s.span())),
            ("a", t.a.as_ref().map(|s| s.span())),
            ("b", t.b.as_ref().map(|s| s.span())),
            ("noll", t.noll.as_ref().map(|s| s.span())),
            ("rms_waves", t.rms_waves.as_ref().map(|s| s.span())),
            ("file", t.file.as_ref().map(|s| s.span())),
            ("profile", t.profile.as_ref().map(|s| s.span())),
        ];
        for (name, span) in present {
            let Some(span) = span else { continue };
            if !allowed.contains(&name) {
                let line = Some(c.line(span));
                c.push(crate::error::Diagnostic::invalid(
                    self.key(name),
                    line,
                    format!(
                        "does not belong to kind = \"{}\", which takes {}",
                        self.kind(),
                        allowed.join(", ")
                    ),
                ));
            }
        }
    }

    /// A number the kind needs.
    fn need(
        &self,
        c: &mut Ctx<'_>,
        v: &Option<Spanned<f64>>,
        name: &str,
        example: &str,
    ) -> Option<f64> {
        match v {
            Some(s) => Some(c.finite(&self.key(name), s)),
            None => {
                let line = c.at(self.kind);
                c.missing(
                    &self.key(name),
                    line,
                    &format!(
                        "kind = \"{}\" needs {name} (e.g. {name} = {example})",
                        self.kind()
                    ),
                );
                None
            }
        }
    }

    /// A number the kind may take (default 0).
    fn opt(&self, c: &mut Ctx<'_>, v: &Option<Spanned<f64>>, name: &str) -> f64 {
        v.as_ref()
            .map(|s| c.finite(&self.key(name), s))
            .unwrap_or(0.0)
    }

    /// `a·ln(1 + b·ρ²)` waves: needs a and b, with b > −1.
    fn log_asphere(&self, c: &mut Ctx<'_>) -> Option<PhaseTerm> {
        let a = self.need(c, &self.t.a, "a", "-20");
        let b = self.need(c, &self.t.b, "b", "1.0");
        if let (Some(bs), Some(bv)) = (&self.t.b, b) {
            if bv <= -1.0 {
                let line = c.at(bs);
                c.push(crate::error::Diagnostic::out_of_range(
                    self.key("b"),
                    line,
                    bv,
                    "b > -1",
                    format!("{bv} must be > -1 so that ln(1 + b·ρ²) exists on the pupil"),
                ));
            }
        }
        Some(PhaseTerm::LogAsphere { a_waves: a?, b: b? })
    }

    /// A Zernike term by Noll index (1..=1000) and RMS waves.
    fn zernike(&self, c: &mut Ctx<'_>) -> Option<PhaseTerm> {
        let rms = self.need(c, &self.t.rms_waves, "rms_waves", "0.1");
        let noll = match &self.t.noll {
            Some(j) => {
                let v = *j.get_ref();
                if !(1..=1000).contains(&v) {
                    let line = c.at(j);
                    c.push(crate::error::Diagnostic::out_of_range(
                        self.key("noll"),
                        line,
                        v,
                        "1..=1000",
                        format!("{v} is out of range: Noll indices run 1..=1000"),
                    ));
                    None
                } else {
                    Some(v as u32)
                }
            }
            None => {
                let line = c.at(self.kind);
                c.missing(
                    &self.key("noll"),
                    line,
                    "kind = \"zernike\" needs noll (e.g. noll = 11, primary spherical)",
                );
                None
            }
        };
        Some(PhaseTerm::Zernike {
            noll: noll?,
            rms_waves: rms?,
        })
    }

    /// A sampled phase map (waves on the pupil square), every sample finite.
    fn map(&self, c: &mut Ctx<'_>, base: &Path) -> Option<PhaseTerm> {
        let Some(f) = &self.t.file else {
            let line = c.at(self.kind);
            c.missing(
                &self.key("file"),
                line,
                "kind = \"map\" needs file = \"phase.npy\" (waves on the pupil square)",
            );
            return None;
        };
        match read_map(base, f.get_ref()) {
            Ok(data) => {
                if data.iter().any(|v| !v.is_finite()) {
                    c.invalid(
                        &self.key("file"),
                        f,
                        "the phase map holds NaN or Inf; every sample must be finite (waves)"
                            .into(),
                    );
                }
                Some(PhaseTerm::Map(SampledMap { data }))
            }
            Err(e) => {
                c.invalid(&self.key("file"), f, e.to_string());
                None
            }
        }
    }

    /// A radial profile: finite `[ρ, waves]` nodes, ρ ≥ 0 strictly increasing.
    fn radial(&self, c: &mut Ctx<'_>) -> Option<PhaseTerm> {
        let Some(pr) = &self.t.profile else {
            let line = c.at(self.kind);
            c.missing(
                &self.key("profile"),
                line,
                "kind = \"radial\" needs profile = [[0.0, 0.0], [1.0, 2.0]]",
            );
            return None;
        };
        let nodes: Vec<(f64, f64)> = pr.get_ref().iter().map(|[r, w]| (*r, *w)).collect();
        let sorted = nodes.windows(2).all(|w| w[1].0 > w[0].0);
        if nodes.is_empty()
            || !sorted
            || nodes
                .iter()
                .any(|(r, w)| !r.is_finite() || !w.is_finite() || *r < 0.0)
        {
            c.invalid(
                &self.key("profile"),
                pr,
                "needs finite [rho, waves] pairs with rho >= 0 strictly increasing".into(),
            );
            None
        } else {
            Some(PhaseTerm::Radial(nodes))
        }
    }
}
