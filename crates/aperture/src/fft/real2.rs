//! Planned real 2D FFTs for the convolution pipelines of [`crate::imaging`]
//! and [`crate::restore`]: a forward pass over the real rows of a working
//! grid, work done on the half spectrum one block of columns at a time
//! (transform along y, multiply, accumulate, transform back) while the
//! block is in cache, and an inverse pass that writes only a requested
//! window of the grid.
//!
//! ## Conventions
//! - The working grid holds `rows × cols` real samples, row-major `[y][x]`.
//! - Forward kernel `exp(−i2π(kx·x/cols + ky·y/rows))`, unnormalised; the
//!   inverse pass divides by `rows·cols`.
//! - Spectra are half spectra `kx = 0..half`, `half = cols/2 + 1`, stored
//!   transposed: `spec[kx·rows + ky]`, so one column of the spectrum is
//!   contiguous and the y transforms run on contiguous memory.
//! - Two real rows `a`, `b` share one complex FFT of `z = a + i·b`; with
//!   `Z` its transform, `A(k) = (Z(k) + Z̄(−k))/2` and
//!   `B(k) = (Z(k) − Z̄(−k))/(2i)` (Press et al., *Numerical Recipes*,
//!   3rd ed., §12.3). Rows that are known to be zero are not transformed.
//! - Between the passes, the row spectra are kept by groups of rows and
//!   tiles of columns ([`RowSpectra`]), and the fused filters leave their
//!   inverse column transforms row by row within each tile
//!   ([`RealFft2::column_blocks_to_rows`]), so that both transposing reads
//!   go over long contiguous runs rather than one short run per row or
//!   column (the layouts change no value: same operations, same order).
//! - Plans come from one process-wide planner, so repeated calls on grids
//!   of the same size reuse them.
//! - Large work buffers (spectra, packed rows) come from a small
//!   process-wide pool and go back to it when dropped, so repeated calls
//!   of one size do not page-fault fresh memory in every call. The pool
//!   keeps at most [`POOL_LIMIT_BYTES`] (buffers of at least
//!   [`POOL_MIN_BYTES`]); [`release_buffers`] empties it. New pool
//!   buffers of 4 MiB or more are advised for transparent huge pages
//!   before their first write (`fft::pages`), so the strided column
//!   gathers of the passes below miss the TLB far less often.
//! - Precision: the buffers (row spectra, half spectra, scratch) are
//!   `Complex<T>` for `T` = `f64` (the default type of every type here) or
//!   `f32` ([`Pooled`], one pool per precision); the real samples read and
//!   written are `f64` in both, rounded once into the buffers and widened
//!   once out of them, and the sums the callers take stay `f64`.

pub use super::pool::{release_buffers, Pooled, WorkBuf, POOL_LIMIT_BYTES, POOL_MIN_BYTES};
use super::{plan_in, Real};
use num_complex::Complex;
use rayon::prelude::*;
use rustfft::Fft;
use std::sync::Arc;

/// Columns of the half spectrum handled together by one task.
pub(crate) const TILE: usize = 16;

/// Row pairs per task of the inverse row pass.
const PAIRS_PER_TASK: usize = 8;

/// The plain row emitter of an inverse row pass (`RealFft2::rows_inverse_tiled_with`):
/// copies the values, no sums.
pub(crate) fn copy_row(_: usize, out: &mut [f64], values: &[f64]) -> (f64, f64) {
    out.copy_from_slice(values);
    (0.0, 0.0)
}

/// `a + b` for the pairs of sums the passes return; folded over blocks
/// collected in block order, the total does not depend on the schedule.
fn add_pair(a: (f64, f64), b: &(f64, f64)) -> (f64, f64) {
    (a.0 + b.0, a.1 + b.1)
}

/// Smallest length `≥ n` whose only prime factors are 2, 3 and 5 (fast FFTs).
pub(crate) fn smooth_len(n: usize) -> usize {
    let mut m = n.max(1);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// `z` in `f64` (exact).
#[inline(always)]
pub(crate) fn widen_c<T: Real>(z: Complex<T>) -> Complex<f64> {
    Complex::new(z.re.widen(), z.im.widen())
}

/// `z` rounded to precision `T` (the identity for `f64`).
#[inline(always)]
pub(crate) fn narrow_c<T: Real>(z: Complex<f64>) -> Complex<T> {
    Complex::new(T::narrow(z.re), T::narrow(z.im))
}

/// Whether every sample of `v` is finite, in one vectorisable pass
/// (`0·x` is 0 for a finite `x` and NaN otherwise).
pub(crate) fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let chunks = v.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += x * 0.0;
        }
    }
    for (a, x) in acc.iter_mut().zip(rest) {
        *a += x * 0.0;
    }
    acc.iter().sum::<f64>() == 0.0
}

/// [`crate::error::check_array`] with a parallel vectorised pass for the
/// common case (contiguous, all finite); the scalar check gives the error.
pub(crate) fn check_array_fast(field: &str, a: &ndarray::Array2<f64>) -> crate::error::Result<()> {
    if let Some(s) = a.as_slice() {
        if !s.is_empty() && s.par_chunks(1 << 14).all(all_finite) {
            return Ok(());
        }
    }
    crate::error::check_array(field, a)
}

/// Listed grid rows per group of a [`RowSpectra`] (an even number, so a
/// group holds whole row pairs).
const GROUP_ROWS: usize = 16;

/// Half-spectrum rows (transformed along x) of some rows of a real grid.
///
/// The row transforms run two rows per complex FFT (module doc) and are
/// unpacked at once. The half rows are stored by groups of
/// [`GROUP_ROWS`] listed rows and, within a group, by tiles of [`TILE`]
/// columns: listed row `i = GROUP_ROWS·g + r`, column `kx = TILE·j + dk`
/// is at `((g·tiles + j)·GROUP_ROWS + r)·TILE + dk`. One tile of one group
/// (`GROUP_ROWS·TILE` values) is then contiguous, so the column pass reads
/// each block of columns as a few long runs instead of one short run per
/// row (the rows being a whole row apart; that gather was the largest
/// single share of the 2048² Wiener filter).
pub(crate) struct RowSpectra<T: Pooled = f64> {
    /// The listed grid rows, in the order given.
    listed: Vec<usize>,
    /// Tiles of [`TILE`] columns per half row (`ceil(half / TILE)`).
    tiles: usize,
    /// `groups × tiles × GROUP_ROWS × TILE` values, laid out as above.
    data: Option<WorkBuf<T>>,
    /// The listed rows are every grid row in order (no zero-filling needed).
    dense: bool,
}

impl<T: Pooled> Default for RowSpectra<T> {
    fn default() -> Self {
        RowSpectra {
            listed: Vec::new(),
            tiles: 0,
            data: None,
            dense: false,
        }
    }
}

impl<T: Pooled> RowSpectra<T> {
    /// The stored half rows (empty before the first row pass).
    fn data(&self) -> &[Complex<T>] {
        self.data.as_deref().unwrap_or(&[])
    }

    /// Values per group (`tiles × GROUP_ROWS × TILE`).
    fn group_len(&self) -> usize {
        self.tiles * GROUP_ROWS * TILE
    }
}

/// A planned real 2D FFT of a `rows × cols` grid whose buffers are in
/// precision `T` (the real samples it reads and writes are `f64`).
pub(crate) struct RealFft2<T: Pooled = f64> {
    rows: usize,
    cols: usize,
    half: usize,
    row_fwd: Arc<dyn Fft<T>>,
    row_inv: Arc<dyn Fft<T>>,
    col_fwd: Arc<dyn Fft<T>>,
    col_inv: Arc<dyn Fft<T>>,
    scratch_len: usize,
}

impl RealFft2 {
    /// Plans the `f64` transforms of a `rows × cols` grid (both ≥ 1).
    pub(crate) fn new(rows: usize, cols: usize) -> Self {
        Self::new_in(rows, cols)
    }
}

impl<T: Pooled> RealFft2<T> {
    /// Plans the transforms of a `rows × cols` grid (both ≥ 1) in precision `T`.
    pub(crate) fn new_in(rows: usize, cols: usize) -> Self {
        let (row_fwd, row_inv) = (plan_in::<T>(cols, false), plan_in::<T>(cols, true));
        let (col_fwd, col_inv) = (plan_in::<T>(rows, false), plan_in::<T>(rows, true));
        let scratch_len = [&row_fwd, &row_inv, &col_fwd, &col_inv]
            .iter()
            .map(|f| f.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        RealFft2 {
            rows,
            cols,
            half: cols / 2 + 1,
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            scratch_len,
        }
    }

    /// Rows of the grid.
    pub(crate) fn rows(&self) -> usize {
        self.rows
    }

    /// Columns of the grid.
    pub(crate) fn cols(&self) -> usize {
        self.cols
    }

    /// Columns `kx` of the half spectrum.
    pub(crate) fn half(&self) -> usize {
        self.half
    }

    /// A zeroed half spectrum (`half · rows`), pooled.
    pub(crate) fn spectrum(&self) -> WorkBuf<T> {
        WorkBuf::zeroed(self.half * self.rows)
    }

    /// A half spectrum of unspecified contents, pooled (for passes that
    /// overwrite every element).
    pub(crate) fn work_spectrum(&self) -> WorkBuf<T> {
        WorkBuf::uninit(self.half * self.rows)
    }

    /// A buffer for one block of [`TILE`] spectrum columns.
    pub(crate) fn block_buffer(&self) -> Vec<Complex<T>> {
        vec![Complex::default(); TILE * self.rows]
    }

    /// FFT scratch large enough for every transform of this plan.
    pub(crate) fn scratch(&self) -> Vec<Complex<T>> {
        vec![Complex::default(); self.scratch_len]
    }

    /// Row pass: transforms along x the listed grid rows (distinct), whose
    /// first `in_cols` samples `fill(y, row)` writes; the other samples of
    /// those rows, and every unlisted row, are zero. Returns whether every
    /// written sample was finite.
    pub(crate) fn rows_forward<F>(
        &self,
        grid_rows: &[usize],
        in_cols: usize,
        out: &mut RowSpectra<T>,
        fill: F,
    ) -> bool
    where
        F: Fn(usize, &mut [f64]) + Sync,
    {
        let (cols, half) = (self.cols, self.half);
        let in_cols = in_cols.min(cols);
        out.listed.clear();
        out.listed.extend_from_slice(grid_rows);
        out.dense = grid_rows.len() == self.rows;
        out.tiles = half.div_ceil(TILE);
        let group_len = out.group_len();
        let len = grid_rows.len().div_ceil(GROUP_ROWS) * group_len;
        let data = match out.data.take() {
            Some(mut d) if d.0.capacity() >= len => {
                d.0.resize(len, Complex::default());
                d
            }
            _ => WorkBuf::uninit(len),
        };
        let data = out.data.insert(data);
        let fft = &self.row_fwd;
        let real_half = T::narrow(0.5);
        let minus_half_i = Complex::new(T::zero(), -real_half);
        data.par_chunks_mut(group_len)
            .zip(grid_rows.par_chunks(GROUP_ROWS))
            .map_init(
                || {
                    let z = vec![Complex::<T>::default(); cols];
                    (vec![0.0; in_cols], vec![0.0; in_cols], z, self.scratch())
                },
                |(a, b, z, scratch), (group, ys)| {
                    let mut finite = true;
                    for (q, pair) in ys.chunks(2).enumerate() {
                        fill(pair[0], a);
                        finite &= all_finite(a);
                        match pair.get(1) {
                            Some(&yb) => {
                                fill(yb, b);
                                finite &= all_finite(b);
                                for ((o, x), y) in z.iter_mut().zip(a.iter()).zip(b.iter()) {
                                    *o = Complex::new(T::narrow(*x), T::narrow(*y));
                                }
                            }
                            None => {
                                for (o, x) in z.iter_mut().zip(a.iter()) {
                                    *o = Complex::new(T::narrow(*x), T::zero());
                                }
                            }
                        }
                        z[in_cols..].fill(Complex::default());
                        fft.process_with_scratch(z, scratch);
                        // unpack A(k) = (Z(k) + Z̄(−k))/2, B(k) = (Z(k) − Z̄(−k))/(2i)
                        let ra = 2 * q;
                        let with_b = pair.len() == 2;
                        for kx in 0..half {
                            let (j, dk) = (kx / TILE, kx % TILE);
                            let zk = z[kx];
                            let zm = z[(cols - kx) % cols].conj();
                            let at = (j * GROUP_ROWS + ra) * TILE + dk;
                            group[at] = (zk + zm) * real_half;
                            if with_b {
                                group[at + TILE] = (zk - zm) * minus_half_i;
                            }
                        }
                    }
                    finite
                },
            )
            .reduce(|| true, |a, b| a && b)
    }

    /// Columns `k0..k0 + nk` of the 2D half spectrum of the rows in `rs`
    /// (`k0` a multiple of [`TILE`], `nk = block.len() / rows ≤ TILE`),
    /// transformed along y, into `block`.
    pub(crate) fn columns_forward(
        &self,
        rs: &RowSpectra<T>,
        k0: usize,
        block: &mut [Complex<T>],
        scratch: &mut [Complex<T>],
    ) {
        let rows = self.rows;
        let nk = block.len() / rows;
        debug_assert!(
            k0.is_multiple_of(TILE) && nk <= TILE,
            "column block {k0}+{nk}"
        );
        if !rs.dense {
            block.fill(Complex::default());
        }
        let (j, group_len) = (k0 / TILE, rs.group_len());
        let data = rs.data();
        for (g, ys) in rs.listed.chunks(GROUP_ROWS).enumerate() {
            let start = g * group_len + j * GROUP_ROWS * TILE;
            let tile = &data[start..start + GROUP_ROWS * TILE];
            for dk in 0..nk {
                let col = &mut block[dk * rows..(dk + 1) * rows];
                for (r, &y) in ys.iter().enumerate() {
                    col[y] = tile[r * TILE + dk];
                }
            }
        }
        self.col_fwd.process_with_scratch(block, scratch);
    }

    /// Inverse transforms along y every column in `block` (whole columns).
    pub(crate) fn columns_inverse(&self, block: &mut [Complex<T>], scratch: &mut [Complex<T>]) {
        if !block.is_empty() {
            self.col_inv.process_with_scratch(block, scratch);
        }
    }

    /// Runs `body(scratch, k0, block)` over blocks of [`TILE`] columns of
    /// `spec` (a half spectrum) in parallel and sums what it returns, the
    /// blocks' sums added in block order ([`add_pair`]).
    pub(crate) fn column_blocks<S, I, B>(
        &self,
        spec: &mut [Complex<T>],
        init: I,
        body: B,
    ) -> (f64, f64)
    where
        S: Send,
        I: Fn() -> S + Sync + Send,
        B: Fn(&mut S, usize, &mut [Complex<T>]) -> (f64, f64) + Sync + Send,
    {
        spec.par_chunks_mut(TILE * self.rows)
            .enumerate()
            .map_init(init, |s, (b, block)| body(s, b * TILE, block))
            .collect::<Vec<_>>()
            .iter()
            .fold((0.0, 0.0), add_pair)
    }

    /// As [`RealFft2::column_blocks`], but `body(state, k0, chunk, block)`
    /// works in a per-task block buffer (`chunk` is the block's part of
    /// `spec` as it was), which is then stored into `spec` in the
    /// *row-tiled* layout: tile `j` (columns `TILE·j..`, `nk` of them) keeps
    /// its part `spec[TILE·j·rows..]` but row by row, `(ky, dk)` at
    /// `TILE·j·rows + ky·nk + dk`. [`RealFft2::rows_inverse_tiled_with`]
    /// reads that layout in runs of whole row groups, where the plain
    /// layout makes the inverse row pass read one short run per column.
    pub(crate) fn column_blocks_to_rows<S, I, B>(
        &self,
        spec: &mut [Complex<T>],
        init: I,
        body: B,
    ) -> (f64, f64)
    where
        S: Send,
        I: Fn() -> S + Sync + Send,
        B: Fn(&mut S, usize, &[Complex<T>], &mut [Complex<T>]) -> (f64, f64) + Sync + Send,
    {
        let rows = self.rows;
        spec.par_chunks_mut(TILE * rows)
            .enumerate()
            .map_init(
                || (init(), self.block_buffer()),
                |(s, buf), (b, chunk)| {
                    let block = &mut buf[..chunk.len()];
                    let sums = body(s, b * TILE, chunk, block);
                    let nk = chunk.len() / rows;
                    for (y, out) in chunk.chunks_exact_mut(nk).enumerate() {
                        for (dk, o) in out.iter_mut().enumerate() {
                            *o = block[dk * rows + y];
                        }
                    }
                    sums
                },
            )
            .collect::<Vec<_>>()
            .iter()
            .fold((0.0, 0.0), add_pair)
    }

    /// The inverse row pass of [`RealFft2::rows_inverse_tiled_with`] for a
    /// half spectrum in the plain layout (`spec[kx·rows + ky]`), reading
    /// one short run per column: the reference the tests hold the tiled
    /// pass to, bit for bit.
    #[cfg(test)]
    pub(crate) fn rows_inverse_with<E>(
        &self,
        spec: &[Complex<T>],
        y0: usize,
        x0: usize,
        nc: usize,
        out: &mut [f64],
        emit: E,
    ) -> (f64, f64)
    where
        E: Fn(usize, &mut [f64], &[f64]) -> (f64, f64) + Sync + Send,
    {
        let (rows, cols, half) = (self.rows, self.cols, self.half);
        // full row spectra of rows r0.., two rows per complex row;
        // kx ≥ half from the Hermitian symmetry of real rows
        let gather = |r0: usize, nrows: usize, buf: &mut [Complex<T>]| {
            let np = nrows.div_ceil(2);
            for kx in 0..cols {
                let (src, conj) = if kx < half {
                    (kx, false)
                } else {
                    (cols - kx, true)
                };
                let col = &spec[src * rows..(src + 1) * rows];
                for q in 0..np {
                    let ya = r0 + 2 * q;
                    let a = col[ya];
                    let b = if 2 * q + 1 < nrows {
                        col[ya + 1]
                    } else {
                        Complex::default()
                    };
                    let (a, b) = if conj { (a.conj(), b.conj()) } else { (a, b) };
                    buf[q * cols + kx] = Complex::new(a.re - b.im, a.im + b.re);
                }
            }
        };
        self.rows_inverse_core(y0, x0, nc, out, gather, emit)
    }

    /// Inverse row pass: `spec` is a half spectrum in the row-tiled layout
    /// of [`RealFft2::column_blocks_to_rows`] whose columns are already
    /// inverse-transformed along y. Each row `i` of the grid window of rows
    /// `y0..y0 + nr` and columns `x0..x0 + nc` (`nr = out.len() / nc`),
    /// scaled by `1/(rows·cols)`, is handed to `emit(i, out_row, values)`,
    /// which writes what it wants into that row of `out` (row-major);
    /// returns the sum of what `emit` returns.
    pub(crate) fn rows_inverse_tiled_with<E>(
        &self,
        spec: &[Complex<T>],
        y0: usize,
        x0: usize,
        nc: usize,
        out: &mut [f64],
        emit: E,
    ) -> (f64, f64)
    where
        E: Fn(usize, &mut [f64], &[f64]) -> (f64, f64) + Sync + Send,
    {
        let (rows, cols, half) = (self.rows, self.cols, self.half);
        let gather = |r0: usize, nrows: usize, buf: &mut [Complex<T>]| {
            for (j, tile) in spec.chunks(TILE * rows).enumerate() {
                let nk = tile.len() / rows;
                let run = &tile[r0 * nk..(r0 + nrows) * nk];
                for (q, pair) in run.chunks(2 * nk).enumerate() {
                    let (ra, rb) = pair.split_at(nk);
                    let dst = &mut buf[q * cols..(q + 1) * cols];
                    for (dk, &a) in ra.iter().enumerate() {
                        let kx = j * TILE + dk;
                        let b = rb.get(dk).copied().unwrap_or_default();
                        dst[kx] = Complex::new(a.re - b.im, a.im + b.re);
                        // kx' = cols − kx ≥ half from the Hermitian symmetry
                        if kx > 0 && cols - kx >= half {
                            let (a, b) = (a.conj(), b.conj());
                            dst[cols - kx] = Complex::new(a.re - b.im, a.im + b.re);
                        }
                    }
                }
            }
        };
        self.rows_inverse_core(y0, x0, nc, out, gather, emit)
    }

    /// The inverse row pass of [`RealFft2::rows_inverse_tiled_with`] with the
    /// spectrum read by `gather(r0, nrows, buf)`, which fills `buf` with
    /// the full row spectra of grid rows `r0..r0 + nrows`, two rows per
    /// complex row (`a + i·b`).
    fn rows_inverse_core<G, E>(
        &self,
        y0: usize,
        x0: usize,
        nc: usize,
        out: &mut [f64],
        gather: G,
        emit: E,
    ) -> (f64, f64)
    where
        G: Fn(usize, usize, &mut [Complex<T>]) + Sync + Send,
        E: Fn(usize, &mut [f64], &[f64]) -> (f64, f64) + Sync + Send,
    {
        let (rows, cols) = (self.rows, self.cols);
        if nc == 0 || out.is_empty() {
            return (0.0, 0.0);
        }
        let scale = 1.0 / (rows * cols) as f64;
        let fft = &self.row_inv;
        out.par_chunks_mut(2 * PAIRS_PER_TASK * nc)
            .enumerate()
            .map_init(
                || {
                    (
                        vec![Complex::<T>::default(); PAIRS_PER_TASK * cols],
                        self.scratch(),
                        vec![0.0; nc],
                    )
                },
                |(buf, scratch, vals), (block, chunk)| {
                    let i0 = block * 2 * PAIRS_PER_TASK;
                    let r0 = y0 + i0;
                    let nrows = chunk.len() / nc;
                    let np = nrows.div_ceil(2);
                    let buf = &mut buf[..np * cols];
                    gather(r0, nrows, buf);
                    fft.process_with_scratch(buf, scratch);
                    let mut sums = (0.0, 0.0);
                    for (i, orow) in chunk.chunks_mut(nc).enumerate() {
                        let q = i / 2;
                        let z = &buf[q * cols + x0..q * cols + x0 + nc];
                        if i % 2 == 0 {
                            for (o, v) in vals.iter_mut().zip(z) {
                                *o = v.re.widen() * scale;
                            }
                        } else {
                            for (o, v) in vals.iter_mut().zip(z) {
                                *o = v.im.widen() * scale;
                            }
                        }
                        let s = emit(i0 + i, orow, vals);
                        sums = (sums.0 + s.0, sums.1 + s.1);
                    }
                    sums
                },
            )
            .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    }
}

/// A planned 2D FFT of real `rows × cols` images with reusable buffers.
///
/// The spectrum is the half `kx = 0..half` (`half = cols/2 + 1`) stored
/// transposed, `spec[kx·rows + ky]`, unnormalised forward kernel
/// `exp(−i2π(kx·x/cols + ky·y/rows))`; [`Rfft2::inverse`] divides by `rows·cols`.
/// The passes are those of the module doc; plans come from the process-wide
/// cache and the row buffer is kept between calls.
///
/// ```
/// use aperture::imaging::fft_plan::Rfft2;
/// let (rows, cols) = (6, 10);
/// let img: Vec<f64> = (0..rows * cols).map(|k| ((k * 7) % 11) as f64).collect();
/// let mut fft = Rfft2::new(rows, cols);
/// let mut spec = fft.spectrum();
/// fft.forward(&img, &mut spec);
/// // DC term = sum of the samples
/// assert!((spec[0].re - img.iter().sum::<f64>()).abs() < 1e-9);
/// let mut back = vec![0.0; rows * cols];
/// fft.inverse(&mut spec, &mut back);
/// assert!(img.iter().zip(&back).all(|(a, b)| (a - b).abs() < 1e-12));
/// ```
pub struct Rfft2<T: Pooled = f64> {
    pub(crate) plan: RealFft2<T>,
    /// Row transforms of the last forward pass (two rows per complex row).
    pub(crate) rows_buf: RowSpectra<T>,
    /// `0..rows`, the rows every full-grid transform reads.
    pub(crate) all_rows: Vec<usize>,
}

impl Rfft2 {
    /// Plans the `f64` transforms of a `rows × cols` image (both ≥ 1).
    pub fn new(rows: usize, cols: usize) -> Self {
        Self::new_in(rows, cols)
    }
}

impl<T: Pooled> Rfft2<T> {
    /// Plans the transforms of a `rows × cols` image (both ≥ 1) with
    /// buffers in precision `T` (`f64` samples in and out).
    pub fn new_in(rows: usize, cols: usize) -> Self {
        Rfft2 {
            plan: RealFft2::new_in(rows, cols),
            rows_buf: RowSpectra::default(),
            all_rows: (0..rows).collect(),
        }
    }

    /// Rows of the image.
    pub fn rows(&self) -> usize {
        self.plan.rows()
    }

    /// Columns of the image.
    pub fn cols(&self) -> usize {
        self.plan.cols()
    }

    /// Columns `kx` of the stored half spectrum.
    pub fn half(&self) -> usize {
        self.plan.half()
    }

    /// A zeroed half spectrum (`half · rows`; a pooled buffer, see the
    /// module doc).
    pub fn spectrum(&self) -> WorkBuf<T> {
        self.plan.spectrum()
    }

    /// A half spectrum of unspecified contents, for [`Rfft2::forward`]
    /// (which overwrites all of it); pooled.
    pub fn work_spectrum(&self) -> WorkBuf<T> {
        self.plan.work_spectrum()
    }

    /// Row pass of the real image `input` (`rows·cols`, row-major) into
    /// the internal row buffer.
    pub(crate) fn rows_of(&mut self, input: &[f64]) {
        let cols = self.cols();
        self.plan
            .rows_forward(&self.all_rows, cols, &mut self.rows_buf, |y, dst| {
                dst.copy_from_slice(&input[y * cols..(y + 1) * cols])
            });
    }

    /// Forward transform of the real image `input` (`rows·cols`, row-major)
    /// into the half spectrum `spec` (`half·rows`, `spec[kx·rows + ky]`).
    ///
    /// # Panics
    /// If a slice has the wrong length (a programmer error).
    pub fn forward(&mut self, input: &[f64], spec: &mut [Complex<T>]) {
        let (rows, cols) = (self.rows(), self.cols());
        assert_eq!(input.len(), rows * cols, "Rfft2::forward: input length");
        assert_eq!(
            spec.len(),
            self.half() * rows,
            "Rfft2::forward: spectrum length"
        );
        self.rows_of(input);
        let (plan, rows_buf) = (&self.plan, &self.rows_buf);
        plan.column_blocks(
            spec,
            || plan.scratch(),
            |scratch, k0, block| {
                plan.columns_forward(rows_buf, k0, block, scratch);
                (0.0, 0.0)
            },
        );
    }

    /// Inverse transform of a half spectrum (overwritten) into the real
    /// image `out`, scaled by `1/(rows·cols)`.
    ///
    /// # Panics
    /// If a slice has the wrong length (a programmer error).
    pub fn inverse(&mut self, spec: &mut [Complex<T>], out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.rows() * self.cols(),
            "Rfft2::inverse: output length"
        );
        assert_eq!(
            spec.len(),
            self.half() * self.rows(),
            "Rfft2::inverse: spectrum length"
        );
        let plan = &self.plan;
        plan.column_blocks_to_rows(
            spec,
            || plan.scratch(),
            |scratch, _, chunk, block| {
                block.copy_from_slice(chunk);
                plan.columns_inverse(block, scratch);
                (0.0, 0.0)
            },
        );
        plan.rows_inverse_tiled_with(spec, 0, 0, self.cols(), out, copy_row);
    }
}

#[cfg(test)]
#[path = "real2_tests.rs"]
mod tests;
