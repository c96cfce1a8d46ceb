//! One-call scores of a pupil over a range (restored, stopped down), the
//! summaries of a curve (worst case, range above a threshold) and the
//! geometric rules (harmonic focus, stopped-down f-number, cubic search).

use super::*;
use crate::dof;
use crate::error::{require_positive, Error, Result};
use crate::pupil::{Aperture, PhaseTerm, Pupil};
use ndarray::Array2;

/// The shared engine: `f_number` sets the light factor `(N0/N)²`.
pub(super) fn evaluate(
    camera: &StudyCamera,
    pupil: &Pupil,
    f_number: f64,
    scene: &Array2<f64>,
    distances_m: &[f64],
    filter_distance_m: f64,
    prior: StudyPrior,
) -> Result<Vec<QualityRow>> {
    check_scene(scene)?;
    let bank = PsfBank::new(
        camera,
        pupil,
        f_number,
        scene.dim(),
        distances_m,
        filter_distance_m,
    )?;
    bank.score(scene, &camera.noise, prior)
}

/// Restored quality of `pupil` on the camera, at each distance of
/// `distances_m`, with one Wiener filter built for the PSF at
/// `filter_distance_m` and the [`StudyPrior::SceneSpectrum`] prior (module
/// doc for the model).
///
/// # Errors
/// [`Error::InvalidInput`] for an invalid camera, pupil or scene, an empty
/// distance list or a distance not beyond the focal length;
/// [`Error::Undersampled`] when the pupil phase plus the largest defocus is
/// not resolved by `camera.pupil_samples`.
pub fn restored_quality(
    camera: &StudyCamera,
    pupil: &Pupil,
    scene: &Array2<f64>,
    distances_m: &[f64],
    filter_distance_m: f64,
) -> Result<Vec<QualityRow>> {
    restored_quality_with(
        camera,
        pupil,
        scene,
        distances_m,
        filter_distance_m,
        StudyPrior::SceneSpectrum,
    )
}

/// As [`restored_quality`] with a chosen signal prior.
///
/// # Errors
/// As [`restored_quality`]; with [`StudyPrior::FitPowerLaw`], also when too
/// few spectral rings rise above the noise to fit.
pub fn restored_quality_with(
    camera: &StudyCamera,
    pupil: &Pupil,
    scene: &Array2<f64>,
    distances_m: &[f64],
    filter_distance_m: f64,
    prior: StudyPrior,
) -> Result<Vec<QualityRow>> {
    evaluate(
        camera,
        pupil,
        camera.lens.f_number,
        scene,
        distances_m,
        filter_distance_m,
        prior,
    )
}

/// Restored quality of the same pupil shape stopped down to `f_number`
/// (`N ≥ N0`): the pupil width becomes `F/N`, defocus is counted for `N`,
/// the PSF stays on the camera's sample grid `λ·N0/Q`, and the signal is
/// scaled by the light factor `(N0/N)²` before noise (exposure time and
/// scene radiance unchanged); the restored image is divided by that factor.
/// The focus distance stays the camera's. Restored with one Wiener filter
/// at `filter_distance_m`, prior [`StudyPrior::SceneSpectrum`].
///
/// # Errors
/// As [`restored_quality`], and [`Error::InvalidInput`] for `f_number`
/// below the camera's.
pub fn stopped_down_quality(
    camera: &StudyCamera,
    pupil: &Pupil,
    f_number: f64,
    scene: &Array2<f64>,
    distances_m: &[f64],
    filter_distance_m: f64,
) -> Result<Vec<QualityRow>> {
    require_positive("f_number", f_number)?;
    let n0 = camera.lens.f_number;
    if f_number < n0 {
        return Err(Error::invalid(
            "f_number",
            f_number,
            format!("stopping down needs N >= the camera's N0 = {n0}"),
        ));
    }
    evaluate(
        camera,
        pupil,
        f_number,
        scene,
        distances_m,
        filter_distance_m,
        StudyPrior::SceneSpectrum,
    )
}

/// Worst PSNR and worst SSIM over `rows` (each minimised separately);
/// `None` for no rows. NaN scores are ignored.
pub fn worst_case(rows: &[QualityRow]) -> Option<(f64, f64)> {
    if rows.is_empty() {
        return None;
    }
    let p = rows.iter().map(|r| r.psnr_db).fold(f64::INFINITY, f64::min);
    let s = rows.iter().map(|r| r.ssim).fold(f64::INFINITY, f64::min);
    Some((p, s))
}

/// The contiguous interval of distances `(near_m, far_m)` around the row
/// nearest `filter_distance_m` over which the PSNR stays at or above
/// `psnr_threshold_db`, the rows taken in order of distance; `None` when
/// there are no rows or the row nearest the filter distance is already below
/// the threshold. The ends are sampled distances (no interpolation).
pub fn range_above(
    rows: &[QualityRow],
    filter_distance_m: f64,
    psnr_threshold_db: f64,
) -> Option<(f64, f64)> {
    let mut sorted: Vec<&QualityRow> = rows.iter().filter(|r| r.distance_m.is_finite()).collect();
    sorted.sort_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
    let start = sorted
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let da = (a.1.distance_m - filter_distance_m).abs();
            let db = (b.1.distance_m - filter_distance_m).abs();
            da.total_cmp(&db)
        })
        .map(|(i, _)| i)?;
    let ok = |i: usize| sorted[i].psnr_db >= psnr_threshold_db;
    if !ok(start) {
        return None;
    }
    let (mut lo, mut hi) = (start, start);
    while lo > 0 && ok(lo - 1) {
        lo -= 1;
    }
    while hi + 1 < sorted.len() && ok(hi + 1) {
        hi += 1;
    }
    Some((sorted[lo].distance_m, sorted[hi].distance_m))
}

/// Harmonic-mean focus `2·near·far/(near + far)` (`2·near` for an infinite
/// far end): the focus distance whose defocus is equal and opposite at the
/// two ends of `[near, far]`.
pub fn harmonic_focus_m(near_m: f64, far_m: f64) -> f64 {
    2.0 / (1.0 / near_m + 1.0 / far_m)
}

/// The f-number at which the geometric depth of field of the camera's lens,
/// focused at [`harmonic_focus_m`]`(near_m, far_m)`, just covers
/// `[near_m, far_m]` for a circle of confusion `coc_m` (a diameter on the
/// detector): with the blur `c = (F/N)·d·|1/z − 1/s|` of
/// [`dof::blur_diameter_m`] (`d` the image distance of the focus `s`),
/// equal at both ends,
///
/// ```text
/// N = F · d · (1/near − 1/far) / (2 · coc)
/// ```
///
/// and [`dof::dof_limits`] at this `N` returns `[near, far]`. Diffraction is
/// ignored. The light collected scales as `1/N²`: relative to the camera's
/// `N0`, the signal is `(N0/N)²` of the full aperture's, which is what
/// [`stopped_down_quality`] models. The result may be below `N0` when the
/// camera already covers the range.
///
/// # Errors
/// [`Error::InvalidInput`] for an invalid camera or circle of confusion,
/// `near_m` not beyond the focal length, or `far_m ≤ near_m` (`far_m` may be
/// infinite).
pub fn stopped_down_f_number(
    camera: &StudyCamera,
    near_m: f64,
    far_m: f64,
    coc_m: f64,
) -> Result<f64> {
    camera.validate()?;
    let f = camera.lens.focal_length_m;
    check_distance("near_m", near_m, f)?;
    if far_m.is_nan() || far_m <= near_m {
        return Err(Error::invalid(
            "far_m",
            far_m,
            "must be beyond near_m (infinity allowed)",
        ));
    }
    require_positive("coc_m", coc_m)?;
    let s = harmonic_focus_m(near_m, far_m);
    let d = dof::image_distance_m(f, s);
    Ok(f * d * (1.0 / near_m - 1.0 / far_m) / (2.0 * coc_m))
}

/// A square pupil carrying the cubic phase `α(x³ + y³)` (waves at the edge).
pub fn square_cubic_pupil(alpha_waves: f64) -> Pupil {
    Pupil {
        aperture: Aperture::Square,
        phase: Vec::new(),
    }
    .with(PhaseTerm::Cubic {
        alpha_waves,
        beta_waves: 0.0,
    })
}

/// Grid search of the cubic strength: for each candidate `α` (waves) the
/// square cubic pupil of [`square_cubic_pupil`] is scored by
/// [`restored_quality`] with its own filter at `filter_distance_m`; returns
/// the `α` with the best worst-case PSNR over `distances_m` and that PSNR
/// (the first candidate wins ties): the grid stage of the one EDOF
/// optimiser, [`crate::edof::search::grid_then_golden`].
///
/// # Errors
/// [`Error::InvalidInput`] for an empty or non-finite candidate list, and
/// every error of [`restored_quality`] — in particular
/// [`Error::Undersampled`] for a candidate whose phase `camera.pupil_samples`
/// does not resolve (the error gives the samples needed).
pub fn optimise_cubic_alpha(
    camera: &StudyCamera,
    scene: &Array2<f64>,
    distances_m: &[f64],
    filter_distance_m: f64,
    candidates_waves: &[f64],
) -> Result<(f64, f64)> {
    if candidates_waves.is_empty() {
        return Err(Error::invalid(
            "candidates_waves",
            "[]",
            "give at least one cubic strength (waves)",
        ));
    }
    if let Some(a) = candidates_waves.iter().find(|a| !a.is_finite()) {
        return Err(Error::invalid(
            "candidates_waves",
            a,
            "cubic strengths must be finite (waves)",
        ));
    }
    let best = crate::edof::search::grid_search(candidates_waves, |alpha| {
        let rows = restored_quality(
            camera,
            &square_cubic_pupil(alpha),
            scene,
            distances_m,
            filter_distance_m,
        )?;
        Ok(worst_case(&rows).map_or(f64::NEG_INFINITY, |w| w.0))
    })?;
    best.map(|b| (b.value, b.score)).ok_or_else(|| {
        Error::invalid(
            "candidates_waves",
            "[]",
            "give at least one cubic strength (waves)",
        )
    })
}
