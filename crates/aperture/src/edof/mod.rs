//! Extended depth of field (EDOF): reference models of pupils engineered to
//! keep the MTF nearly unchanged through focus.
//!
//! This module owns one-dimensional, semi-analytic references for such pupils,
//! independent of the sampled 2D FFT path of [`crate::psf`] and
//! [`crate::otf`], so that the two can be checked against each other. Today it
//! holds the cubic phase plate of wavefront coding ([`cubic`]) and the
//! logarithmic asphere designed from an object-distance range ([`log_asphere`]),
//! the digital-EDOF study: restored quality against object distance ([`study`]),
//! and the one optimiser of its design parameters ([`search`]).
//!
//! # Conventions
//!
//! * Pupil coordinate `x ∈ [−1, 1]` across the full pupil width `D` (the
//!   normalised coordinate of [`crate::pupil::amplitude`]).
//! * Phases are in **radians** at the pupil edge, as in the sources below:
//!   cubic strength `α` (phase `α·x³`) and misfocus `ψ` (phase `ψ·x²`). The
//!   project's pupil terms are in waves: `α = 2π·alpha_waves`
//!   ([`crate::pupil::PhaseTerm::Cubic`]) and `ψ = 2π·w20_waves`
//!   ([`crate::pupil::PhaseTerm::Defocus`]); [`cubic::waves_to_rad`] converts.
//! * Frequency `u ∈ [0, 2]` is the shift of the 1D pupil autocorrelation in
//!   pupil half-widths, `u = 2` being the cutoff. In the project's normalised
//!   frequency `ν` (units of the incoherent cutoff `1/(λN)`) that is `ν = u/2`.
//!
//! # Sources
//!
//! * D. J. Brady, *Optical Imaging and Spectroscopy* (Wiley, 2009), §10.2.3,
//!   eqs. 10.14–10.15.
//! * E. R. Dowski and W. T. Cathey, "Extended depth of field through
//!   wave-front coding", Appl. Opt. 34, 1859–1866 (1995).

pub mod cubic;
pub mod log_asphere;
pub mod pixel;
pub mod search;
pub mod study;

pub use cubic::{
    clear_otf_1d, clear_otf_1d_closed_form, cubic_otf_1d, stationary_phase_mtf, try_cubic_otf_1d,
    waves_to_rad,
};
pub use log_asphere::log_asphere_for_range;
