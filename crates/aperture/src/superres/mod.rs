//! Digital superresolution from multiaperture (TOMBO) or multi-frame
//! captures: sub-pixel registration of the frames ([`registration`]), the
//! multiframe forward model of Brady eq. 10.46 ([`forward`]),
//! a simulated TOMBO capture ([`simulate`](mod@simulate)), fixed-pattern gain and offset
//! ([`nonuniformity`]) and reconstructions ([`reconstruct`]): aligned bicubic
//! upsampling of one frame (the baseline), shift-and-add, interpolation with
//! least-gradient smoothing, and regularised least squares by conjugate
//! gradients (Tikhonov, TV), with the frames' noise σ estimated from the
//! frames when it is not known ([`estimate_noise`]).
//!
//! This module owns the [`LinearOperator`] trait the solvers use, the
//! [`Shift`] type and the frame checks shared by every method.
//!
//! ## Conventions (written once, tested in `tests/superres.rs`)
//! - **Grids.** `K` low-resolution frames of `m × n` pixels (`[row][col] =
//!   [y][x]`) are reconstructed on a fine grid of `r·m × r·n` pixels, `r` the
//!   integer `scale`. Low-resolution pixel `(i, j)` covers the fine pixels
//!   `r·i .. r·i + r − 1` (rows) and `r·j .. r·j + r − 1` (columns); its
//!   centre sits at fine position `r·i + (r − 1)/2` in fine-pixel-centre
//!   coordinates (fine pixel `p` has its centre at `p`).
//! - **Shifts** are the shift of frame `k` relative to the reference, in
//!   low-resolution pixels, `+x` = columns increasing, `+y` = rows
//!   increasing. A positive shift moves image content towards `+x`/`+y`:
//!   frame `k` sees the scene `x(p − r·s_k)`, so its sample `(i, j)` is
//!   centred on the scene's fine position `r·i + (r − 1)/2 − r·dy_k` (rows)
//!   and `r·j + (r − 1)/2 − r·dx_k` (columns).
//! - **Boundaries are periodic** (circular): blur and shift wrap around the
//!   fine grid, as in [`crate::restore`].
//! - **Intensities** are linear; the pixel value is the mean (not the sum) of
//!   the scene over its active area, so a uniform scene of level `c` gives
//!   frames of level `c`.
//!
//! ## Example
//! ```
//! use aperture::restore::psnr;
//! use aperture::superres::{bicubic_upsample, simulate, Lambda, LeastSquares, TomboDesign};
//! use ndarray::Array2;
//! // a 64² scene seen by the acceptance design: 4×4 frames of 16² at M = 1/4
//! let scene = Array2::from_shape_fn((64, 64), |(i, j)| {
//!     0.5 + 0.3 * ((i as f64 * 0.35).sin() * (j as f64 * 0.25).cos())
//! });
//! let capture = simulate(&TomboDesign::acceptance((16, 16), 7), &scene)?;
//! let mut op = capture.operator()?;
//! let ls = LeastSquares::tikhonov(Lambda::GradientPrior { sigma: capture.noise_sigma });
//! let (x, report) = ls.solve(&mut op, &capture.frames)?;
//! let baseline = bicubic_upsample(&capture.frames[0], capture.shifts[0], 4)?;
//! assert!(psnr(&x, &scene, 1.0)? > psnr(&baseline, &scene, 1.0)? + 3.0);
//! assert!(report.iterations > 0 && report.lambda > 0.0);
//! # Ok::<(), aperture::Error>(())
//! ```
//!
//! ## Sources
//! - D. J. Brady, *Optical Imaging and Spectroscopy* (Wiley, 2009), §10.4
//!   (eq. 10.46 multiframe forward model, TOMBO, COMP-I).
//! - J. Tanida et al., Appl. Opt. 40, 1806 (2001) (TOMBO).
//! - M. R. Hestenes & E. Stiefel, J. Res. NBS 49, 409 (1952) (conjugate
//!   gradients); C. R. Vogel & M. E. Oman, SIAM J. Sci. Comput. 17, 227 (1996)
//!   (lagged diffusivity for TV).
//! - R. G. Keys, IEEE TASSP 29, 1153 (1981) (cubic convolution, a = −0.5).
//! - S. Farsiu, M. D. Robinson, M. Elad & P. Milanfar, IEEE TIP 13, 1327 (2004)
//!   (robust shift-and-add with the median).
//! - Noise estimate ([`estimate_noise`]): D. L. Donoho & I. M. Johnstone,
//!   Biometrika 81, 425 (1994) (MAD of the finest Haar detail); X. Liu,
//!   M. Tanaka & M. Okutomi, IEEE TIP 22, 5226 (2013) (weak-texture
//!   selection); M. Wax & T. Kailath, IEEE TASSP 33, 387 (1985) (noise
//!   eigenvalues by MDL); D. Slepian, Bell Syst. Tech. J. 43, 3009 (1964)
//!   (dimension of band-limited signals on a region).

pub mod forward;
pub mod nonuniformity;
pub mod reconstruct;
pub mod registration;
pub mod simulate;

pub use forward::{MultiFrameOperator, Optics};
pub use nonuniformity::FixedPattern;
pub use reconstruct::cg::SHIFT_CONDITION_LIMIT;
pub use reconstruct::{
    bicubic_upsample, estimate_noise, estimate_noise_sigma, interpolate_smooth, shift_and_add,
    Combine, Lambda, LeastSquares, NoiseEstimate, NoiseSource, Prior, SuperresReport,
};
pub use simulate::{
    parallax_shifts_px, simulate, simulate_with_depth, Capture, Parallax, TomboDesign,
};

use crate::error::{check_array, require_finite, Error, Result};
use ndarray::Array2;

/// Shift of a frame relative to the reference, in low-resolution pixels
/// (`+x` = columns increasing, `+y` = rows increasing; see the module
/// conventions).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Shift {
    /// Shift along x (columns), in low-resolution pixels.
    pub dx_px: f64,
    /// Shift along y (rows), in low-resolution pixels.
    pub dy_px: f64,
}

impl Shift {
    /// A shift of `dx_px` columns and `dy_px` rows.
    pub fn new(dx_px: f64, dy_px: f64) -> Self {
        Shift { dx_px, dy_px }
    }
}

/// A real linear map between flat vectors, with its adjoint: what the
/// conjugate-gradient solver needs, without a matrix.
///
/// Implementations keep their own scratch buffers (hence `&mut self`), so
/// that repeated calls do not allocate.
pub trait LinearOperator {
    /// Length of the input vector `x`.
    fn domain_len(&self) -> usize;
    /// Length of the output vector `y = A·x`.
    fn range_len(&self) -> usize;
    /// `y = A·x`.
    ///
    /// # Panics
    /// If the slice lengths differ from [`Self::domain_len`] / [`Self::range_len`].
    fn apply(&mut self, x: &[f64], y: &mut [f64]);
    /// `x = Aᵀ·y`, the true adjoint: `⟨A·x, y⟩ = ⟨x, Aᵀ·y⟩`.
    ///
    /// # Panics
    /// If the slice lengths differ from [`Self::range_len`] / [`Self::domain_len`].
    fn adjoint(&mut self, y: &[f64], x: &mut [f64]);
}

/// Largest number of entries [`measurement_matrix`] builds.
pub const MATRIX_LIMIT_ENTRIES: usize = 64 << 20;

/// The explicit matrix of a linear operator, `range_len × domain_len`
/// (column `j` is `A·e_j`): the characterised forward matrix `H` of a
/// point-source scan, as in the COMP-I experiment (Brady §10.4), for
/// truncated-SVD studies.
///
/// # Errors
/// [`Error::InvalidInput`] above [`MATRIX_LIMIT_ENTRIES`] entries (512 MB).
pub fn measurement_matrix<O: LinearOperator>(op: &mut O) -> Result<Array2<f64>> {
    let (rows, cols) = (op.range_len(), op.domain_len());
    if rows.saturating_mul(cols) > MATRIX_LIMIT_ENTRIES {
        return Err(Error::invalid(
            "measurement_matrix",
            format!("{rows}×{cols}"),
            format!("at most {MATRIX_LIMIT_ENTRIES} entries: use a smaller grid or fewer frames"),
        ));
    }
    let mut h = Array2::zeros((rows, cols));
    let mut e = vec![0.0; cols];
    let mut col = vec![0.0; rows];
    for j in 0..cols {
        e[j] = 1.0;
        op.apply(&e, &mut col);
        e[j] = 0.0;
        for (i, v) in col.iter().enumerate() {
            h[[i, j]] = *v;
        }
    }
    Ok(h)
}

/// Conditioning of the shifts for separating the aliases at scale `r`:
/// the ratio of the largest to the smallest diagonal of the pivoted QR
/// factor of the `K × r²` phase matrix `E[k, (a, b)] = exp(−i2π(b·dx_k +
/// a·dy_k))`, `a, b = 0..r`. At every low-resolution frequency the `r²`
/// aliases reach frame `k` with these phases (times a common phase per
/// frame, which leaves the conditioning unchanged; exactly so when every
/// `r·s_k` is an integer), so the frames determine the fine image only if
/// `E` has full column rank. 1 for the regular `r × r` grid of shifts `k/r`;
/// `+∞` when `K < r²` or when shifts coincide modulo a low-resolution pixel.
/// The pixel and optical transfer functions are not included (the box
/// pixel's own zeros at multiples of the sampling frequency are a separate,
/// shift-independent limit).
pub fn shift_condition(shifts: &[Shift], scale: usize) -> f64 {
    use num_complex::Complex64;
    let r = scale.max(1);
    let cols = r * r;
    let k = shifts.len();
    if k < cols {
        return f64::INFINITY;
    }
    // columns of E, each of length K
    let mut e: Vec<Vec<Complex64>> = (0..cols)
        .map(|c| {
            let (a, b) = ((c / r) as f64, (c % r) as f64);
            shifts
                .iter()
                .map(|s| {
                    Complex64::from_polar(
                        1.0,
                        -2.0 * std::f64::consts::PI * (b * s.dx_px + a * s.dy_px),
                    )
                })
                .collect()
        })
        .collect();
    let norm = |v: &[Complex64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let (mut rmax, mut rmin) = (0.0f64, f64::INFINITY);
    for j in 0..cols {
        // pivot: the remaining column of largest norm
        let p = (j..cols)
            .max_by(|&a, &b| norm(&e[a]).total_cmp(&norm(&e[b])))
            .expect("non-empty");
        e.swap(j, p);
        let d = norm(&e[j]);
        rmax = rmax.max(d);
        rmin = rmin.min(d);
        if d <= 1e-13 * rmax.max(1.0) {
            return f64::INFINITY;
        }
        let q: Vec<Complex64> = e[j].iter().map(|z| z / d).collect();
        for col in e.iter_mut().skip(j + 1) {
            let proj: Complex64 = q.iter().zip(col.iter()).map(|(a, b)| a.conj() * b).sum();
            for (c, qv) in col.iter_mut().zip(&q) {
                *c -= proj * qv;
            }
        }
    }
    rmax / rmin
}

/// Checks a set of frames and their shifts: at least one frame, all of one
/// size, finite samples, one finite shift per frame. Returns `(m, n)`.
///
/// # Errors
/// [`Error::InvalidInput`] naming the first problem found.
pub fn check_frames(frames: &[Array2<f64>], shifts: &[Shift]) -> Result<(usize, usize)> {
    if frames.is_empty() {
        return Err(Error::invalid(
            "frames",
            0,
            "give at least one low-resolution frame",
        ));
    }
    let dim = frames[0].dim();
    for (k, f) in frames.iter().enumerate() {
        if f.dim() != dim {
            return Err(Error::invalid(
                format!("frames[{k}]"),
                format!("{:?} against {:?} for frames[0]", f.dim(), dim),
                "every frame must have the same size",
            ));
        }
        check_array(&format!("frames[{k}]"), f)?;
    }
    if shifts.len() != frames.len() {
        return Err(Error::invalid(
            "shifts",
            format!("{} shifts for {} frames", shifts.len(), frames.len()),
            "give exactly one shift per frame",
        ));
    }
    for (k, s) in shifts.iter().enumerate() {
        require_finite(&format!("shifts[{k}].dx_px"), s.dx_px)?;
        require_finite(&format!("shifts[{k}].dy_px"), s.dy_px)?;
    }
    Ok(dim)
}

/// Checks the integer scale factor (1 to 16).
///
/// # Errors
/// [`Error::InvalidInput`] outside that range.
pub fn check_scale(scale: usize) -> Result<usize> {
    if (1..=16).contains(&scale) {
        Ok(scale)
    } else {
        Err(Error::invalid(
            "scale",
            scale,
            "the scale factor must be an integer from 1 to 16",
        ))
    }
}
