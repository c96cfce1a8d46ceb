//! The noise-regime sweep: every design's worst-case PSNR over a grid of
//! light level (full well) and read noise, the searched parameters
//! optionally re-chosen per regime. Whether coding beats stopping down
//! depends on the light level (Cossairt, Gupta & Nayar, IEEE TIP 2013).

use super::candidates::Candidate;
use super::frame::Frame;
use crate::{Progress, WorkflowResult};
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
/// The result is that of the serial rule: in each regime the design's own
/// bank is scored first, then its alternatives in list order, each
/// replacing the best only when its worst-case PSNR is strictly higher.
/// The alternative whose value is the design's own searched value is the
/// design's bank (the search kept it from the grid), so it cannot replace
/// it and is not scored.
///
/// Only the winner and its worst case are reported, so an alternative is
/// scored only as far as it can still win (branch and bound): the worst
/// case is a minimum over distances, and any one distance's PSNR bounds it
/// from above. Each alternative is first scored at the distance where the
/// design's own bank is worst; they are then taken from the highest bound
/// down, and one is dropped at the first distance whose PSNR cannot beat
/// the best so far ([`beats`], which keeps the serial rule's tie-break).
/// Every PSNR computed is the full scoring's, so the rows are the serial
/// rule's exactly; what is saved is the frames of alternatives that lose.
/// The (design, regime) cells are independent (own noise model, seeds
/// fixed by the list position) and run in parallel.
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
    cells
        .par_iter()
        .map(|(i, c, fw, rn, noise)| {
            let (worst_psnr_db, reoptimised) =
                best_in_regime(frame, c, alternatives(c), noise, progress)?;
            Ok(RegimeRow {
                design: *i,
                full_well_e: *fw,
                read_noise_e: *rn,
                worst_psnr_db,
                reoptimised,
            })
        })
        .collect()
}

/// The best of a design's bank and its first `n_alternatives` alternatives
/// under `noise` ([`sweep`]): the worst-case PSNR and, when an alternative
/// won, its value. Advances `progress` by one per bank.
fn best_in_regime(
    frame: &Frame,
    c: &Candidate,
    n_alternatives: usize,
    noise: &NoiseModel,
    progress: &dyn Progress,
) -> WorkflowResult<(f64, Option<f64>)> {
    let own = c.bank.scorer(&frame.scene, noise, frame.prior)?;
    let own_psnr = (0..own.len())
        .into_par_iter()
        .map(|k| own.psnr(k))
        .collect::<Result<Vec<f64>, _>>()?;
    progress.advance(1);
    let alternatives: Vec<usize> = (0..n_alternatives)
        .filter(|&j| c.searched_value != Some(c.alternatives[j].0))
        .collect();
    progress.advance((n_alternatives - alternatives.len()) as u64);
    let scorers = alternatives
        .par_iter()
        .map(|&j| c.alternatives[j].1.scorer(&frame.scene, noise, frame.prior))
        .collect::<Result<Vec<_>, _>>()?;
    let (worst, winner) = branch_and_bound(
        &own_psnr,
        alternatives.len(),
        |a, k| Ok(scorers[a].psnr(k)?),
        &|| progress.advance(1),
    )?;
    Ok((worst, winner.map(|a| c.alternatives[alternatives[a]].0)))
}

/// The serial rule of [`sweep`] with pruning: `own` holds the design's
/// PSNR at every distance, `psnr(a, k)` scores alternative `a` (of
/// `n_alternatives`, in list order) at distance `k`. Returns the best worst
/// case and the winning alternative (`None`: the design's own bank);
/// `done` is called once per alternative.
///
/// # Errors
/// The first error of `psnr`.
fn branch_and_bound(
    own: &[f64],
    n_alternatives: usize,
    psnr: impl Fn(usize, usize) -> WorkflowResult<f64> + Sync,
    done: &(dyn Fn() + Sync),
) -> WorkflowResult<(f64, Option<usize>)> {
    let mut best = Best {
        worst: worst_case(own),
        alternative: None,
    };
    if n_alternatives == 0 || own.is_empty() {
        return Ok((best.worst, None));
    }
    // the design's own distances from worst to best (NaN, which the worst
    // case skips, last)
    let mut order: Vec<usize> = (0..own.len()).collect();
    order.sort_by(|&a, &b| nan_last(own[a]).total_cmp(&nan_last(own[b])));
    let first = order[0];
    let mut bounded = (0..n_alternatives)
        .into_par_iter()
        .map(|a| Ok((a, psnr(a, first)?)))
        .collect::<WorkflowResult<Vec<_>>>()?;
    // highest bound first, ties in list order
    bounded.sort_by(|x, y| {
        nan_last(-x.1)
            .total_cmp(&nan_last(-y.1))
            .then(x.0.cmp(&y.0))
    });
    for (a, p_first) in bounded {
        let mut scores = vec![f64::NAN; own.len()];
        scores[first] = p_first;
        let mut alive = !best.rules_out(p_first, a);
        for &k in &order[1..] {
            if !alive {
                break;
            }
            scores[k] = psnr(a, k)?;
            alive = !best.rules_out(scores[k], a);
        }
        if alive {
            let w = worst_case(&scores);
            if beats(w, a, &best) {
                best = Best {
                    worst: w,
                    alternative: Some(a),
                };
            }
        }
        done();
    }
    Ok((best.worst, best.alternative))
}

/// The best so far in a regime: its worst-case PSNR and which alternative
/// holds it (`None`: the design's own bank).
struct Best {
    worst: f64,
    alternative: Option<usize>,
}

impl Best {
    /// Whether one distance's PSNR `p` of alternative `j` already shows
    /// that `j` cannot replace the best: its worst case is at most `p`.
    /// A NaN PSNR, which the worst case skips, rules nothing out.
    fn rules_out(&self, p: f64, j: usize) -> bool {
        !p.is_nan() && !beats(p, j, self)
    }
}

/// Whether a worst case `w` of alternative `j` replaces `best` under the
/// serial rule (own bank first, then alternatives in list order, each
/// replacing only when strictly better): strictly higher, or equal and
/// earlier in the list than the alternative that holds the best.
fn beats(w: f64, j: usize, best: &Best) -> bool {
    w > best.worst || (w == best.worst && best.alternative.is_some_and(|i| j < i))
}

/// The worst case of a list of PSNRs: the minimum folded from `+∞` with
/// `f64::min` in list order, as [`aperture::edof::study::PsfBank::worst_psnr`] folds it.
fn worst_case(psnr: &[f64]) -> f64 {
    psnr.iter().copied().fold(f64::INFINITY, f64::min)
}

/// NaN as `+∞` for sorting (NaN PSNRs go last, after every number).
fn nan_last(v: f64) -> f64 {
    if v.is_nan() {
        f64::INFINITY
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The serial rule of [`sweep`], as it was computed before the pruning:
    /// every alternative scored at every distance, taken in list order.
    fn serial(own: &[f64], alts: &[Vec<f64>]) -> (f64, Option<usize>) {
        let nominal = worst_case(own);
        let (mut w, mut winner) = (nominal, None);
        for (a, scores) in alts.iter().enumerate() {
            let wa = worst_case(scores);
            if wa > w {
                (w, winner) = (wa, Some(a));
            }
        }
        (w, winner)
    }

    /// PSNRs from a few levels (so that ties are common), some NaN.
    fn level() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => (0u8..6).prop_map(|v| 15.0 + f64::from(v)),
            1 => Just(f64::NAN),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn pruning_gives_the_serial_rule_exactly(
            (own, alts) in (1usize..6).prop_flat_map(|d| (
                prop::collection::vec(level(), d),
                prop::collection::vec(prop::collection::vec(level(), d), 0..6),
            ))
        ) {
            let calls = std::sync::atomic::AtomicUsize::new(0);
            let (w, winner) = branch_and_bound(
                &own,
                alts.len(),
                |a, k| Ok(alts[a][k]),
                &|| { calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed); },
            ).unwrap();
            let (ws, winner_s) = serial(&own, &alts);
            prop_assert!(w.to_bits() == ws.to_bits(), "{w} vs serial {ws}");
            prop_assert_eq!(winner, winner_s);
            prop_assert_eq!(calls.into_inner(), alts.len());
        }
    }

    #[test]
    fn a_losing_alternative_is_dropped_at_its_first_distance() {
        // own worst 20; alternative 0 is worse everywhere, alternative 1
        // wins at 22, alternative 2 ties alternative 1 but comes later
        let own = [20.0, 25.0, 30.0];
        let alts = [
            vec![18.0, 19.0, 19.0],
            vec![22.0, 23.0, 24.0],
            vec![22.0, 22.0, 22.0],
        ];
        let scored = std::sync::Mutex::new(Vec::new());
        let (w, winner) = branch_and_bound(
            &own,
            alts.len(),
            |a, k| {
                scored.lock().unwrap().push((a, k));
                Ok(alts[a][k])
            },
            &|| {},
        )
        .unwrap();
        assert_eq!((w, winner), (22.0, Some(1)));
        let scored = scored.into_inner().unwrap();
        // each at the own bank's worst distance (0); then only the leader
        // (alternatives 1 and 2 tie at 22: list order) is scored further,
        // and alternative 2 stops at its first distance, which only ties
        assert_eq!(scored.iter().filter(|s| s.0 == 0).count(), 1);
        assert_eq!(scored.iter().filter(|s| s.0 == 1).count(), 3);
        assert_eq!(scored.iter().filter(|s| s.0 == 2).count(), 1);
    }
}
