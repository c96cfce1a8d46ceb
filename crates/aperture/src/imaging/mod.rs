//! Imaging tests: synthetic test targets ([`targets`]), the slanted-edge MTF
//! measurement after ISO 12233 ([`slanted_edge`]) and the FFT convolution
//! that images a target through a PSF ([`fft_convolve_same`]).
//!
//! ## Conventions
//! - Arrays are `[row][column] = [y][x]`, as in the rest of the crate.
//!   Targets come as a [`crate::field::Field`] on an image-plane grid
//!   centred at index `n/2`; measurements take a plain `Array2<f64>` whose
//!   sample pitch is one pixel and report frequencies in cycles per pixel
//!   (multiply by `1/pitch` for cycles per metre).
//! - A PSF used as a convolution kernel is centred at index
//!   `(rows/2, cols/2)`, the centre of [`crate::grid::Grid::centred`] and of
//!   [`crate::psf::Psf`].

pub mod depth;
/// The real 2D FFT pipelines, now in [`crate::fft::real2`].
pub use crate::fft::real2 as fft_plan;
pub mod formation;
pub mod slanted_edge;
pub mod targets;

pub use slanted_edge::{slanted_edge_mtf, EdgeOrientation, SfrOptions, SfrResult};

use crate::error::{Error, Result};
use ndarray::Array2;

/// Working memory that [`fft_convolve_same`] and [`ConvolutionSum`] may
/// use, in GB (10^9 bytes).
pub const CONVOLVE_LIMIT_GB: f64 = 4.0;

use fft_plan::{check_array_fast, copy_row, smooth_len, Pooled, RealFft2, RowSpectra, WorkBuf};
use formation::Edges;

/// The centred `rows × cols` part of `a` (at most `a` itself) and the
/// offset `(row, column)` of its first sample in `a`; an odd excess is split
/// with the extra sample at the end.
pub fn centre_crop(a: &Array2<f64>, rows: usize, cols: usize) -> (Array2<f64>, (usize, usize)) {
    let (rows, cols) = (rows.min(a.nrows()), cols.min(a.ncols()));
    let (y0, x0) = ((a.nrows() - rows) / 2, (a.ncols() - cols) / 2);
    (
        a.slice(ndarray::s![y0..y0 + rows, x0..x0 + cols])
            .to_owned(),
        (y0, x0),
    )
}

/// Linear (zero-padded) 2D convolution of `image` with `kernel`, cut to the
/// shape of `image`: `out[i][j] = Σ_{a,b} kernel[a][b]·image[i − a + kr/2][j − b + kc/2]`
/// with `(kr, kc)` the kernel shape, i.e. the kernel's centre is index
/// `(kr/2, kc/2)` and a kernel with a single 1 there returns the image.
/// Samples outside the image count as zero, so values within half a kernel
/// of the border lose the part of the kernel that falls outside.
///
/// Real 2D FFTs on a grid padded to `rows + kr − 1` by `cols + kc − 1`,
/// rounded up to a product of 2, 3 and 5 (see [`ConvolutionSum`], of which
/// this is the one-term case).
///
/// # Errors
/// [`Error::InvalidInput`] for an empty or non-finite array;
/// [`Error::MemoryLimit`] when the work buffers would exceed
/// [`CONVOLVE_LIMIT_GB`].
pub fn fft_convolve_same(image: &Array2<f64>, kernel: &Array2<f64>) -> Result<Array2<f64>> {
    fft_convolve_same_in(image, kernel, crate::fft::Precision::F64)
}

/// [`fft_convolve_same`] with the transforms in `precision` (image, kernel
/// and result `f64`; `F32` rounds the spectra to `f32`).
///
/// # Errors
/// As [`fft_convolve_same`].
pub fn fft_convolve_same_in(
    image: &Array2<f64>,
    kernel: &Array2<f64>,
    precision: crate::fft::Precision,
) -> Result<Array2<f64>> {
    check_array_fast("image", image)?;
    check_array_fast("kernel", kernel)?;
    match precision {
        crate::fft::Precision::F64 => convolve_same_with::<f64>(image, kernel),
        crate::fft::Precision::F32 => convolve_same_with::<f32>(image, kernel),
    }
}

fn convolve_same_with<T: Pooled>(image: &Array2<f64>, kernel: &Array2<f64>) -> Result<Array2<f64>> {
    let mut sum = ConvolutionSum::<T>::new_in(image.dim(), kernel.dim(), Edges::Zero)?;
    sum.add(image, kernel)?;
    Ok(sum.finish())
}

/// A planned sum of 2D convolutions `Σ_l layer_l ⊛ kernel_l` of real
/// images of one shape, each with its own kernel: the image formation of
/// a layered scene without occlusion.
///
/// By linearity the spectra `FFT(layer_l)·FFT(kernel_l)` are summed and
/// transformed back once, so `L` terms cost `L` forward real 2D FFTs of
/// the layers, `L` transforms of the kernels (which occupy few rows of the
/// grid, and only those rows are transformed) and **one** inverse FFT,
/// instead of `L` inverse FFTs. The product and the sum are done one block
/// of spectrum columns at a time, right after the column transforms, while
/// the block is in cache; plans and buffers are reused from term to term
/// and across [`ConvolutionSum::finish`].
///
/// Edges ([`Edges`]):
/// - `Zero`: each term is the linear convolution of [`fft_convolve_same`]
///   (kernel centre `(kr/2, kc/2)`, black outside the image); the grid is
///   padded for kernels up to the `max_kernel` shape given to
///   [`ConvolutionSum::new`], and smaller kernels are placed so that their
///   centres coincide, which keeps every term exact.
/// - `Periodic`: each term is the circular convolution on the image's own
///   grid (kernel centre `(kr/2, kc/2)` moved to the origin and wrapped,
///   the model of [`crate::restore::convolve_periodic`], but with the kernel
///   taken as given, not rescaled to unit sum); kernels up to the image size.
///
/// ```
/// use aperture::imaging::{fft_convolve_same, formation::Edges, ConvolutionSum};
/// use ndarray::Array2;
/// let a = Array2::from_shape_fn((32, 40), |(i, j)| ((i * 3 + j) % 7) as f64);
/// let b = Array2::from_shape_fn((32, 40), |(i, j)| ((i + 2 * j) % 5) as f64);
/// let k1 = Array2::from_shape_fn((5, 5), |(i, j)| 1.0 + (i * j) as f64);
/// let k2 = Array2::from_shape_fn((3, 4), |(i, j)| 1.0 / (1.0 + (i + j) as f64));
/// let mut sum = ConvolutionSum::new((32, 40), (5, 5), Edges::Zero)?;
/// sum.add(&a, &k1)?;
/// sum.add(&b, &k2)?;
/// let fused = sum.finish();
/// let separate = fft_convolve_same(&a, &k1)? + fft_convolve_same(&b, &k2)?;
/// let err = (&fused - &separate).iter().fold(0.0f64, |m, v| m.max(v.abs()));
/// assert!(err < 1e-10);
/// # Ok::<(), aperture::Error>(())
/// ```
pub struct ConvolutionSum<T: Pooled = f64> {
    plan: RealFft2<T>,
    edges: Edges,
    shape: (usize, usize),
    max_kernel: (usize, usize),
    /// Sum of the product spectra (half spectrum, `[kx][ky]`).
    acc: WorkBuf<T>,
    layer_rows: RowSpectra<T>,
    kernel_rows: RowSpectra<T>,
    /// Grid rows of the layers, `0..rows`.
    image_rows: Vec<usize>,
    terms: usize,
}

impl ConvolutionSum {
    /// Plans the sum for layers of `shape` and kernels up to `max_kernel`
    /// (for `Edges::Periodic`, up to `shape`), in `f64`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an empty shape or kernel shape, or a
    /// periodic kernel shape larger than the image; [`Error::MemoryLimit`]
    /// when the work buffers would exceed [`CONVOLVE_LIMIT_GB`].
    pub fn new(shape: (usize, usize), max_kernel: (usize, usize), edges: Edges) -> Result<Self> {
        Self::planned(shape, max_kernel, edges, RealFft2::new)
    }
}

impl<T: Pooled> ConvolutionSum<T> {
    /// As [`ConvolutionSum::new`], with the transforms and the summed
    /// spectrum in precision `T` (`f32`: layers, kernels and the result
    /// stay `f64`, the spectra are rounded to `f32`).
    ///
    /// # Errors
    /// As [`ConvolutionSum::new`].
    pub fn new_in(shape: (usize, usize), max_kernel: (usize, usize), edges: Edges) -> Result<Self> {
        Self::planned(shape, max_kernel, edges, RealFft2::<T>::new_in)
    }

    /// The checks of [`ConvolutionSum::new`], then the sum on the grid
    /// planned by `plan(rows, cols)`.
    fn planned(
        shape: (usize, usize),
        max_kernel: (usize, usize),
        edges: Edges,
        plan: fn(usize, usize) -> RealFft2<T>,
    ) -> Result<Self> {
        let (r, c) = shape;
        let (kr, kc) = max_kernel;
        if r == 0 || c == 0 {
            return Err(Error::invalid(
                "shape",
                format!("{r}×{c}"),
                "the layers must hold at least one sample",
            ));
        }
        if kr == 0 || kc == 0 {
            return Err(Error::invalid(
                "max_kernel",
                format!("{kr}×{kc}"),
                "the kernels must hold at least one sample",
            ));
        }
        let (pr, pc) = match edges {
            Edges::Zero => (smooth_len(r + kr - 1), smooth_len(c + kc - 1)),
            Edges::Periodic => {
                if kr > r || kc > c {
                    return Err(Error::invalid(
                        "max_kernel",
                        format!("{kr}×{kc} for {r}×{c} layers"),
                        "a periodic kernel may not be larger than the image: crop it about (rows/2, cols/2)",
                    ));
                }
                (r, c)
            }
        };
        // the summed half spectrum, the packed layer rows (complex of T),
        // the output (f64)
        let half = pc / 2 + 1;
        let complex = 2.0 * std::mem::size_of::<T>() as f64;
        let bytes = complex * (half * pr) as f64
            + complex * (pr.div_ceil(2) * pc) as f64
            + 8.0 * (r * c) as f64;
        if bytes / 1e9 > CONVOLVE_LIMIT_GB {
            return Err(Error::MemoryLimit {
                what: format!("convolution on a {pr}×{pc} padded grid"),
                needed_gb: bytes / 1e9,
                limit_gb: CONVOLVE_LIMIT_GB,
            });
        }
        let plan = plan(pr, pc);
        let acc = plan.work_spectrum();
        Ok(ConvolutionSum {
            plan,
            edges,
            shape,
            max_kernel: match edges {
                Edges::Zero => max_kernel,
                Edges::Periodic => shape,
            },
            acc,
            layer_rows: RowSpectra::default(),
            kernel_rows: RowSpectra::default(),
            image_rows: (0..r).collect(),
            terms: 0,
        })
    }

    /// The largest kernel shape this sum accepts.
    pub fn max_kernel(&self) -> (usize, usize) {
        self.max_kernel
    }

    /// Terms added since the last [`ConvolutionSum::finish`].
    pub fn terms(&self) -> usize {
        self.terms
    }

    /// Adds `layer ⊛ kernel`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a layer of another shape, a kernel that
    /// is empty or larger than the planned maximum, or non-finite samples.
    pub fn add(&mut self, layer: &Array2<f64>, kernel: &Array2<f64>) -> Result<()> {
        self.check_shape("layer", layer)?;
        self.check_kernel(kernel)?;
        let c = self.shape.1;
        let finite = self
            .plan
            .rows_forward(&self.image_rows, c, &mut self.layer_rows, |y, dst| {
                for (d, v) in dst.iter_mut().zip(layer.row(y)) {
                    *d = *v;
                }
            });
        if !finite {
            return check_array_fast("layer", layer);
        }
        self.accumulate(kernel);
        Ok(())
    }

    /// Adds `(mask ⊙ image) ⊛ kernel` (`⊙` the sample-wise product, formed
    /// on the fly inside the transform's first pass).
    ///
    /// # Errors
    /// As [`ConvolutionSum::add`], for both `image` and `mask`.
    pub fn add_masked(
        &mut self,
        image: &Array2<f64>,
        mask: &Array2<f64>,
        kernel: &Array2<f64>,
    ) -> Result<()> {
        self.check_shape("image", image)?;
        self.check_shape("mask", mask)?;
        self.check_kernel(kernel)?;
        let c = self.shape.1;
        // the finiteness of image and mask is checked on their products
        // inside the row pass (0·inf and inf·x are not finite either)
        let finite = self
            .plan
            .rows_forward(&self.image_rows, c, &mut self.layer_rows, |y, dst| {
                for ((d, v), m) in dst.iter_mut().zip(image.row(y)).zip(mask.row(y)) {
                    *d = v * m;
                }
            });
        if !finite {
            check_array_fast("image", image)?;
            check_array_fast("mask", mask)?;
            return Err(Error::invalid(
                "mask·image",
                "a product that overflows",
                "scale the image or the mask so their products stay finite",
            ));
        }
        self.accumulate(kernel);
        Ok(())
    }

    /// The sum of the terms added so far (zeros if none), at the shape of
    /// the layers; the sum is then reset for reuse.
    pub fn finish(&mut self) -> Array2<f64> {
        let (r, c) = self.shape;
        let mut out = vec![0.0; r * c];
        if self.terms > 0 {
            let plan = &self.plan;
            // the sum left row-tiled: the next term overwrites it whole
            plan.column_blocks_to_rows(
                &mut self.acc,
                || plan.scratch(),
                |scratch, _, chunk, block| {
                    block.copy_from_slice(chunk);
                    plan.columns_inverse(block, scratch);
                    (0.0, 0.0)
                },
            );
            let (oy, ox) = self.offset();
            plan.rows_inverse_tiled_with(&self.acc, oy, ox, c, &mut out, copy_row);
        }
        self.terms = 0;
        Array2::from_shape_vec((r, c), out).expect("shape matches")
    }

    /// Grid index of the output sample (0, 0).
    fn offset(&self) -> (usize, usize) {
        match self.edges {
            Edges::Zero => (self.max_kernel.0 / 2, self.max_kernel.1 / 2),
            Edges::Periodic => (0, 0),
        }
    }

    fn check_shape(&self, field: &str, a: &Array2<f64>) -> Result<()> {
        if a.dim() != self.shape {
            return Err(Error::invalid(
                field,
                format!("{:?}", a.dim()),
                format!("must have the planned shape {:?}", self.shape),
            ));
        }
        Ok(())
    }

    fn check_kernel(&self, kernel: &Array2<f64>) -> Result<()> {
        let (kr, kc) = kernel.dim();
        let (mr, mc) = self.max_kernel;
        if kr == 0 || kc == 0 || kr > mr || kc > mc {
            return Err(Error::invalid(
                "kernel",
                format!("{kr}×{kc}"),
                format!("must be non-empty and at most the planned {mr}×{mc}"),
            ));
        }
        check_array_fast("kernel", kernel)
    }

    /// Transforms `kernel` and adds the product with the transformed layer
    /// (in `layer_rows`) to the sum, one block of columns at a time.
    fn accumulate(&mut self, kernel: &Array2<f64>) {
        let (kr, kc) = kernel.dim();
        let (pr, pc) = (self.plan.rows(), self.plan.cols());
        // kernel sample (a, b) → grid (ya(a), xb(b))
        let (ry, rx, wrap) = match self.edges {
            Edges::Zero => (
                self.max_kernel.0 / 2 - kr / 2,
                self.max_kernel.1 / 2 - kc / 2,
                false,
            ),
            Edges::Periodic => (pr - kr / 2, pc - kc / 2, true),
        };
        let grid_row = |a: usize| if wrap { (a + ry) % pr } else { a + ry };
        let rows: Vec<usize> = (0..kr).map(grid_row).collect();
        let in_cols = if wrap { pc } else { rx + kc };
        self.plan
            .rows_forward(&rows, in_cols, &mut self.kernel_rows, |y, dst| {
                let a = if wrap { (y + pr - ry) % pr } else { y - ry };
                dst.fill(0.0);
                for (b, v) in kernel.row(a).iter().enumerate() {
                    let x = if wrap { (b + rx) % pc } else { b + rx };
                    dst[x] += *v;
                }
            });
        let (plan, lr, kr_rows) = (&self.plan, &self.layer_rows, &self.kernel_rows);
        let first = self.terms == 0;
        plan.column_blocks(
            &mut self.acc,
            || (plan.scratch(), plan.block_buffer(), plan.block_buffer()),
            |(scratch, xb, hb), k0, acc| {
                let (xb, hb) = (&mut xb[..acc.len()], &mut hb[..acc.len()]);
                plan.columns_forward(lr, k0, xb, scratch);
                plan.columns_forward(kr_rows, k0, hb, scratch);
                if first {
                    for ((a, x), h) in acc.iter_mut().zip(xb.iter()).zip(hb.iter()) {
                        *a = x * h;
                    }
                } else {
                    for ((a, x), h) in acc.iter_mut().zip(xb.iter()).zip(hb.iter()) {
                        *a = *a + x * h;
                    }
                }
                (0.0, 0.0)
            },
        );
        self.terms += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct summation of the same convolution.
    fn direct(image: &Array2<f64>, kernel: &Array2<f64>) -> Array2<f64> {
        let (r, c) = image.dim();
        let (kr, kc) = kernel.dim();
        Array2::from_shape_fn((r, c), |(i, j)| {
            let mut s = 0.0;
            for ((a, b), k) in kernel.indexed_iter() {
                let y = i as isize - a as isize + (kr / 2) as isize;
                let x = j as isize - b as isize + (kc / 2) as isize;
                if y >= 0 && x >= 0 && (y as usize) < r && (x as usize) < c {
                    s += k * image[[y as usize, x as usize]];
                }
            }
            s
        })
    }

    #[test]
    fn matches_direct_sum_for_odd_and_even_kernels() {
        let image = Array2::from_shape_fn((13, 17), |(i, j)| ((i * 7 + j * 3) % 11) as f64 - 4.0);
        for shape in [(3, 5), (4, 6), (1, 1), (20, 9)] {
            let kernel =
                Array2::from_shape_fn(shape, |(a, b)| 1.0 / (1.0 + a as f64 + 2.0 * b as f64));
            let f = fft_convolve_same(&image, &kernel).unwrap();
            let d = direct(&image, &kernel);
            let err = (&f - &d).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(err < 1e-12, "{shape:?}: {err}");
        }
    }

    #[test]
    fn centred_delta_is_identity() {
        let image = Array2::from_shape_fn((8, 10), |(i, j)| (i + 2 * j) as f64);
        let mut kernel = Array2::zeros((5, 4));
        kernel[[2, 2]] = 1.0;
        let f = fft_convolve_same(&image, &kernel).unwrap();
        let err = (&f - &image).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-12);
        assert_eq!(smooth_len(1535), 1536);
        assert_eq!(smooth_len(7), 8);
        assert!(fft_convolve_same(&Array2::zeros((0, 3)), &kernel).is_err());
        let mut bad = image.clone();
        bad[[1, 1]] = f64::NAN;
        assert!(fft_convolve_same(&bad, &kernel).is_err());
    }

    /// Direct circular convolution with the kernel centre `(kr/2, kc/2)`.
    fn direct_periodic(image: &Array2<f64>, kernel: &Array2<f64>) -> Array2<f64> {
        let (r, c) = image.dim();
        let (kr, kc) = kernel.dim();
        Array2::from_shape_fn((r, c), |(i, j)| {
            let mut s = 0.0;
            for ((a, b), k) in kernel.indexed_iter() {
                let y = (i + r + kr / 2 - a) % r;
                let x = (j + c + kc / 2 - b) % c;
                s += k * image[[y, x]];
            }
            s
        })
    }

    #[test]
    fn convolution_sum_matches_direct_sums_for_mixed_kernels_and_both_edges() {
        let (r, c) = (11, 14);
        let layers: Vec<Array2<f64>> = (0..3)
            .map(|l| {
                Array2::from_shape_fn((r, c), |(i, j)| {
                    ((i * (3 + l) + j * 5 + l) % 9) as f64 - 3.0
                })
            })
            .collect();
        let mask = Array2::from_shape_fn((r, c), |(i, j)| ((i + j) % 3) as f64 * 0.5);
        // odd, even and 1-sample kernels, all smaller than or equal to the maximum
        let kernels: Vec<Array2<f64>> = [(5, 4), (2, 3), (1, 1)]
            .iter()
            .map(|&sh| Array2::from_shape_fn(sh, |(a, b)| 1.0 / (1.0 + a as f64 + 3.0 * b as f64)))
            .collect();
        for edges in [Edges::Zero, Edges::Periodic] {
            let reference = |x: &Array2<f64>, k: &Array2<f64>| match edges {
                Edges::Zero => direct(x, k),
                Edges::Periodic => direct_periodic(x, k),
            };
            let mut sum = ConvolutionSum::new((r, c), (5, 4), edges).unwrap();
            let mut expected = Array2::<f64>::zeros((r, c));
            for (x, k) in layers.iter().zip(&kernels) {
                sum.add(x, k).unwrap();
                expected += &reference(x, k);
            }
            sum.add_masked(&layers[0], &mask, &kernels[1]).unwrap();
            expected += &reference(&(&layers[0] * &mask), &kernels[1]);
            assert_eq!(sum.terms(), 4);
            let got = sum.finish();
            let err = (&got - &expected)
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(err < 1e-12, "{edges:?}: {err}");
            // finish resets: an empty sum is zero, and the plan is reusable
            assert!(sum.finish().iter().all(|v| *v == 0.0));
            sum.add(&layers[2], &kernels[0]).unwrap();
            let again = sum.finish();
            let err = (&again - &reference(&layers[2], &kernels[0]))
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(err < 1e-12, "{edges:?} reuse: {err}");
            // errors: kernel above the maximum, wrong layer shape
            assert!(sum.add(&layers[0], &Array2::ones((12, 4))).is_err());
            assert!(sum.add(&Array2::zeros((r, c + 1)), &kernels[0]).is_err());
        }
        assert!(ConvolutionSum::new((0, 3), (1, 1), Edges::Zero).is_err());
        assert!(ConvolutionSum::new((4, 3), (0, 1), Edges::Zero).is_err());
        assert!(ConvolutionSum::new((4, 3), (5, 1), Edges::Periodic).is_err());
    }
}
