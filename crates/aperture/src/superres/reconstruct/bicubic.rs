//! The baseline: Keys cubic convolution (a = −0.5) upsampling of one
//! low-resolution frame by the scale r, aligned with the reference.
//!
//! Output fine pixel `p` reads the frame at the fractional index
//! `t = (p − (r−1)/2 + r·s)/r` (the inverse of the sample position of
//! [`super`]), so the result is registered with the scene for any frame
//! shift `s`; indices wrap periodically, as in the forward model. Kernel
//! (Keys 1981): `W(t) = (a+2)|t|³ − (a+3)|t|² + 1` for `|t| ≤ 1`,
//! `a|t|³ − 5a|t|² + 8a|t| − 4a` for `1 < |t| < 2`, 0 beyond.

use crate::error::{check_array, Error, Result};
use crate::superres::{check_scale, Shift};
use ndarray::Array2;

const KEYS_A: f64 = -0.5;

/// The Keys cubic kernel with `a = −0.5`.
pub fn keys_kernel(t: f64) -> f64 {
    let t = t.abs();
    let a = KEYS_A;
    if t <= 1.0 {
        ((a + 2.0) * t - (a + 3.0)) * t * t + 1.0
    } else if t < 2.0 {
        ((a * t - 5.0 * a) * t + 8.0 * a) * t - 4.0 * a
    } else {
        0.0
    }
}

/// Indices and weights of the four taps for each output sample along one axis.
fn taps(out_len: usize, in_len: usize, r: usize, s: f64) -> Vec<([usize; 4], [f64; 4])> {
    let rf = r as f64;
    (0..out_len)
        .map(|p| {
            let t = (p as f64 - 0.5 * (rf - 1.0) + rf * s) / rf;
            let base = t.floor();
            let frac = t - base;
            let mut idx = [0usize; 4];
            let mut w = [0.0; 4];
            for q in 0..4 {
                let off = q as f64 - 1.0;
                idx[q] = ((base as i64 + q as i64 - 1).rem_euclid(in_len as i64)) as usize;
                w[q] = keys_kernel(frac - off);
            }
            (idx, w)
        })
        .collect()
}

/// Upsamples `frame` (shifted by `shift` from the reference) by `scale`
/// onto the fine grid, aligned with the reference.
///
/// # Errors
/// [`Error::InvalidInput`] for an empty or non-finite frame, a scale
/// outside 1..=16 or a non-finite shift.
pub fn bicubic_upsample(frame: &Array2<f64>, shift: Shift, scale: usize) -> Result<Array2<f64>> {
    check_array("frame", frame)?;
    check_scale(scale)?;
    if !(shift.dx_px.is_finite() && shift.dy_px.is_finite()) {
        return Err(Error::invalid(
            "shift",
            format!("{shift:?}"),
            "the shift must be finite",
        ));
    }
    let (m, n) = frame.dim();
    let (rows, cols) = (scale * m, scale * n);
    let ty = taps(rows, m, scale, shift.dy_px);
    let tx = taps(cols, n, scale, shift.dx_px);
    // rows first (columns of the frame), then columns
    let mut tmp = Array2::<f64>::zeros((m, cols));
    for i in 0..m {
        for (j, (idx, w)) in tx.iter().enumerate() {
            tmp[[i, j]] = (0..4).map(|q| w[q] * frame[[i, idx[q]]]).sum();
        }
    }
    let mut out = Array2::<f64>::zeros((rows, cols));
    for (p, (idx, w)) in ty.iter().enumerate() {
        for j in 0..cols {
            out[[p, j]] = (0..4).map(|q| w[q] * tmp[[idx[q], j]]).sum();
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_interpolates_and_reproduces_quadratics() {
        assert_eq!(keys_kernel(0.0), 1.0);
        assert!(keys_kernel(1.0).abs() < 1e-15 && keys_kernel(2.0).abs() < 1e-15);
        // partition of unity and exact for linear data (any a), exact for
        // quadratics only with a = −1/2 (Keys 1981, §III: the choice that
        // makes the interpolation error O(h³)), not for cubics
        for t in [0.1, 0.37, 0.5, 0.9] {
            let w: Vec<f64> = (-1..3).map(|q| keys_kernel(t - q as f64)).collect();
            let moment =
                |k: i32| -> f64 { (-1..3).zip(&w).map(|(q, w)| f64::from(q).powi(k) * w).sum() };
            assert!((moment(0) - 1.0).abs() < 1e-14);
            assert!((moment(1) - t).abs() < 1e-14);
            assert!((moment(2) - t * t).abs() < 1e-14, "t = {t}: {}", moment(2));
            // cubics are not reproduced: expanding the four taps gives
            // Σ q³ W(t − q) = t³ + t(1 − t)(1 − 2t)
            let cubic_error = t * (1.0 - t) * (1.0 - 2.0 * t);
            assert!(
                (moment(3) - t * t * t - cubic_error).abs() < 1e-14,
                "t = {t}"
            );
        }
    }
}
