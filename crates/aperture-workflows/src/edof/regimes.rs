//! The noise-regime sweep: every design's worst-case PSNR over a grid of
//! light level (full well) and read noise, the searched parameters
//! optionally re-chosen per regime. Whether coding beats stopping down
//! depends on the light level (Cossairt, Gupta & Nayar, IEEE TIP 2013).

use super::candidates::Candidate;
use super::frame::Frame;
use crate::{Progress, WorkflowResult};
use aperture::edof::study::PsfBank;
use aperture::noise::NoiseModel;
use rayon::prelude::*;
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
///
/// Every (design, regime, bank) score is independent (own noise model,
/// seeds fixed by the list position), so they run in parallel and are then
/// combined in the serial order: the nominal bank first, then the
/// alternatives, each replacing the best only when strictly better. The
/// alternative whose value is the design's own searched value is the
/// design's bank (the search kept it from the grid), so its score is the
/// nominal bank's, not computed twice.
pub(super) fn sweep(
    frame: &Frame,
    candidates: &[Candidate],
    progress: &dyn Progress,
) -> WorkflowResult<Vec<RegimeRow>> {
    let st = &frame.settings;
    let alternatives = |c: &'_ Candidate| -> usize {
        if st.regimes_reoptimise {
            c.alternatives.len()
        } else {
            0
        }
    };
    let mut cells = Vec::new();
    for (i, c) in candidates.iter().enumerate() {
        for &fw in &st.regimes_full_well_e {
            for &rn in &st.regimes_read_noise_e {
                cells.push((i, c, fw, rn, NoiseModel::new(fw, rn, st.bits, st.seed)?));
            }
        }
    }
    let per_cell: usize = candidates.iter().map(|c| 1 + alternatives(c)).sum();
    let n_cells = st.regimes_full_well_e.len() * st.regimes_read_noise_e.len();
    if n_cells == 0 {
        // an empty list in the settings: the sweep is not run
        return Ok(Vec::new());
    }
    progress.stage("noise regimes", (n_cells * per_cell) as u64);
    // (cell, bank): 0 the design's own bank, k ≥ 1 its alternative k − 1
    let jobs: Vec<(usize, usize)> = cells
        .iter()
        .enumerate()
        .flat_map(|(n, cell)| (0..=alternatives(cell.1)).map(move |k| (n, k)))
        .collect();
    let scores = jobs
        .par_iter()
        .map(|&(n, k)| -> WorkflowResult<Option<f64>> {
            let (_, c, _, _, noise) = &cells[n];
            let bank = match k {
                0 => &c.bank,
                _ if c.searched_value == Some(c.alternatives[k - 1].0) => {
                    progress.advance(1);
                    return Ok(None);
                }
                _ => &c.alternatives[k - 1].1,
            };
            let w = worst_of(frame, bank, noise)?;
            progress.advance(1);
            Ok(Some(w))
        })
        .collect::<WorkflowResult<Vec<_>>>()?;
    let mut rows = Vec::with_capacity(cells.len());
    let mut scores = scores.into_iter();
    for (i, c, fw, rn, _) in &cells {
        let nominal = scores.next().flatten().unwrap_or(f64::NAN);
        let mut w = nominal;
        let mut reoptimised = None;
        for (v, _) in c.alternatives.iter().take(alternatives(c)) {
            let wv = scores.next().flatten().unwrap_or(nominal);
            if wv > w {
                w = wv;
                reoptimised = Some(*v);
            }
        }
        rows.push(RegimeRow {
            design: *i,
            full_well_e: *fw,
            read_noise_e: *rn,
            worst_psnr_db: w,
            reoptimised,
        });
    }
    Ok(rows)
}

/// Worst-case PSNR of a bank under `noise` (NaN without distances, as
/// before; the bank always has some).
fn worst_of(frame: &Frame, b: &PsfBank, noise: &NoiseModel) -> WorkflowResult<f64> {
    Ok(b.worst_psnr(&frame.scene, noise, frame.prior)?)
}
