//! A design's PSFs over the range and its one restoration filter, computed
//! once and scored under any noise model: planar scenes at each distance,
//! or a scene with a depth map, layer by layer.

use super::*;
use crate::error::{require_positive, Error, Result};
use crate::imaging::formation::FocusedLens;
use crate::noise::NoiseModel;
use crate::pupil::Pupil;
use crate::restore::{
    convolve_periodic_in, psnr, ssim, Deconvolver, NoiseLevel, Precision, PreparedWiener,
    RadialSpectrum, SignalPrior, Wiener,
};
use ndarray::Array2;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// The PSFs of one design at a list of object distances and its one
/// restoration filter's PSF, computed once so that the design can be scored
/// under many noise models (the regime sweep) without recomputing optics.
#[derive(Debug, Clone)]
pub struct PsfBank {
    /// f-number of the design (the camera's `N0`, or larger when stopped down).
    pub f_number: f64,
    /// Samples across the pupil actually used (the camera's, or a few more
    /// when that makes the fast FFT grid exact).
    pub pupil_samples: usize,
    /// Whether the PSFs came from the FFT grid (else from the matrix Fourier
    /// transform).
    pub fft_grid: bool,
    /// Signal relative to the camera at `N0`: `(N0/N)²`.
    pub light: f64,
    /// Distance the filter is built for (m).
    pub filter_distance_m: f64,
    /// Folded, unit-sum PSF at `filter_distance_m`, on the scene's grid.
    pub filter_psf: Array2<f64>,
    /// `(distance_m, w20_waves, folded unit-sum PSF)` per distance, in list order.
    pub entries: Vec<(f64, f64, Array2<f64>)>,
    /// Width of the bank's transforms: the FFT PSFs, the blur and the
    /// Wiener filter (the camera's, see the module doc).
    pub precision: Precision,
    /// What the last scene scored needs at every noise level (shared by clones).
    cache: SceneCache,
}

/// The noise-independent part of scoring one scene: the blurred images at
/// every distance (light factor applied, clipped at 0) and the filter
/// prepared with the prior, kept for the last scene and prior scored.
#[derive(Clone, Default)]
struct SceneCache(Arc<Mutex<Option<Arc<ScenePart>>>>);

struct ScenePart {
    scene: Array2<f64>,
    prior: StudyPrior,
    blurred: Vec<Array2<f64>>,
    wiener: PreparedWiener,
}

impl std::fmt::Debug for SceneCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SceneCache")
    }
}

/// One scored distance: its row and the images behind it.
#[derive(Debug, Clone)]
pub struct ScoredDistance {
    /// Distance, defocus and scores.
    pub row: QualityRow,
    /// The simulated measurement, divided by the light factor (full-well
    /// fractions at `N0`), unclipped.
    pub measured: Array2<f64>,
    /// The restored image, clipped to `[0, 1]`.
    pub restored: Array2<f64>,
}

/// A bank prepared for one scene, prior and noise model
/// ([`PsfBank::scorer`]): the restored PSNR of any of its distances.
pub struct BankScorer<'a> {
    bank: &'a PsfBank,
    scene: &'a Array2<f64>,
    noise: NoiseModel,
    part: Arc<ScenePart>,
    wiener: PreparedWiener,
}

impl BankScorer<'_> {
    /// Number of distances of the bank.
    pub fn len(&self) -> usize {
        self.bank.entries.len()
    }

    /// Whether the bank has no distance (never, once built).
    pub fn is_empty(&self) -> bool {
        self.bank.entries.is_empty()
    }

    /// The restored PSNR (dB) at list position `k`: element `k` of
    /// [`PsfBank::psnr_at`].
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for `k` beyond the bank's distances; the
    /// errors of the noise model and the filter.
    pub fn psnr(&self, k: usize) -> Result<f64> {
        let blurred = self.part.blurred.get(k).ok_or_else(|| {
            Error::invalid(
                "distance index",
                k,
                format!("the bank has {} distances", self.len()),
            )
        })?;
        let (_, restored) = self.bank.frame(k, blurred, &self.wiener, &self.noise)?;
        psnr(&restored, self.scene, 1.0)
    }
}

/// One depth layer's score in [`PsfBank::score_depth_map`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerScore {
    /// Layer distance, defocus and the scores over its pixels (SSIM NaN
    /// when no full SSIM window is centred in the layer).
    pub row: QualityRow,
    /// Pixels in the layer.
    pub pixels: usize,
}

/// The score of a scene with a depth map.
#[derive(Debug, Clone)]
pub struct DepthScore {
    /// Layers present in the map, near to far.
    pub layers: Vec<LayerScore>,
    /// PSNR of the whole restored image (dB).
    pub psnr_db: f64,
    /// Mean SSIM of the whole image.
    pub ssim: f64,
    /// The measurement (full-well fractions at `N0`).
    pub measured: Array2<f64>,
    /// The restored image, clipped to `[0, 1]`.
    pub restored: Array2<f64>,
}

impl PsfBank {
    /// Computes the PSFs of `pupil` at `f_number` on a scene grid of shape
    /// `scene_dim` (module doc for the model).
    ///
    /// # Errors
    /// As [`restored_quality`]; also `f_number` below the camera's.
    pub fn new(
        camera: &StudyCamera,
        pupil: &Pupil,
        f_number: f64,
        scene_dim: (usize, usize),
        distances_m: &[f64],
        filter_distance_m: f64,
    ) -> Result<Self> {
        require_positive("f_number", f_number)?;
        let n0 = camera.lens.f_number;
        if f_number < n0 * (1.0 - 1e-12) {
            return Err(Error::invalid(
                "f_number",
                f_number,
                format!("a design cannot open beyond the camera's N0 = {n0}"),
            ));
        }
        check_scene_dim(scene_dim)?;
        if distances_m.is_empty() {
            return Err(Error::invalid(
                "distances_m",
                "[]",
                "give at least one object distance",
            ));
        }
        let f = camera.lens.focal_length_m;
        for z in distances_m {
            check_distance("distances_m", *z, f)?;
        }
        check_distance("filter_distance_m", filter_distance_m, f)?;
        let design = Design::new(camera, pupil, f_number, scene_dim)?;
        let engine = design.engine();
        // the filter's PSF first and alone, then the distances', whose first
        // error in list order is returned whatever the threads' timing: an
        // undersampled pupil's refusal says how far to raise the sampling,
        // so which refusal comes back must not depend on the schedule
        let filter_psf = design.folded_psf(engine.as_ref(), filter_distance_m, scene_dim)?;
        let entries = distances_m
            .par_iter()
            .map(|&z| {
                let psf = design.folded_psf(engine.as_ref(), z, scene_dim)?;
                Ok((z, design.w20(z), psf))
            })
            .collect::<Vec<Result<_>>>()
            .into_iter()
            .collect::<Result<Vec<_>>>()?;
        Ok(PsfBank {
            f_number,
            pupil_samples: design.pupil.n(),
            fft_grid: design.fft_plan.is_some(),
            light: (n0 / f_number).powi(2),
            filter_distance_m,
            filter_psf,
            entries,
            precision: camera.precision,
            cache: SceneCache::default(),
        })
    }

    /// Scores the bank on `scene` under `noise` (the camera's noise model or
    /// another one of a regime sweep), keeping the images. The seed of the
    /// `k`-th distance is `noise.seed + k`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a scene of another shape than the bank's,
    /// values outside `[0, 1]` or an invalid noise model.
    pub fn score_images(
        &self,
        scene: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<Vec<ScoredDistance>> {
        self.check_scored(scene, noise)?;
        let (part, wiener) = self.prepared(scene, noise, prior)?;
        let light = self.light;
        // one filter for every distance, prepared once per scene; the
        // distances are independent (own seed, own images), so they run in
        // parallel and are collected in list order
        self.entries
            .par_iter()
            .zip(part.blurred.par_iter())
            .enumerate()
            .map(|(k, ((z, w20, _), blurred))| {
                let (measured, restored) = self.frame(k, blurred, &wiener, noise)?;
                Ok(ScoredDistance {
                    row: QualityRow {
                        distance_m: *z,
                        w20_waves: *w20,
                        psnr_db: psnr(&restored, scene, 1.0)?,
                        ssim: ssim(&restored, scene, 1.0)?,
                    },
                    measured: measured.mapv(|v| v / light),
                    restored,
                })
            })
            .collect()
    }

    /// The PSNR (dB) of [`PsfBank::score_images`] at every distance, in list
    /// order, without the SSIM and the images: the same measurements,
    /// restorations and PSNRs bit for bit (one code path,
    /// [`PsfBank::frame`]), for the searches and the regime sweep, which
    /// rank designs by the worst-case PSNR alone.
    ///
    /// # Errors
    /// As [`PsfBank::score_images`].
    pub fn psnr_at(
        &self,
        scene: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<Vec<f64>> {
        let scorer = self.scorer(scene, noise, prior)?;
        (0..self.entries.len())
            .into_par_iter()
            .map(|k| scorer.psnr(k))
            .collect()
    }

    /// The bank prepared to score `scene` under `noise` one distance at a
    /// time ([`BankScorer::psnr`]): the same frames and PSNRs as
    /// [`PsfBank::psnr_at`], bit for bit, for searches that stop scoring a
    /// design as soon as one distance rules it out.
    ///
    /// # Errors
    /// As [`PsfBank::score_images`].
    pub fn scorer<'a>(
        &'a self,
        scene: &'a Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<BankScorer<'a>> {
        self.check_scored(scene, noise)?;
        let (part, wiener) = self.prepared(scene, noise, prior)?;
        Ok(BankScorer {
            bank: self,
            scene,
            noise: *noise,
            part,
            wiener,
        })
    }

    /// The worst-case PSNR of [`PsfBank::psnr_at`]: the minimum, folded
    /// from `+∞` with `f64::min` as [`worst_case`] folds it (so the same
    /// value as `worst_case(&self.score(..)?)`'s first element).
    ///
    /// # Errors
    /// As [`PsfBank::score_images`].
    pub fn worst_psnr(
        &self,
        scene: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<f64> {
        Ok(self
            .psnr_at(scene, noise, prior)?
            .into_iter()
            .fold(f64::INFINITY, f64::min))
    }

    /// The checks of [`PsfBank::score_images`] on its inputs.
    fn check_scored(&self, scene: &Array2<f64>, noise: &NoiseModel) -> Result<()> {
        check_scene(scene)?;
        noise.validate()?;
        if scene.dim() != self.filter_psf.dim() {
            return Err(Error::invalid(
                "scene",
                format!("{:?}", scene.dim()),
                format!(
                    "the PSF bank was computed for a {:?} scene",
                    self.filter_psf.dim()
                ),
            ));
        }
        Ok(())
    }

    /// The scene part and the one filter with the noise variance of `noise`.
    fn prepared(
        &self,
        scene: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<(Arc<ScenePart>, PreparedWiener)> {
        let part = self.scene_part(scene, noise, prior)?;
        let wiener = part.wiener.with_noise(NoiseLevel::Model(*noise))?;
        Ok((part, wiener))
    }

    /// One frame at list position `k`: the measurement of `blurred` under
    /// `noise` seeded `noise.seed + k` (wrapping) and its restoration with
    /// the one filter, divided by the light factor and clipped to `[0, 1]`.
    fn frame(
        &self,
        k: usize,
        blurred: &Array2<f64>,
        wiener: &PreparedWiener,
        noise: &NoiseModel,
    ) -> Result<(Array2<f64>, Array2<f64>)> {
        let light = self.light;
        let draw = noise.with_seed(noise.seed.wrapping_add(k as u64));
        let measured = draw.apply(blurred)?;
        let (mut restored, _) = wiener.restore(&measured)?;
        restored.mapv_inplace(|v| (v / light).clamp(0.0, 1.0));
        Ok((measured, restored))
    }

    /// The noise-independent part of scoring `scene` with `prior`, from the
    /// cache when the last call scored the same scene and prior (`noise`
    /// only seeds the filter preparation, whose result does not depend on it).
    fn scene_part(
        &self,
        scene: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<Arc<ScenePart>> {
        // the lock is not held while the part is computed: that work runs on
        // rayon, whose waiting thread may take up another scoring of this
        // bank (the regime sweep scores banks in parallel), which would
        // then block on the lock its own thread holds
        {
            let slot = self.cache.0.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(part) = slot.as_ref() {
                if part.prior == prior && part.scene == scene {
                    return Ok(Arc::clone(part));
                }
            }
        }
        let light = self.light;
        let blurred = self
            .entries
            .par_iter()
            .map(|(_, _, psf)| {
                let blurred = convolve_periodic_in(scene, psf, self.precision)?;
                Ok(blurred.mapv(|v| (v * light).max(0.0)))
            })
            .collect::<Result<Vec<_>>>()?;
        let wiener = self
            .filter(scene, noise, prior)?
            .prepare(&self.filter_psf, scene.dim())?;
        let part = Arc::new(ScenePart {
            scene: scene.clone(),
            prior,
            blurred,
            wiener,
        });
        *self.cache.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(Arc::clone(&part));
        Ok(part)
    }

    /// Scores the bank on a scene with a depth map (metres per pixel): the
    /// bank's distances are the layers (every pixel goes to the layer
    /// nearest in `1/z`), the measurement is the layered formation of
    /// [`crate::imaging::formation::form_from_depth_map`] (the plain layer
    /// sum without occlusion, periodic edges, no pixel integration) with the bank's PSFs, then the
    /// light factor and `noise`; the one filter restores it. Each layer is
    /// scored over its own pixels (PSNR of the masked error, SSIM averaged
    /// over the windows centred in it), and the whole image once.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a depth map of another shape than the
    /// scene, non-positive or NaN depths, and the errors of
    /// [`PsfBank::score_images`].
    pub fn score_depth_map(
        &self,
        camera: &StudyCamera,
        scene: &Array2<f64>,
        depth_m: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<DepthScore> {
        use crate::imaging::formation::{
            assign_layers, form_from_depth_map, FormationOptions, LayerSpec,
        };
        check_scene(scene)?;
        noise.validate()?;
        if depth_m.dim() != scene.dim() {
            return Err(Error::invalid(
                "depth",
                format!("{:?}", depth_m.dim()),
                format!(
                    "the depth map must have the scene's shape {:?}",
                    scene.dim()
                ),
            ));
        }
        if let Some(((i, j), z)) = depth_m
            .indexed_iter()
            .find(|(_, z)| z.is_nan() || **z <= 0.0)
        {
            return Err(Error::invalid(
                "depth",
                z,
                format!("pixel ({i}, {j}): depths are object distances in metres, positive (inf allowed)"),
            ));
        }
        let distances: Vec<f64> = self.entries.iter().map(|e| e.0).collect();
        let spec = LayerSpec::Distances(distances.clone());
        let assignment = assign_layers(depth_m, &spec)?;
        let l = &camera.lens;
        let lens = FocusedLens::new(l.focal_length_m, self.f_number, l.focus_m, l.wavelength_m);
        let psf_for = |w20: f64| -> Result<Array2<f64>> {
            self.entries
                .iter()
                .min_by(|a, b| (a.1 - w20).abs().total_cmp(&(b.1 - w20).abs()))
                .map(|e| e.2.clone())
                .ok_or_else(|| Error::invalid("bank", "empty", "no PSF in the bank"))
        };
        let formed = form_from_depth_map(
            scene,
            depth_m,
            camera.sample_m(),
            &lens,
            &spec,
            // the plain layer sum: a single image with a depth map does not
            // know the background hidden behind near objects, and the
            // occlusion model darkens a band as wide as the PSF beside every
            // near edge (wide for coded pupils), which would score the model's
            // artefact rather than the optics
            &FormationOptions {
                occlusion: false,
                precision: self.precision,
                ..FormationOptions::default()
            },
            &psf_for,
        )?;
        let light = self.light;
        let wiener = self.filter(scene, noise, prior)?;
        let measured = noise.apply(&formed.blurred.mapv(|v| (v * light).max(0.0)))?;
        let (restored, _) = wiener.restore(&measured, &self.filter_psf)?;
        let restored = restored.mapv(|v| (v / light).clamp(0.0, 1.0));
        // the assigned layer of each pixel, in the order of the bank's distances
        let order: Vec<usize> = assignment
            .distances_m
            .iter()
            .map(|z| distances.iter().position(|d| d == z).unwrap_or(0))
            .collect();
        let mut layers = Vec::new();
        for (k, &bank_k) in order.iter().enumerate() {
            let mask = assignment.index.mapv(|i| i == k);
            let n = assignment.pixels[k];
            if n == 0 {
                continue;
            }
            let sse: f64 =
                ndarray::Zip::from(&restored)
                    .and(scene)
                    .and(&mask)
                    .fold(
                        0.0,
                        |acc, r, t, m| if *m { acc + (r - t) * (r - t) } else { acc },
                    );
            let mse = sse / n as f64;
            let psnr_db = if mse > 0.0 {
                -10.0 * mse.log10()
            } else {
                f64::INFINITY
            };
            let ssim_v = crate::restore::ssim_masked(&restored, scene, 1.0, &mask)?;
            let e = &self.entries[bank_k];
            layers.push(LayerScore {
                row: QualityRow {
                    distance_m: e.0,
                    w20_waves: e.1,
                    psnr_db,
                    ssim: ssim_v.unwrap_or(f64::NAN),
                },
                pixels: n,
            });
        }
        layers.sort_by(|a, b| a.row.distance_m.total_cmp(&b.row.distance_m));
        Ok(DepthScore {
            layers,
            psnr_db: psnr(&restored, scene, 1.0)?,
            ssim: ssim(&restored, scene, 1.0)?,
            measured: measured.mapv(|v| v / light),
            restored,
        })
    }

    /// The one Wiener filter of the design: the noise variance of `noise`
    /// and the signal prior of `prior` (the scene's spectrum at this light
    /// level, or a power law fitted to each measurement).
    fn filter(&self, scene: &Array2<f64>, noise: &NoiseModel, prior: StudyPrior) -> Result<Wiener> {
        let signal_prior = match prior {
            StudyPrior::SceneSpectrum => {
                SignalPrior::Spectrum(RadialSpectrum::measure(&scene.mapv(|v| v * self.light))?)
            }
            StudyPrior::FitPowerLaw => SignalPrior::FitPowerLaw,
        };
        Ok(Wiener::new(signal_prior, NoiseLevel::Model(*noise)).precision(self.precision))
    }

    /// The rows of [`PsfBank::score_images`] without the images.
    ///
    /// # Errors
    /// As [`PsfBank::score_images`].
    pub fn score(
        &self,
        scene: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<Vec<QualityRow>> {
        Ok(self
            .score_images(scene, noise, prior)?
            .into_iter()
            .map(|s| s.row)
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dof;
    use crate::imaging::formation::FocusedLens;
    use crate::restore::convolve_periodic;

    /// PSNR, SSIM, measurement and restored image of one distance.
    type Scored = (f64, f64, Array2<f64>, Array2<f64>);

    /// The scoring of one distance as `score_images` did it before the
    /// PSNR-only path (session 10): kept as the reference.
    fn reference_scores(
        bank: &PsfBank,
        scene: &Array2<f64>,
        noise: &NoiseModel,
        prior: StudyPrior,
    ) -> Result<Vec<Scored>> {
        let light = bank.light;
        let wiener = bank
            .filter(scene, noise, prior)?
            .prepare(&bank.filter_psf, scene.dim())?
            .with_noise(NoiseLevel::Model(*noise))?;
        bank.entries
            .iter()
            .enumerate()
            .map(|(k, (_, _, psf))| {
                let blurred = convolve_periodic(scene, psf)?.mapv(|v| (v * light).max(0.0));
                let draw = noise.with_seed(noise.seed.wrapping_add(k as u64));
                let measured = draw.apply(&blurred)?;
                let (restored, _) = wiener.restore(&measured)?;
                let restored = restored.mapv(|v| (v / light).clamp(0.0, 1.0));
                Ok((
                    psnr(&restored, scene, 1.0)?,
                    ssim(&restored, scene, 1.0)?,
                    measured.mapv(|v| v / light),
                    restored,
                ))
            })
            .collect()
    }

    /// On one thread: the radial ring sums of the spectrum prior and of the
    /// power-law fit (`restore::wiener::ring_average`) are rayon
    /// fold/reduce, whose association follows the work stealing, so two
    /// preparations of the same filter may differ in the last bits on
    /// several threads; on one they are one sequence of additions.
    #[test]
    fn psnr_only_scores_are_the_full_scores_bit_for_bit() {
        rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(psnr_only_scores_match);
    }

    fn psnr_only_scores_match() {
        let (f, n0, focus, lam) = (0.05, 2.0, 2.0, 550e-9);
        let camera = StudyCamera::new(
            FocusedLens::new(f, n0, focus, lam),
            64,
            2.0,
            NoiseModel::new(20_000.0, 3.0, 12, 7).unwrap(),
        );
        let distances: Vec<f64> = [1.5, 0.5, -0.5, -1.5]
            .iter()
            .map(|w| dof::object_distance_for_w20_m(f, n0, focus, w * lam).unwrap())
            .collect();
        // a broadband texture: a deterministic white part on a pattern
        let side = 48;
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let scene = Array2::from_shape_fn((side, side), |(i, j)| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let white = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            0.5 + 0.3 * white
                + 0.15 * ((i * 7 + j * 3) as f64 * 0.37).sin() * ((j as f64) * 0.21).cos()
        });
        let stopped = fft_exact_f_number(&camera, 64, 3.1);
        let (mut checked, mut refused) = (0, 0);
        for (pupil, n) in [(Pupil::circle(), n0), (Pupil::circle(), stopped)] {
            let bank = PsfBank::new(&camera, &pupil, n, scene.dim(), &distances, focus).unwrap();
            for noise in [
                camera.noise,
                NoiseModel::new(100.0, 20.0, 12, 1).unwrap(),
                NoiseModel::new(1e5, 1.0, 10, u64::MAX - 1).unwrap(),
            ] {
                for prior in [StudyPrior::SceneSpectrum, StudyPrior::FitPowerLaw] {
                    let Ok(want) = reference_scores(&bank, &scene, &noise, prior) else {
                        // a refused case (a power law fitted to too few
                        // rings) is refused by both paths
                        assert!(bank.score_images(&scene, &noise, prior).is_err());
                        assert!(bank.psnr_at(&scene, &noise, prior).is_err());
                        refused += 1;
                        continue;
                    };
                    let full = bank.score_images(&scene, &noise, prior).unwrap();
                    let fast = bank.psnr_at(&scene, &noise, prior).unwrap();
                    assert_eq!(full.len(), want.len());
                    assert_eq!(fast.len(), want.len());
                    for ((w, s), p) in want.iter().zip(&full).zip(&fast) {
                        assert_eq!(w.0.to_bits(), s.row.psnr_db.to_bits());
                        assert_eq!(w.0.to_bits(), p.to_bits());
                        assert_eq!(w.1.to_bits(), s.row.ssim.to_bits());
                        assert_eq!(w.2, s.measured);
                        assert_eq!(w.3, s.restored);
                        checked += 1;
                    }
                    let rows: Vec<QualityRow> = full.iter().map(|s| s.row).collect();
                    let worst = bank.worst_psnr(&scene, &noise, prior).unwrap();
                    assert_eq!(worst.to_bits(), worst_case(&rows).unwrap().0.to_bits());
                }
            }
        }
        // most cases are scored, each distance compared
        assert!(refused <= 4, "{refused} cases refused");
        assert_eq!(checked, (2 * 3 * 2 - refused) * distances.len());
    }

    #[test]
    fn psnr_only_scores_refuse_what_the_full_scores_refuse() {
        let camera = StudyCamera::new(
            FocusedLens::new(0.05, 2.0, 2.0, 550e-9),
            64,
            2.0,
            NoiseModel::new(20_000.0, 3.0, 12, 7).unwrap(),
        );
        let bank = PsfBank::new(&camera, &Pupil::circle(), 2.0, (32, 32), &[2.0], 2.0).unwrap();
        let other = Array2::from_elem((24, 32), 0.5);
        let e = bank
            .psnr_at(&other, &camera.noise, StudyPrior::SceneSpectrum)
            .unwrap_err();
        assert!(e.to_string().contains("scene"), "{e}");
        let mut bad = Array2::from_elem((32, 32), 0.5);
        bad[[3, 4]] = 1.5;
        assert!(bank
            .worst_psnr(&bad, &camera.noise, StudyPrior::SceneSpectrum)
            .is_err());
    }
}
