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
//! * **Precision** ([`StudyCamera::precision`]).
//!   [`crate::fft::Precision::F32`] runs
//!   the study's transforms in single precision: the FFT PSFs
//!   ([`crate::psf::PsfEngine`] on an f32 plan; the matrix Fourier
//!   transform of a non-FFT-exact grid stays f64), the blur
//!   ([`crate::restore::convolve_periodic_in`]) and the Wiener filter
//!   ([`crate::restore::Wiener::precision`]). The pupil field, the fold,
//!   the unit-sum scale, the noise draws, the prior and the scores stay
//!   f64. Tested on the acceptance case (tests/precision_edof_f32.rs):
//!   each PSF within 1e-6 of its f64 peak, each restored PSNR within
//!   0.01 dB of f64. `F64` (the default) is the reference.
//!
//! # Sources
//!
//! * D. J. Brady, *Optical Imaging and Spectroscopy* (Wiley, 2009), §10.2.
//! * O. Cossairt, M. Gupta and S. K. Nayar, "When does computational
//!   imaging improve performance?", IEEE Trans. Image Process. 22, 447–458
//!   (2013).
//! * E. R. Dowski and W. T. Cathey, "Extended depth of field through
//!   wave-front coding", Appl. Opt. 34, 1859–1866 (1995).

mod bank;
mod camera;
mod optics;
mod quality;

pub use bank::*;
pub use camera::*;
use optics::*;
pub use quality::*;
