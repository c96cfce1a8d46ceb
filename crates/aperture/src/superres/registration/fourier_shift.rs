//! Circular sub-pixel translation by the Fourier shift theorem: the exact
//! shifted frame of the registration convention.

use super::phase::signed_freqs;
use crate::error::{check_array, Result};
use crate::propagation::fft2::{fft_rows, transpose_into};
use ndarray::Array2;
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Circular sub-pixel translation by the Fourier shift theorem:
/// `out(x, y) = image(x − shift_x_px, y − shift_y_px)` on the periodic
/// extension of `image` (the module's sign convention). Each spectrum bin is
/// multiplied by `exp(−i2π(f_x·s_x/cols + f_y·s_y/rows))` with signed bin
/// frequencies; the Nyquist bin of an even size gets the real part of that
/// factor, so the output is real. An integer shift is a circular roll.
///
/// # Errors
/// [`Error::InvalidInput`] for an empty or non-finite image or a
/// non-finite shift.
pub fn fourier_shift(image: &Array2<f64>, shift_x_px: f64, shift_y_px: f64) -> Result<Array2<f64>> {
    check_array("image", image)?;
    crate::error::require_finite("shift_x_px", shift_x_px)?;
    crate::error::require_finite("shift_y_px", shift_y_px)?;
    let (rows, cols) = image.dim();
    let mut planner = FftPlanner::new();
    let (fr, fc) = (
        planner.plan_fft_forward(rows),
        planner.plan_fft_forward(cols),
    );
    let (ir, ic) = (
        planner.plan_fft_inverse(rows),
        planner.plan_fft_inverse(cols),
    );
    let mut a: Vec<Complex64> = image.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    let mut b = vec![Complex64::default(); rows * cols];
    fft_rows(&mut a, cols, &fc, true);
    transpose_into(&a, rows, cols, &mut b, rows, 0, true);
    fft_rows(&mut b, rows, &fr, true);
    let phase = |n: usize, s: f64| -> Vec<Complex64> {
        signed_freqs(n)
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let e = Complex64::from_polar(1.0, -2.0 * PI * f * s / n as f64);
                if n.is_multiple_of(2) && k == n / 2 {
                    Complex64::new(e.re, 0.0)
                } else {
                    e
                }
            })
            .collect()
    };
    let (py, px) = (phase(rows, shift_y_px), phase(cols, shift_x_px));
    for (u, row) in b.chunks_exact_mut(rows).enumerate() {
        for (v, z) in row.iter_mut().enumerate() {
            *z *= px[u] * py[v];
        }
    }
    fft_rows(&mut b, rows, &ir, true);
    transpose_into(&b, cols, rows, &mut a, cols, 0, true);
    fft_rows(&mut a, cols, &ic, true);
    let n = (rows * cols) as f64;
    Ok(Array2::from_shape_fn((rows, cols), |(i, j)| {
        a[i * cols + j].re / n
    }))
}
