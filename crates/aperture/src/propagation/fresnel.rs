//! Fresnel propagation between parallel planes by the transfer-function method
//! (Goodman, *Introduction to Fourier Optics*, eq. 4-21):
//! `U₂ = F⁻¹{ F{U₁}·H }`, `H(fx, fy) = exp(i k z)·exp(−iπ λ z (fx² + fy²))`.
//!
//! The output has the input's grid. The method is accurate while
//! `z ≤ L·dx/λ` (L = n·dx the window width; Voelz, *Computational Fourier
//! Optics*, §5.1); beyond it the transfer function is undersampled, which
//! [`fresnel_tf_check`] reports.

use crate::error::{Error, Result};
use crate::fft::complex2::{fft_rows, transpose_into};
use crate::field::Field;
use crate::grid::Plane;
use num_complex::Complex64;

/// Checks the sampling condition `|z| ≤ n·dx²/λ` of the transfer-function method.
///
/// # Errors
/// [`Error::InvalidInput`] naming `z_m` with the largest distance allowed.
pub fn fresnel_tf_check(n: usize, dx_m: f64, wavelength_m: f64, z_m: f64) -> Result<()> {
    let z_max = n as f64 * dx_m * dx_m / wavelength_m;
    if z_m.abs() > z_max {
        return Err(Error::invalid(
            "z_m",
            z_m,
            format!("the transfer-function method is undersampled beyond |z| = n·dx²/λ = {z_max:.4e} m; use a finer or wider grid"),
        ));
    }
    Ok(())
}

/// Propagates a square pupil-plane (or any spatial-plane) field by `z_m`.
///
/// # Errors
/// [`Error::InvalidInput`] for a non-square field, a frequency-plane field,
/// a bad wavelength, or an undersampled transfer function.
pub fn fresnel_propagate(
    field: &Field<Complex64>,
    wavelength_m: f64,
    z_m: f64,
) -> Result<Field<Complex64>> {
    let g = field.grid;
    if g.rows != g.cols || g.dx != g.dy {
        return Err(Error::invalid(
            "field",
            format!("{}×{}", g.rows, g.cols),
            "Fresnel propagation needs a square grid with equal spacing",
        ));
    }
    if g.plane == Plane::Frequency {
        return Err(Error::invalid(
            "field.plane",
            "frequency",
            "propagate a spatial field",
        ));
    }
    crate::error::require_positive("wavelength_m", wavelength_m)?;
    fresnel_tf_check(g.rows, g.dx, wavelength_m, z_m)?;
    let n = g.rows;
    let fwd = crate::fft::plan(n, false);
    let inv = crate::fft::plan(n, true);
    let mut a: Vec<Complex64> = field.data.iter().copied().collect();
    let mut b = vec![Complex64::default(); n * n];
    fft_rows(&mut a, n, &fwd, true);
    transpose_into(&a, n, n, &mut b, n, 0, true);
    fft_rows(&mut b, n, &fwd, true);
    // b is indexed [kx][ky]
    let df = 1.0 / (n as f64 * g.dx);
    let freq = |k: usize| {
        if k < n.div_ceil(2) {
            k as f64 * df
        } else {
            (k as f64 - n as f64) * df
        }
    };
    let k0 = 2.0 * std::f64::consts::PI / wavelength_m;
    let piz = std::f64::consts::PI * wavelength_m * z_m;
    for kx in 0..n {
        let fx = freq(kx);
        for ky in 0..n {
            let fy = freq(ky);
            b[kx * n + ky] *= Complex64::from_polar(1.0, k0 * z_m - piz * (fx * fx + fy * fy));
        }
    }
    fft_rows(&mut b, n, &inv, true);
    transpose_into(&b, n, n, &mut a, n, 0, true);
    fft_rows(&mut a, n, &inv, true);
    let scale = 1.0 / (n * n) as f64;
    let data = ndarray::Array2::from_shape_vec((n, n), a.into_iter().map(|v| v * scale).collect())
        .map_err(|e| Error::invalid("field", e, "internal shape error"))?;
    Ok(Field::new(data, g))
}
