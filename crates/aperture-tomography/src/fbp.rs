//! Filtered backprojection as scikit-image's `iradon(…, circle=True,
//! interpolation="linear")` computes it.
//!
//! ## Steps
//! 1. The `(N, K)` sinogram is zero-padded to the diagonal
//!    `D = ⌈√2·N⌉` detectors, `D/2 − N/2` of them before the data.
//! 2. Every projection is zero-padded to `P = max(64, 2^⌈log2 2D⌉)` samples,
//!    transformed (FFT), multiplied by the filter `H[k]` and transformed
//!    back; the first `D` samples are kept.
//! 3. Backprojection with linear interpolation: pixel `(i, j)` of the
//!    `N×N` output (offsets `x = i − N/2`, `y = j − N/2`) receives, for
//!    each angle, the filtered projection at `t = y·cos θ − x·sin θ` on the
//!    detector grid `t_d = d − D/2` (zero beyond the first and last
//!    detector); pixels outside the disc `x² + y² ≤ (N/2)²` are set to 0.
//! 4. The sum is scaled by `π/(2K)` (the angular step of `K` angles over
//!    180°, with the factor 1/2 of the band-limited ramp below).
//!
//! ## Filters
//! The ramp is the band-limited one of Kak & Slaney (ch. 3, eq. 61): the
//! DFT of the sampled impulse response `h[0] = 1/4`, `h[k] = −1/(π·k)²` for
//! odd `k` (with `k` taken as `min(k, P − k)`), `0` for even `k ≠ 0`, times 2:
//! `H_ramp[k] = 2·Re Σ_m h[m]·e^{−i2πkm/P}`. The others multiply it by a
//! window of the frequency index `k` (with `ν = k/P` folded to
//! `[−1/2, 1/2)`, and `w(·)` evaluated at the index `(k + P/2) mod P`, i.e.
//! centred at the zero frequency):
//! - Shepp–Logan: `sin(πν)/(πν)`;
//! - cosine: `sin(π·((k + P/2) mod P)/P)` (= `cos(πν)`);
//! - Hamming: `0.54 − 0.46·cos(2π·((k + P/2) mod P)/(P − 1))`;
//! - Hann: `0.5 − 0.5·cos(2π·((k + P/2) mod P)/(P − 1))`.
//!
//! The filtered projection is the real part of the inverse transform, so
//! only the even part `(H[k] + H[P − k])/2` of the filter acts (the Hamming
//! and Hann windows over `P − 1` are not exactly even); that even part is
//! applied.

use crate::geometry::{check_sinogram, Angles};
use aperture::Result;
use ndarray::Array2;
use num_complex::Complex64;
use rayon::prelude::*;

/// The frequency-domain filter of filtered backprojection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Filter {
    /// The band-limited ramp `|ν|`.
    #[default]
    Ramp,
    /// Ramp × `sinc(ν)`.
    SheppLogan,
    /// Ramp × `cos(πν)`.
    Cosine,
    /// Ramp × a Hamming window.
    Hamming,
    /// Ramp × a Hann window.
    Hann,
}

impl Filter {
    /// Every filter, in the order of the module doc.
    pub const ALL: [Filter; 5] = [
        Filter::Ramp,
        Filter::SheppLogan,
        Filter::Cosine,
        Filter::Hamming,
        Filter::Hann,
    ];

    /// scikit-image's name of the filter (`filter_name`).
    pub fn name(self) -> &'static str {
        match self {
            Filter::Ramp => "ramp",
            Filter::SheppLogan => "shepp-logan",
            Filter::Cosine => "cosine",
            Filter::Hamming => "hamming",
            Filter::Hann => "hann",
        }
    }

    /// The filter's `P` frequency samples (see the module doc); `P` even.
    pub fn response(self, p: usize) -> Vec<f64> {
        assert!(p >= 2 && p.is_multiple_of(2), "filter length must be even");
        let mut h = vec![Complex64::new(0.0, 0.0); p];
        h[0].re = 0.25;
        for (k, v) in h.iter_mut().enumerate().skip(1).step_by(2) {
            let m = k.min(p - k) as f64;
            v.re = -1.0 / (std::f64::consts::PI * m).powi(2);
        }
        aperture::fft::plan(p, false).process(&mut h);
        let pi = std::f64::consts::PI;
        let shifted = |k: usize| ((k + p / 2) % p) as f64;
        h.iter()
            .enumerate()
            .map(|(k, v)| {
                let ramp = 2.0 * v.re;
                let window = match self {
                    Filter::Ramp => 1.0,
                    Filter::SheppLogan if k == 0 => 1.0,
                    Filter::SheppLogan => {
                        let nu = if k < p / 2 {
                            k as f64
                        } else {
                            k as f64 - p as f64
                        } / p as f64;
                        (pi * nu).sin() / (pi * nu)
                    }
                    Filter::Cosine => (pi * shifted(k) / p as f64).sin(),
                    Filter::Hamming => 0.54 - 0.46 * (2.0 * pi * shifted(k) / (p - 1) as f64).cos(),
                    Filter::Hann => 0.5 - 0.5 * (2.0 * pi * shifted(k) / (p - 1) as f64).cos(),
                };
                ramp * window
            })
            .collect()
    }
}

/// The padded detector count `D = ⌈√2·N⌉` and FFT length `P` for `N` detectors.
pub fn padded_sizes(n: usize) -> (usize, usize) {
    let d = (std::f64::consts::SQRT_2 * n as f64).ceil() as usize;
    let p = (2 * d).next_power_of_two().max(64);
    (d, p)
}

/// The filtered projections, angle-major (`out[a·D + t]`), of a sinogram
/// given angle-major (`proj[a·N + d]`).
fn filter_projections(proj: &[f64], n: usize, angles: usize, filter: Filter) -> Vec<f64> {
    let (d, p) = padded_sizes(n);
    let before = d / 2 - n / 2;
    // only the even part of the filter reaches the real part of the
    // filtered projection (the odd part of a real filter maps a real signal
    // to an imaginary one, which the reference discards); the Hamming and
    // Hann windows over P − 1 are not exactly even
    let raw = filter.response(p);
    let response: Vec<f64> = (0..p).map(|k| 0.5 * (raw[k] + raw[(p - k) % p])).collect();
    let fwd = aperture::fft::plan(p, false);
    let inv = aperture::fft::plan(p, true);
    let mut out = vec![0.0; d * angles];
    // two real projections per complex transform: the (even part of the)
    // filter is real and even, so the real and imaginary parts stay apart
    out.par_chunks_mut(2 * d)
        .enumerate()
        .for_each(|(pair, dst)| {
            let mut buf = vec![Complex64::new(0.0, 0.0); p];
            let a0 = 2 * pair;
            let second = dst.len() > d;
            for t in 0..n {
                let im = if second { proj[(a0 + 1) * n + t] } else { 0.0 };
                buf[before + t] = Complex64::new(proj[a0 * n + t], im);
            }
            fwd.process(&mut buf);
            buf.iter_mut()
                .zip(&response)
                .for_each(|(b, h)| *b *= h / p as f64);
            inv.process(&mut buf);
            for t in 0..d {
                dst[t] = buf[t].re;
                if second {
                    dst[d + t] = buf[t].im;
                }
            }
        });
    out
}

/// Rows of the output backprojected together (the filtered projections
/// are read once per block rather than once per row).
const ROW_BLOCK: usize = 8;

/// Linear interpolation of `col` at `u` on the grid `0…D−1`, zero outside
/// (numpy's `interp(…, left=0, right=0)`).
#[inline(always)]
fn interp_checked(col: &[f64], u: f64) -> f64 {
    let last = (col.len() - 1) as f64;
    if (0.0..last).contains(&u) {
        let k = u as usize;
        col[k] + (u - k as f64) * (col[k + 1] - col[k])
    } else if u == last {
        col[col.len() - 1]
    } else {
        0.0
    }
}

/// Backprojects angle-major filtered projections of `D` samples onto an
/// `n×n` image with linear interpolation, inside the disc only (no scale).
fn backproject_linear(filtered: &[f64], d: usize, n: usize, cos_sin: &[(f64, f64)]) -> Vec<f64> {
    let centre = (n / 2) as i64;
    let r2 = centre * centre;
    let t0 = (d / 2) as f64;
    // a pixel of the disc has |t| ≤ n/2, so u = t + D/2 stays inside
    // [0, D − 1) whenever n/2 < D − 1 − D/2 (every n ≥ 8): no range checks
    let unchecked = (centre as f64) < (d - 1 - d / 2) as f64 && centre as f64 <= t0;
    // the filtered projections with their forward differences, for the
    // linear interpolation of the unchecked path
    let pairs: Vec<[f64; 2]> = filtered
        .chunks(d)
        .flat_map(|col| col.windows(2).map(|w| [w[0], w[1] - w[0]]))
        .collect();
    let mut out = vec![0.0; n * n];
    out.par_chunks_mut(n * ROW_BLOCK)
        .enumerate()
        .for_each(|(block, rows)| {
            // the disc's columns j_lo..=j_hi of every row of the block
            let spans: Vec<(usize, usize)> = (0..rows.len() / n)
                .map(|r| {
                    let x = (block * ROW_BLOCK + r) as i64 - centre;
                    let half = ((r2 - x * x).max(0) as f64).sqrt().floor() as i64;
                    (
                        (centre - half) as usize,
                        ((centre + half) as usize).min(n - 1),
                    )
                })
                .collect();
            for (a, &(c, s)) in cos_sin.iter().enumerate() {
                let col = &filtered[a * d..(a + 1) * d];
                for (r, row) in rows.chunks_mut(n).enumerate() {
                    let x = (block * ROW_BLOCK + r) as i64 - centre;
                    if x * x > r2 {
                        continue;
                    }
                    let (j_lo, j_hi) = spans[r];
                    // u = t + D/2 = (j − n/2)·c − x·s + D/2, linear in j
                    let base = -(centre as f64) * c - x as f64 * s + t0;
                    let row = &mut row[j_lo..=j_hi];
                    if unchecked {
                        let pairs = &pairs[a * (d - 1)..(a + 1) * (d - 1)];
                        crate::kernels::interp_row(pairs, base, c, j_lo, row);
                    } else {
                        for (jj, v) in row.iter_mut().enumerate() {
                            *v += interp_checked(col, base + (j_lo + jj) as f64 * c);
                        }
                    }
                }
            }
        });
    out
}

/// Filtered backprojection of a `(N, K)` sinogram onto an `N×N` image
/// (scikit-image's `iradon(sinogram, theta, filter_name, circle=True)`).
///
/// # Errors
/// [`aperture::Error::InvalidInput`] when the sinogram's width does not
/// match the angles, or for non-finite or too few detector values.
pub fn reconstruct(sinogram: &Array2<f64>, angles: &Angles, filter: Filter) -> Result<Array2<f64>> {
    check_sinogram(sinogram, angles)?;
    let n = sinogram.nrows();
    let k = angles.len();
    let proj = crate::radon::from_sinogram(sinogram.view());
    let filtered = filter_projections(&proj, n, k, filter);
    let (d, _) = padded_sizes(n);
    let mut img = backproject_linear(&filtered, d, n, &angles.cos_sin());
    let scale = std::f64::consts::PI / (2.0 * k as f64);
    img.iter_mut().for_each(|v| *v *= scale);
    Ok(Array2::from_shape_vec((n, n), img).expect("n×n image"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_is_the_band_limited_ramp() {
        // the band-limited ramp approaches |k|/P (×2 for the one-sided
        // convention of scikit-image) away from zero, and is 1/2·(1/4·2) at 0
        let p = 256;
        let h = Filter::Ramp.response(p);
        assert!(
            (h[0]
                - 2.0
                    * (0.25
                        - 2.0
                            * (1..p / 2)
                                .step_by(2)
                                .map(|m| 1.0 / (std::f64::consts::PI * m as f64).powi(2))
                                .sum::<f64>()))
            .abs()
                < 1e-12
        );
        for k in [16, 64, 100] {
            let nu = k as f64 / p as f64;
            assert!(
                (h[k] - 2.0 * nu).abs() < 2e-3,
                "k={k}: {} vs {}",
                h[k],
                2.0 * nu
            );
            assert!((h[k] - h[p - k]).abs() < 1e-12, "even");
        }
        // at the Nyquist frequency the windows take their closed-form values
        let k = p / 2;
        let ramp = h[k];
        let close = |f: Filter, w: f64| (f.response(p)[k] - ramp * w).abs() < 1e-12;
        assert!(close(Filter::SheppLogan, 2.0 / std::f64::consts::PI));
        assert!(close(Filter::Cosine, 0.0));
        assert!(close(Filter::Hamming, 0.08));
        assert!(close(Filter::Hann, 0.0));
    }

    #[test]
    fn padded_sizes_follow_the_power_of_two_rule() {
        assert_eq!(padded_sizes(160), (227, 512));
        assert_eq!(padded_sizes(400), (566, 2048));
        assert_eq!(padded_sizes(10), (15, 64));
    }
}
