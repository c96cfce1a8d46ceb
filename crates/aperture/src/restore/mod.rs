//! Image restoration (deconvolution) with a known PSF: a Wiener filter with a
//! signal-spectrum prior ([`wiener`]), Richardson–Lucy ([`richardson_lucy`]),
//! total-variation regularised deconvolution ([`tv`]) and the quality
//! metrics PSNR and SSIM ([`metrics`]).
//!
//! This module owns the [`Deconvolver`] trait that every method implements,
//! the [`RestoreReport`] they return, the [`Boundary`] handling and the
//! periodic forward model [`convolve_periodic`].
//!
//! ## Conventions
//! - Arrays are `[row][column] = [y][x]`, as in the rest of the crate. The
//!   image and the PSF share one sample pitch (one pixel).
//! - The PSF is centred at index `(rows/2, cols/2)` of its own array (the
//!   centre of [`crate::psf::Psf`] and of the kernel of
//!   [`crate::imaging::fft_convolve_same`]); it may have any size up to the
//!   image's and is zero-padded and re-centred internally. It is scaled to
//!   unit sum, so the methods preserve the mean level.
//! - **Boundaries are periodic.** Every method models the blur as a circular
//!   convolution on its working grid (the FFT diagonalises it). On a scene
//!   that is not periodic the jump between opposite edges rings into the
//!   restoration; [`Boundary::Taper`] blends the edges into their blurred
//!   version first and [`Boundary::Mirror`] restores the even (mirrored)
//!   extension of the image to twice its size and crops it back.
//! - Intensities are in any linear unit; the Wiener noise model expects the
//!   normalised units of [`crate::noise::NoiseModel::apply`] (fraction of
//!   full well).
//! - The 2D real FFTs pack two real rows into one complex row (the missing
//!   half of a real signal's spectrum follows from Hermitian symmetry), work
//!   on the half spectrum `kx = 0..=cols/2`, run rows in parallel with rayon
//!   and keep their plans and buffers across iterations.
//! - Precision: [`Wiener::precision`], [`RichardsonLucy::precision`] and
//!   [`convolve_periodic_in`] run the transforms and the spectrum products in
//!   `f32` ([`Precision::F32`]) or `f64` (the default, every golden result);
//!   images in and out, gains, estimates and every sum stay `f64`.
//!
//! ## Example
//! ```
//! use aperture::restore::{convolve_periodic, psnr, Deconvolver, RichardsonLucy};
//! use ndarray::Array2;
//! let scene = Array2::from_shape_fn((64, 64), |(i, j)| {
//!     if (i / 16 + j / 16) % 2 == 0 { 0.8 } else { 0.2 }
//! });
//! let psf = Array2::from_shape_fn((9, 9), |(i, j)| {
//!     let r2 = (i as f64 - 4.0).powi(2) + (j as f64 - 4.0).powi(2);
//!     (-r2 / 4.0).exp()
//! });
//! let blurred = convolve_periodic(&scene, &psf)?;
//! let (restored, report) = RichardsonLucy::new(50).restore(&blurred, &psf)?;
//! assert_eq!(report.iterations, 50);
//! // 18.7 dB blurred, 21.5 dB restored
//! assert!(psnr(&restored, &scene, 1.0)? > psnr(&blurred, &scene, 1.0)? + 2.0);
//! # Ok::<(), aperture::Error>(())
//! ```
//!
//! ## Sources
//! - N. Wiener, *Extrapolation, Interpolation and Smoothing of Stationary
//!   Time Series* (1949); R. C. Gonzalez & R. E. Woods, *Digital Image
//!   Processing*, ch. 5 (Wiener filter `H*·S_f/(|H|²·S_f + S_n)`).
//! - W. H. Richardson, JOSA 62, 55 (1972); L. B. Lucy, AJ 79, 745 (1974).
//! - A. Chambolle & T. Pock, J. Math. Imaging Vis. 40, 120 (2011).
//! - Z. Wang, A. C. Bovik, H. R. Sheikh & E. P. Simoncelli, IEEE TIP 13, 600
//!   (2004) (SSIM).

pub mod metrics;
pub mod richardson_lucy;
pub mod tv;
pub mod wiener;

pub use metrics::{psnr, rmse, ssim, ssim_map, ssim_masked};
pub use richardson_lucy::RichardsonLucy;
pub use tv::TotalVariation;
pub use wiener::{NoiseLevel, PowerLaw, PreparedWiener, RadialSpectrum, SignalPrior, Wiener};

use crate::error::{Error, Result};
pub(crate) use crate::fft::real2::Rfft2 as Fft2;
use crate::fft::real2::{Pooled, RealFft2, RowSpectra, WorkBuf, TILE};
pub use crate::fft::Precision;

/// Samples per block of the parallel sums over images: the block of
/// [`crate::ordered`], whose fixed association (blocks added in order)
/// every sum here follows, whatever the thread count.
pub(crate) const ORDERED_BLOCK: usize = crate::ordered::BLOCK;
use ndarray::Array2;
use num_complex::Complex;
use rayon::prelude::*;

/// Working memory the restorers may use, in GB (10^9 bytes).
pub const RESTORE_LIMIT_GB: f64 = 8.0;

/// What a restoration did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RestoreReport {
    /// Iterations run (1 for the direct Wiener filter).
    pub iterations: usize,
    /// Relative data residual `‖h ⊛ x − y‖₂ / ‖y‖₂` of the result on the
    /// working grid (the image, or its mirrored extension).
    pub residual: f64,
    /// Wall-clock time in seconds.
    pub seconds: f64,
    /// The objective of an iterative method at the iterates listed in
    /// [`RestoreReport::objective_at`]: the I-divergence
    /// `Σ y·ln(y/(h⊛x)) − y + h⊛x` for Richardson–Lucy, the TV-regularised
    /// least-squares objective for [`TotalVariation`]; empty for Wiener.
    pub objective: Vec<f64>,
    /// The iterate of each [`RestoreReport::objective`] entry (0 is the
    /// starting point): every iterate `0..=iterations` for TV, every
    /// [`RichardsonLucy::objective_every`]-th and the last for
    /// Richardson–Lucy.
    pub objective_at: Vec<usize>,
}

/// A deconvolution method.
pub trait Deconvolver {
    /// Short name of the method.
    fn name(&self) -> &str;

    /// Restores `measured` blurred by `psf` (see the module conventions).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for bad parameters, an empty or non-finite
    /// array, or a PSF larger than the image or of non-positive sum;
    /// [`Error::MemoryLimit`] beyond [`RESTORE_LIMIT_GB`].
    fn restore(
        &self,
        measured: &Array2<f64>,
        psf: &Array2<f64>,
    ) -> Result<(Array2<f64>, RestoreReport)>;
}

/// How the image edges are treated by the (periodic) FFT methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Boundary {
    /// The image is taken as one period of a periodic scene (fastest; rings
    /// at the edges of a non-periodic scene).
    #[default]
    Periodic,
    /// Within `width_px` of each edge the image is blended into its own
    /// circular blur with a raised-cosine weight, which removes the jump
    /// between opposite edges (an edge taper). Same cost as `Periodic`.
    Taper {
        /// Width of the blend in pixels, 1 to half the smaller side; about
        /// the PSF's radius is a good choice.
        width_px: usize,
    },
    /// The image is extended by mirror reflection to `2·rows × 2·cols`,
    /// which is continuous across the periodic wrap, restored and cropped.
    /// Four times the work of `Periodic`.
    Mirror,
}

pub(crate) use crate::error::check_array;
pub(crate) use crate::fft::real2::check_array_fast;
pub(crate) use crate::fft::real2::copy_row;

impl<T: Pooled> Fft2<T> {
    /// Frequencies `(fx, fy)` in cycles per pixel of spectrum index `(kx, ky)`.
    pub(crate) fn freq(&self, kx: usize, ky: usize) -> (f64, f64) {
        let rows = self.rows();
        let fy = if 2 * ky <= rows {
            ky as f64
        } else {
            ky as f64 - rows as f64
        };
        (kx as f64 / self.cols() as f64, fy / rows as f64)
    }

    /// Multiplicity of column `kx` in the full spectrum (1 for DC and, for
    /// even `cols`, Nyquist; 2 otherwise), for Parseval sums.
    pub(crate) fn weight(&self, kx: usize) -> f64 {
        let cols = self.cols();
        if kx == 0 || (cols.is_multiple_of(2) && kx == cols / 2) {
            1.0
        } else {
            2.0
        }
    }

    /// `Σ |x|²` over the image from its half spectrum (Parseval).
    pub(crate) fn energy<F: Fn(usize, usize) -> f64 + Sync>(&self, value_sq: F) -> f64 {
        let rows = self.rows();
        let n = (self.rows() * self.cols()) as f64;
        // one term per column, added in column order (independent of threads)
        (0..self.half())
            .into_par_iter()
            .map(|kx| self.weight(kx) * (0..rows).map(|ky| value_sq(kx, ky)).sum::<f64>())
            .collect::<Vec<f64>>()
            .iter()
            .sum::<f64>()
            / n
    }

    /// Fused filter: transforms `input`, replaces every column block of its
    /// half spectrum by `gain(k0, block, otf_block)` in place (returning
    /// partial sums, added up and returned), and transforms back into
    /// `out`. `spec` is a work half spectrum; `otf` gives the transfer
    /// function's columns. Also returns whether every input sample was finite.
    pub(crate) fn filter<G>(
        &mut self,
        input: &[f64],
        otf: &Otf<T>,
        spec: &mut [Complex<T>],
        out: &mut [f64],
        gain: G,
    ) -> ((f64, f64), bool)
    where
        G: Fn(usize, &mut [Complex<T>], &[Complex<T>]) -> (f64, f64) + Sync + Send,
    {
        let fill = rows_of(input, self.cols());
        let emit = copy_row;
        let (sums, _, finite) = self.filter_with(fill, otf, spec, out, gain, emit);
        (sums, finite)
    }

    /// [`Fft2::filter`] with the input rows written by `fill(y, row)` and
    /// the output rows handed to `emit(y, out_row, values)` (see
    /// `RealFft2::rows_inverse_tiled_with`), so that pointwise work before and
    /// after the filter rides on the transforms' own passes. Returns the
    /// sums of `gain` and of `emit`, and whether `fill` wrote only finite
    /// samples.
    pub(crate) fn filter_with<F, G, E>(
        &mut self,
        fill: F,
        otf: &Otf<T>,
        spec: &mut [Complex<T>],
        out: &mut [f64],
        gain: G,
        emit: E,
    ) -> ((f64, f64), (f64, f64), bool)
    where
        F: Fn(usize, &mut [f64]) + Sync,
        G: Fn(usize, &mut [Complex<T>], &[Complex<T>]) -> (f64, f64) + Sync + Send,
        E: Fn(usize, &mut [f64], &[f64]) -> (f64, f64) + Sync + Send,
    {
        let cols = self.cols();
        let finite = self
            .plan
            .rows_forward(&self.all_rows, cols, &mut self.rows_buf, fill);
        let (plan, rows_buf) = (&self.plan, &self.rows_buf);
        let rows = plan.rows();
        let sums = plan.column_blocks_to_rows(
            spec,
            || (plan.scratch(), vec![Complex::<T>::default(); TILE * rows]),
            |(scratch, hbuf), k0, _, block| {
                plan.columns_forward(rows_buf, k0, block, scratch);
                let h = otf.block(plan, k0, block.len(), hbuf, scratch);
                let s = gain(k0, block, h);
                plan.columns_inverse(block, scratch);
                s
            },
        );
        let emitted = plan.rows_inverse_tiled_with(spec, 0, 0, cols, out, emit);
        (sums, emitted, finite)
    }
}

/// The transfer function of the PSF on a working grid: its row transforms
/// (the PSF occupies few rows), and optionally the whole half spectrum.
pub(crate) struct Otf<T: Pooled = f64> {
    /// Row transforms of the wrapped unit-sum PSF.
    rows: RowSpectra<T>,
    /// The half spectrum, when stored (methods that apply it many times).
    stored: Option<WorkBuf<T>>,
}

impl<T: Pooled> Otf<T> {
    /// The transfer function of `psf` (centre `(pr/2, pc/2)`, no larger
    /// than the grid) on the grid of `plan`, scaled by `1/total`; the half
    /// spectrum is kept when `store`.
    fn new(plan: &RealFft2<T>, psf: &Array2<f64>, total: f64, store: bool) -> Self {
        let (wr, wc) = (plan.rows(), plan.cols());
        let (pr, pc) = psf.dim();
        let (cy, cx) = (pr / 2, pc / 2);
        let inv = 1.0 / total;
        // PSF row a lands on grid row (a − cy) mod wr, sample b on (b − cx) mod wc
        let grid_rows: Vec<usize> = (0..pr).map(|a| (a + wr - cy) % wr).collect();
        let mut rows = RowSpectra::default();
        plan.rows_forward(&grid_rows, wc, &mut rows, |y, dst| {
            let a = (y + cy) % wr;
            dst.fill(0.0);
            for (b, v) in psf.row(a).iter().enumerate() {
                dst[(b + wc - cx) % wc] += v * inv;
            }
        });
        let mut otf = Otf { rows, stored: None };
        if store {
            let mut spec = plan.work_spectrum();
            let rows = &otf.rows;
            plan.column_blocks(
                &mut spec,
                || plan.scratch(),
                |scratch, k0, block| {
                    plan.columns_forward(rows, k0, block, scratch);
                    (0.0, 0.0)
                },
            );
            otf.stored = Some(spec);
        }
        otf
    }

    /// Columns `k0..k0 + len/rows` of the transfer function: a slice of the
    /// stored spectrum, or computed into `buf`.
    fn block<'a>(
        &'a self,
        plan: &RealFft2<T>,
        k0: usize,
        len: usize,
        buf: &'a mut [Complex<T>],
        scratch: &mut [Complex<T>],
    ) -> &'a [Complex<T>] {
        let start = k0 * plan.rows();
        match &self.stored {
            Some(s) => &s[start..start + len],
            None => {
                let b = &mut buf[..len];
                plan.columns_forward(&self.rows, k0, b, scratch);
                b
            }
        }
    }

    /// The stored half spectrum (the problem must have been built with it).
    pub(crate) fn stored(&self) -> &[Complex<T>] {
        self.stored
            .as_deref()
            .expect("Problem built without a stored OTF")
    }
}

/// The row filler of the row-major image `x` (`cols` wide) for a forward
/// row pass.
pub(crate) fn rows_of(x: &[f64], cols: usize) -> impl Fn(usize, &mut [f64]) + Sync + '_ {
    move |y, dst| dst.copy_from_slice(&x[y * cols..(y + 1) * cols])
}

/// `block *= h` (or `h̄` when `adjoint`), element-wise; no sums.
pub(crate) fn apply_otf<T: Pooled>(
    block: &mut [Complex<T>],
    h: &[Complex<T>],
    adjoint: bool,
) -> (f64, f64) {
    if adjoint {
        for (v, h) in block.iter_mut().zip(h) {
            *v = *v * h.conj();
        }
    } else {
        for (v, h) in block.iter_mut().zip(h) {
            *v = *v * *h;
        }
    }
    (0.0, 0.0)
}

/// The restoration problem on its working grid: planned FFT, PSF spectrum
/// and the (extended or tapered) measured image.
pub(crate) struct Problem<T: Pooled = f64> {
    /// The planned transforms of the working grid.
    pub(crate) fft: Fft2<T>,
    /// Transfer function of the unit-sum PSF, centre moved to index (0, 0)
    /// (shared by a prepared filter and its problems).
    pub(crate) otf: std::sync::Arc<Otf<T>>,
    /// The measured image on the working grid, row-major.
    pub(crate) data: Vec<f64>,
    /// Shape of the input image (the crop of the working grid at (0, 0)).
    image_dim: (usize, usize),
}

impl Problem {
    /// Checks the inputs and builds the working grid for `boundary`, with
    /// the OTF's half spectrum stored. `buffers` is the number of
    /// full-size complex half spectra and real images the method keeps,
    /// for the memory estimate.
    pub(crate) fn new(
        measured: &Array2<f64>,
        psf: &Array2<f64>,
        boundary: Boundary,
        buffers: usize,
    ) -> Result<Self> {
        Self::with_otf(measured, psf, boundary, buffers, true, true)
    }

    /// As [`Problem::new`]; the OTF's half spectrum is stored only when
    /// `store_otf` (otherwise each filter pass recomputes its columns from
    /// the PSF's few row transforms, which is cheaper for a single pass).
    /// Without `copy_data`, periodic boundaries and a contiguous `measured`,
    /// `data` is left empty and the caller reads `measured` itself (it is
    /// the working-grid image then); its finiteness is then not checked
    /// here but by the caller, from the `finite` flag of [`Fft2::filter`].
    pub(crate) fn with_otf(
        measured: &Array2<f64>,
        psf: &Array2<f64>,
        boundary: Boundary,
        buffers: usize,
        store_otf: bool,
        copy_data: bool,
    ) -> Result<Self> {
        Self::build(measured, psf, boundary, buffers, store_otf, copy_data, None)
    }
}

impl<T: Pooled> Problem<T> {
    /// As [`Problem::with_otf`] on a working grid whose transforms run in
    /// precision `T`; with `shared`, the OTF made before by a problem of the
    /// same shape, PSF and boundary is reused (not recomputed).
    pub(crate) fn build(
        measured: &Array2<f64>,
        psf: &Array2<f64>,
        boundary: Boundary,
        buffers: usize,
        store_otf: bool,
        copy_data: bool,
        shared: Option<std::sync::Arc<Otf<T>>>,
    ) -> Result<Self> {
        let borrow = !copy_data && boundary == Boundary::Periodic && measured.as_slice().is_some();
        if !borrow {
            check_array_fast("measured", measured)?;
        } else if measured.is_empty() {
            crate::error::check_array("measured", measured)?;
        }
        check_array_fast("psf", psf)?;
        let (rows, cols) = measured.dim();
        let (pr, pc) = psf.dim();
        if pr > rows || pc > cols {
            return Err(Error::invalid(
                "psf",
                format!("{pr}×{pc} for a {rows}×{cols} image"),
                "the PSF may not be larger than the image: crop it about its centre (rows/2, cols/2)",
            ));
        }
        let total: f64 = psf.sum();
        if !(total.is_finite() && total > 0.0) {
            return Err(Error::invalid(
                "psf",
                format!("sum {total}"),
                "the PSF must have a positive finite sum",
            ));
        }
        let (wr, wc) = match boundary {
            Boundary::Mirror => (2 * rows, 2 * cols),
            _ => (rows, cols),
        };
        let half = wc / 2 + 1;
        // complex half spectra (OTF, work, packed rows) plus real images
        let bytes =
            std::mem::size_of::<Complex<T>>() as f64 * (half * wr) as f64 * (2 + buffers) as f64
                + 8.0 * (wr * wc) as f64 * (2 + buffers) as f64;
        if bytes / 1e9 > RESTORE_LIMIT_GB {
            return Err(Error::MemoryLimit {
                what: format!("restoration on a {wr}×{wc} working grid"),
                needed_gb: bytes / 1e9,
                limit_gb: RESTORE_LIMIT_GB,
            });
        }
        let fft = Fft2::new_in(wr, wc);
        let otf = match shared {
            Some(o) => o,
            None => std::sync::Arc::new(Otf::new(&fft.plan, psf, total, store_otf)),
        };
        let mut data = Vec::new();
        if !borrow {
            data = vec![0.0; wr * wc];
            if let Some(src) = measured.as_slice() {
                data.par_chunks_mut(wc)
                    .zip(src.par_chunks(cols))
                    .for_each(|(d, s)| d[..cols].copy_from_slice(s));
            } else {
                for ((i, j), v) in measured.indexed_iter() {
                    data[i * wc + j] = *v;
                }
            }
        }
        let mut problem = Problem {
            fft,
            otf,
            data,
            image_dim: (rows, cols),
        };
        match boundary {
            Boundary::Periodic => {}
            Boundary::Mirror => problem.mirror(),
            Boundary::Taper { width_px } => {
                let max = rows.min(cols) / 2;
                if width_px == 0 || width_px > max {
                    return Err(Error::invalid(
                        "boundary.taper.width_px",
                        width_px,
                        format!("must be in 1..={max} (half the smaller image side)"),
                    ));
                }
                problem.taper(width_px);
            }
        }
        Ok(problem)
    }

    /// Fills the working grid with the even extension of the image.
    fn mirror(&mut self) {
        let (rows, cols) = self.image_dim;
        let wc = self.fft.cols();
        let data = &mut self.data;
        for i in 0..rows {
            let row = &mut data[i * wc..(i + 1) * wc];
            for j in 0..cols {
                row[wc - 1 - j] = row[j];
            }
        }
        let (top, bottom) = data.split_at_mut(rows * wc);
        for (k, row) in bottom.chunks_mut(wc).enumerate() {
            let src = rows - 1 - k;
            row.copy_from_slice(&top[src * wc..(src + 1) * wc]);
        }
    }

    /// Blends the edges of the image into its circular blur.
    fn taper(&mut self, width: usize) {
        let (rows, cols) = (self.fft.rows(), self.fft.cols());
        let ramp = |n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let d = i.min(n - 1 - i);
                    if d >= width {
                        1.0
                    } else {
                        let t = (d as f64 + 0.5) / width as f64;
                        (0.5 * std::f64::consts::PI * t).sin().powi(2)
                    }
                })
                .collect()
        };
        let (wy, wx) = (ramp(rows), ramp(cols));
        let mut spec = self.fft.work_spectrum();
        let mut blurred = vec![0.0; rows * cols];
        let data = std::mem::take(&mut self.data);
        self.convolve(&data, &mut spec, &mut blurred, false);
        self.data = data;
        self.data
            .par_chunks_mut(cols)
            .zip(blurred.par_chunks(cols))
            .enumerate()
            .for_each(|(i, (row, b))| {
                for ((v, bv), w) in row.iter_mut().zip(b).zip(&wx) {
                    let w = w * wy[i];
                    *v = w * *v + (1.0 - w) * bv;
                }
            });
    }

    /// `out = h ⊛ x` (or the adjoint, correlation with `h`, when `adjoint`),
    /// circular on the working grid; `spec` is a work spectrum. One fused
    /// pass: row transforms, then per block of columns the forward y
    /// transform, the product with the OTF and the inverse y transform,
    /// then the inverse row transforms.
    pub(crate) fn convolve(
        &mut self,
        x: &[f64],
        spec: &mut [Complex<T>],
        out: &mut [f64],
        adjoint: bool,
    ) {
        self.fft
            .filter(x, &self.otf, spec, out, |_, b, h| apply_otf(b, h, adjoint));
    }

    /// The image-sized crop (at the origin) of a working-grid array.
    pub(crate) fn crop(&self, work: &[f64]) -> Array2<f64> {
        let wc = self.fft.cols();
        let (rows, cols) = self.image_dim;
        if wc == cols && work.len() == rows * cols {
            return Array2::from_shape_vec((rows, cols), work.to_vec())
                .expect("shape matches the working grid");
        }
        Array2::from_shape_fn(self.image_dim, |(i, j)| work[i * wc + j])
    }

    /// The image-sized crop of a working-grid array, without a copy when
    /// the working grid is the image.
    pub(crate) fn crop_owned(&self, work: Vec<f64>) -> Array2<f64> {
        let (rows, cols) = self.image_dim;
        if self.fft.cols() == cols && work.len() == rows * cols {
            return Array2::from_shape_vec((rows, cols), work).expect("shape matches");
        }
        self.crop(&work)
    }

    /// `‖h ⊛ x − y‖₂ / ‖y‖₂` on the working grid given `h ⊛ x`.
    pub(crate) fn relative_residual(&self, hx: &[f64]) -> f64 {
        // fixed blocks whose sums are added in order (independent of threads)
        let (num, den) = hx
            .par_chunks(ORDERED_BLOCK)
            .zip(self.data.par_chunks(ORDERED_BLOCK))
            .map(|(a, y)| {
                a.iter().zip(y).fold((0.0, 0.0), |s, (a, y)| {
                    (s.0 + (a - y) * (a - y), s.1 + y * y)
                })
            })
            .collect::<Vec<_>>()
            .into_iter()
            .fold((0.0, 0.0), |p, q| (p.0 + q.0, p.1 + q.1));
        if den > 0.0 {
            (num / den).sqrt()
        } else {
            num.sqrt()
        }
    }
}
/// Circular convolution `h ⊛ image` with the restorers' conventions: the PSF
/// (any size up to the image's, centred at `(rows/2, cols/2)`) is scaled to
/// unit sum and wrapped around the image's edges. This is the forward model
/// that the methods of this module invert.
///
/// # Errors
/// As [`Deconvolver::restore`].
pub fn convolve_periodic(image: &Array2<f64>, psf: &Array2<f64>) -> Result<Array2<f64>> {
    convolve_periodic_in(image, psf, Precision::F64)
}

/// [`convolve_periodic`] with the transforms in `precision` (image, PSF
/// and result in `f64`; [`Precision::F32`] rounds the spectra to `f32`).
///
/// # Errors
/// As [`Deconvolver::restore`].
pub fn convolve_periodic_in(
    image: &Array2<f64>,
    psf: &Array2<f64>,
    precision: Precision,
) -> Result<Array2<f64>> {
    match precision {
        Precision::F64 => convolve_periodic_with::<f64>(image, psf),
        Precision::F32 => convolve_periodic_with::<f32>(image, psf),
    }
}

fn convolve_periodic_with<T: Pooled>(
    image: &Array2<f64>,
    psf: &Array2<f64>,
) -> Result<Array2<f64>> {
    let mut p = Problem::<T>::build(image, psf, Boundary::Periodic, 1, false, false, None)?;
    let mut spec = p.fft.work_spectrum();
    let (rows, cols) = image.dim();
    let mut out = crate::fft::pages::zeros_huge(rows * cols);
    let data = std::mem::take(&mut p.data);
    let input = if data.is_empty() {
        image.as_slice().expect("borrowed only when contiguous")
    } else {
        &data
    };
    let (_, finite) = p.fft.filter(input, &p.otf, &mut spec, &mut out, |_, b, h| {
        apply_otf(b, h, false)
    });
    if !finite {
        check_array_fast("measured", image)?;
    }
    Ok(p.crop_owned(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct circular convolution with the same centring.
    fn direct(image: &Array2<f64>, psf: &Array2<f64>) -> Array2<f64> {
        let (r, c) = image.dim();
        let (pr, pc) = psf.dim();
        let s = psf.sum();
        Array2::from_shape_fn((r, c), |(i, j)| {
            let mut acc = 0.0;
            for ((a, b), k) in psf.indexed_iter() {
                let y = (i + r + pr / 2 - a % r) % r;
                let x = (j + c + pc / 2 - b % c) % c;
                acc += k / s * image[[y, x]];
            }
            acc
        })
    }

    #[test]
    fn real_fft_round_trip_and_convolution_match_direct_sums() {
        for (r, c) in [(8, 8), (7, 9), (6, 5), (1, 4), (5, 1), (12, 10)] {
            let img = Array2::from_shape_fn((r, c), |(i, j)| {
                ((i * 7 + j * 3) % 11) as f64 - 4.0 + 0.1 * j as f64
            });
            let mut f = Fft2::new(r, c);
            let mut spec = f.spectrum();
            let src: Vec<f64> = img.iter().copied().collect();
            f.forward(&src, &mut spec);
            // DC and Parseval
            assert!((spec[0].re - img.sum()).abs() < 1e-9);
            let e = f.energy(|kx, ky| spec[kx * r + ky].norm_sqr());
            let e0: f64 = img.iter().map(|v| v * v).sum();
            assert!((e - e0).abs() < 1e-9 * e0, "{r}×{c}: {e} {e0}");
            let mut back = vec![0.0; r * c];
            f.inverse(&mut spec, &mut back);
            let err = src
                .iter()
                .zip(&back)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(err < 1e-12, "{r}×{c}: {err}");
            for shape in [(1, 1), (3.min(r), 2.min(c)), (r.min(4), c.min(3)), (r, c)] {
                let psf = Array2::from_shape_fn(shape, |(a, b)| 1.0 + a as f64 + 0.5 * b as f64);
                let fast = convolve_periodic(&img, &psf).unwrap();
                let slow = direct(&img, &psf);
                let err = (&fast - &slow).iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(err < 1e-12, "{r}×{c} psf {shape:?}: {err}");
            }
        }
    }

    #[test]
    fn adjoint_is_correlation() {
        let (r, c) = (9, 8);
        let x = Array2::from_shape_fn((r, c), |(i, j)| ((i * 5 + j * 2) % 7) as f64);
        let y = Array2::from_shape_fn((r, c), |(i, j)| ((i + 3 * j) % 5) as f64 - 2.0);
        let psf = Array2::from_shape_fn((3, 4), |(a, b)| (1 + a * 4 + b) as f64);
        let mut p = Problem::new(&x, &psf, Boundary::Periodic, 1).unwrap();
        let mut spec = p.fft.spectrum();
        let xs: Vec<f64> = x.iter().copied().collect();
        let ys: Vec<f64> = y.iter().copied().collect();
        let mut hx = vec![0.0; r * c];
        let mut hty = vec![0.0; r * c];
        p.convolve(&xs, &mut spec, &mut hx, false);
        p.convolve(&ys, &mut spec, &mut hty, true);
        let a: f64 = hx.iter().zip(&ys).map(|(u, v)| u * v).sum();
        let b: f64 = xs.iter().zip(&hty).map(|(u, v)| u * v).sum();
        assert!((a - b).abs() < 1e-10 * a.abs().max(1.0), "{a} {b}");
    }

    #[test]
    fn boundaries_and_errors() {
        let img = Array2::from_shape_fn((6, 4), |(i, j)| (i * 4 + j) as f64);
        let psf = Array2::from_elem((1, 1), 2.0);
        let p = Problem::new(&img, &psf, Boundary::Mirror, 1).unwrap();
        assert_eq!((p.fft.rows(), p.fft.cols()), (12, 8));
        assert_eq!(p.data[0], 0.0);
        assert_eq!(p.data[7], 0.0);
        assert_eq!(p.data[11 * 8], 0.0);
        assert_eq!(p.data[11 * 8 + 7], 0.0);
        assert_eq!(p.data[5 * 8 + 4], 23.0);
        assert_eq!(p.crop(&p.data), img);
        // a delta PSF leaves the taper's blend equal to the image
        let t = Problem::new(&img, &psf, Boundary::Taper { width_px: 2 }, 1).unwrap();
        let err = (&t.crop(&t.data) - &img)
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-12, "{err}");
        assert!(Problem::new(&img, &psf, Boundary::Taper { width_px: 3 }, 1).is_err());
        assert!(Problem::new(&img, &psf, Boundary::Taper { width_px: 0 }, 1).is_err());
        assert!(Problem::new(&img, &Array2::zeros((7, 1)), Boundary::Periodic, 1).is_err());
        assert!(Problem::new(&img, &Array2::zeros((2, 2)), Boundary::Periodic, 1).is_err());
        assert!(Problem::new(&Array2::zeros((0, 0)), &psf, Boundary::Periodic, 1).is_err());
    }
}
