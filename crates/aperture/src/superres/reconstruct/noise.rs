//! Blind estimation of the white-noise σ of low-resolution frames, for data
//! whose σ is not known (it sets λ of the gradient-prior rule,
//! [`super::Lambda::GradientPrior`]).
//!
//! Two estimators on the orthonormal 2×2 Haar transform of every frame
//! (formulas, sources and how they are combined: [`estimate_noise`]):
//!
//! - **single frame**: the MAD of the diagonal detail over the blocks whose
//!   neighbourhood shows no structure beyond the noise, the structure
//!   measured on coefficients that are independent of that detail;
//! - **across frames**: the frames of a multiaperture or multi-frame capture
//!   see one band-limited scene at sub-pixel shifts, so at every pixel the
//!   vector of their values lies in a subspace of few dimensions; the
//!   remaining eigenvalues of the frames' covariance are the noise alone.
//!
//! Haar blocks: the 2×2 block `[[a, b], [c, d]]` starting at pixel `(2i, 2j)`
//! has the orthonormal coefficients `L = (a+b+c+d)/2`, `H = (a−b+c−d)/2`,
//! `V = (a+b−c−d)/2` and `D = (a−b−c+d)/2`; an odd last row or column is
//! not used. For white Gaussian noise of std σ every coefficient of every
//! block is an independent N(0, σ²) draw.

use crate::error::{Error, Result};
use crate::superres::{check_frames, Shift};
use ndarray::Array2;

/// The 99 % point of χ² with 4 degrees of freedom: `e^{−c/2}·(1 + c/2) = 0.01`.
const CHI2_4_99: f64 = 13.276_704_135_987_622;
/// Interior blocks (all frames) needed to select among them; with fewer,
/// every block's diagonal detail is used.
const MIN_SELECTABLE: usize = 128;
/// Iterations of the single-frame selection at most (it converges in a few).
const MAX_ITERATIONS: usize = 30;
/// Asymptotic relative standard error of the MAD estimate of a normal σ
/// times √N: `√(1/4)/(2·φ(z)·z)`, `z = Φ⁻¹(3/4)`.
const MAD_RELATIVE_SE: f64 = 1.166;
/// Frames per group of the cross-frame estimate (the covariance is
/// `group × group`; larger sets are split into balanced groups).
const MAX_GROUP: usize = 32;
/// Detail coefficients needed per frame of a group for the cross-frame
/// estimate (`N ≥ 64·p`: the Marchenko–Pastur spread `√(p/N)` at most 1/8).
const SAMPLES_PER_DIMENSION: usize = 64;
/// `Φ⁻¹(3/4)`: the median of `|N(0, 1)|`.
const MAD_NORMAL: f64 = 0.674_489_750_196_081_7;

/// Which part of [`estimate_noise`] gave the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseSource {
    /// The mean noise eigenvalue of the frames' covariance across frames.
    CrossFrame,
    /// The Haar-diagonal MAD over the blocks without structure.
    SingleFrame,
}

impl NoiseSource {
    /// `"cross_frame"` or `"single_frame"`.
    pub fn as_str(self) -> &'static str {
        match self {
            NoiseSource::CrossFrame => "cross_frame",
            NoiseSource::SingleFrame => "single_frame",
        }
    }
}

/// The noise estimate of [`estimate_noise`] with its two parts.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseEstimate {
    /// The estimate: [`Self::cross_frame`], or [`Self::single_frame`] when
    /// it is significantly smaller or the only one.
    pub sigma: f64,
    /// Which of the two [`Self::sigma`] is.
    pub source: NoiseSource,
    /// The single-frame estimate (MAD of the diagonal Haar detail of the
    /// blocks without structure).
    pub single_frame: f64,
    /// Blocks (all frames) whose diagonal detail made [`Self::single_frame`].
    pub single_frame_blocks: usize,
    /// The cross-frame estimate (mean of the noise eigenvalues of the
    /// frames' covariance), `None` for one frame or too few pixels.
    pub cross_frame: Option<f64>,
    /// Dimensions the cross-frame estimate took as noise alone, summed over
    /// its groups of frames (0 when it was not computed).
    pub noise_dimensions: usize,
    /// Frames in the largest group of the cross-frame estimate (0 when it
    /// was not computed).
    pub group_size: usize,
}

/// Estimate of the white-noise std of `frames` (see [`estimate_noise`]):
/// `estimate_noise(frames)?.sigma`.
///
/// # Errors
/// As [`estimate_noise`].
///
/// # Example
/// ```
/// use aperture::superres::estimate_noise_sigma;
/// use ndarray::Array2;
/// // a flat frame has no noise and no structure: the estimate is 0
/// let flat = vec![Array2::from_elem((16, 16), 0.3); 4];
/// assert_eq!(estimate_noise_sigma(&flat)?, 0.0);
/// # Ok::<(), aperture::Error>(())
/// ```
pub fn estimate_noise_sigma(frames: &[Array2<f64>]) -> Result<f64> {
    Ok(estimate_noise(frames)?.sigma)
}

/// Estimate of the std σ of white Gaussian noise, independent between
/// pixels and frames, in `frames`; robust to the frames' own detail at
/// their Nyquist frequency (aliased, as in TOMBO sub-images, or sharp
/// texture), which biased the plain Haar-diagonal MAD over all blocks
/// upwards 1.4–3.9× on the 512² TOMBO acceptance captures at 30–40 dB
/// (12× on brick at 256²).
///
/// With the 2×2 Haar coefficients `L, H, V, D` of the module docs:
///
/// 1. **Single frame** `σ̂₁`. For an interior block `b` (one with all
///    eight neighbour blocks in its frame) the structure statistic is
///    `s_b = [(H_b − H̄_b)² + (V_b − V̄_b)²]/1.25 + 4·D̄_b² + (L_{↘} − L_{↙} − L_{↗} + L_{↖})²/4`,
///    bars the means over its 4 edge neighbours and `L_{↘}` … the block
///    means of its diagonal neighbours: the local variation of the
///    horizontal and vertical details, the diagonal detail of the
///    neighbours and the mixed curvature of the block means. Every term
///    uses coefficients orthogonal to `D_b` and vanishes on a linear ramp;
///    for white noise `s_b/σ² ~ χ²₄` and `D_b` is independent of `s_b`, so
///    selecting blocks by `s_b` does not bias the noise in their `D_b`
///    downwards, while it leaves out the textured blocks that bias it
///    upwards. Starting from `σ̂⁽⁰⁾` = the MAD over every interior block,
///    `σ̂⁽ⁱ⁺¹⁾ = median |D_b| / 0.6745` over the blocks with
///    `s_b ≤ c·σ̂⁽ⁱ⁾²` (`c = 13.28`, the 99 % point of χ²₄; at least 1/64 of
///    the blocks, the smoothest), until the selection stops changing: the
///    weak-texture iteration of X. Liu, M. Tanaka & M. Okutomi, IEEE Trans.
///    Image Process. 22, 5226 (2013), with the MAD rule of D. L. Donoho &
///    I. M. Johnstone, Biometrika 81, 425 (1994). All frames are pooled;
///    with fewer than 128 interior blocks (frames of a few pixels) every
///    block's `D_b` is used, unselected. A flat frame gives 0.
/// 2. **Across frames** `σ̂₂` (two frames or more). A multi-frame capture
///    sees one scene band-limited by the optics (cutoff `ν_c` cycles per
///    pixel) at sub-pixel shifts `s_k`; at a pixel the vector of the `K`
///    frames' values samples one band-limited function at the points `s_k`,
///    and such vectors fill only about `π·ν_c²·A` dimensions for shifts
///    spread over an area `A` (pixels²): the Landau–Pollak count of
///    essentially band- and space-limited signals, in two dimensions
///    D. Slepian, Bell Syst. Tech. J. 43, 3009 (1964). For the 4×4
///    TOMBO array (`A ≈ 1`, `ν_c = 1.5`) that leaves about 9 of 16
///    dimensions to the noise. With `x_c ∈ R^K` one of the `H`, `V` and `D`
///    coefficients of one block across the frames (`N = 3·⌊m/2⌋·⌊n/2⌋`
///    samples `c`) and `C = (1/N)·Σ_c x_c·x_cᵀ` with eigenvalues
///    `λ₁ ≤ … ≤ λ_K` (cyclic Jacobi; G. H. Golub & C. F. Van Loan, *Matrix
///    Computations*, 4th ed., §8.5), the number `q` of noise eigenvalues
///    minimises the minimum-description-length criterion of M. Wax &
///    T. Kailath, IEEE Trans. ASSP 33, 387 (1985), for real data,
///    `MDL(q) = (N/2)·q·ln(a_q/g_q) + ½·ν(K−q)·ln N`, `a_q`, `g_q` the
///    arithmetic and geometric means of `λ₁ … λ_q` and
///    `ν(k) = k·K − k(k−1)/2` the free parameters of `k` signal
///    eigenvectors and eigenvalues; then `σ̂₂² = a_q`, the maximum-likelihood
///    noise variance of that model. The detail coefficients leave out the
///    block means, where a frame's gain or vignetting would leak most
///    scene power into the noise dimensions. More than 32 frames are split
///    into balanced groups of consecutive frames, `σ̂₂²` is the mean of the
///    groups'; it is computed when every group has `N ≥ 64·K_group`.
/// 3. `σ̂ = σ̂₂`, unless `σ̂₁ < σ̂₂·(1 − 3·1.166/√n₁)` (`n₁` the blocks
///    of `σ̂₁`, `1.166/√n₁` its relative standard error): scene structure
///    only adds to either estimate, so the smaller bound is taken, but
///    `σ̂₁` only when it is lower by more than its sampling error (frames
///    that are not of one scene at sub-pixel shifts, whose `σ̂₂` keeps
///    scene power); `σ̂ = σ̂₁` when `σ̂₂` is not computed.
///
/// Limits: noise shared by all frames (a fixed pattern common to them, or
/// one frame given twice) is indistinguishable from scene and is not
/// counted; on one frame with texture everywhere, `σ̂₁` still includes the
/// texture's finest detail.
///
/// # Errors
/// As [`check_frames`] (no shifts needed), and for frames smaller than 2×2.
pub fn estimate_noise(frames: &[Array2<f64>]) -> Result<NoiseEstimate> {
    let shifts = vec![Shift::default(); frames.len()];
    let (m, n) = check_frames(frames, &shifts)?;
    if m < 2 || n < 2 {
        return Err(Error::invalid(
            "frames",
            format!("{m}×{n}"),
            "frames must be at least 2×2 to estimate the noise",
        ));
    }
    let blocks: Vec<Blocks> = frames.iter().map(Blocks::of).collect();
    let (single_frame, single_frame_blocks) = single_frame_sigma(&blocks);
    let k = frames.len();
    let groups = k.div_ceil(MAX_GROUP);
    let positions = 3 * blocks[0].len();
    let largest = k.div_ceil(groups.max(1));
    let (cross_frame, noise_dimensions, group_size) =
        if k >= 2 && positions >= SAMPLES_PER_DIMENSION * largest {
            let (mut var, mut dims) = (0.0, 0);
            for g in 0..groups {
                let (lo, hi) = (g * k / groups, (g + 1) * k / groups);
                let (v, q) = cross_frame_variance(&blocks[lo..hi]);
                var += v;
                dims += q;
            }
            (Some((var / groups as f64).sqrt()), dims, largest)
        } else {
            (None, 0, 0)
        };
    let margin = 1.0 - 3.0 * MAD_RELATIVE_SE / (single_frame_blocks as f64).sqrt();
    let (sigma, source) = match cross_frame {
        Some(c) if single_frame >= c * margin => (c, NoiseSource::CrossFrame),
        _ => (single_frame, NoiseSource::SingleFrame),
    };
    Ok(NoiseEstimate {
        sigma,
        source,
        single_frame,
        single_frame_blocks,
        cross_frame,
        noise_dimensions,
        group_size,
    })
}

/// The Haar coefficients of the 2×2 blocks of one frame, row-major over
/// the `rows × cols` blocks.
struct Blocks {
    rows: usize,
    cols: usize,
    l: Vec<f64>,
    h: Vec<f64>,
    v: Vec<f64>,
    d: Vec<f64>,
}

impl Blocks {
    fn of(f: &Array2<f64>) -> Self {
        let (rows, cols) = (f.nrows() / 2, f.ncols() / 2);
        let len = rows * cols;
        let mut b = Blocks {
            rows,
            cols,
            l: Vec::with_capacity(len),
            h: Vec::with_capacity(len),
            v: Vec::with_capacity(len),
            d: Vec::with_capacity(len),
        };
        for i in 0..rows {
            for j in 0..cols {
                let (p, q) = (2 * i, 2 * j);
                let (a, bb, c, d) = (f[[p, q]], f[[p, q + 1]], f[[p + 1, q]], f[[p + 1, q + 1]]);
                b.l.push(0.5 * (a + bb + c + d));
                b.h.push(0.5 * (a - bb + c - d));
                b.v.push(0.5 * (a + bb - c - d));
                b.d.push(0.5 * (a - bb - c + d));
            }
        }
        b
    }

    fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// `s_b` of [`estimate_noise`] for the interior block `(i, j)`.
    fn structure(&self, i: usize, j: usize) -> f64 {
        let at = |i: usize, j: usize| i * self.cols + j;
        let edge = [at(i - 1, j), at(i + 1, j), at(i, j - 1), at(i, j + 1)];
        let mean = |x: &[f64]| 0.25 * edge.iter().map(|&e| x[e]).sum::<f64>();
        let b = at(i, j);
        let h = self.h[b] - mean(&self.h);
        let v = self.v[b] - mean(&self.v);
        let d = mean(&self.d);
        let l = self.l[at(i + 1, j + 1)] - self.l[at(i + 1, j - 1)] - self.l[at(i - 1, j + 1)]
            + self.l[at(i - 1, j - 1)];
        (h * h + v * v) / 1.25 + 4.0 * d * d + 0.25 * l * l
    }
}

/// `σ̂₁` of [`estimate_noise`] and the number of blocks it used.
fn single_frame_sigma(blocks: &[Blocks]) -> (f64, usize) {
    // (s_b, |D_b|) of every interior block
    let mut scored: Vec<(f64, f64)> = Vec::new();
    for b in blocks {
        for i in 1..b.rows.saturating_sub(1) {
            for j in 1..b.cols.saturating_sub(1) {
                scored.push((b.structure(i, j), b.d[i * b.cols + j].abs()));
            }
        }
    }
    if scored.len() < MIN_SELECTABLE {
        let mut d: Vec<f64> = blocks
            .iter()
            .flat_map(|b| b.d.iter().map(|v| v.abs()))
            .collect();
        let n = d.len();
        return (median(&mut d) / MAD_NORMAL, n);
    }
    let mut d: Vec<f64> = scored.iter().map(|s| s.1).collect();
    let mut sigma = median(&mut d) / MAD_NORMAL;
    let fewest = (scored.len() / 64).clamp(1, scored.len());
    let mut previous = usize::MAX;
    for _ in 0..MAX_ITERATIONS {
        let t = CHI2_4_99 * sigma * sigma;
        d.clear();
        d.extend(scored.iter().filter(|s| s.0 <= t).map(|s| s.1));
        if d.len() < fewest {
            scored.select_nth_unstable_by(fewest - 1, |a, b| a.0.total_cmp(&b.0));
            d.clear();
            d.extend(scored[..fewest].iter().map(|s| s.1));
        }
        let selected = d.len();
        sigma = median(&mut d) / MAD_NORMAL;
        if selected == previous {
            break;
        }
        previous = selected;
    }
    (sigma, d.len())
}

/// Median of `v` (the mean of the two middle values for an even length).
/// The classic all-block estimate: the median absolute value of the finest
/// diagonal Haar detail `(x₀₀ − x₀₁ − x₁₀ + x₁₁)/2` over every 2×2 block of
/// every frame, over 0.6745 (D. L. Donoho & I. M. Johnstone, Biometrika 81,
/// 425 (1994)). Exact for white noise on smooth frames, but image detail at
/// the frames' Nyquist frequency adds to it: on aliased TOMBO frames it
/// reads 1.4–12× the true σ, which is why [`estimate_noise`] does not use
/// it. Kept as the baseline the tests compare against.
///
/// # Errors
/// [`Error::InvalidInput`] for no frames or frames smaller than 2×2.
pub fn all_blocks_haar_mad(frames: &[Array2<f64>]) -> Result<f64> {
    let mut d = Vec::new();
    for f in frames {
        if f.nrows() < 2 || f.ncols() < 2 {
            return Err(Error::invalid(
                "frames",
                format!("{}×{}", f.nrows(), f.ncols()),
                "frames must be at least 2×2 to estimate the noise",
            ));
        }
        for i in (0..f.nrows() - 1).step_by(2) {
            for j in (0..f.ncols() - 1).step_by(2) {
                d.push(0.5 * (f[[i, j]] - f[[i, j + 1]] - f[[i + 1, j]] + f[[i + 1, j + 1]]).abs());
            }
        }
    }
    if d.is_empty() {
        return Err(Error::invalid("frames", "none", "give at least one frame"));
    }
    Ok(median(&mut d) / 0.674_489_750_196_081_7)
}

fn median(v: &mut [f64]) -> f64 {
    let (len, mid) = (v.len(), v.len() / 2);
    let (lower, m, _) = v.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    if len % 2 == 1 {
        *m
    } else {
        let hi = *m;
        let lo = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lo + hi)
    }
}

/// `σ̂₂²` of [`estimate_noise`] for one group of frames, with the number of
/// noise eigenvalues used.
fn cross_frame_variance(group: &[Blocks]) -> (f64, usize) {
    let k = group.len();
    let details: Vec<Vec<f64>> = group
        .iter()
        .map(|b| b.h.iter().chain(&b.v).chain(&b.d).copied().collect())
        .collect();
    let n = details[0].len();
    let mut c = vec![0.0; k * k];
    for a in 0..k {
        for b in a..k {
            let s = details[a]
                .iter()
                .zip(&details[b])
                .map(|(x, y)| x * y)
                .sum::<f64>()
                / n as f64;
            c[a * k + b] = s;
            c[b * k + a] = s;
        }
    }
    let lambda = symmetric_eigenvalues(&mut c, k);
    noise_eigenvalues(&lambda, n)
}

/// Wax–Kailath MDL choice of the noise eigenvalues among `lambda`
/// (ascending) of a covariance from `n` samples: `(mean of the noise
/// eigenvalues, their number)`.
fn noise_eigenvalues(lambda: &[f64], n: usize) -> (f64, usize) {
    let k = lambda.len();
    let nf = n as f64;
    let ln_n = nf.ln();
    let mut best = (f64::INFINITY, 0.0, 1usize);
    let (mut sum, mut sum_ln) = (0.0, 0.0);
    for q in 1..=k {
        let l = lambda[q - 1].max(0.0);
        sum += l;
        sum_ln += l.ln();
        let a = sum / q as f64;
        // an all-zero tail (noise-free frames) is perfectly white: ratio 1
        let ln_ratio = if a > 0.0 {
            a.ln() - sum_ln / q as f64
        } else {
            0.0
        };
        let signal = (k - q) as f64;
        let params = signal * k as f64 - signal * (signal - 1.0) / 2.0;
        let mdl = 0.5 * nf * q as f64 * ln_ratio + 0.5 * params * ln_n;
        if mdl < best.0 {
            best = (mdl, a, q);
        }
    }
    (best.1, best.2)
}

/// Eigenvalues, ascending, of the symmetric `k × k` matrix `a` (row-major;
/// overwritten) by the cyclic Jacobi method (Golub & Van Loan §8.5).
fn symmetric_eigenvalues(a: &mut [f64], k: usize) -> Vec<f64> {
    for _sweep in 0..64 {
        let off: f64 = (0..k)
            .flat_map(|i| (0..k).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * k + j] * a[i * k + j])
            .sum();
        let diag: f64 = (0..k).map(|i| a[i * k + i] * a[i * k + i]).sum();
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for p in 0..k {
            for q in p + 1..k {
                let apq = a[p * k + q];
                if apq == 0.0 {
                    continue;
                }
                // the rotation that zeroes a[p][q] (the 2×2 symmetric Schur
                // decomposition of Golub & Van Loan §8.5)
                let theta = (a[q * k + q] - a[p * k + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for r in 0..k {
                    let (x, y) = (a[r * k + p], a[r * k + q]);
                    a[r * k + p] = c * x - s * y;
                    a[r * k + q] = s * x + c * y;
                }
                for r in 0..k {
                    let (x, y) = (a[p * k + r], a[q * k + r]);
                    a[p * k + r] = c * x - s * y;
                    a[q * k + r] = s * x + c * y;
                }
            }
        }
    }
    let mut e: Vec<f64> = (0..k).map(|i| a[i * k + i]).collect();
    e.sort_by(f64::total_cmp);
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_matches_a_known_spectrum() {
        // [[2, 1, 0], [1, 2, 1], [0, 1, 2]]: 2 − √2, 2, 2 + √2
        let mut a = vec![2.0, 1.0, 0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0];
        let e = symmetric_eigenvalues(&mut a, 3);
        let s = 2f64.sqrt();
        for (x, y) in e.iter().zip([2.0 - s, 2.0, 2.0 + s]) {
            assert!((x - y).abs() < 1e-12, "{e:?}");
        }
        let mut one = vec![5.0];
        assert_eq!(symmetric_eigenvalues(&mut one, 1), vec![5.0]);
    }

    #[test]
    fn mdl_separates_a_spike_from_a_flat_tail() {
        // three white eigenvalues near 1 and two spikes: q = 3, mean 1
        let (v, q) = noise_eigenvalues(&[0.99, 1.0, 1.01, 7.0, 40.0], 10_000);
        assert_eq!(q, 3);
        assert!((v - 1.0).abs() < 1e-12);
        // all white: every eigenvalue is noise
        let (v, q) = noise_eigenvalues(&[0.98, 1.0, 1.02], 10_000);
        assert_eq!(q, 3);
        assert!((v - 1.0).abs() < 1e-12);
        // an exactly zero tail (noise-free)
        let (v, _) = noise_eigenvalues(&[0.0, 0.0, 3.0], 100);
        assert_eq!(v, 0.0);
    }

    #[test]
    fn median_of_even_and_odd_lengths() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    }
}
