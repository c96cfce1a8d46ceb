//! 2D FFT building blocks on row-major buffers: row transforms, blocked
//! transposes and the centring (fftshift) folded into the final write.
//!
//! Convention: forward transform `X_k = Σ_j x_j·exp(−i2π jk/M)`, unnormalised.
//! Real inputs are transformed two rows (or columns) per complex FFT and
//! unpacked; the missing half of their spectrum follows from its symmetry.
//!
//! The transform buffers are `Complex<T>` for either [`Real`] precision;
//! real inputs and outputs are `f64` and converted on the fly (one rounding
//! to `T` on the way in, an exact widening on the way out).

use super::Real;
use num_complex::{Complex, Complex64};
use rayon::prelude::*;
use rustfft::Fft;
use std::sync::Arc;

/// Side of the square tiles used by the transposes.
const TILE: usize = 16;

/// Runs `body(index, chunk)` over consecutive chunks of `len` elements, on all
/// cores when `parallel`.
fn for_each_chunk<T: Send>(
    buf: &mut [T],
    len: usize,
    parallel: bool,
    body: impl Fn((usize, &mut [T])) + Sync + Send,
) {
    if parallel {
        buf.par_chunks_mut(len).enumerate().for_each(body);
    } else {
        buf.chunks_mut(len).enumerate().for_each(body);
    }
}

/// Runs `fft` in place over every row of length `len` in `buf`.
pub fn fft_rows<T: Real>(
    buf: &mut [Complex<T>],
    len: usize,
    fft: &Arc<dyn Fft<T>>,
    parallel: bool,
) {
    let scratch_len = fft.get_inplace_scratch_len();
    let zero = Complex::new(T::zero(), T::zero());
    if parallel && buf.len() > len {
        let rows = buf.len() / len;
        let per_chunk = rows.div_ceil(rayon::current_num_threads() * 4).max(1);
        buf.par_chunks_mut(len * per_chunk).for_each_init(
            || vec![zero; scratch_len],
            |scratch, chunk| fft.process_with_scratch(chunk, scratch),
        );
    } else {
        let mut scratch = vec![zero; scratch_len];
        fft.process_with_scratch(buf, &mut scratch);
    }
}

/// Transposes `src` (`rows × cols`) into `dst` (`cols × dst_cols`), placing
/// source row `r` at destination column `r + offset`; destination columns
/// outside `[offset, offset + rows)` are zeroed.
pub fn transpose_into<C: Copy + Default + Send + Sync>(
    src: &[C],
    rows: usize,
    cols: usize,
    dst: &mut [C],
    dst_cols: usize,
    offset: usize,
    parallel: bool,
) {
    let body = |(block, chunk): (usize, &mut [C])| {
        let c0 = block * TILE;
        let nc = chunk.len() / dst_cols;
        for dc in 0..nc {
            let row = &mut chunk[dc * dst_cols..(dc + 1) * dst_cols];
            row[..offset].fill(C::default());
            row[offset + rows..].fill(C::default());
        }
        for r0 in (0..rows).step_by(TILE) {
            let r1 = (r0 + TILE).min(rows);
            for dc in 0..nc {
                let c = c0 + dc;
                let row = &mut chunk[dc * dst_cols..(dc + 1) * dst_cols];
                for r in r0..r1 {
                    row[offset + r] = src[r * cols + c];
                }
            }
        }
    };
    for_each_chunk(dst, TILE * dst_cols, parallel, body);
}

/// Writes `f(spec)` element-wise into `out` (same row-major layout), in parallel rows.
pub fn map_rows<C: Copy + Sync>(
    spec: &[C],
    out: &mut [f64],
    m: usize,
    f: impl Fn(C) -> f64 + Sync,
    parallel: bool,
) {
    let body = |(o, s): (&mut [f64], &[C])| {
        for (v, c) in o.iter_mut().zip(s) {
            *v = f(*c);
        }
    };
    if parallel {
        out.par_chunks_mut(m).zip(spec.par_chunks(m)).for_each(body);
    } else {
        out.chunks_mut(m).zip(spec.chunks(m)).for_each(body);
    }
}

/// Fills rows `h..m` of a centred `m×m` array (even `m`) from rows `1..m/2`
/// by the point symmetry about `[m/2, m/2]` of the spectrum of a real input
/// modulated by `(−1)^(i+j)`: `out[y][x] = out[m−y][(m−x) mod m]`.
pub fn mirror_lower_rows(out: &mut [f64], h: usize, m: usize) {
    let (top, bottom) = out.split_at_mut(h * m);
    let top = &*top;
    bottom.par_chunks_mut(m).enumerate().for_each(|(k, row)| {
        let y = h + k;
        let src = &top[(m - y) * m..(m - y + 1) * m];
        row[0] = src[0];
        for (x, v) in row.iter_mut().enumerate().skip(1) {
            *v = src[m - x];
        }
    });
}

/// Transposes `f(spec)` with `spec` of `h` rows × `m` columns (`[kx][ky]`,
/// `kx < h`) into `out` (`m×m`, `[ky][kx]`); with `h < m` the columns `h..m`
/// come from the point symmetry `out[y][x] = out[(m−y) mod m][m−x]`
/// ([`mirror_columns`], a copy of the values: the same bits as evaluating
/// `f` there again).
pub fn transpose_map_mirror<C: Copy + Sync>(
    spec: &[C],
    h: usize,
    m: usize,
    out: &mut [f64],
    f: impl Fn(C) -> f64 + Sync,
    parallel: bool,
) {
    // per block of TILE output rows: f of SIDE spectrum rows' runs (contiguous
    // reads), then stored transposed, SIDE values per output row
    const SIDE: usize = 8;
    let body = |(block, chunk): (usize, &mut [f64])| {
        let y0 = block * TILE;
        let ny = chunk.len() / m;
        let mut vals = [0.0f64; SIDE * TILE];
        for x0 in (0..h.min(m)).step_by(SIDE) {
            let x1 = (x0 + SIDE).min(h.min(m));
            for (k, x) in (x0..x1).enumerate() {
                let run = &spec[x * m + y0..x * m + y0 + ny];
                for (v, c) in vals[k * TILE..k * TILE + ny].iter_mut().zip(run) {
                    *v = f(*c);
                }
            }
            store_transposed(&vals, TILE, x1 - x0, ny, m, chunk, x0);
        }
    };
    for_each_chunk(out, TILE * m, parallel, body);
    mirror_columns(out, h, m, parallel);
}

/// `out[y·m + x0 + k] = block[k·stride + y]` for `k < rows`, `y < ny`: the
/// transposed store of `rows` runs of `ny` values into columns `x0..x0+rows`
/// of the rows of `out` (each `m` long), in 8×8 tiles, so that eight source
/// lines feed each group of destination rows, within the ways of an L1 set.
pub(crate) fn store_transposed(
    block: &[f64],
    stride: usize,
    rows: usize,
    ny: usize,
    m: usize,
    out: &mut [f64],
    x0: usize,
) {
    const SIDE: usize = 8;
    for y0 in (0..ny).step_by(SIDE) {
        let y1 = (y0 + SIDE).min(ny);
        for k0 in (0..rows).step_by(SIDE) {
            let k1 = (k0 + SIDE).min(rows);
            for y in y0..y1 {
                let dst = &mut out[y * m + x0 + k0..y * m + x0 + k1];
                for (dk, v) in dst.iter_mut().enumerate() {
                    *v = block[(k0 + dk) * stride + y];
                }
            }
        }
    }
}

/// Fills the columns `h..m` of an `m×m` array from its columns `1..=m−h` by
/// the point symmetry of a real input's spectrum about the origin of the
/// periodic grid, `out[y][x] = out[(m−y) mod m][m−x]` (rows `y` and `m − y`
/// fill each other's right parts; with `h = m/2 + 1` the two parts are
/// disjoint).
pub(crate) fn mirror_columns(out: &mut [f64], h: usize, m: usize, parallel: bool) {
    if h >= m || m < 2 || out.len() < m * m {
        return;
    }
    let own = |row: &mut [f64]| {
        for x in h..m {
            row[x] = row[m - x];
        }
    };
    let pair = |(a, b): (&mut [f64], &mut [f64])| {
        for x in h..m {
            a[x] = b[m - x];
            b[x] = a[m - x];
        }
    };
    let (first, rest) = out[..m * m].split_at_mut(m);
    own(first);
    // rows 1..=q pair with rows m−1..=m−q; for even m, row m/2 pairs with itself
    let q = (m - 1) / 2;
    let (top, rest) = rest.split_at_mut(q * m);
    let (middle, bottom) = rest.split_at_mut((m - 1 - 2 * q) * m);
    if !middle.is_empty() {
        own(middle);
    }
    if parallel {
        top.par_chunks_mut(m)
            .zip(bottom.par_chunks_mut(m).rev())
            .for_each(pair);
    } else {
        top.chunks_mut(m)
            .zip(bottom.chunks_mut(m).rev())
            .for_each(pair);
    }
}

/// Writes the transpose of the `n×n` array `src`, modulated by `(−1)^(i+j)`,
/// into the `n` rows of `dst` (each `m` long) at offset `o`, zeroing the rest:
/// `dst[j][o + i] = (−1)^(i+j)·src[i][j]`, rounded to `T`. Tiled, rows in parallel.
pub fn fill_transposed_modulated<T: Real>(
    src: &[Complex64],
    n: usize,
    dst: &mut [Complex<T>],
    m: usize,
    o: usize,
    parallel: bool,
) {
    let zero = Complex::new(T::zero(), T::zero());
    let body = |(block, chunk): (usize, &mut [Complex<T>])| {
        let j0 = block * TILE;
        let nj = chunk.len() / m;
        for dj in 0..nj {
            let row = &mut chunk[dj * m..(dj + 1) * m];
            row[..o].fill(zero);
            row[o + n..].fill(zero);
        }
        // square tiles: the source tile stays in L1 while each destination row is written contiguously
        for i0 in (0..n).step_by(TILE) {
            let i1 = (i0 + TILE).min(n);
            for dj in 0..nj {
                let j = j0 + dj;
                let row = &mut chunk[dj * m + o..dj * m + o + n];
                let mut sign = if (i0 + j) & 1 == 0 { 1.0 } else { -1.0 };
                for i in i0..i1 {
                    let c = src[i * n + j] * sign;
                    row[i] = Complex::new(T::narrow(c.re), T::narrow(c.im));
                    sign = -sign;
                }
            }
        }
    };
    for_each_chunk(dst, TILE * m, parallel, body);
}

/// Packs the modulated transpose of a real `n×n` array two columns at a time:
/// `dst[p][o + i] = s_{2p}(i) + i·s_{2p+1}(i)`, `s_j(i) = (−1)^(i+j)·src[i][j]`,
/// for `p < ⌈n/2⌉` rows of length `m` (zero outside `[o, o + n)`). One complex
/// FFT of a packed row then yields the FFTs of both real columns
/// (Press et al., *Numerical Recipes*, §12.3), see [`transpose_unpack_pairs`].
pub fn fill_packed_pairs<T: Real>(
    src: &[f64],
    n: usize,
    dst: &mut [Complex<T>],
    m: usize,
    o: usize,
    parallel: bool,
) {
    let zero = Complex::new(T::zero(), T::zero());
    let body = |(block, chunk): (usize, &mut [Complex<T>])| {
        let p0 = block * TILE;
        let np = chunk.len() / m;
        for dp in 0..np {
            let row = &mut chunk[dp * m..(dp + 1) * m];
            row[..o].fill(zero);
            row[o + n..].fill(zero);
        }
        for i0 in (0..n).step_by(TILE) {
            let i1 = (i0 + TILE).min(n);
            for dp in 0..np {
                let j = 2 * (p0 + dp);
                let row = &mut chunk[dp * m + o..dp * m + o + n];
                let mut sign = if (i0 + j) & 1 == 0 { 1.0 } else { -1.0 };
                for (i, v) in row.iter_mut().enumerate().take(i1).skip(i0) {
                    let re = src[i * n + j];
                    let im = if j + 1 < n { -src[i * n + j + 1] } else { 0.0 };
                    *v = Complex::new(T::narrow(re * sign), T::narrow(im * sign));
                    sign = -sign;
                }
            }
        }
    };
    for_each_chunk(dst, TILE * m, parallel, body);
}

/// Unpacks the FFTs `Z_p` of packed column pairs and transposes them into the
/// `h` rows of `dst` (length `m`, zero outside `[o, o + n)`):
/// `dst[k][o + 2p] = (Z_p(k) + Z̄_p(−k))/2`, `dst[k][o + 2p + 1] = (Z_p(k) − Z̄_p(−k))/(2i)`.
pub fn transpose_unpack_pairs<T: Real>(
    src: &[Complex<T>],
    n: usize,
    dst: &mut [Complex<T>],
    m: usize,
    o: usize,
    parallel: bool,
) {
    let np = n.div_ceil(2);
    let half = T::narrow(0.5);
    let minus_half_i = Complex::new(T::zero(), -half);
    let zero = Complex::new(T::zero(), T::zero());
    let body = |(block, chunk): (usize, &mut [Complex<T>])| {
        let k0 = block * TILE;
        let nk = chunk.len() / m;
        for dk in 0..nk {
            let row = &mut chunk[dk * m..(dk + 1) * m];
            row[..o].fill(zero);
            row[o + n..].fill(zero);
        }
        for p0 in (0..np).step_by(TILE) {
            let p1 = (p0 + TILE).min(np);
            for dk in 0..nk {
                let k = k0 + dk;
                let km = if k == 0 { 0 } else { m - k };
                let row = &mut chunk[dk * m + o..dk * m + o + n];
                for p in p0..p1 {
                    let z = src[p * m + k];
                    let zc = src[p * m + km].conj();
                    row[2 * p] = (z + zc) * half;
                    if 2 * p + 1 < n {
                        row[2 * p + 1] = (z - zc) * minus_half_i;
                    }
                }
            }
        }
    };
    for_each_chunk(dst, TILE * m, parallel, body);
}

/// Packs the rows of a real `m×m` image two at a time, modulated by
/// `(−1)^(x+y)`: `dst[p][x] = s(2p, x) + i·s(2p+1, x)` (see [`fill_packed_pairs`]).
pub fn pack_row_pairs<T: Real>(src: &[f64], m: usize, dst: &mut [Complex<T>], parallel: bool) {
    let body = |(p, row): (usize, &mut [Complex<T>])| {
        let (a, b) = (
            &src[2 * p * m..(2 * p + 1) * m],
            &src[(2 * p + 1) * m..(2 * p + 2) * m],
        );
        let mut sign = 1.0; // (2p + x) even at x = 0; row 2p+1 has the opposite sign
        for ((v, x), y) in row.iter_mut().zip(a).zip(b) {
            *v = Complex::new(T::narrow(x * sign), T::narrow(-y * sign));
            sign = -sign;
        }
    };
    for_each_chunk(dst, m, parallel, body);
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    #[test]
    fn transpose_map_mirror_is_the_transpose_and_the_point_symmetry() {
        // even and odd m, blocks that do and do not divide m, serial and parallel
        for m in [2usize, 3, 7, 8, 16, 17, 40, 63] {
            let h = m / 2 + 1;
            let spec: Vec<Complex64> = (0..h * m)
                .map(|k| Complex64::new((k * 7 % 13) as f64 - 6.0, (k % 5) as f64 * 0.3))
                .collect();
            let f = |c: Complex64| c.norm_sqr().sqrt() * 0.7;
            let mut expected = vec![0.0; m * m];
            for y in 0..m {
                for x in 0..m {
                    expected[y * m + x] = if x < h {
                        f(spec[x * m + y])
                    } else {
                        f(spec[(m - x) * m + (m - y) % m])
                    };
                }
            }
            for parallel in [false, true] {
                let mut out = vec![f64::NAN; m * m];
                transpose_map_mirror(&spec, h, m, &mut out, f, parallel);
                assert_eq!(out, expected, "m={m} parallel={parallel}");
            }
        }
    }
}
