//! Digital extended depth of field: restored image quality of a pupil design
//! over a range of object distances, with one fixed restoration filter.
//!
//! The premise of digital EDOF (Brady §10.2; Cossairt, Gupta & Nayar 2013) is
//! that a coded pupil makes the PSF nearly invariant with depth, so that a
//! *single* deconvolution filter, built for the PSF at one distance, restores
//! the whole range. This module measures how well that works: a planar scene
//! is placed at each distance of a list, its measurement is simulated and
//! restored with the one filter, and the result is scored against the scene.
//! It also gives the conventional alternative, stopping the lens down until
//! its geometric depth of field covers the range, at the cost of light.
//!
//! # Conventions
//!
//! * **Scene.** An image with values in `[0, 1]`, read as the mean signal as
//!   a fraction of the full well of [`StudyCamera::noise`] *at the camera's
//!   own f-number*. One scene sample is one detector pixel, of pitch
//!   `p = λ·N0/Q` ([`StudyCamera::sample_m`]), `N0` the camera's f-number
//!   and `Q` its padding (pixels per `λ·N0`).
//! * **Pixels** ([`DetectorPixel`]). `Point` (the default): the pixel is a
//!   point sample of the optical image, `Q ≥ 1`. `Box`: the pixel
//!   integrates the optical image over a centred square of side `p·√ff`
//!   and the optics are computed on a grid fine enough to be alias-free,
//!   so the measurement aliases as a real detector does when `p > λN/2`
//!   ([`super::pixel`]); `Q ≥ 0.1` (pixels up to `10·λ·N0`).
//! * **Forward model.** The scene is treated as one period of a periodic
//!   image: the PSF of the design at the scene's distance is folded
//!   (wrapped) into the scene's period and applied by circular convolution
//!   ([`crate::restore::convolve_periodic`]). The folding is exact for the
//!   periodic model and keeps all the PSF's energy, even when the PSF is
//!   wider than the scene. The restorer uses the same periodic model, so the
//!   scores contain no edge artefacts — they are a best case for real edges.
//! * **PSF.** Monochromatic, at the lens wavelength, computed on a grid of
//!   `s` samples per pixel (`s = 1` for point pixels; for box pixels the
//!   smallest `s` with `s·Q·N/N0 ≥ 2`), folded into `s` times the scene's
//!   period and, for box pixels, integrated and sampled as above. Below,
//!   `Q` stands for `s·Q`. When `M = n·Q·N/N0`
//!   is an even integer (always at the camera's own f-number with an even
//!   `n·Q`; stopped-down f-numbers can be snapped to it with
//!   [`fft_exact_f_number`]), the FFT grid of the pupil
//!   ([`crate::psf::PsfEngine`], `M` samples of `λ·N·n/M = λ·N0/Q`) is the
//!   scene's sample grid, and its whole period is folded into the scene.
//!   Otherwise it is computed by matrix Fourier transform
//!   ([`crate::psf::mono_psf_on_grid`]) on the scene's sample grid, over a
//!   window of at most `n·λ·N_design` (the replica period of an `n`-sample
//!   pupil) and at most four times the scene's larger side (energy beyond
//!   that window is dropped before the PSF is scaled to unit sum). Defocus is `W20` of [`crate::dof::w20_waves`] for the design's
//!   f-number, the camera's focal length, focus distance and wavelength,
//!   added to the pupil's own phase. Undersampled pupil phases are refused
//!   with [`crate::Error::Undersampled`], which states the samples needed.
//! * **Noise.** [`crate::noise::NoiseModel::apply`] on the blurred scene
//!   times the light factor (1 for the camera; `(N0/N)²` for the lens
//!   stopped down from `N0` to `N`). The seed for the `k`-th distance of the
//!   list is `noise.seed + k` (wrapping), so every design sees the same
//!   random draws at the same list position (common random numbers).
//! * **Restoration.** One [`crate::restore::Wiener`] filter per call, built
//!   from the design's PSF at `filter_distance_m`, with the noise variance
//!   of the camera's model ([`crate::restore::NoiseLevel::Model`]) and the
//!   signal prior of [`StudyPrior`]. The restored image is divided by the
//!   light factor (the exposure gain a user applies) and clipped to
//!   `[0, 1]` before scoring.
//! * **Scores.** PSNR (dB, data range 1) and mean SSIM against the scene
//!   ([`crate::restore::metrics`]).
//!
//! # Sources
//!
//! * D. J. Brady, *Optical Imaging and Spectroscopy* (Wiley, 2009), §10.2.
//! * O. Cossairt, M. Gupta and S. K. Nayar, "When does computational
//!   imaging improve performance?", IEEE Trans. Image Process. 22, 447–458
//!   (2013).
//! * E. R. Dowski and W. T. Cathey, "Extended depth of field through
//!   wave-front coding", Appl. Opt. 34, 1859–1866 (1995).

use crate::dof;
use crate::error::{check_array, require_positive, Error, Result};
use crate::grid::{Grid, Plane};
use crate::imaging::formation::FocusedLens;
use crate::noise::NoiseModel;
use crate::psf::mono_psf_on_grid;
use crate::pupil::{Aperture, PhaseTerm, Pupil, SampledPupil};
use crate::restore::{
    convolve_periodic, psnr, ssim, Deconvolver, NoiseLevel, RadialSpectrum, SignalPrior, Wiener,
};
use ndarray::Array2;
use rayon::prelude::*;

/// Largest FFT image grid the study uses for a PSF (samples per side).
pub const MAX_FFT_GRID: usize = 8192;

/// The f-number nearest `f_number` (and not below the camera's `N0`) whose
/// FFT image grid is exactly the scene grid for an `n`-sample pupil: with
/// `M = n·Q·N/N0` an even integer, the FFT sample `λ·N·n/M` equals the
/// scene sample `λ·N0/Q`. The study's PSFs are then a fast FFT folded into
/// the scene (see the module doc); the change of `N` is below `N0/(n·Q)`.
pub fn fft_exact_f_number(camera: &StudyCamera, pupil_samples: usize, f_number: f64) -> f64 {
    let nq = pupil_samples as f64 * camera.padding;
    let n0 = camera.lens.f_number;
    let m = (2.0 * (nq * f_number / n0 / 2.0).round()).max(2.0 * (nq / 2.0).ceil());
    n0 * m / nq
}

/// Smallest scene side accepted (the SSIM window is 11 pixels).
pub const MIN_SCENE_SIDE: usize = 16;

/// Largest scene side accepted.
pub const MAX_SCENE_SIDE: usize = 4096;

/// How a detector pixel samples the optical image (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DetectorPixel {
    /// A point sample at the pixel centre.
    #[default]
    Point,
    /// The mean over a centred square active area of side `p·√fill_factor`
    /// (`fill_factor` the area fraction in `(0, 1]`).
    Box {
        /// Area fill factor in `(0, 1]`.
        fill_factor: f64,
    },
}

/// Smallest padding (pixels per `λ·N0`) of a study with box pixels.
pub const MIN_BOX_PADDING: f64 = 0.1;

/// The camera of a study: lens, PSF sampling and detector noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyCamera {
    /// Focal length, f-number `N0`, focus distance and wavelength.
    pub lens: FocusedLens,
    /// Samples across the pupil width.
    pub pupil_samples: usize,
    /// Zero-padding factor `Q`: the scene (and PSF) sample is `λ·N0/Q`.
    pub padding: f64,
    /// Detector noise; the scene value 1 fills the well at `N0`.
    pub noise: NoiseModel,
    /// How a pixel samples the optical image.
    pub pixel: DetectorPixel,
}

impl StudyCamera {
    /// A camera (checked by every function of this module).
    pub fn new(lens: FocusedLens, pupil_samples: usize, padding: f64, noise: NoiseModel) -> Self {
        StudyCamera {
            lens,
            pupil_samples,
            padding,
            noise,
            pixel: DetectorPixel::Point,
        }
    }

    /// The same camera with another pixel model.
    pub fn with_pixel(mut self, pixel: DetectorPixel) -> Self {
        self.pixel = pixel;
        self
    }

    /// PSF samples per pixel for a design at `f_number`: 1 for point
    /// pixels, the alias-free [`super::pixel::oversampling`] for box pixels.
    pub fn oversampling(&self, f_number: f64) -> usize {
        match self.pixel {
            DetectorPixel::Point => 1,
            DetectorPixel::Box { .. } => {
                super::pixel::oversampling(self.padding * f_number / self.lens.f_number)
            }
        }
    }

    /// Scene, PSF and detector sample pitch `λ·N0/Q` in metres.
    pub fn sample_m(&self) -> f64 {
        self.lens.wavelength_m * self.lens.f_number / self.padding
    }

    /// Checks every parameter.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for the first parameter out of range.
    pub fn validate(&self) -> Result<()> {
        self.lens.validate()?;
        if !self.lens.focus_m.is_finite() || self.lens.focus_m <= self.lens.focal_length_m {
            return Err(Error::invalid(
                "camera.lens.focus_m",
                self.lens.focus_m,
                "the study needs a finite focus distance beyond the focal length",
            ));
        }
        if !(8..=4096).contains(&self.pupil_samples) {
            return Err(Error::invalid(
                "camera.pupil_samples",
                self.pupil_samples,
                "must be in 8..=4096 (128 is a good start)",
            ));
        }
        require_positive("camera.padding", self.padding)?;
        match self.pixel {
            DetectorPixel::Point => {
                if !(1.0..=16.0).contains(&self.padding) {
                    return Err(Error::invalid(
                        "camera.padding",
                        self.padding,
                        "must be in [1, 16] for point pixels; 2 samples the intensity at Nyquist (box pixels allow down to 0.1)",
                    ));
                }
            }
            DetectorPixel::Box { fill_factor } => {
                if !(MIN_BOX_PADDING..=16.0).contains(&self.padding) {
                    return Err(Error::invalid(
                        "camera.padding",
                        self.padding,
                        format!("pixels per λ·N0 must be in [{MIN_BOX_PADDING}, 16] (a pixel pitch from λ·N0/16 to 10·λ·N0)"),
                    ));
                }
                if !(fill_factor > 0.0 && fill_factor <= 1.0) {
                    return Err(Error::invalid(
                        "detector.fill_factor",
                        fill_factor,
                        "must be in (0, 1] (area fraction of the pixel that collects light)",
                    ));
                }
            }
        }
        self.noise.validate()
    }
}

/// The signal prior of the study's Wiener filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StudyPrior {
    /// The radially averaged spectrum measured on the (light-scaled) scene
    /// itself: an oracle prior, identical for every design, so that designs
    /// are compared with the best filter of this family.
    #[default]
    SceneSpectrum,
    /// A power law fitted to each measured image at restore time
    /// ([`SignalPrior::FitPowerLaw`]): what a camera without the scene can do.
    /// The fit only uses rings where the filter's MTF is at least 0.1, so a
    /// strongly coded PSF (a cubic mask of several waves) can leave too few
    /// rings and the call fails with [`Error::InvalidInput`] (`wiener.prior`).
    FitPowerLaw,
}

/// Restored quality at one object distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityRow {
    /// Object distance in metres.
    pub distance_m: f64,
    /// Defocus of that distance in waves at the pupil edge (for the
    /// design's f-number).
    pub w20_waves: f64,
    /// PSNR of the restored image against the scene, dB (data range 1).
    pub psnr_db: f64,
    /// Mean SSIM of the restored image against the scene.
    pub ssim: f64,
}

/// Checks a scene shape: sides in `MIN_SCENE_SIDE..=MAX_SCENE_SIDE`.
fn check_scene_dim((r, c): (usize, usize)) -> Result<()> {
    if !(MIN_SCENE_SIDE..=MAX_SCENE_SIDE).contains(&r)
        || !(MIN_SCENE_SIDE..=MAX_SCENE_SIDE).contains(&c)
    {
        return Err(Error::invalid(
            "scene",
            format!("{r}×{c}"),
            format!("each side must be in {MIN_SCENE_SIDE}..={MAX_SCENE_SIDE} samples"),
        ));
    }
    Ok(())
}

/// Checks a scene: finite, in `[0, 1]`, sides in
/// `MIN_SCENE_SIDE..=MAX_SCENE_SIDE`.
fn check_scene(scene: &Array2<f64>) -> Result<()> {
    check_scene_dim(scene.dim())?;
    check_array("scene", scene)?;
    if let Some(v) = scene.iter().find(|v| !(0.0..=1.0).contains(*v)) {
        return Err(Error::invalid(
            "scene",
            v,
            "scene values are full-well fractions in [0, 1]",
        ));
    }
    Ok(())
}

/// Checks an object distance: beyond the focal length, `+∞` allowed (its
/// defocus is the finite `W20(∞) = −(D²/8)/s`).
fn check_distance(field: &str, z: f64, focal_length_m: f64) -> Result<()> {
    // false for NaN
    if z > focal_length_m {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            z,
            format!(
                "object distances must lie beyond the focal length ({focal_length_m} m); inf is allowed"
            ),
        ))
    }
}

/// A design evaluated on the camera's sample grid.
struct Design<'a> {
    camera: &'a StudyCamera,
    pupil: SampledPupil,
    f_number: f64,
    /// PSF samples per pixel (1 for point pixels).
    oversample: usize,
    /// Fine samples per `λ·N` at the design's f-number: `s·Q·N/N0`.
    fine_padding: f64,
    /// Side of the PSF window in fine samples (even).
    window: usize,
    /// The FFT plan when the FFT image grid (`M = n·Q` samples of `λN/Q`,
    /// `Q` the fine padding) is exactly the fine sample grid: an even
    /// integer `n·Q`. The whole FFT period is then folded into the scene,
    /// which keeps all the energy and is much faster than the matrix
    /// Fourier transform used otherwise.
    fft_plan: Option<crate::propagation::FocusPlan>,
}

impl<'a> Design<'a> {
    fn new(
        camera: &'a StudyCamera,
        pupil: &Pupil,
        f_number: f64,
        scene_dim: (usize, usize),
    ) -> Result<Self> {
        camera.validate()?;
        pupil.validate()?;
        require_positive("f_number", f_number)?;
        let lens = &camera.lens;
        let q = camera.padding * f_number / lens.f_number;
        let s_min = camera.oversampling(f_number);
        let (n, oversample) = fft_friendly_sampling(camera, q, s_min);
        let sampled = pupil.sample(n, lens.focal_length_m / f_number);
        if sampled.energy() <= 0.0 {
            return Err(Error::invalid(
                "pupil",
                "no transmission",
                "the pupil transmits nothing: check the mask or the obscuration",
            ));
        }
        let fine_padding = oversample as f64 * q;
        // replica period n·λ·N in fine samples of λ·N0/(s·Q)
        let period = n as f64 * fine_padding;
        let cap = 4 * oversample * scene_dim.0.max(scene_dim.1);
        let mut window = (period.floor() as usize).min(cap).max(2);
        window -= window % 2;
        let m_int = period.round();
        let fft_plan = if (period - m_int).abs() <= 1e-9 * period
            && (m_int as usize).is_multiple_of(2)
            && m_int as usize <= MAX_FFT_GRID
        {
            Some(crate::propagation::FocusPlan::new(n, m_int as usize)?)
        } else {
            None
        };
        Ok(Design {
            camera,
            pupil: sampled,
            f_number,
            oversample,
            fine_padding,
            window,
            fft_plan,
        })
    }

    fn w20(&self, z: f64) -> f64 {
        let l = &self.camera.lens;
        dof::w20_waves(
            l.focal_length_m,
            self.f_number,
            l.focus_m,
            z,
            l.wavelength_m,
        )
    }

    /// The FFT engine of the design, when its FFT grid is the fine grid;
    /// made once per bank, so that the base pupil field is computed once.
    fn engine(&self) -> Option<crate::psf::PsfEngine<'_>> {
        self.fft_plan.as_ref().map(|plan| {
            crate::psf::PsfEngine::with_plan(
                &self.pupil,
                plan.clone(),
                self.fine_padding,
                self.camera.lens.wavelength_m,
                self.f_number,
            )
        })
    }

    /// The PSF at distance `z` on the scene's pixels, folded into a `dim`
    /// period, unit sum; `engine` is [`Design::engine`].
    fn folded_psf(
        &self,
        engine: Option<&crate::psf::PsfEngine<'_>>,
        z: f64,
        dim: (usize, usize),
    ) -> Result<Array2<f64>> {
        let s = self.oversample;
        let optical = match engine {
            Some(engine) => engine.psf(self.w20(z))?.data,
            None => {
                let grid =
                    Grid::centred(self.window, self.camera.sample_m() / s as f64, Plane::Image);
                mono_psf_on_grid(
                    &self.pupil,
                    1.0,
                    self.w20(z),
                    self.camera.lens.wavelength_m,
                    self.f_number,
                    &grid,
                )?
            }
        };
        let fine_dim = (s * dim.0, s * dim.1);
        let mut folded = fold(&optical, fine_dim, (s * (dim.0 / 2), s * (dim.1 / 2)));
        if let DetectorPixel::Box { fill_factor } = self.camera.pixel {
            folded = super::pixel::integrate_box(&folded, s, fill_factor);
        }
        let total = folded.sum();
        if total > 0.0 {
            folded /= total;
        }
        Ok(folded)
    }
}

/// Pupil samples searched above the camera's for an FFT-exact grid.
const FFT_SEARCH_SAMPLES: usize = 64;

/// The pupil samples `n` (from the camera's up to [`FFT_SEARCH_SAMPLES`]
/// more) and PSF samples per pixel `s` (from `s_min` up to 2 more, box
/// pixels only) that make the FFT grid `n·s·q` an even integer no larger
/// than [`MAX_FFT_GRID`], so that the fast FFT path applies (`q` pixels per
/// `λ·N` of the design). The smallest grid wins; `(camera's n, s_min)` when
/// none does (the matrix Fourier transform is used then). More pupil
/// samples only sample the same pupil finer, and more PSF samples per pixel
/// only refine the alias-free grid, so the physics is unchanged.
fn fft_friendly_sampling(camera: &StudyCamera, q: f64, s_min: usize) -> (usize, usize) {
    let n0 = camera.pupil_samples;
    let s_max = match camera.pixel {
        DetectorPixel::Point => s_min,
        DetectorPixel::Box { .. } => s_min + 2,
    };
    let mut best: Option<(f64, usize, usize)> = None;
    for s in s_min..=s_max {
        for n in n0..=n0 + FFT_SEARCH_SAMPLES {
            let m = n as f64 * s as f64 * q;
            let mi = m.round();
            let exact = (m - mi).abs() <= 1e-9 * m && (mi as usize).is_multiple_of(2);
            if exact && mi as usize <= MAX_FFT_GRID && best.is_none_or(|b| mi < b.0) {
                best = Some((mi, n, s));
                break;
            }
        }
    }
    best.map_or((n0, s_min), |(_, n, s)| (n, s))
}

/// Wraps `psf` (centre at `m/2`) into a `dim` period with its centre at
/// `centre`.
fn fold(psf: &Array2<f64>, dim: (usize, usize), centre: (usize, usize)) -> Array2<f64> {
    let (r, c) = dim;
    let (pr, pc) = psf.dim();
    let wrap = |k: usize, from: usize, to: usize, n: usize| {
        (k as isize - from as isize + to as isize).rem_euclid(n as isize) as usize
    };
    let cols: Vec<usize> = (0..pc).map(|j| wrap(j, pc / 2, centre.1, c)).collect();
    let mut out = Array2::<f64>::zeros(dim);
    for (i, row) in psf.outer_iter().enumerate() {
        let mut dst = out.row_mut(wrap(i, pr / 2, centre.0, r));
        for (v, x) in row.iter().zip(&cols) {
            dst[*x] += v;
        }
    }
    out
}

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
        let filter_psf = design.folded_psf(engine.as_ref(), filter_distance_m, scene_dim)?;
        let entries = distances_m
            .par_iter()
            .map(|&z| {
                let psf = design.folded_psf(engine.as_ref(), z, scene_dim)?;
                Ok((z, design.w20(z), psf))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(PsfBank {
            f_number,
            pupil_samples: design.pupil.n(),
            fft_grid: design.fft_plan.is_some(),
            light: (n0 / f_number).powi(2),
            filter_distance_m,
            filter_psf,
            entries,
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
        let light = self.light;
        // one filter for every distance, prepared once
        let wiener = self
            .filter(scene, noise, prior)?
            .prepare(&self.filter_psf, scene.dim())?;
        self.entries
            .iter()
            .enumerate()
            .map(|(k, (z, w20, psf))| {
                let blurred = convolve_periodic(scene, psf)?.mapv(|v| (v * light).max(0.0));
                let draw = noise.with_seed(noise.seed.wrapping_add(k as u64));
                let measured = draw.apply(&blurred)?;
                let (restored, _) = wiener.restore(&measured)?;
                let restored = restored.mapv(|v| (v / light).clamp(0.0, 1.0));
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
        Ok(Wiener::new(signal_prior, NoiseLevel::Model(*noise)))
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

/// The shared engine: `f_number` sets the light factor `(N0/N)²`.
fn evaluate(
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
/// optimiser, [`super::search::grid_then_golden`].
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
    let best = super::search::grid_search(candidates_waves, |alpha| {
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
