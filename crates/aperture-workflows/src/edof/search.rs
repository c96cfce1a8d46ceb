//! PSF banks of the candidate pupils and the search of their parameters
//! with the one EDOF optimiser, [`aperture::edof::search::grid_then_golden`].

use super::frame::Frame;
use super::kinds::CandidateKind;
use crate::{WorkflowError, WorkflowResult};
use aperture::edof::search::{evaluation_count, golden_after_grid, uniform_grid, SearchEdge};
use aperture::edof::study::{fft_exact_f_number, PsfBank};
use aperture::pupil::Pupil;
use aperture::Error;
use aperture_io::edof::EdofSettings;
use rayon::prelude::*;
use serde::Serialize;

/// Largest pupil sampling the study raises to when a strong mask needs it.
const MAX_PUPIL_SAMPLES: usize = 1024;

/// Pupil samples of a stopped-down clear lens: its defocus shrinks as
/// `(N0/N)²`, so few samples resolve it, and its FFT grid `n·Q·N/N0` stays
/// moderate.
const STOPPED_PUPIL_SAMPLES: usize = 128;

/// Golden-section steps after the grid search (one evaluation each, two
/// for the first): the best grid cell pair shrinks to 0.618^6 ≈ 6 % of
/// its width.
const GOLDEN_STEPS: usize = 6;

/// One candidate scored by a search (a row of `optimisation.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct SearchRow {
    /// The design searched.
    #[serde(rename = "design")]
    pub kind: CandidateKind,
    /// The parameter's name (`alpha_waves`, `span_waves`, `f_number`).
    pub parameter: &'static str,
    /// Its value.
    pub value: f64,
    /// Worst-case PSNR over the range (dB), NaN when the candidate is not
    /// valid.
    pub worst_psnr_db: f64,
}

/// A bank of `pupil` at `f_number` and the pupil samples it used, raising
/// the sampling (up to 1024) when the phase needs it.
pub(super) fn bank(
    frame: &Frame,
    pupil: &Pupil,
    f_number: f64,
) -> WorkflowResult<(PsfBank, usize)> {
    bank_with(frame, pupil, f_number, frame.camera.pupil_samples)
}

/// A stopped-down clear lens at (about) `f_number`: snapped to the nearest
/// f-number whose FFT grid is the scene grid (a change below `N0/(n·Q)`).
pub(super) fn stopped_bank(frame: &Frame, f_number: f64) -> WorkflowResult<(PsfBank, usize)> {
    let n = STOPPED_PUPIL_SAMPLES.min(frame.camera.pupil_samples);
    let exact = fft_exact_f_number(&frame.camera, n, f_number);
    let (pupil, _) = frame
        .optics
        .clear_pupil(exact, frame.camera.lens.f_number)?;
    bank_with(frame, &pupil, exact, n)
}

fn bank_with(
    frame: &Frame,
    pupil: &Pupil,
    f_number: f64,
    samples: usize,
) -> WorkflowResult<(PsfBank, usize)> {
    let mut cam = frame.camera;
    cam.pupil_samples = samples;
    loop {
        match PsfBank::new(
            &cam,
            pupil,
            f_number,
            frame.scene.dim(),
            &frame.distances_m,
            frame.camera.lens.focus_m,
        ) {
            Ok(b) => {
                let n = b.pupil_samples;
                return Ok((b, n));
            }
            Err(Error::Undersampled { needed_samples, .. })
                if needed_samples > cam.pupil_samples && needed_samples <= MAX_PUPIL_SAMPLES =>
            {
                cam.pupil_samples = needed_samples.next_multiple_of(8);
            }
            Err(Error::Undersampled {
                max_step_waves,
                pupil_samples,
                needed_samples,
            }) if frame.optics.is_lens() => {
                return Err(lens_beyond_study(
                    frame,
                    f_number,
                    max_step_waves,
                    pupil_samples,
                    needed_samples,
                ))
            }
            Err(e) => return Err(e.into()),
        }
    }
}

/// The error of a traced lens whose wavefront (with a candidate's mask and
/// the range's defocus) needs more pupil samples than the study raises to:
/// a lens file has no pupil sampling to set, so the fix is the lens.
fn lens_beyond_study(
    frame: &Frame,
    f_number: f64,
    step_waves: f64,
    samples: usize,
    needed: usize,
) -> WorkflowError {
    let name = frame.optics.lens_name().unwrap_or("the lens");
    WorkflowError::invalid(
        "lens",
        format!("{name} at f/{f_number:.4}"),
        format!(
            "its traced wavefront, with the design's mask and the range's defocus, changes by \
             {step_waves:.3} waves between neighbouring samples of a {samples}-sample pupil and \
             would need {needed} samples (the study raises to at most {MAX_PUPIL_SAMPLES}): the \
             lens is far from diffraction-limited for a wave-optics EDOF study. Check it with \
             `aperture lens` (spot diagram, Seidel sums), or close \
             lens.entrance_pupil_diameter_mm"
        ),
    )
}

/// Worst-case PSNR of a bank at the nominal noise.
fn worst_psnr(frame: &Frame, b: &PsfBank) -> WorkflowResult<f64> {
    // the bank's distances are never empty, so this is the worst case of
    // `score`'s rows, without their SSIM
    Ok(b.worst_psnr(&frame.scene, &frame.camera.noise, frame.prior)?)
}

/// The result of a search.
pub(super) struct Searched {
    /// The best value.
    pub value: f64,
    /// Its bank.
    pub bank: PsfBank,
    /// Its pupil samples.
    pub pupil_samples: usize,
    /// The grid candidates' banks.
    pub alternatives: Vec<(f64, PsfBank)>,
    /// Set when the best value is an end of the searched interval (the
    /// optimum may lie beyond it).
    pub edge: Option<SearchEdge>,
}

/// What a search scores: a bank for a parameter value (`None`: not a
/// valid candidate).
pub(super) type MakeBank<'a> = dyn Fn(f64) -> WorkflowResult<Option<(PsfBank, usize)>> + Sync + 'a;

/// Grid search over `values`, then a golden-section refinement inside the
/// best grid cell; every candidate scored is appended to `rows`.
pub(super) fn search(
    frame: &Frame,
    kind: CandidateKind,
    parameter: &'static str,
    values: &[f64],
    make: &MakeBank<'_>,
    tick: &(dyn Fn() + Sync),
    rows: &mut Vec<SearchRow>,
) -> WorkflowResult<Searched> {
    let score = |v: f64| -> WorkflowResult<Option<(f64, (PsfBank, usize))>> {
        let out = match make(v)? {
            Some((b, n)) => Some((worst_psnr(frame, &b)?, (b, n))),
            None => None,
        };
        tick();
        Ok(out)
    };
    let row = |v: f64, out: &Option<(f64, (PsfBank, usize))>| SearchRow {
        kind,
        parameter,
        value: v,
        worst_psnr_db: out.as_ref().map_or(f64::NAN, |o| o.0),
    };
    // the grid's candidates are independent: scored in parallel, their rows
    // written in grid order; the refinement is sequential. Every candidate
    // is scored before any error is returned, so the error is the first in
    // grid order, whatever the threads' timing
    let grid = values
        .par_iter()
        .map(|&v| score(v))
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<WorkflowResult<Vec<_>>>()?;
    rows.extend(values.iter().zip(&grid).map(|(&v, out)| row(v, out)));
    let eval = |v: f64| -> WorkflowResult<_> {
        let out = score(v)?;
        rows.push(row(v, &out));
        Ok(out)
    };
    let best = golden_after_grid(values, GOLDEN_STEPS, grid, eval)?.ok_or_else(|| {
        WorkflowError::invalid(
            "edof.designs",
            kind,
            format!("no {kind} candidate could be evaluated over the range; widen its parameter interval"),
        )
    })?;
    Ok(Searched {
        value: best.value,
        bank: best.payload.0,
        pupil_samples: best.payload.1,
        alternatives: best.grid.into_iter().map(|(v, (b, _))| (v, b)).collect(),
        edge: best.edge,
    })
}

/// Searches a pupil family at the design f-number.
pub(super) fn search_pupils(
    frame: &Frame,
    kind: CandidateKind,
    parameter: &'static str,
    values: &[f64],
    make: &(dyn Fn(f64) -> WorkflowResult<Option<Pupil>> + Sync),
    tick: &(dyn Fn() + Sync),
    rows: &mut Vec<SearchRow>,
) -> WorkflowResult<Searched> {
    let n0 = frame.camera.lens.f_number;
    let make_bank = |v: f64| -> WorkflowResult<Option<(PsfBank, usize)>> {
        match make(v)? {
            Some(p) => Ok(Some(bank(frame, &p, n0)?)),
            None => Ok(None),
        }
    };
    search(frame, kind, parameter, values, &make_bank, tick, rows)
}

/// Evaluations of the designs-and-search stage (one per fixed design, the
/// searches' grid and golden steps), for progress.
pub(super) fn evaluations(kinds: &[CandidateKind], settings: &EdofSettings) -> usize {
    let steps = settings.optimise_steps;
    let count =
        |(lo, hi): (f64, f64)| evaluation_count(uniform_grid(lo, hi, steps).len(), GOLDEN_STEPS);
    kinds
        .iter()
        .map(|k| match k {
            CandidateKind::Cubic => count(settings.cubic_alpha_waves),
            CandidateKind::LogAsphere => count(settings.log_asphere_span_waves),
            CandidateKind::StoppedOptimal => evaluation_count(steps, GOLDEN_STEPS),
            _ => 1,
        })
        .sum()
}
