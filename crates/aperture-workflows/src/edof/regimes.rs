//! The noise-regime sweep: every design's worst-case PSNR over a grid of
//! light level (full well) and read noise, the searched parameters
//! optionally re-chosen per regime. Whether coding beats stopping down
//! depends on the light level (Cossairt, Gupta & Nayar, IEEE TIP 2013).

use super::candidates::Candidate;
use super::frame::Frame;
use crate::{Progress, WorkflowResult};
use aperture::edof::study::{worst_case, PsfBank};
use aperture::noise::NoiseModel;
use serde::Serialize;

/// One design in one noise regime (a row of `regimes.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegimeRow {
    /// Index of the design in [`super::EdofStudy::candidates`].
    pub design: usize,
    /// Full well (e⁻).
    pub full_well_e: f64,
    /// Read noise (e⁻ rms).
    pub read_noise_e: f64,
    /// Worst-case PSNR over the range (dB).
    pub worst_psnr_db: f64,
    /// The searched parameter re-chosen for this regime among its grid
    /// candidates (`None`: the nominal one stayed best, or the design is
    /// fixed).
    pub reoptimised: Option<f64>,
}

/// Scores every candidate in every regime of the settings.
pub(super) fn sweep(
    frame: &Frame,
    candidates: &[Candidate],
    progress: &dyn Progress,
) -> WorkflowResult<Vec<RegimeRow>> {
    let st = &frame.settings;
    let cells = st.regimes_full_well_e.len() * st.regimes_read_noise_e.len();
    let per_cell: usize = candidates
        .iter()
        .map(|c| {
            1 + if st.regimes_reoptimise {
                c.alternatives.len()
            } else {
                0
            }
        })
        .sum();
    progress.stage("noise regimes", (cells * per_cell) as u64);
    let mut rows = Vec::new();
    for (i, c) in candidates.iter().enumerate() {
        for &fw in &st.regimes_full_well_e {
            for &rn in &st.regimes_read_noise_e {
                let noise = NoiseModel::new(fw, rn, st.bits, st.seed)?;
                let worst_of = |b: &PsfBank| -> WorkflowResult<f64> {
                    let rows = b.score(&frame.scene, &noise, frame.prior)?;
                    Ok(worst_case(&rows).map_or(f64::NAN, |w| w.0))
                };
                let mut w = worst_of(&c.bank)?;
                let mut reoptimised = None;
                progress.advance(1);
                if st.regimes_reoptimise {
                    for (v, b) in &c.alternatives {
                        let wv = worst_of(b)?;
                        if wv > w {
                            w = wv;
                            reoptimised = Some(*v);
                        }
                        progress.advance(1);
                    }
                }
                rows.push(RegimeRow {
                    design: i,
                    full_well_e: fw,
                    read_noise_e: rn,
                    worst_psnr_db: w,
                    reoptimised,
                });
            }
        }
    }
    Ok(rows)
}
