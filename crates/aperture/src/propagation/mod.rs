//! Propagators: focusing by FFT, matrix Fourier transform, Fresnel transfer
//! function, and the Hankel (J0) focal field of radially symmetric pupils.

pub mod focus;
pub mod focus_fused;
pub mod fresnel;
pub mod hankel;
pub mod mft;

pub use focus::{FocusPlan, FocusWork};
pub use focus_fused::SeparableField;

/// The complex 2D FFT blocks, now in [`crate::fft::complex2`].
pub use crate::fft::complex2 as fft2;
