//! Full-reference image quality: RMSE, PSNR and SSIM.
//!
//! - `PSNR = 10·log10(L² / MSE)` dB for a data range `L` (1 for normalised
//!   images, 255 for 8-bit ones); identical images give `+∞`.
//! - SSIM after Z. Wang, A. C. Bovik, H. R. Sheikh & E. P. Simoncelli,
//!   "Image quality assessment: from error visibility to structural
//!   similarity", IEEE TIP 13, 600 (2004): local means, variances and the
//!   covariance under an 11×11 Gaussian window of σ = 1.5 (normalised to unit
//!   sum), `C1 = (K1·L)²`, `C2 = (K2·L)²` with `K1 = 0.01`, `K2 = 0.03`, and
//!   `SSIM = (2μxμy + C1)(2σxy + C2) / ((μx² + μy² + C1)(σx² + σy² + C2))`
//!   averaged over the valid region, the window centres whose whole window
//!   lies inside the image (`(rows − 10) × (cols − 10)` of them). Variances
//!   use the window weights directly (no `N/(N−1)` correction).

use super::check_array;
use crate::error::{require_positive, Error, Result};
use ndarray::Array2;
use rayon::prelude::*;

/// Side of the SSIM window.
pub const SSIM_WINDOW: usize = 11;
/// Standard deviation of the SSIM Gaussian window, in pixels.
pub const SSIM_SIGMA: f64 = 1.5;
/// SSIM luminance constant `K1`.
pub const SSIM_K1: f64 = 0.01;
/// SSIM contrast constant `K2`.
pub const SSIM_K2: f64 = 0.03;

/// Checks that two arrays have one shape and are finite.
fn check_pair(a: &Array2<f64>, b: &Array2<f64>) -> Result<()> {
    check_array("image", a)?;
    check_array("reference", b)?;
    if a.dim() != b.dim() {
        return Err(Error::invalid(
            "image",
            format!("{:?} against a {:?} reference", a.dim(), b.dim()),
            "both images must have the same shape",
        ));
    }
    Ok(())
}

/// Root-mean-square difference of two images of one shape.
///
/// # Errors
/// [`Error::InvalidInput`] for empty, non-finite or differently shaped arrays.
pub fn rmse(image: &Array2<f64>, reference: &Array2<f64>) -> Result<f64> {
    check_pair(image, reference)?;
    let sum: f64 = image
        .iter()
        .zip(reference.iter())
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    Ok((sum / image.len() as f64).sqrt())
}

/// Peak signal-to-noise ratio in dB for the data range `data_range`
/// (`+∞` for identical images).
///
/// # Errors
/// As [`rmse`], and for a non-positive data range.
pub fn psnr(image: &Array2<f64>, reference: &Array2<f64>, data_range: f64) -> Result<f64> {
    require_positive("data_range", data_range)?;
    let e = rmse(image, reference)?;
    if e == 0.0 {
        return Ok(f64::INFINITY);
    }
    Ok(20.0 * (data_range / e).log10())
}

/// The normalised 1D Gaussian window (the 2D window is its outer product).
fn window() -> [f64; SSIM_WINDOW] {
    let mut w = [0.0; SSIM_WINDOW];
    let c = (SSIM_WINDOW / 2) as f64;
    for (i, v) in w.iter_mut().enumerate() {
        let d = i as f64 - c;
        *v = (-d * d / (2.0 * SSIM_SIGMA * SSIM_SIGMA)).exp();
    }
    let s: f64 = w.iter().sum();
    w.iter_mut().for_each(|v| *v /= s);
    w
}

/// Mean SSIM of `image` against `reference` (see the module doc).
///
/// # Errors
/// As [`psnr`], and for images smaller than 11×11.
pub fn ssim(image: &Array2<f64>, reference: &Array2<f64>, data_range: f64) -> Result<f64> {
    let map = ssim_map(image, reference, data_range)?;
    Ok(map.sum() / map.len() as f64)
}

/// Mean SSIM over the windows whose centre pixel lies in `mask` (same shape
/// as the images): the score of one region, e.g. one depth layer. `None`
/// when no window centre is in the mask.
///
/// # Errors
/// As [`ssim`], and for a mask of another shape.
pub fn ssim_masked(
    image: &Array2<f64>,
    reference: &Array2<f64>,
    data_range: f64,
    mask: &Array2<bool>,
) -> Result<Option<f64>> {
    if mask.dim() != image.dim() {
        return Err(Error::invalid(
            "mask",
            format!("{:?}", mask.dim()),
            format!("the mask must have the image's shape {:?}", image.dim()),
        ));
    }
    let map = ssim_map(image, reference, data_range)?;
    let h = SSIM_WINDOW / 2;
    let (mut sum, mut n) = (0.0, 0usize);
    for ((i, j), v) in map.indexed_iter() {
        if mask[[i + h, j + h]] {
            sum += v;
            n += 1;
        }
    }
    Ok((n > 0).then(|| sum / n as f64))
}

/// The horizontal window pass of `x`, `y`, `x²`, `y²` and `xy`: per image
/// row `i`, five planes of `vc` sums laid out one after the other
/// (`[i][plane][j]`). Each sum adds its eleven terms `w_k·a` (`w_k·a·a`,
/// `w_k·a·b`) in window order from 0, so the sums are those of a per-pixel
/// loop bit for bit, while the loop over `j` is contiguous (vectorised).
// one index over seven slices of length `vc`: clearer than a six-fold zip
#[allow(clippy::needless_range_loop)]
fn horizontal_pass(
    xs: &[f64],
    ys: &[f64],
    rows: usize,
    cols: usize,
    vc: usize,
    w: &[f64; SSIM_WINDOW],
) -> Vec<f64> {
    let mut h = vec![0.0f64; rows * 5 * vc];
    h.par_chunks_mut(5 * vc).enumerate().for_each(|(i, out)| {
        let (xr, yr) = (&xs[i * cols..(i + 1) * cols], &ys[i * cols..(i + 1) * cols]);
        let (mx, rest) = out.split_at_mut(vc);
        let (my, rest) = rest.split_at_mut(vc);
        let (xx, rest) = rest.split_at_mut(vc);
        let (yy, xy) = rest.split_at_mut(vc);
        for (k, wk) in w.iter().enumerate() {
            let (xk, yk) = (&xr[k..k + vc], &yr[k..k + vc]);
            for j in 0..vc {
                let (a, b) = (xk[j], yk[j]);
                mx[j] += wk * a;
                my[j] += wk * b;
                xx[j] += wk * a * a;
                yy[j] += wk * b * b;
                xy[j] += wk * a * b;
            }
        }
    });
    h
}

/// The SSIM map over every full window ("valid" positions: `(rows − 10) ×
/// (cols − 10)`; entry `(i, j)` is the window centred at pixel `(i+5, j+5)`).
///
/// # Errors
/// As [`ssim`].
pub fn ssim_map(
    image: &Array2<f64>,
    reference: &Array2<f64>,
    data_range: f64,
) -> Result<Array2<f64>> {
    require_positive("data_range", data_range)?;
    check_pair(image, reference)?;
    let (rows, cols) = image.dim();
    if rows < SSIM_WINDOW || cols < SSIM_WINDOW {
        return Err(Error::invalid(
            "image",
            format!("{rows}×{cols}"),
            format!("SSIM needs at least {SSIM_WINDOW}×{SSIM_WINDOW} pixels"),
        ));
    }
    let w = window();
    let (vr, vc) = (rows - SSIM_WINDOW + 1, cols - SSIM_WINDOW + 1);
    let x = image.as_standard_layout();
    let y = reference.as_standard_layout();
    let (xs, ys) = (x.as_slice().unwrap_or(&[]), y.as_slice().unwrap_or(&[]));
    let h = horizontal_pass(xs, ys, rows, cols, vc, &w);
    let c1 = (SSIM_K1 * data_range).powi(2);
    let c2 = (SSIM_K2 * data_range).powi(2);
    // vertical pass and the SSIM map
    let mut map = vec![0.0f64; vr * vc];
    map.par_chunks_mut(vc).enumerate().for_each(|(i, out)| {
        let mut acc = vec![0.0f64; 5 * vc];
        for (k, wk) in w.iter().enumerate() {
            let row = &h[(i + k) * 5 * vc..(i + k + 1) * 5 * vc];
            for (a, b) in acc.iter_mut().zip(row) {
                *a += wk * b;
            }
        }
        let (mxs, rest) = acc.split_at(vc);
        let (mys, rest) = rest.split_at(vc);
        let (xxs, rest) = rest.split_at(vc);
        let (yys, xys) = rest.split_at(vc);
        for (j, o) in out.iter_mut().enumerate() {
            let (mx, my) = (mxs[j], mys[j]);
            let vx = xxs[j] - mx * mx;
            let vy = yys[j] - my * my;
            let cxy = xys[j] - mx * my;
            *o = ((2.0 * mx * my + c1) * (2.0 * cxy + c2))
                / ((mx * mx + my * my + c1) * (vx + vy + c2));
        }
    });
    Array2::from_shape_vec((vr, vc), map)
        .map_err(|e| Error::invalid("image", format!("{rows}×{cols}"), e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pre-vectorisation SSIM map (one pixel at a time, five sums per
    /// window position), kept as the reference of the fast passes.
    fn ssim_map_per_pixel(x: &Array2<f64>, y: &Array2<f64>, l: f64) -> Vec<f64> {
        let w = window();
        let (rows, cols) = x.dim();
        let (vr, vc) = (rows - SSIM_WINDOW + 1, cols - SSIM_WINDOW + 1);
        let mut h = vec![[0.0f64; 5]; rows * vc];
        for i in 0..rows {
            for j in 0..vc {
                let mut acc = [0.0; 5];
                for (k, wk) in w.iter().enumerate() {
                    let (a, b) = (x[[i, j + k]], y[[i, j + k]]);
                    acc[0] += wk * a;
                    acc[1] += wk * b;
                    acc[2] += wk * a * a;
                    acc[3] += wk * b * b;
                    acc[4] += wk * a * b;
                }
                h[i * vc + j] = acc;
            }
        }
        let (c1, c2) = ((SSIM_K1 * l).powi(2), (SSIM_K2 * l).powi(2));
        let mut map = vec![0.0; vr * vc];
        for i in 0..vr {
            for j in 0..vc {
                let mut acc = [0.0; 5];
                for (k, wk) in w.iter().enumerate() {
                    for (a, b) in acc.iter_mut().zip(&h[(i + k) * vc + j]) {
                        *a += wk * b;
                    }
                }
                let (mx, my) = (acc[0], acc[1]);
                let (vx, vy, cxy) = (acc[2] - mx * mx, acc[3] - my * my, acc[4] - mx * my);
                map[i * vc + j] = ((2.0 * mx * my + c1) * (2.0 * cxy + c2))
                    / ((mx * mx + my * my + c1) * (vx + vy + c2));
            }
        }
        map
    }

    #[test]
    fn fast_ssim_map_is_the_per_pixel_map_bit_for_bit() {
        // a smooth pattern, a noisy copy, odd and even non-square shapes
        for (rows, cols) in [(11, 11), (37, 64), (64, 23), (130, 97)] {
            let x = Array2::from_shape_fn((rows, cols), |(i, j)| {
                0.5 + 0.4 * ((i as f64 * 0.37).sin() * (j as f64 * 0.21).cos())
            });
            let y = Array2::from_shape_fn((rows, cols), |(i, j)| {
                let h = (i * 7919 + j * 104_729) % 1000;
                (x[[i, j]] + (h as f64 / 1000.0 - 0.5) * 0.2).clamp(0.0, 1.0)
            });
            for l in [1.0, 255.0] {
                let fast = ssim_map(&x, &y, l).unwrap();
                let slow = ssim_map_per_pixel(&x, &y, l);
                assert_eq!(fast.len(), slow.len());
                for (a, b) in fast.iter().zip(&slow) {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "{rows}×{cols}, L = {l}: {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn window_is_normalised_and_errors_are_caught() {
        let w = window();
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert!((w[5] / w[4] - (1.0 / 4.5f64).exp()).abs() < 1e-15);
        let a = Array2::zeros((12, 12));
        assert!(ssim(&a, &Array2::zeros((12, 13)), 1.0).is_err());
        assert!(ssim(&Array2::zeros((10, 12)), &Array2::zeros((10, 12)), 1.0).is_err());
        assert!(psnr(&a, &a, 0.0).is_err());
        assert_eq!(psnr(&a, &a, 1.0).unwrap(), f64::INFINITY);
        let b = Array2::from_elem((12, 12), 0.1);
        assert!((psnr(&a, &b, 1.0).unwrap() - 20.0).abs() < 1e-12);
    }
}
