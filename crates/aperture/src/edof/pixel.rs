//! Detector pixels of the EDOF study: integration of the optical PSF over
//! the pixel's active area, then sampling at the pixel centres.
//!
//! # Method
//!
//! The optical PSF is computed on a grid `s` times finer than the pixels,
//! fine enough to be alias-free: the incoherent cutoff is `1/(λN)`, so a
//! fine pitch `≤ λN/2` holds every frequency of the intensity
//! ([`oversampling`] picks the smallest such integer `s`). Folded into `s`
//! times the scene's period, the fine samples are then the exact Fourier
//! series of the continuous periodic PSF. A square active area of side `a`
//! centred on the pixel multiplies the coefficient at `(fx, fy)` by
//! `sinc(a·fx)·sinc(a·fy)`, `sinc(t) = sin(πt)/(πt)` (the pixel transfer
//! function: G. D. Boreman, *Modulation Transfer Function in Optical and
//! Electro-Optical Systems*, SPIE 2001, §2.2; [`crate::detector`]). The
//! integrated PSF is sampled at every `s`-th fine sample, the pixel
//! centres, which folds its spectrum onto the pixel grid,
//! `X_p(k) = s⁻² Σ_{m,n} X_f(k_y + m·R, k_x + n·C)`, before one inverse
//! transform of the pixel grid: frequencies beyond the pixel Nyquist
//! `1/(2p)` alias as in a real detector.
//!
//! # Conventions
//!
//! * Pixel pitch `p` = one scene sample; active side `a = p·√ff` for the
//!   area fill factor `ff`.
//! * The fine grid is `(s·R, s·C)` for an `R × C` scene, its centre at
//!   fine index `(s·⌊R/2⌋, s·⌊C/2⌋)`, which is the fine sample under the
//!   scene's centre pixel `(⌊R/2⌋, ⌊C/2⌋)`.

use crate::imaging::fft_plan::plan;
use crate::propagation::fft2::{fft_rows, transpose_into};
use ndarray::Array2;
use num_complex::Complex64;

/// The smallest integer `s ≥ 1` with `q·s ≥ 2`, where `q = λN/p` is the
/// number of pixels per `λN` for the design's f-number `N`: the fine pitch
/// `p/s` is then at most the Nyquist pitch `λN/2` of the intensity.
pub fn oversampling(q: f64) -> usize {
    // a relative slack so that q = 2/3 (to rounding) gives 3, not 4
    ((2.0 / q) * (1.0 - 1e-9)).ceil().max(1.0) as usize
}

/// `sin(πt)/(πt)`.
fn sinc(t: f64) -> f64 {
    crate::detector::sinc(t)
}

/// Signed frequency of DFT index `k` of an `n`-sample axis, in cycles per
/// sample.
fn frequency(k: usize, n: usize) -> f64 {
    if 2 * k < n {
        k as f64 / n as f64
    } else {
        k as f64 / n as f64 - 1.0
    }
}

/// In-place 2D complex DFT of a row-major `rows × cols` buffer (forward
/// kernel `exp(−i2π(...))`, unnormalised), single-threaded (the study runs
/// its PSFs in parallel).
fn fft2(buf: &mut [Complex64], rows: usize, cols: usize, inverse: bool) {
    let mut t = vec![Complex64::default(); rows * cols];
    fft_rows(buf, cols, &plan(cols, inverse), false);
    transpose_into(buf, rows, cols, &mut t, rows, 0, false);
    fft_rows(&mut t, rows, &plan(rows, inverse), false);
    transpose_into(&t, cols, rows, buf, cols, 0, false);
}

/// The PSF `fine` (periodic, `(s·R, s·C)`, alias-free, centre as in the
/// module conventions) integrated over square pixels of `s` fine samples
/// with active side `s·√fill_factor`, sampled at the `R × C` pixel centres.
/// Sums are kept up to the sinc's own weight at DC (1): the result sums to
/// `Σ fine / s²`.
pub fn integrate_box(fine: &Array2<f64>, s: usize, fill_factor: f64) -> Array2<f64> {
    let (fr, fc) = fine.dim();
    let (r, c) = (fr / s, fc / s);
    let mut buf: Vec<Complex64> = fine.iter().map(|v| Complex64::new(*v, 0.0)).collect();
    fft2(&mut buf, fr, fc, false);
    let a = s as f64 * fill_factor.sqrt();
    let gx: Vec<f64> = (0..fc).map(|k| sinc(a * frequency(k, fc))).collect();
    for (ky, row) in buf.chunks_mut(fc).enumerate() {
        let gy = sinc(a * frequency(ky, fr));
        for (v, g) in row.iter_mut().zip(&gx) {
            *v *= gy * g;
        }
    }
    // sampling every s-th fine sample folds the spectrum onto the pixel
    // grid: A(ky, kx) = s⁻² Σ_{m,n} F(ky + m·R, kx + n·C), then one
    // R × C inverse transform
    let mut coarse = vec![Complex64::default(); r * c];
    for (fy, row) in buf.chunks(fc).enumerate() {
        let dst = &mut coarse[(fy % r) * c..(fy % r + 1) * c];
        for (fx, v) in row.iter().enumerate() {
            dst[fx % c] += v;
        }
    }
    fft2(&mut coarse, r, c, true);
    let norm = 1.0 / (fr * fc) as f64;
    Array2::from_shape_fn((r, c), |(i, j)| coarse[i * c + j].re * norm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oversampling_reaches_nyquist() {
        assert_eq!(oversampling(2.0), 1);
        assert_eq!(oversampling(4.0), 1);
        assert_eq!(oversampling(1.999), 2);
        assert_eq!(oversampling(1.0), 2);
        assert_eq!(oversampling(2.0 / 3.0), 3);
        assert_eq!(oversampling(0.55), 4);
    }

    #[test]
    fn box_of_a_smooth_periodic_function_matches_its_analytic_average() {
        // f(x, y) = 1 + cos(2π·3x/L)·cos(2π·2y/L) on a fine grid; its
        // average over a centred square of side a is
        // 1 + sinc(3a/L)·sinc(2a/L)·f-part at the centre
        let (r, c, s) = (16usize, 20usize, 3usize);
        let (fr, fc) = (r * s, c * s);
        let (fy, fx) = (2.0 / fr as f64, 3.0 / fc as f64);
        let tau = 2.0 * std::f64::consts::PI;
        let fine = Array2::from_shape_fn((fr, fc), |(i, j)| {
            1.0 + (tau * fx * j as f64).cos() * (tau * fy * i as f64).cos()
        });
        for ff in [1.0, 0.25] {
            let a = s as f64 * f64::sqrt(ff);
            let out = integrate_box(&fine, s, ff);
            let g = sinc(a * fx) * sinc(a * fy);
            for ((i, j), v) in out.indexed_iter() {
                let (y, x) = ((s * i) as f64, (s * j) as f64);
                let want = 1.0 + g * (tau * fx * x).cos() * (tau * fy * y).cos();
                assert!(
                    (v - want).abs() < 1e-12,
                    "ff {ff} ({i}, {j}): {v} vs {want}"
                );
            }
        }
    }
}
