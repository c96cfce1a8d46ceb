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

use crate::fft::plan;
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

/// Box-filters and samples `lines` real sequences of length `len` along
/// their axis, two at a time (one complex transform carries a pair as
/// `a + i·b`): the length-`len` DFT, the product with the pixel transfer
/// function `g` (real and even in frequency), the fold onto `out_len`
/// bins, `A(k) = Σ_n g(k + n·out_len)·F(k + n·out_len)`, and the
/// unnormalised inverse DFT of length `out_len`. The fold of the
/// Hermitian spectrum of a real line times an even `g` is Hermitian, so
/// the inverse is real and the pair separates into its real and imaginary
/// parts. `value(l, k)` is sample `k` of line `l`; the result is
/// `lines × out_len`, row-major.
fn filter_lines(
    lines: usize,
    len: usize,
    out_len: usize,
    g: &[f64],
    value: impl Fn(usize, usize) -> f64,
) -> Vec<f64> {
    let (forward, inverse) = (plan(len, false), plan(out_len, true));
    let mut scratch = vec![
        Complex64::default();
        forward
            .get_inplace_scratch_len()
            .max(inverse.get_inplace_scratch_len())
    ];
    let mut line = vec![Complex64::default(); len];
    let mut folded = vec![Complex64::default(); out_len];
    let mut out = vec![0.0; lines * out_len];
    for l in (0..lines).step_by(2) {
        let pair = l + 1 < lines;
        for (k, v) in line.iter_mut().enumerate() {
            let b = if pair { value(l + 1, k) } else { 0.0 };
            *v = Complex64::new(value(l, k), b);
        }
        forward.process_with_scratch(&mut line, &mut scratch);
        folded.iter_mut().for_each(|v| *v = Complex64::default());
        for (chunk_g, chunk) in g.chunks(out_len).zip(line.chunks(out_len)) {
            for ((dst, gk), v) in folded.iter_mut().zip(chunk_g).zip(chunk) {
                *dst += v * gk;
            }
        }
        inverse.process_with_scratch(&mut folded, &mut scratch);
        for (j, v) in folded.iter().enumerate() {
            out[l * out_len + j] = v.re;
            if pair {
                out[(l + 1) * out_len + j] = v.im;
            }
        }
    }
    out
}

/// The PSF `fine` (periodic, `(s·R, s·C)`, alias-free, centre as in the
/// module conventions) integrated over square pixels of `s` fine samples
/// with active side `s·√fill_factor`, sampled at the `R × C` pixel centres.
/// Sums are kept up to the sinc's own weight at DC (1): the result sums to
/// `Σ fine / s²`.
///
/// The 2D filter, fold and inverse of the module doc are separable, so
/// they run along the `s·R` rows of `s·C` samples (two per transform) and
/// then along the `C` remaining columns, never on the whole fine grid.
pub fn integrate_box(fine: &Array2<f64>, s: usize, fill_factor: f64) -> Array2<f64> {
    let (fr, fc) = fine.dim();
    let (r, c) = (fr / s, fc / s);
    let a = s as f64 * fill_factor.sqrt();
    let gx: Vec<f64> = (0..fc).map(|k| sinc(a * frequency(k, fc))).collect();
    let gy: Vec<f64> = (0..fr).map(|k| sinc(a * frequency(k, fr))).collect();
    // along x: fr rows of fc samples → fr × c
    let rows = filter_lines(fr, fc, c, &gx, |i, k| fine[(i, k)]);
    // along y: c columns of fr samples → c × r (column j is line j)
    let cols = filter_lines(c, fr, r, &gy, |j, k| rows[k * c + j]);
    let norm = 1.0 / (fr * fc) as f64;
    Array2::from_shape_fn((r, c), |(i, j)| cols[j * r + i] * norm)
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

    /// The 2D route of the module doc, whole fine grid at once: the
    /// reference of the separable [`integrate_box`].
    fn integrate_box_2d(fine: &Array2<f64>, s: usize, fill_factor: f64) -> Array2<f64> {
        use crate::propagation::fft2::{fft_rows, transpose_into};
        let fft2 = |buf: &mut [Complex64], rows: usize, cols: usize, inverse: bool| {
            let mut t = vec![Complex64::default(); rows * cols];
            fft_rows(buf, cols, &plan(cols, inverse), false);
            transpose_into(buf, rows, cols, &mut t, rows, 0, false);
            fft_rows(&mut t, rows, &plan(rows, inverse), false);
            transpose_into(&t, cols, rows, buf, cols, 0, false);
        };
        let (fr, fc) = fine.dim();
        let (r, c) = (fr / s, fc / s);
        let mut buf: Vec<Complex64> = fine.iter().map(|v| Complex64::new(*v, 0.0)).collect();
        fft2(&mut buf, fr, fc, false);
        let a = s as f64 * fill_factor.sqrt();
        let mut coarse = vec![Complex64::default(); r * c];
        for (fy, row) in buf.chunks(fc).enumerate() {
            let gy = sinc(a * frequency(fy, fr));
            for (fx, v) in row.iter().enumerate() {
                coarse[(fy % r) * c + fx % c] += v * gy * sinc(a * frequency(fx, fc));
            }
        }
        fft2(&mut coarse, r, c, true);
        let norm = 1.0 / (fr * fc) as f64;
        Array2::from_shape_fn((r, c), |(i, j)| coarse[i * c + j].re * norm)
    }

    #[test]
    fn separable_route_equals_the_2d_route() {
        // an asymmetric, off-centre blob with a sharp edge (all frequencies
        // present), odd and even sides, odd line counts (an unpaired last line)
        for (r, c, s, ff) in [
            (16, 20, 3, 1.0),
            (15, 9, 4, 0.5),
            (8, 8, 1, 0.7),
            (7, 12, 2, 0.25),
        ] {
            let (fr, fc) = (r * s, c * s);
            let fine = Array2::from_shape_fn((fr, fc), |(i, j)| {
                let (y, x) = (i as f64 - 0.3 * fr as f64, j as f64 - 0.6 * fc as f64);
                let g = (-(x * x + 2.0 * y * y) / 9.0).exp();
                g + if x > 0.0 && y.abs() < 2.0 { 0.2 } else { 0.0 }
            });
            let want = integrate_box_2d(&fine, s, ff);
            let got = integrate_box(&fine, s, ff);
            let peak = want.iter().cloned().fold(0.0, f64::max);
            let worst = got
                .iter()
                .zip(want.iter())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-14 * peak,
                "{r}×{c} s {s} ff {ff}: {worst:e} vs peak {peak}"
            );
        }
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
