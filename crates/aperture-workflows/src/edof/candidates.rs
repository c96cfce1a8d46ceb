//! The compared designs: each kind built (and its parameter searched) into
//! a [`Candidate`] with its PSF bank over the range.

use super::frame::Frame;
use super::kinds::CandidateKind;
use super::optics::LensWavefront;
use super::search::{bank, search, search_pupils, stopped_bank, SearchRow, Searched};
use super::ser;
use super::EdofSpec;
use crate::table::file_safe;
use crate::WorkflowResult;
use aperture::analytic::J1_FIRST_ZERO;
use aperture::dof::object_distance_for_w20_m;
use aperture::edof::log_asphere_for_range;
use aperture::edof::search::{uniform_grid, SearchEdge};
use aperture::edof::study::{square_cubic_pupil, stopped_down_f_number, PsfBank};
use aperture::pupil::Pupil;
use serde::Serialize;
use std::f64::consts::PI;

/// The fixed or searched parameters of a design, as `summary.json` gives
/// them (`parameters`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Parameters {
    /// The clear lens.
    Clear {
        /// Its f-number (the design's).
        f_number: f64,
    },
    /// The lens stopped down by the geometric rule.
    Stopped {
        /// The f-number (snapped to the scene's FFT grid).
        #[serde(serialize_with = "ser::round")]
        f_number: f64,
        /// The circle of confusion of the rule (µm).
        #[serde(serialize_with = "ser::round")]
        coc_um: f64,
        /// Light collected relative to the open lens, `(N0/N)²`.
        #[serde(serialize_with = "ser::round")]
        light_fraction: f64,
    },
    /// The lens stopped down to the searched f-number.
    StoppedOptimal {
        /// The best f-number.
        #[serde(serialize_with = "ser::round")]
        f_number: f64,
        /// `(N0/N)²`.
        #[serde(serialize_with = "ser::round")]
        light_fraction: f64,
        /// Whether the f-number was searched (more than one candidate).
        searched: bool,
        /// The end of the interval the best sits on, if any.
        #[serde(serialize_with = "ser::edge")]
        search_edge: Option<SearchEdge>,
    },
    /// The square cubic mask.
    Cubic {
        /// Strength α in waves at the pupil edge.
        #[serde(serialize_with = "ser::round")]
        alpha_waves: f64,
        /// The same in radians, `2π·α`.
        #[serde(serialize_with = "ser::round")]
        alpha_rad: f64,
        /// `"square"`: the mask's aperture.
        aperture: &'static str,
        /// Whether α was searched.
        searched: bool,
        /// The end of the interval the best sits on, if any.
        #[serde(serialize_with = "ser::edge")]
        search_edge: Option<SearchEdge>,
    },
    /// The logarithmic asphere.
    LogAsphere {
        /// The designed half-range in waves of W20.
        #[serde(serialize_with = "ser::round")]
        span_waves: f64,
        /// The designed near end (m).
        #[serde(serialize_with = "ser::distance")]
        designed_near_m: f64,
        /// The designed far end (m; `"inf"` at infinity).
        #[serde(serialize_with = "ser::distance")]
        designed_far_m: f64,
        /// Whether the half-range was searched.
        searched: bool,
        /// The end of the interval the best sits on, if any.
        #[serde(serialize_with = "ser::edge")]
        search_edge: Option<SearchEdge>,
        /// The largest half-range whose far end stays before infinity,
        /// when it cut the searched interval.
        #[serde(serialize_with = "ser::round_opt")]
        span_cap_waves: Option<f64>,
    },
    /// The design file's own pupil.
    Design {
        /// Its description (the first 300 characters).
        pupil: String,
    },
}

/// One compared design after its parameter search.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Name: the kind's, or `design_<name>` for the design's own pupil.
    pub name: String,
    /// Kind.
    pub kind: CandidateKind,
    /// Its PSFs over the range.
    pub bank: PsfBank,
    /// Searched or fixed parameters.
    pub parameters: Parameters,
    /// Pupil samples used.
    pub pupil_samples: usize,
    /// The searched parameter's grid candidates with their banks (empty for
    /// fixed designs): the regime sweep re-optimises over them.
    pub alternatives: Vec<(f64, PsfBank)>,
    /// The searched parameter's chosen value (`None` for fixed designs):
    /// the alternative of the same value is this candidate's own bank.
    pub searched_value: Option<f64>,
    /// With a traced lens: its wavefront at this design's f-number.
    pub lens_wavefront: Option<LensWavefront>,
}

impl Candidate {
    fn fixed(kind: CandidateKind, (bank, n): (PsfBank, usize), parameters: Parameters) -> Self {
        Candidate {
            name: kind.as_str().into(),
            kind,
            bank,
            parameters,
            pupil_samples: n,
            alternatives: Vec::new(),
            searched_value: None,
            lens_wavefront: None,
        }
    }

    fn searched(kind: CandidateKind, sr: Searched, parameters: Parameters) -> Self {
        Candidate {
            name: kind.as_str().into(),
            kind,
            bank: sr.bank,
            parameters,
            pupil_samples: sr.pupil_samples,
            alternatives: sr.alternatives,
            searched_value: Some(sr.value),
            lens_wavefront: None,
        }
    }
}

/// The stopped-down f-number of the geometric rule: the depth of field
/// covers the range with circle of confusion `edof.coc_um`, default the
/// Airy diameter `2·j₁,₁/π·λ·N0 ≈ 2.44·λ·N0`.
fn geometric_f_number(frame: &Frame) -> WorkflowResult<(f64, f64)> {
    let lens = frame.camera.lens;
    let n0 = lens.f_number;
    let coc = frame
        .settings
        .coc_m
        .unwrap_or(2.0 * J1_FIRST_ZERO / PI * lens.wavelength_m * n0);
    let n = stopped_down_f_number(&frame.camera, frame.near_m, frame.far_m, coc)?.max(n0);
    Ok((coc, n))
}

/// Study context for the builders.
struct Ctx<'a> {
    frame: &'a Frame,
    tick: &'a (dyn Fn() + Sync),
}

fn stopped(cx: &Ctx) -> WorkflowResult<Candidate> {
    let n0 = cx.frame.camera.lens.f_number;
    let (coc, n_geo) = geometric_f_number(cx.frame)?;
    let b = stopped_bank(cx.frame, n_geo)?;
    let n_stop = b.0.f_number;
    (cx.tick)();
    Ok(Candidate::fixed(
        CandidateKind::Stopped,
        b,
        Parameters::Stopped {
            f_number: n_stop,
            coc_um: coc * 1e6,
            light_fraction: (n0 / n_stop).powi(2),
        },
    ))
}

/// f-numbers log-spaced from N0 to twice the geometric rule's, the best
/// worst case kept.
fn stopped_optimal(cx: &Ctx, rows: &mut Vec<SearchRow>) -> WorkflowResult<Candidate> {
    let frame = cx.frame;
    let n0 = frame.camera.lens.f_number;
    let (_, n_geo) = geometric_f_number(frame)?;
    let values: Vec<f64> =
        uniform_grid(0.0, (2.0 * n_geo / n0).ln(), frame.settings.optimise_steps)
            .into_iter()
            .map(|t| n0 * t.exp())
            .collect();
    let make = |v| stopped_bank(frame, v).map(Some);
    let kind = CandidateKind::StoppedOptimal;
    let sr = search(frame, kind, "f_number", &values, &make, cx.tick, rows)?;
    let n_best = sr.bank.f_number;
    let parameters = Parameters::StoppedOptimal {
        f_number: n_best,
        light_fraction: (n0 / n_best).powi(2),
        searched: values.len() > 1,
        search_edge: sr.edge,
    };
    Ok(Candidate::searched(kind, sr, parameters))
}

fn cubic(cx: &Ctx, rows: &mut Vec<SearchRow>) -> WorkflowResult<Candidate> {
    let (lo, hi) = cx.frame.settings.cubic_alpha_waves;
    let values = uniform_grid(lo, hi, cx.frame.settings.optimise_steps);
    let kind = CandidateKind::Cubic;
    let optics = &cx.frame.optics;
    let n0 = cx.frame.camera.lens.f_number;
    let make = |a| Ok(Some(optics.with_mask(square_cubic_pupil(a), n0)?));
    let sr = search_pupils(cx.frame, kind, "alpha_waves", &values, &make, cx.tick, rows)?;
    let parameters = Parameters::Cubic {
        alpha_waves: sr.value,
        alpha_rad: 2.0 * PI * sr.value,
        // a traced lens keeps its circular stop
        aperture: if optics.is_lens() { "circle" } else { "square" },
        searched: values.len() > 1,
        search_edge: sr.edge,
    };
    Ok(Candidate::searched(kind, sr, parameters))
}

fn log_asphere(cx: &Ctx, rows: &mut Vec<SearchRow>) -> WorkflowResult<Candidate> {
    let lens = cx.frame.camera.lens;
    let (f, n0, lam, focus) = (
        lens.focal_length_m,
        lens.f_number,
        lens.wavelength_m,
        lens.focus_m,
    );
    let (lo, hi) = cx.frame.settings.log_asphere_span_waves;
    // a designed far end at W20 = −span must stay before infinity, where
    // W20(∞) = −(D²/8)/s
    let cap = -lens.w20_waves(f64::INFINITY) * (1.0 - 1e-6);
    let values = uniform_grid(lo.min(cap), hi.min(cap), cx.frame.settings.optimise_steps);
    let ends = |span: f64| {
        (
            object_distance_for_w20_m(f, n0, focus, span * lam),
            object_distance_for_w20_m(f, n0, focus, -span * lam),
        )
    };
    let make = |span: f64| -> WorkflowResult<Option<Pupil>> {
        match ends(span) {
            (Some(zn), Some(zf)) if zn > f * 1.01 => {
                let terms = log_asphere_for_range(f, n0, lam, focus, zn, zf)?;
                let mask = terms.iter().fold(Pupil::circle(), |p, t| p.with(t.clone()));
                Ok(Some(cx.frame.optics.with_mask(mask, n0)?))
            }
            _ => Ok(None),
        }
    };
    let kind = CandidateKind::LogAsphere;
    let sr = search_pupils(cx.frame, kind, "span_waves", &values, &make, cx.tick, rows)?;
    let (zn, zf) = ends(sr.value);
    let parameters = Parameters::LogAsphere {
        span_waves: sr.value,
        designed_near_m: zn.unwrap_or(f64::NAN),
        designed_far_m: zf.unwrap_or(f64::NAN),
        searched: values.len() > 1,
        search_edge: sr.edge,
        span_cap_waves: (hi > cap).then_some(cap),
    };
    Ok(Candidate::searched(kind, sr, parameters))
}

/// With a traced lens, `c` with the lens's wavefront at its f-number (the
/// coded designs' is the open lens's).
fn with_wavefront(frame: &Frame, mut c: Candidate) -> WorkflowResult<Candidate> {
    if c.lens_wavefront.is_none() && frame.optics.is_lens() {
        c.lens_wavefront = frame
            .optics
            .clear_pupil(c.bank.f_number, frame.camera.lens.f_number)?
            .1;
    }
    Ok(c)
}

/// Builds every design of `spec` (with its parameter search); returns them
/// and the stopped-down f-number (when `stopped` is compared). `tick` is
/// called once per evaluation; every searched candidate is appended to
/// `rows`.
pub(super) fn build(
    frame: &Frame,
    spec: &EdofSpec,
    tick: &(dyn Fn() + Sync),
    rows: &mut Vec<SearchRow>,
) -> WorkflowResult<(Vec<Candidate>, Option<f64>)> {
    let n0 = frame.camera.lens.f_number;
    let cx = Ctx { frame, tick };
    let mut out = Vec::new();
    let mut stopped_n = None;
    for &kind in &spec.kinds {
        let c = match kind {
            CandidateKind::Clear => {
                let (pupil, wavefront) = frame.optics.clear_pupil(n0, n0)?;
                let b = bank(frame, &pupil, n0)?;
                tick();
                let mut c = Candidate::fixed(kind, b, Parameters::Clear { f_number: n0 });
                c.lens_wavefront = wavefront;
                c
            }
            CandidateKind::Stopped => {
                let c = stopped(&cx)?;
                stopped_n = Some(c.bank.f_number);
                c
            }
            CandidateKind::StoppedOptimal => stopped_optimal(&cx, rows)?,
            CandidateKind::Cubic => cubic(&cx, rows)?,
            CandidateKind::LogAsphere => log_asphere(&cx, rows)?,
            CandidateKind::Design => {
                let pupil = &spec.design.system.pupil;
                let b = bank(frame, pupil, n0)?;
                tick();
                let mut c = Candidate::fixed(
                    kind,
                    b,
                    Parameters::Design {
                        pupil: format!("{pupil:?}").chars().take(300).collect(),
                    },
                );
                c.name = format!("design_{}", file_safe(&spec.design.name));
                c
            }
        };
        out.push(with_wavefront(frame, c)?);
    }
    Ok((out, stopped_n))
}
