//! # aperture-tomography: parallel-beam projection tomography in 2D
//!
//! The tomography core of the data-cube chapter (Brady §10.4.3, "Optical
//! projection tomography"): the parallel-beam Radon transform of an image
//! and its exact adjoint ([`radon`]), filtered backprojection ([`fbp`]),
//! the simultaneous algebraic reconstruction technique as scikit-image runs
//! it ([`sart`]), and the operator-based solvers SIRT, CGLS and
//! TV-regularised least squares ([`iterative`]); [`quality`] scores a
//! reconstruction against the truth.
//!
//! ## Conventions (those of scikit-image's `radon` / `iradon`, so that
//! sinograms interchange)
//! - **Image** `N×N`, `[row][column] = [y][x]`, centre pixel `(N/2, N/2)`
//!   (integer division). Only the inscribed disc of radius `N/2` is
//!   reconstructed (scikit-image's `circle=True`); the image is expected to
//!   vanish outside it. A non-square image is cropped to its central square
//!   first, as scikit-image does.
//! - **Sinogram** `(detectors, angles)`: column `a` is the projection at
//!   angle `θ_a`, detector `d` sits at offset `t = d − N/2` from the centre
//!   (the detector count equals the image side).
//! - **Angles** in degrees. For the angle `θ` the projection is
//!   `p(t) = Σ_u f(row = c − t·sinθ + u·cosθ, col = c + t·cosθ + u·sinθ)`
//!   over the rows `u` of the rotated grid, `c = N/2`, with `f` sampled by
//!   bilinear interpolation (zero outside the array): at `θ = 0` the
//!   projection is the column sum, `p(t) = Σ_row f(row, c + t)`.
//! - **Angle grids** `START:STOP:COUNT` exclude the end point
//!   ([`Angles::grid`], numpy's `linspace(..., endpoint=False)`).
//!
//! ## Example
//! ```
//! use aperture_tomography::{fbp, radon, Angles, Filter};
//! use ndarray::Array2;
//! let n = 64;
//! let disc = Array2::from_shape_fn((n, n), |(i, j)| {
//!     let r2 = (i as f64 - 32.0).powi(2) + (j as f64 - 32.0).powi(2);
//!     if r2 < 15.0 * 15.0 { 1.0 } else { 0.0 }
//! });
//! let angles = Angles::grid(0.0, 180.0, 90)?;
//! let sinogram = radon::forward(&disc, &angles)?;
//! assert_eq!(sinogram.dim(), (64, 90));
//! let image = fbp::reconstruct(&sinogram, &angles, Filter::Ramp)?;
//! assert!((image[[32, 32]] - 1.0).abs() < 0.05);
//! # Ok::<(), aperture::Error>(())
//! ```
//!
//! ## Sources
//! - A. C. Kak & M. Slaney, *Principles of Computerized Tomographic
//!   Imaging* (IEEE Press, 1988): ch. 3 (filtered backprojection, the
//!   band-limited ramp of eq. 61), ch. 7 (ART, SART, SIRT).
//! - A. H. Andersen & A. C. Kak, "Simultaneous algebraic reconstruction
//!   technique (SART)", Ultrasonic Imaging 6, 81 (1984).
//! - T. Köhler, "A projection access scheme for iterative reconstruction
//!   based on the golden section", IEEE NSS 2004.
//! - Å. Björck, *Numerical Methods for Least Squares Problems* (SIAM 1996),
//!   §7.4 (CGLS).
//! - A. Beck & M. Teboulle, SIAM J. Imaging Sci. 2, 183 (2009) (FISTA).
//! - D. J. Brady, *Optical Imaging and Spectroscopy* (Wiley 2009), §10.4.3.
#![deny(missing_docs)]

pub mod fbp;
pub mod geometry;
pub mod iterative;
mod kernels;
pub mod quality;
pub mod radon;
pub mod sart;
mod sart_rays;

pub use fbp::Filter;
pub use geometry::Angles;
pub use iterative::{Method, Reconstruction, Solver};
pub use quality::Quality;

pub use aperture::{Error, Result};
