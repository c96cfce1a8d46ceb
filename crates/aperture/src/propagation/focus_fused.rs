//! Fused focusing of a separable defocused pupil: field → PSF → MTF in three
//! passes, each over blocks of [`BLOCK`] rows that stay in cache.
//!
//! The pupil field is `E[i][j] = B[i][j]·(e[j]·e[i])` with `B = A·exp(i2πW)`
//! and `e(x) = exp(i2πW20·x²)` (the defocus `exp(i2πW20(x²+y²))` is
//! separable). Conventions as [`crate::propagation::focus`]: `E` sits at
//! offset `o = (M−n)/2` of an `M×M` zero array, modulated by `(−1)^(i+j)` so
//! the spectrum is centred; forward kernel `exp(−i2π jk/M)`, unnormalised.
//!
//! 1. `E` is evaluated straight into the transposed, modulated, zero-padded
//!    pupil columns (no field buffer), and `Σ E` is summed in row-major order
//!    (the Strehl numerator, as [`crate::psf::strehl_of_field`] sums it);
//!    then the `n` column FFTs (along y).
//! 2. Per block of image rows `ky`: the transposed gather with its zero fill,
//!    the row FFTs (along x), `scale·|·|²` into the PSF, and the PSF rows
//!    packed in pairs, `s(2p, x) + i·s(2p+1, x)` with `s = (−1)^(x+y)·PSF`,
//!    for the MTF's real-input transform (Press et al., *Numerical Recipes*,
//!    §12.3), whose row FFTs run on the block while it is in cache.
//! 3. Per block of MTF spectrum rows `kx ≤ M/2`: the pair unpacking
//!    `(Z(k) + Z̄(−k))/2`, `(Z(k) − Z̄(−k))/(2i)` with its transpose, the FFTs
//!    along y, and `|·|/DC` written to the MTF columns `kx` and, by the point
//!    symmetry of a real input's spectrum, `M − kx`. The block holding the DC
//!    runs first so the division happens in the same pass.
//!
//! Every value is computed by the same expression, in the same order of
//! operations, as the unfused path (pupil field, [`FocusPlan::intensity`],
//! [`FocusPlan::mtf_real`]); the tests check the outputs to the bit.

use super::focus::{Buffers, FocusPlan, FocusWork, Transform};
use crate::fft::Real;
use num_complex::{Complex, Complex64};
use rayon::prelude::*;
use rustfft::Fft;
use std::sync::Arc;

/// Rows per block (and side of the transposing tiles).
pub const BLOCK: usize = 16;

/// A pupil field `E[i][j] = base[i][j]·(e[j]·e[i])` (`n = e.len()`).
#[derive(Clone, Copy, Debug)]
pub struct SeparableField<'a> {
    /// `A·exp(i2πW)`, `n×n` row-major.
    pub base: &'a [Complex64],
    /// `exp(i2πW20·c_j²)` at the normalised coordinates `c_j`.
    pub e: &'a [Complex64],
}

impl SeparableField<'_> {
    /// `E[i][j]`, the same expression as the materialised field.
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> Complex64 {
        let n = self.e.len();
        self.base[i * n + j] * (self.e[j] * self.e[i])
    }

    /// `Σ E` in row-major order, from zero (as `Iterator::sum`).
    fn sum(&self) -> Complex64 {
        let n = self.e.len();
        let mut acc = Complex64::new(0.0, 0.0);
        for i in 0..n {
            for j in 0..n {
                acc += self.at(i, j);
            }
        }
        acc
    }
}

impl FocusPlan {
    /// `psf = scale·|FFT(pad(E))|²`, centred (as [`FocusPlan::intensity`] of
    /// the materialised field), and, when `mtf` is given, its MTF (as
    /// [`FocusPlan::mtf_real`] of `psf`), both to the bit. Returns `Σ E` in
    /// row-major order. With `parallel` the MTF runs through
    /// [`FocusPlan::mtf_real`] (the fused pass writes columns, serially).
    ///
    /// # Panics
    /// When `field` is not `n×n` or an output is shorter than `M×M`.
    pub fn psf_mtf_separable(
        &self,
        field: SeparableField<'_>,
        scale: f64,
        work: &mut FocusWork,
        psf: &mut [f64],
        mut mtf: Option<&mut [f64]>,
        parallel: bool,
    ) -> Complex64 {
        let (n, m) = (self.n(), self.m());
        assert!(field.e.len() == n && field.base.len() == n * n);
        assert!(psf.len() >= m * m && mtf.as_ref().is_none_or(|t| t.len() >= m * m));
        let fused_mtf = if parallel { None } else { mtf.as_deref_mut() };
        // the pupil columns, and the packed spectra only for a fused MTF
        let rows = n * m;
        let spec = if fused_mtf.is_some() { (m / 2) * m } else { 0 };
        let sum = match &self.fft {
            Transform::F64(f) => {
                work.b64.ensure(rows, spec);
                fused_in(
                    f,
                    n,
                    m,
                    field,
                    scale,
                    &mut work.b64,
                    psf,
                    fused_mtf,
                    parallel,
                )
            }
            Transform::F32(f) => {
                work.b32.ensure(rows, spec);
                fused_in(
                    f,
                    n,
                    m,
                    field,
                    scale,
                    &mut work.b32,
                    psf,
                    fused_mtf,
                    parallel,
                )
            }
        };
        if let (true, Some(t)) = (parallel, mtf) {
            self.mtf_real(psf, work, t, parallel);
        }
        sum
    }
}

/// [`FocusPlan::psf_mtf_separable`] in precision `T`.
#[allow(clippy::too_many_arguments)]
fn fused_in<T: Real>(
    fft: &Arc<dyn Fft<T>>,
    n: usize,
    m: usize,
    field: SeparableField<'_>,
    scale: f64,
    b: &mut Buffers<T>,
    psf: &mut [f64],
    mtf: Option<&mut [f64]>,
    parallel: bool,
) -> Complex64 {
    let o = (m - n) / 2;
    let zero = Complex::new(T::zero(), T::zero());
    let scratch_len = fft.get_inplace_scratch_len();
    if b.tile.len() < BLOCK * m.max(n) {
        b.tile.resize(BLOCK * m.max(n), zero);
    }
    if b.scratch.len() < scratch_len {
        b.scratch.resize(scratch_len, zero);
    }
    let cols = &mut b.rows_c[..n * m];
    let sum = if parallel {
        let (s, ()) = rayon::join(|| field.sum(), || fill_columns_par(field, cols, m, o));
        s
    } else {
        fill_columns(field, cols, m, o, &mut b.field_tile)
    };
    crate::fft::complex2::fft_rows(cols, m, fft, parallel);
    let cols = &b.rows_c[..n * m];
    let packed = mtf.is_some().then(|| &mut b.spec[..(m / 2) * m]);
    psf_blocks(
        fft,
        n,
        m,
        o,
        cols,
        scale,
        &mut psf[..m * m],
        packed,
        (&mut b.tile, &mut b.scratch),
        parallel,
    );
    if let Some(t) = mtf {
        let packed = &b.spec[..(m / 2) * m];
        if b.mag.len() < BLOCK * m {
            b.mag.resize(BLOCK * m, 0.0);
        }
        mtf_blocks(
            fft,
            m,
            packed,
            &mut t[..m * m],
            &mut b.tile,
            &mut b.scratch,
            &mut b.mag,
        );
    }
    sum
}

/// `(−1)^k` as a float.
#[inline(always)]
fn sign_of(k: usize) -> f64 {
    if k & 1 == 0 {
        1.0
    } else {
        -1.0
    }
}

/// Stage 1, serial: `cols[j][o + i] = (−1)^(i+j)·E[i][j]` (zero outside
/// `[o, o + n)`), evaluating `E` one tile of pupil rows at a time and summing
/// it in row-major order on the way.
fn fill_columns<T: Real>(
    field: SeparableField<'_>,
    cols: &mut [Complex<T>],
    m: usize,
    o: usize,
    tile: &mut Vec<Complex64>,
) -> Complex64 {
    let n = field.e.len();
    let zero = Complex::new(T::zero(), T::zero());
    for row in cols.chunks_mut(m) {
        row[..o].fill(zero);
        row[o + n..].fill(zero);
    }
    tile.resize(BLOCK * n, Complex64::default());
    let mut acc = Complex64::new(0.0, 0.0);
    for i0 in (0..n).step_by(BLOCK) {
        let i1 = (i0 + BLOCK).min(n);
        for i in i0..i1 {
            let t = &mut tile[(i - i0) * n..(i - i0 + 1) * n];
            for (j, v) in t.iter_mut().enumerate() {
                *v = field.at(i, j);
                acc += *v;
            }
        }
        for j in 0..n {
            let row = &mut cols[j * m + o..j * m + o + n];
            let mut sign = sign_of(i0 + j);
            for i in i0..i1 {
                let c = tile[(i - i0) * n + j] * sign;
                row[i] = Complex::new(T::narrow(c.re), T::narrow(c.im));
                sign = -sign;
            }
        }
    }
    acc
}

/// Stage 1 on all cores (blocks of pupil columns), without the sum.
fn fill_columns_par<T: Real>(
    field: SeparableField<'_>,
    cols: &mut [Complex<T>],
    m: usize,
    o: usize,
) {
    let n = field.e.len();
    let zero = Complex::new(T::zero(), T::zero());
    cols.par_chunks_mut(BLOCK * m)
        .enumerate()
        .for_each(|(block, chunk)| {
            let j0 = block * BLOCK;
            for (dj, row) in chunk.chunks_mut(m).enumerate() {
                row[..o].fill(zero);
                row[o + n..].fill(zero);
                let j = j0 + dj;
                let mut sign = sign_of(j);
                for (i, v) in row[o..o + n].iter_mut().enumerate() {
                    let c = field.at(i, j) * sign;
                    *v = Complex::new(T::narrow(c.re), T::narrow(c.im));
                    sign = -sign;
                }
            }
        });
}

/// Stage 2: per block of image rows, the transposed gather of the column
/// spectra `cols` (`n×M`) into rows `[o, o + n)` of the tile, the FFTs along
/// x, `psf = scale·|·|²`, and, with `packed`, the MTF's packed row pairs and
/// their FFTs.
#[allow(clippy::too_many_arguments)]
fn psf_blocks<T: Real>(
    fft: &Arc<dyn Fft<T>>,
    n: usize,
    m: usize,
    o: usize,
    cols: &[Complex<T>],
    scale: f64,
    psf: &mut [f64],
    packed: Option<&mut [Complex<T>]>,
    bufs: (&mut [Complex<T>], &mut [Complex<T>]),
    parallel: bool,
) {
    let zero = Complex::new(T::zero(), T::zero());
    let body = |block: usize,
                out: &mut [f64],
                pk: Option<&mut [Complex<T>]>,
                tile: &mut [Complex<T>],
                scratch: &mut [Complex<T>]| {
        let ky0 = block * BLOCK;
        let nk = out.len() / m;
        let t = &mut tile[..nk * m];
        for row in t.chunks_mut(m) {
            row[..o].fill(zero);
            row[o + n..].fill(zero);
        }
        for j0 in (0..n).step_by(BLOCK) {
            let j1 = (j0 + BLOCK).min(n);
            for (dk, row) in t.chunks_mut(m).enumerate() {
                for j in j0..j1 {
                    row[o + j] = cols[j * m + ky0 + dk];
                }
            }
        }
        fft.process_with_scratch(t, scratch);
        for (v, c) in out.iter_mut().zip(t.iter()) {
            *v = scale * c.norm_sqr().widen();
        }
        if let Some(pk) = pk {
            for (q, row) in pk.chunks_mut(m).enumerate() {
                let (a, b) = (
                    &out[2 * q * m..(2 * q + 1) * m],
                    &out[(2 * q + 1) * m..(2 * q + 2) * m],
                );
                let mut sign = 1.0;
                for ((v, x), y) in row.iter_mut().zip(a).zip(b) {
                    *v = Complex::new(T::narrow(x * sign), T::narrow(-y * sign));
                    sign = -sign;
                }
            }
            fft.process_with_scratch(pk, scratch);
        }
    };
    if parallel {
        let scratch_len = fft.get_inplace_scratch_len();
        psf.par_chunks_mut(BLOCK * m).enumerate().for_each_init(
            || (vec![zero; BLOCK * m], vec![zero; scratch_len]),
            |(tile, scratch), (block, out)| body(block, out, None, tile, scratch),
        );
    } else {
        let (tile, scratch) = bufs;
        match packed {
            Some(pk) => {
                for (block, (out, pk)) in psf
                    .chunks_mut(BLOCK * m)
                    .zip(pk.chunks_mut(BLOCK / 2 * m))
                    .enumerate()
                {
                    body(block, out, Some(pk), tile, scratch);
                }
            }
            None => {
                for (block, out) in psf.chunks_mut(BLOCK * m).enumerate() {
                    body(block, out, None, tile, scratch);
                }
            }
        }
    }
}

/// Stage 3: the MTF from the packed row-pair spectra `packed` (`M/2 × M`),
/// one block of spectrum rows `kx ∈ [r0, r1) ⊂ [0, M/2]` at a time, the DC
/// block first.
fn mtf_blocks<T: Real>(
    fft: &Arc<dyn Fft<T>>,
    m: usize,
    packed: &[Complex<T>],
    mtf: &mut [f64],
    tile: &mut [Complex<T>],
    scratch: &mut [Complex<T>],
    mag: &mut [f64],
) {
    let h = m / 2 + 1;
    let half = T::narrow(0.5);
    let minus_half_i = Complex::new(T::zero(), -half);
    let np = m / 2;
    let mut spectrum_rows = |r0: usize, r1: usize, tile: &mut [Complex<T>]| {
        let t = &mut tile[..(r1 - r0) * m];
        for p0 in (0..np).step_by(BLOCK) {
            let p1 = (p0 + BLOCK).min(np);
            for (dk, row) in t.chunks_mut(m).enumerate() {
                let k = r0 + dk;
                let km = if k == 0 { 0 } else { m - k };
                for p in p0..p1 {
                    let z = packed[p * m + k];
                    let zc = packed[p * m + km].conj();
                    row[2 * p] = (z + zc) * half;
                    row[2 * p + 1] = (z - zc) * minus_half_i;
                }
            }
        }
        fft.process_with_scratch(t, scratch);
    };
    let dc_block = (m / 2) / BLOCK;
    let (d0, d1) = (dc_block * BLOCK, ((dc_block + 1) * BLOCK).min(h));
    spectrum_rows(d0, d1, tile);
    // the centred DC out[m/2][m/2] comes from spectrum row m/2, column m/2
    let dc = tile[(m / 2 - d0) * m + m / 2].norm_sqr().widen().sqrt();
    let inv = if dc > 0.0 { 1.0 / dc } else { 1.0 };
    let f = |c: Complex<T>| c.norm_sqr().widen().sqrt() * inv;
    // |·|/DC of each spectrum row taken contiguously (vectorised), then
    // stored transposed into the MTF columns `r0..r1`
    let mut write = |r0: usize, r1: usize, tile: &[Complex<T>], mtf: &mut [f64]| {
        let nr = r1 - r0;
        let mag = &mut mag[..nr * m];
        for (v, c) in mag.iter_mut().zip(&tile[..nr * m]) {
            *v = f(*c);
        }
        crate::fft::complex2::store_transposed(mag, m, nr, m, m, &mut mtf[..m * m], r0);
    };
    write(d0, d1, tile, mtf);
    for r0 in (0..h).step_by(BLOCK) {
        if r0 == d0 {
            continue;
        }
        let r1 = (r0 + BLOCK).min(h);
        spectrum_rows(r0, r1, tile);
        write(r0, r1, tile, mtf);
    }
    crate::fft::complex2::mirror_columns(mtf, h, m, false);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fft::Precision;

    /// The unfused path: the field materialised, then `intensity`, the
    /// iterator sum and `mtf_real` (the reference the fused path must equal).
    fn unfused(
        plan: &FocusPlan,
        field: SeparableField<'_>,
        scale: f64,
        parallel: bool,
    ) -> (Vec<f64>, Vec<f64>, Complex64) {
        let (n, m) = (plan.n(), plan.m());
        let mut f = vec![Complex64::default(); n * n];
        for i in 0..n {
            for j in 0..n {
                f[i * n + j] = field.base[i * n + j] * (field.e[j] * field.e[i]);
            }
        }
        let mut w = plan.workspace();
        let (mut psf, mut mtf) = (vec![0.0; m * m], vec![0.0; m * m]);
        plan.intensity(&f, scale, &mut w, &mut psf, parallel);
        plan.mtf_real(&psf, &mut w, &mut mtf, parallel);
        (psf, mtf, f.iter().sum())
    }

    fn field_of(n: usize, w20: f64) -> (Vec<Complex64>, Vec<Complex64>) {
        let base = (0..n * n)
            .map(|k| Complex64::from_polar(((k * 7 % 11) as f64) / 11.0, (k as f64 * 0.23).sin()))
            .collect();
        let e = (0..n)
            .map(|j| {
                let c = crate::pupil::normalised_coordinate(j, n);
                Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * w20 * c * c)
            })
            .collect();
        (base, e)
    }

    #[test]
    fn fused_psf_mtf_and_sum_equal_the_unfused_path_to_the_bit() {
        // odd and even n, m below, at and across block multiples (DC block in the middle or last)
        for (n, m) in [(5, 12), (6, 14), (15, 36), (31, 80), (64, 128), (50, 100)] {
            let (base, e) = field_of(n, 1.3);
            let field = SeparableField { base: &base, e: &e };
            for p in [Precision::F64, Precision::F32] {
                let plan = FocusPlan::with_precision(n, m, p).unwrap();
                let mut w = plan.workspace();
                for parallel in [false, true] {
                    let (psf0, mtf0, sum0) = unfused(&plan, field, 0.37, parallel);
                    let (mut psf, mut mtf) = (vec![0.0; m * m], vec![0.0; m * m]);
                    let sum = plan.psf_mtf_separable(
                        field,
                        0.37,
                        &mut w,
                        &mut psf,
                        Some(&mut mtf),
                        parallel,
                    );
                    assert_eq!(psf, psf0, "psf n={n} m={m} {p} par={parallel}");
                    assert_eq!(mtf, mtf0, "mtf n={n} m={m} {p} par={parallel}");
                    assert_eq!(sum, sum0, "sum n={n} m={m} {p} par={parallel}");
                    let mut psf2 = vec![0.0; m * m];
                    plan.psf_mtf_separable(field, 0.37, &mut w, &mut psf2, None, parallel);
                    assert_eq!(psf2, psf0, "psf alone n={n} m={m} {p} par={parallel}");
                }
            }
        }
    }

    #[test]
    #[should_panic]
    fn a_field_of_the_wrong_size_is_a_broken_contract() {
        let plan = FocusPlan::new(8, 16).unwrap();
        let (base, e) = field_of(7, 0.5);
        let mut w = plan.workspace();
        let mut psf = vec![0.0; 256];
        plan.psf_mtf_separable(
            SeparableField { base: &base, e: &e },
            1.0,
            &mut w,
            &mut psf,
            None,
            false,
        );
    }
}
