//! # aperture: wave-optics core
//!
//! Pupils, propagation (FFT, matrix Fourier transform, Fresnel), PSF / OTF /
//! MTF through focus, detector sampling and thin-lens depth of field. Pure
//! maths: no file I/O, plotting or command-line code lives here.
//!
//! ## Conventions (written once, tested)
//! - **Units.** SI inside (metres, cycles per metre); names carry the unit
//!   (`_m`, `_nm`, `_waves`, `_cyc_per_m`). Phase terms are in waves at the
//!   reference wavelength, at the pupil edge.
//! - **Arrays** are `[row][column] = [y][x]`, row-major. Every sampled array
//!   carries its [`grid::Grid`] (spacing, centring, plane). Image and
//!   frequency arrays are centred at index `n/2`; pupil arrays are
//!   pixel-centred (`x_j = (j − (n−1)/2)·2/n` in normalised units).
//! - **f-number** N = F/D, with D the pupil width along x (diameter of a
//!   circle, side of a square): the working f-number at infinite conjugate.
//! - **Sampling.** FFT image sample `λ·N/Q` for zero-padding factor `Q`; the
//!   intensity is Nyquist-sampled for `Q ≥ 2`. Phase steps above π between
//!   pupil samples are errors ([`pupil::sampling`]).
//! - **Signs.** Pupil field `A·exp(+i2πW)`, forward transform kernel
//!   `exp(−i2π f·x)`: a positive x tilt moves the PSF towards +x (by
//!   `2·tilt·λN`). Defocus `W = W20·ρ²`, with `W20 = Δz/(8N²)` and
//!   `W20 > 0` for an object nearer than the focus distance ([`dof`]).
//! - **Normalisation.** PSF: unit sum over the grid. MTF: 1 at zero
//!   frequency; frequencies in cycles/mm and normalised to the incoherent
//!   cutoff `1/(λ·N)`. Strehl: intensity at the chief-ray point over the peak
//!   of the aberration-free PSF of the same pupil amplitude ([`psf`]).
//! - **Precision**: f64 throughout.
//!
//! ## Map, in data-flow order
//! Design → pupil → propagation → PSF/OTF → detector → imaging →
//! restoration, and the studies built on them:
//! - [`error`]: Error with data, ErrorKind by who is at fault
//! - [`memory`]: memory estimates checked before allocating
//! - [`grid`]: Grid: shape, spacing, centring, plane
//! - [`field`]: a sampled array with its Grid
//! - [`analytic`]: closed forms: Airy, diffraction-limited MTF, defocus Strehl
//! - [`system`]: the validated optical system (spectrum, optics, pupil, sampling, detector)
//! - [`pupil`]: amplitude shapes and phase terms, sampled; phase-sampling checks
//! - [`fft`]: the one FFT home: shared planner, complex and real 2D passes
//! - [`propagation`]: focus by FFT, MFT, Fresnel, Hankel
//! - [`psf`]: PSF by FFT/MFT, polychromatic, Strehl, encircled energy
//! - [`otf`]: OTF / MTF / PTF and slices
//! - [`through_focus`]: PSF stack, Strehl and MTF against defocus
//! - [`spectral_focus`]: polychromatic through focus (per-wavelength defocus, weighted sum per plane)
//! - [`dof`]: thin-lens depth of field, W20 of an object distance
//! - [`beams`]: Airy, Gaussian, Bessel beam cross sections and depths of focus
//! - [`detector`]: pixel pitch, fill factor, pixel MTF
//! - [`noise`]: shot noise, read noise, ADC (seeded)
//! - [`imaging`]: scene (+ depth) → measurement; targets; slanted-edge MTF
//! - [`restore`]: Wiener, Richardson–Lucy, TV; PSNR / SSIM
//! - [`edof`]: EDOF pupils (cubic, log asphere) and the restored-quality study
//! - [`multiaperture`]: TOMBO STF, aliasing-aware Wiener MSE
//! - [`superres`]: TOMBO capture, registration, reconstruction
//! - [`scaling`]: resolvable spots against lens scale (Lohmann)
//!
//! ## Example
//! ```
//! use aperture::{pupil::{Pupil, PhaseTerm}, system::System, psf::system_psf};
//! let pupil = Pupil::circle().with(PhaseTerm::Defocus { w20_waves: 0.25 });
//! let sys = System::new(550e-9, 0.05, 2.0, pupil, 64, 2.0);
//! let psf = system_psf(&sys, 0.0).unwrap();
//! let expected = aperture::analytic::defocus_strehl(0.25);
//! assert!((psf.strehl - expected).abs() < 5e-3);
//! assert!((psf.data.sum() - 1.0).abs() < 1e-12);
//! ```
#![deny(missing_docs)]

pub mod analytic;
pub mod beams;
pub mod detector;
pub mod dof;
pub mod edof;
pub mod error;
pub mod fft;
pub mod field;
pub mod grid;
pub mod imaging;
pub mod memory;
pub mod multiaperture;
pub mod noise;
pub mod ordered;
pub mod otf;
pub mod propagation;
pub mod psf;
pub mod pupil;
pub mod restore;
pub mod scaling;
pub mod spectral_focus;
pub mod superres;
pub mod system;
pub mod through_focus;

pub use error::{Error, ErrorKind, Result};
