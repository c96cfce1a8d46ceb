//! The inner loops of the projector and of filtered backprojection, four
//! samples at a time with AVX2 where the processor has it (detected at run
//! time), one at a time otherwise. Both paths evaluate the same formulas
//! in the same order (separate multiplies and adds, no fused
//! multiply-add), so they give bit-identical results (tested).
//!
//! ## The bilinear line
//! Sample `j` of a [`LineCoef`] sits at `row = a_r + b_r·j`,
//! `col = a_c + b_c·j` of a row-major `n×n` image. On an *interior* span
//! both coordinates lie in `[0, n − 1)`, so the four neighbours
//! `(⌊row⌋, ⌊col⌋) … (⌊row⌋ + 1, ⌊col⌋ + 1)` are inside the array and the
//! interpolant is
//! `v = (w₀·f₀₀ + w₁·f₀₁) + (w₂·f₁₀ + w₃·f₁₁)`,
//! `w₀ = (1 − r)(1 − c)`, `w₁ = (1 − r)c`, `w₂ = r(1 − c)`, `w₃ = rc`
//! with `r`, `c` the fractional parts.
//!
//! ## Soundness of the vector path
//! The vector loads are unchecked, so every entry point first checks, with
//! the scalar formula, that the first and the last sample of the span are
//! interior. The coordinates are monotone in `j` (a product and a sum
//! rounded to nearest are monotone in each argument), so the whole span is
//! then interior; otherwise the checked scalar path runs.

/// The coordinates of the samples of one line (see the module doc).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LineCoef {
    pub a_r: f64,
    pub b_r: f64,
    pub a_c: f64,
    pub b_c: f64,
}

impl LineCoef {
    #[inline(always)]
    pub(crate) fn at(&self, j: usize) -> (f64, f64) {
        let jf = j as f64;
        (self.a_r + self.b_r * jf, self.a_c + self.b_c * jf)
    }

    /// The upper-left neighbour and the four weights of interior sample `j`.
    #[inline(always)]
    fn taps(&self, n: usize, j: usize) -> (usize, [f64; 4]) {
        let (row, col) = self.at(j);
        let (ri, ci) = (row as usize, col as usize);
        let (fr, fc) = (row - ri as f64, col - ci as f64);
        let w = [
            (1.0 - fr) * (1.0 - fc),
            (1.0 - fr) * fc,
            fr * (1.0 - fc),
            fr * fc,
        ];
        (ri * n + ci, w)
    }

    /// Whether every sample `j0..j1` is interior (checked at both ends).
    fn interior(&self, n: usize, j0: usize, j1: usize) -> bool {
        let inside = |v: f64| v >= 0.0 && v < (n - 1) as f64;
        let ok = |j: usize| {
            let (r, c) = self.at(j);
            inside(r) && inside(c)
        };
        j1 <= j0 || (ok(j0) && ok(j1 - 1))
    }
}

/// The interpolant of `image` at interior sample `j` (checked indexing).
#[inline(always)]
fn value(image: &[f64], n: usize, line: &LineCoef, j: usize) -> f64 {
    let (p, w) = line.taps(n, j);
    let (top, bottom) = (&image[p..p + 2], &image[p + n..p + n + 2]);
    (w[0] * top[0] + w[1] * top[1]) + (w[2] * bottom[0] + w[3] * bottom[1])
}

/// Adds `g` times the weights of interior sample `j` to `image`.
#[inline(always)]
fn spread(image: &mut [f64], n: usize, line: &LineCoef, j: usize, g: f64) {
    let (p, w) = line.taps(n, j);
    let top = &mut image[p..p + 2];
    top[0] += w[0] * g;
    top[1] += w[1] * g;
    let bottom = &mut image[p + n..p + n + 2];
    bottom[0] += w[2] * g;
    bottom[1] += w[3] * g;
}

/// Whether the AVX2 path can run on this processor.
#[inline]
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `p[j] += v_j` for the interior samples `j0..j1` of `line` (`p` holds
/// one value per sample index).
pub(crate) fn add_values(
    image: &[f64],
    n: usize,
    line: &LineCoef,
    (j0, j1): (usize, usize),
    p: &mut [f64],
) {
    assert!(image.len() == n * n && j1 <= p.len());
    #[cfg(target_arch = "x86_64")]
    if has_avx2() && line.interior(n, j0, j1) && n * n < i32::MAX as usize {
        // SAFETY: AVX2 is present (checked above); every sample of the span
        // is interior (checked at its ends, monotone in between), so each
        // gathered index `p`, `p + 1`, `p + n`, `p + n + 1` is below `n²`,
        // and `n² < 2³¹` fits the 32-bit gather indices.
        unsafe { avx2::add_values(image, n, line, j0, j1, p) };
        return;
    }
    add_values_scalar(image, n, line, (j0, j1), p);
}

fn add_values_scalar(
    image: &[f64],
    n: usize,
    line: &LineCoef,
    (j0, j1): (usize, usize),
    p: &mut [f64],
) {
    for (j, pj) in p.iter_mut().enumerate().take(j1).skip(j0) {
        *pj += value(image, n, line, j);
    }
}

/// `Σ v_j` over the interior samples `j0..j1`, summed in order of `j`
/// starting from `acc`.
pub(crate) fn sum_values(
    image: &[f64],
    n: usize,
    line: &LineCoef,
    (j0, j1): (usize, usize),
    acc: f64,
) -> f64 {
    assert!(image.len() == n * n);
    #[cfg(target_arch = "x86_64")]
    if has_avx2() && line.interior(n, j0, j1) && n * n < i32::MAX as usize {
        // SAFETY: as in `add_values`.
        return unsafe { avx2::sum_values(image, n, line, j0, j1, acc) };
    }
    sum_values_scalar(image, n, line, (j0, j1), acc)
}

fn sum_values_scalar(
    image: &[f64],
    n: usize,
    line: &LineCoef,
    (j0, j1): (usize, usize),
    acc: f64,
) -> f64 {
    (j0..j1).fold(acc, |a, j| a + value(image, n, line, j))
}

/// Spreads `g(j)` with the bilinear weights of the interior samples
/// `j0..j1` into `image`, in order of `j`.
pub(crate) fn spread_values(
    image: &mut [f64],
    n: usize,
    line: &LineCoef,
    (j0, j1): (usize, usize),
    g: impl Fn(usize) -> f64,
) {
    assert!(image.len() == n * n);
    #[cfg(target_arch = "x86_64")]
    if has_avx2() && line.interior(n, j0, j1) && n * n < i32::MAX as usize {
        let mut j = j0;
        while j + 4 <= j1 {
            // SAFETY: AVX2 is present; the function only computes indices
            // and weights (no memory access besides its own arrays).
            let (idx, w) = unsafe { avx2::taps4(n, line, j) };
            for k in 0..4 {
                let (p, gk) = (idx[k] as usize, g(j + k));
                let top = &mut image[p..p + 2];
                top[0] += w[0][k] * gk;
                top[1] += w[1][k] * gk;
                let bottom = &mut image[p + n..p + n + 2];
                bottom[0] += w[2][k] * gk;
                bottom[1] += w[3][k] * gk;
            }
            j += 4;
        }
        for jj in j..j1 {
            spread(image, n, line, jj, g(jj));
        }
        return;
    }
    spread_values_scalar(image, n, line, (j0, j1), g);
}

fn spread_values_scalar(
    image: &mut [f64],
    n: usize,
    line: &LineCoef,
    (j0, j1): (usize, usize),
    g: impl Fn(usize) -> f64,
) {
    for j in j0..j1 {
        spread(image, n, line, j, g(j));
    }
}

/// Filtered backprojection of one angle onto one row segment:
/// `row[k] += lo + (u − ⌊u⌋)·δ` with `u = base + (j_lo + k)·c` and
/// `(lo, δ) = pairs[⌊u⌋]`, the filtered projection and its forward
/// difference (`δ = f[i + 1] − f[i]`, so this is linear interpolation).
/// `u` must stay in `[0, pairs.len())` on the segment (indexing panics
/// otherwise).
pub(crate) fn interp_row(pairs: &[[f64; 2]], base: f64, c: f64, j_lo: usize, row: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() && pairs.len() < i32::MAX as usize {
        // SAFETY: AVX2 is present (checked above)
        unsafe { avx2::interp_row(pairs, base, c, j_lo, row) };
        return;
    }
    interp_row_scalar(pairs, base, c, j_lo, row);
}

fn interp_row_scalar(pairs: &[[f64; 2]], base: f64, c: f64, j_lo: usize, row: &mut [f64]) {
    for (k, v) in row.iter_mut().enumerate() {
        let u = base + (j_lo + k) as f64 * c;
        let i = u as usize;
        let [lo, delta] = pairs[i];
        *v += lo + (u - i as f64) * delta;
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! The four-lane versions; each mirrors its scalar twin operation by
    //! operation.
    use super::LineCoef;
    use std::arch::x86_64::*;

    /// Row and column of samples `j … j + 3`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn coords(line: &LineCoef, j: usize) -> (__m256d, __m256d) {
        let jf = j as f64;
        let jv = _mm256_add_pd(_mm256_set1_pd(jf), _mm256_setr_pd(0.0, 1.0, 2.0, 3.0));
        let row = _mm256_add_pd(
            _mm256_set1_pd(line.a_r),
            _mm256_mul_pd(_mm256_set1_pd(line.b_r), jv),
        );
        let col = _mm256_add_pd(
            _mm256_set1_pd(line.a_c),
            _mm256_mul_pd(_mm256_set1_pd(line.b_c), jv),
        );
        (row, col)
    }

    /// The upper-left indices and the four weights of samples `j … j + 3`
    /// (the coordinates are ≥ 0 on an interior span: truncation is the floor).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn taps(n: usize, line: &LineCoef, j: usize) -> (__m128i, [__m256d; 4]) {
        let (row, col) = coords(line, j);
        let ri = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(row);
        let ci = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(col);
        let (fr, fc) = (_mm256_sub_pd(row, ri), _mm256_sub_pd(col, ci));
        let one = _mm256_set1_pd(1.0);
        let (gr, gc) = (_mm256_sub_pd(one, fr), _mm256_sub_pd(one, fc));
        let w = [
            _mm256_mul_pd(gr, gc),
            _mm256_mul_pd(gr, fc),
            _mm256_mul_pd(fr, gc),
            _mm256_mul_pd(fr, fc),
        ];
        // ri·n + ci is an integer below 2³¹, exact in f64
        let idx = _mm256_cvttpd_epi32(_mm256_add_pd(
            _mm256_mul_pd(ri, _mm256_set1_pd(n as f64)),
            ci,
        ));
        (idx, w)
    }

    /// Four interpolated values.
    ///
    /// # Safety
    /// AVX2 present; samples `j … j + 3` interior in the `n×n` `image`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn values4(image: &[f64], n: usize, line: &LineCoef, j: usize) -> __m256d {
        let (idx, w) = taps(n, line, j);
        let base = image.as_ptr();
        // SAFETY: the caller's interior guarantee bounds every index by n² − 1
        let (f00, f01, f10, f11) = unsafe {
            (
                _mm256_i32gather_pd::<8>(base, idx),
                _mm256_i32gather_pd::<8>(base.add(1), idx),
                _mm256_i32gather_pd::<8>(base.add(n), idx),
                _mm256_i32gather_pd::<8>(base.add(n + 1), idx),
            )
        };
        let top = _mm256_add_pd(_mm256_mul_pd(w[0], f00), _mm256_mul_pd(w[1], f01));
        let bottom = _mm256_add_pd(_mm256_mul_pd(w[2], f10), _mm256_mul_pd(w[3], f11));
        _mm256_add_pd(top, bottom)
    }

    /// # Safety
    /// AVX2 present; every sample `j0..j1` interior; `j1 ≤ p.len()`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn add_values(
        image: &[f64],
        n: usize,
        line: &LineCoef,
        j0: usize,
        j1: usize,
        p: &mut [f64],
    ) {
        let mut j = j0;
        while j + 4 <= j1 {
            // SAFETY: interior samples (caller)
            let v = unsafe { values4(image, n, line, j) };
            let dst = &mut p[j..j + 4];
            let mut lanes = [0.0; 4];
            // SAFETY: `lanes` holds four f64
            unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), v) };
            for (d, l) in dst.iter_mut().zip(lanes) {
                *d += l;
            }
            j += 4;
        }
        for (jj, pj) in p.iter_mut().enumerate().take(j1).skip(j) {
            *pj += super::value(image, n, line, jj);
        }
    }

    /// # Safety
    /// AVX2 present; every sample `j0..j1` interior.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sum_values(
        image: &[f64],
        n: usize,
        line: &LineCoef,
        j0: usize,
        j1: usize,
        acc: f64,
    ) -> f64 {
        let (mut j, mut acc) = (j0, acc);
        while j + 4 <= j1 {
            // SAFETY: interior samples (caller)
            let v = unsafe { values4(image, n, line, j) };
            let mut lanes = [0.0; 4];
            // SAFETY: `lanes` holds four f64
            unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), v) };
            acc = (((acc + lanes[0]) + lanes[1]) + lanes[2]) + lanes[3];
            j += 4;
        }
        (j..j1).fold(acc, |a, jj| a + super::value(image, n, line, jj))
    }

    /// The upper-left indices and the weights (`w[tap][lane]`) of samples
    /// `j … j + 3`, for the scalar scatter.
    ///
    /// # Safety
    /// AVX2 present.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn taps4(n: usize, line: &LineCoef, j: usize) -> ([i32; 4], [[f64; 4]; 4]) {
        let (idx, w) = taps(n, line, j);
        let mut out_i = [0i32; 4];
        let mut out_w = [[0.0; 4]; 4];
        // SAFETY: the destinations hold four i32 / four f64 each
        unsafe {
            _mm_storeu_si128(out_i.as_mut_ptr().cast(), idx);
            for (dst, wk) in out_w.iter_mut().zip(w) {
                _mm256_storeu_pd(dst.as_mut_ptr(), wk);
            }
        }
        (out_i, out_w)
    }

    /// # Safety
    /// AVX2 present.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn interp_row(
        pairs: &[[f64; 2]],
        base: f64,
        c: f64,
        j_lo: usize,
        row: &mut [f64],
    ) {
        let mut k = 0;
        let lanes = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
        while k + 4 <= row.len() {
            let jv = _mm256_add_pd(_mm256_set1_pd((j_lo + k) as f64), lanes);
            let u = _mm256_add_pd(_mm256_set1_pd(base), _mm256_mul_pd(jv, _mm256_set1_pd(c)));
            let uf = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(u);
            let mut idx = [0i32; 4];
            // SAFETY: `idx` holds four i32
            unsafe { _mm_storeu_si128(idx.as_mut_ptr().cast(), _mm256_cvttpd_epi32(uf)) };
            // checked indexing; a negative index (u < 0) wraps to a huge usize and panics
            let p = idx.map(|i| &pairs[i as usize]);
            // SAFETY: each load reads the two f64 of a valid `[f64; 2]`
            let (lo, delta) = unsafe {
                let a = _mm256_insertf128_pd::<1>(
                    _mm256_castpd128_pd256(_mm_loadu_pd(p[0].as_ptr())),
                    _mm_loadu_pd(p[2].as_ptr()),
                );
                let b = _mm256_insertf128_pd::<1>(
                    _mm256_castpd128_pd256(_mm_loadu_pd(p[1].as_ptr())),
                    _mm_loadu_pd(p[3].as_ptr()),
                );
                (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b))
            };
            let v = _mm256_add_pd(lo, _mm256_mul_pd(_mm256_sub_pd(u, uf), delta));
            let dst = &mut row[k..k + 4];
            // SAFETY: `dst` holds four f64
            unsafe {
                let old = _mm256_loadu_pd(dst.as_ptr());
                _mm256_storeu_pd(dst.as_mut_ptr(), _mm256_add_pd(old, v));
            }
            k += 4;
        }
        super::interp_row_scalar(pairs, base, c, j_lo + k, &mut row[k..]);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Deterministic values in `[0, 1)` (a 64-bit LCG), for the tests of the crate.
    pub(crate) fn pseudo_random(len: usize, seed: u64) -> Vec<f64> {
        let mut x = seed;
        (0..len)
            .map(|_| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (x >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect()
    }

    /// Lines through the middle of an `n×n` image at many angles, with
    /// their exact interior spans found by brute force.
    fn lines(n: usize) -> Vec<(LineCoef, (usize, usize))> {
        let m = (n / 2) as f64;
        let angles = pseudo_random(40, 9);
        angles
            .iter()
            .zip(pseudo_random(40, 10))
            .map(|(&a, off)| {
                let th = a * std::f64::consts::TAU;
                let (c, s) = (th.cos(), th.sin());
                let o = (off - 0.5) * n as f64 * 0.6;
                let line = LineCoef {
                    a_r: m + s * m + c * o,
                    b_r: -s,
                    a_c: m - c * m + s * o,
                    b_c: c,
                };
                let inside: Vec<usize> = (0..n)
                    .filter(|&j| {
                        let (r, cc) = line.at(j);
                        (0.0..(n - 1) as f64).contains(&r) && (0.0..(n - 1) as f64).contains(&cc)
                    })
                    .collect();
                let span = match (inside.first(), inside.last()) {
                    (Some(&a), Some(&b)) => (a, b + 1),
                    _ => (0, 0),
                };
                (line, span)
            })
            .collect()
    }

    #[test]
    fn vector_and_scalar_paths_agree_bit_for_bit() {
        let n = 37;
        let image = pseudo_random(n * n, 3);
        for (line, span) in lines(n) {
            let (mut a, mut b) = (pseudo_random(n, 4), pseudo_random(n, 4));
            add_values(&image, n, &line, span, &mut a);
            add_values_scalar(&image, n, &line, span, &mut b);
            assert_eq!(a, b);
            let s1 = sum_values(&image, n, &line, span, 0.25);
            let s2 = sum_values_scalar(&image, n, &line, span, 0.25);
            assert_eq!(s1.to_bits(), s2.to_bits());
            let g = pseudo_random(n, 5);
            let (mut x, mut y) = (image.clone(), image.clone());
            spread_values(&mut x, n, &line, span, |j| g[j]);
            spread_values_scalar(&mut y, n, &line, span, |j| g[j]);
            assert_eq!(x, y);
        }
        // a filtered projection read along rows with positive and negative slopes
        let col = pseudo_random(57, 6);
        let pairs: Vec<[f64; 2]> = col.windows(2).map(|w| [w[0], w[1] - w[0]]).collect();
        for (base, c) in [(3.25, 0.731), (50.5, -0.912), (10.0, 1.0), (28.3, 0.0)] {
            let (mut a, mut b) = (pseudo_random(31, 7), pseudo_random(31, 7));
            let len = (0..31)
                .take_while(|&k| {
                    let u = base + k as f64 * c;
                    (0.0..56.0).contains(&u)
                })
                .count();
            interp_row(&pairs, base, c, 0, &mut a[..len]);
            interp_row_scalar(&pairs, base, c, 0, &mut b[..len]);
            // linear interpolation of the samples themselves
            for (k, (v, v0)) in a.iter().zip(pseudo_random(31, 7)).enumerate().take(len) {
                let u = base + k as f64 * c;
                let i = u as usize;
                let expect = col[i] + (u - i as f64) * (col[i + 1] - col[i]);
                assert!((v - v0 - expect).abs() < 1e-12);
            }
            assert_eq!(a, b, "base {base}, slope {c}");
        }
    }

    #[test]
    fn the_interpolant_reproduces_a_bilinear_function() {
        // f(row, col) = 2 + 0.5·row − 0.25·col + 0.125·row·col is reproduced exactly
        // (to rounding) by bilinear interpolation, on both paths
        let n = 29;
        let f = |r: f64, c: f64| 2.0 + 0.5 * r - 0.25 * c + 0.125 * r * c;
        let image: Vec<f64> = (0..n * n)
            .map(|q| f((q / n) as f64, (q % n) as f64))
            .collect();
        for (line, span) in lines(n) {
            let mut p = vec![0.0; n];
            add_values(&image, n, &line, span, &mut p);
            for (j, pj) in p.iter().enumerate().take(span.1).skip(span.0) {
                let (r, c) = line.at(j);
                assert!((pj - f(r, c)).abs() < 1e-12, "{pj} vs {}", f(r, c));
            }
        }
    }
}
