//! Reconstructions of a fine image from registered low-resolution frames.
//!
//! - [`bicubic`]: the baseline, Keys cubic upsampling of one frame placed
//!   at its true position on the fine grid.
//! - [`shift_add`]: every sample dropped on its nearest fine pixel, mean or
//!   median per pixel (robust), holes filled from their neighbours.
//! - [`interpolate`]: the text's method (Brady §10.4): samples scattered
//!   bilinearly onto the fine grid, then least-gradient smoothing.
//! - [`cg`]: regularised least squares on the full forward model, solved
//!   matrix-free by conjugate gradients (Tikhonov, TV by lagged diffusivity).
//! - [`noise`]: the frames' white-noise σ when it is not known (for the
//!   gradient-prior λ).
//!
//! Sample positions follow the conventions of [`crate::superres`]: sample
//! `(i, j)` of a frame shifted by `(dx, dy)` sits at the fine position
//! `(r·i + (r−1)/2 − r·dy, r·j + (r−1)/2 − r·dx)`, wrapped periodically.

pub mod bicubic;
pub mod cg;
pub mod gradient;
pub mod interpolate;
pub mod noise;
pub mod shift_add;

pub use bicubic::bicubic_upsample;
pub use cg::{conjugate_gradient, Lambda, LeastSquares, Prior};
pub use interpolate::interpolate_smooth;
pub use noise::{
    all_blocks_haar_mad, estimate_noise, estimate_noise_sigma, NoiseEstimate, NoiseSource,
};
pub use shift_add::{shift_and_add, Combine};

/// What a reconstruction did.
#[derive(Debug, Clone, PartialEq)]
pub struct SuperresReport {
    /// Short name of the method.
    pub method: String,
    /// Conjugate-gradient iterations run in total (0 for direct methods).
    pub iterations: usize,
    /// Relative data residual `‖A·x − y‖₂/‖y‖₂` of the result for the
    /// least-squares methods (NaN when not computed).
    pub residual: f64,
    /// Relative residual of the last linear solve, `‖b − N·x‖/‖b‖`.
    pub solver_residual: f64,
    /// The regularisation weight used.
    pub lambda: f64,
    /// How the weight was chosen.
    pub lambda_rule: String,
    /// Wall-clock time in seconds.
    pub seconds: f64,
    /// [`crate::superres::shift_condition`] of the shifts used (NaN when
    /// not computed).
    pub shift_condition: f64,
}

/// Fine position (rows or columns) of low-resolution sample `i` of a frame
/// shifted by `s` low-resolution pixels at scale `r`.
pub(crate) fn sample_position(i: usize, r: usize, s: f64) -> f64 {
    let rf = r as f64;
    rf * i as f64 + 0.5 * (rf - 1.0) - rf * s
}
