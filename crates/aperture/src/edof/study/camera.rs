//! The study's camera (lens, pupil sampling, pixels, noise), its prior and
//! its score rows, with the checks every entry point makes.

use crate::error::{check_array, require_positive, Error, Result};
use crate::fft::Precision;
use crate::imaging::formation::FocusedLens;
use crate::noise::NoiseModel;
use ndarray::Array2;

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
    /// Width of the study's transforms (module doc, "Precision").
    pub precision: Precision,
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
            precision: Precision::F64,
        }
    }

    /// The same camera with the study's transforms in another precision.
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// The same camera with another pixel model.
    pub fn with_pixel(mut self, pixel: DetectorPixel) -> Self {
        self.pixel = pixel;
        self
    }

    /// PSF samples per pixel for a design at `f_number`: 1 for point
    /// pixels, the alias-free [`crate::edof::pixel::oversampling`] for box pixels.
    pub fn oversampling(&self, f_number: f64) -> usize {
        match self.pixel {
            DetectorPixel::Point => 1,
            DetectorPixel::Box { .. } => {
                crate::edof::pixel::oversampling(self.padding * f_number / self.lens.f_number)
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
pub(super) fn check_scene_dim((r, c): (usize, usize)) -> Result<()> {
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
pub(super) fn check_scene(scene: &Array2<f64>) -> Result<()> {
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
pub(super) fn check_distance(field: &str, z: f64, focal_length_m: f64) -> Result<()> {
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
