//! The light-field forward operator of a lenslet array and its exact adjoint.
//!
//! ## Model
//! The scene is a stack of `P` depth planes `x_p` (incoherent emitters, no
//! occlusion), each sampled on the sub-image grid (`rows × cols`, the pixel
//! of view 0: a plane at range `z` has object pixels of `z·Δ/f`, the
//! magnification `f/z` being common to all views). View `k` records
//!
//! `y_k = Σ_p S(s_kp) · H_p · x_p`,
//!
//! with `H_p` the plane's pixel PSF (its defocus PSF integrated over the
//! pixel box, unit sum; [`PlaneOptics`]) and `S(s)` the shift by
//! `s_kp = (dx, dy)` pixels from the shift table ([`crate::geometry`]):
//! `(S(s)u)(x) = u(x − s)`, a positive shift moving content to larger
//! indices. Everything is circular on the sub-image grid (as the TOMBO
//! simulator of [`aperture::superres`] is on its fine grid).
//!
//! ## How it is computed
//! Both factors are diagonal in Fourier space: the transfer of view `k`,
//! plane `p` is `T_kp(f) = Ĥ_p(f)·e^{−i2π(fx·dx + fy·dy)}` (the Fourier shift
//! theorem; exact for integer shifts, band-limited interpolation for
//! sub-pixel ones). At the Nyquist frequency of an even axis the 1D phase
//! factor is replaced by its real part `cos(π·s)`, so every `T_kp` is
//! Hermitian and real planes give real views. With `F` the 2D DFT,
//! `A x = [F⁻¹ Σ_p T_kp F x_p]_k` and its adjoint is
//! `Aᵀ y = [F⁻¹ Σ_k conj(T_kp) F y_k]_p` (since `(F⁻¹ T F)ᴴ = F⁻¹ Tᴴ F`),
//! so `⟨A x, y⟩ = ⟨x, Aᵀ y⟩` to rounding. One application costs `P` real
//! FFTs, `P·K` spectral products and `K` inverse FFTs (the adjoint: `K`,
//! `P·K` and `P`). Every transfer is 1 at `f = 0`, so `A·1 = P` in every
//! view and `Aᵀ·1 = K` in every plane (the row and column sums SIRT uses).

use crate::geometry::ShiftTable;
use aperture::error::check_array;
use aperture::fft::real2::Rfft2;
use aperture::{Error, Result};
use ndarray::Array2;
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The blur of one depth plane.
#[derive(Debug, Clone, PartialEq)]
pub enum PlaneOptics {
    /// No blur (a point stays one pixel).
    None,
    /// A pixel PSF on the sub-image grid, centred at `(rows/2, cols/2)` of
    /// its own array (at most the grid's size), scaled to unit sum here.
    PixelPsf(Array2<f64>),
}

/// The operator `A` of the module doc for one shift table and the plane
/// optics.
#[derive(Debug, Clone)]
pub struct LightFieldOperator {
    rows: usize,
    cols: usize,
    half: usize,
    shifts: ShiftTable,
    views: usize,
    /// Per plane, the OTF half spectrum (`spec[kx·rows + ky]`), `None` = 1.
    otfs: Vec<Option<Vec<Complex64>>>,
}

/// The 1D phase factors `e^{−i2π·f·s}` over the stored frequencies of an
/// axis of `n` samples (`half_only`: `0..n/2+1` as the real FFT keeps),
/// `cos(π·s)` at the Nyquist frequency of an even axis.
fn ramp(n: usize, s: f64, half_only: bool) -> Vec<Complex64> {
    let len = if half_only { n / 2 + 1 } else { n };
    (0..len)
        .map(|k| {
            if n.is_multiple_of(2) && k == n / 2 {
                return Complex64::new((PI * s).cos(), 0.0);
            }
            let signed = if k <= n / 2 {
                k as f64
            } else {
                k as f64 - n as f64
            };
            Complex64::from_polar(1.0, -2.0 * PI * signed * s / n as f64)
        })
        .collect()
}

impl LightFieldOperator {
    /// The operator on `dim = (rows, cols)` grids with `shifts[p][k]` the
    /// shift of plane `p` in view `k` and `optics[p]` its blur.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an empty grid or table, rows of the table
    /// of different lengths, a non-finite shift, an optics list of another
    /// length, or a PSF larger than the grid, non-finite or of zero sum.
    pub fn new(dim: (usize, usize), shifts: ShiftTable, optics: &[PlaneOptics]) -> Result<Self> {
        let (rows, cols) = dim;
        if rows == 0 || cols == 0 {
            return Err(Error::invalid(
                "dim",
                format!("{dim:?}"),
                "the views need at least one pixel",
            ));
        }
        let views = shifts.first().map_or(0, Vec::len);
        if shifts.is_empty() || views == 0 {
            return Err(Error::invalid(
                "shifts",
                "empty",
                "give at least one plane and one view",
            ));
        }
        for (p, row) in shifts.iter().enumerate() {
            if row.len() != views {
                return Err(Error::invalid(
                    format!("shifts[{p}]"),
                    format!("{} views", row.len()),
                    format!("every plane needs one shift per view ({views})"),
                ));
            }
            if let Some(k) = row
                .iter()
                .position(|(x, y)| !(x.is_finite() && y.is_finite()))
            {
                return Err(Error::invalid(
                    format!("shifts[{p}][{k}]"),
                    format!("{:?}", row[k]),
                    "shifts must be finite",
                ));
            }
        }
        if optics.len() != shifts.len() {
            return Err(Error::invalid(
                "optics",
                format!("{} entries", optics.len()),
                format!("give one per plane ({})", shifts.len()),
            ));
        }
        let otfs = optics
            .iter()
            .enumerate()
            .map(|(p, o)| match o {
                PlaneOptics::None => Ok(None),
                PlaneOptics::PixelPsf(psf) => otf_of(psf, dim, p).map(Some),
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(LightFieldOperator {
            rows,
            cols,
            half: cols / 2 + 1,
            shifts,
            views,
            otfs,
        })
    }

    /// Grid `(rows, cols)` of planes and views.
    pub fn dim(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    /// Number of depth planes `P`.
    pub fn planes(&self) -> usize {
        self.shifts.len()
    }

    /// Number of views `K`.
    pub fn views(&self) -> usize {
        self.views
    }

    /// The shift table `[plane][view]`.
    pub fn shifts(&self) -> &ShiftTable {
        &self.shifts
    }

    fn check(&self, field: &str, a: &[Array2<f64>], count: usize) -> Result<()> {
        if a.len() != count {
            return Err(Error::invalid(
                field,
                format!("{} arrays", a.len()),
                format!("expected {count}"),
            ));
        }
        for (i, x) in a.iter().enumerate() {
            check_array(&format!("{field}[{i}]"), x)?;
            if x.dim() != self.dim() {
                return Err(Error::invalid(
                    format!("{field}[{i}]"),
                    format!("{:?}", x.dim()),
                    format!("every array must be {:?}", self.dim()),
                ));
            }
        }
        Ok(())
    }

    /// Half spectra of real images (in parallel, one plan per task).
    pub(crate) fn spectra(&self, imgs: &[Array2<f64>]) -> Vec<Vec<Complex64>> {
        imgs.par_iter()
            .map_init(
                || Rfft2::new(self.rows, self.cols),
                |fft, img| {
                    let mut spec = vec![Complex64::default(); self.half * self.rows];
                    let flat: Vec<f64> = img.iter().copied().collect();
                    fft.forward(&flat, &mut spec);
                    spec
                },
            )
            .collect()
    }

    /// Real images of half spectra (consumed).
    pub(crate) fn images(&self, specs: Vec<Vec<Complex64>>) -> Vec<Array2<f64>> {
        specs
            .into_par_iter()
            .map_init(
                || Rfft2::new(self.rows, self.cols),
                |fft, mut spec| {
                    let mut out = vec![0.0; self.rows * self.cols];
                    fft.inverse(&mut spec, &mut out);
                    Array2::from_shape_vec((self.rows, self.cols), out).expect("grid size")
                },
            )
            .collect()
    }

    /// `acc += T_kp · spec` (or `conj(T_kp)` when `conj`), without the optics.
    pub(crate) fn accumulate(
        &self,
        acc: &mut [Complex64],
        spec: &[Complex64],
        (dx, dy): (f64, f64),
        conj: bool,
    ) {
        let tx = ramp(self.cols, dx, true);
        let ty = ramp(self.rows, dy, false);
        for (kx, t) in tx.iter().enumerate() {
            let t = if conj { t.conj() } else { *t };
            let col = kx * self.rows;
            let (a, s) = (&mut acc[col..col + self.rows], &spec[col..col + self.rows]);
            for ((a, s), u) in a.iter_mut().zip(s).zip(&ty) {
                let u = if conj { u.conj() } else { *u };
                *a += t * u * s;
            }
        }
    }

    /// Plane spectra multiplied by their OTF (the blurred planes).
    fn blurred_spectra(&self, volume: &[Array2<f64>]) -> Vec<Vec<Complex64>> {
        let mut specs = self.spectra(volume);
        specs.par_iter_mut().zip(&self.otfs).for_each(|(s, o)| {
            if let Some(o) = o {
                s.iter_mut().zip(o).for_each(|(s, o)| *s *= o);
            }
        });
        specs
    }

    /// `A x`: the `K` views of the volume `x` (`P` planes).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a volume of another plane count or size,
    /// or non-finite values.
    pub fn forward(&self, volume: &[Array2<f64>]) -> Result<Vec<Array2<f64>>> {
        self.check("volume", volume, self.planes())?;
        let specs = self.blurred_spectra(volume);
        let out: Vec<Vec<Complex64>> = (0..self.views)
            .into_par_iter()
            .map(|k| {
                let mut acc = vec![Complex64::default(); self.half * self.rows];
                for (p, s) in specs.iter().enumerate() {
                    self.accumulate(&mut acc, s, self.shifts[p][k], false);
                }
                acc
            })
            .collect();
        Ok(self.images(out))
    }

    /// `A_k x`: view `k` alone.
    ///
    /// # Errors
    /// As [`Self::forward`], and for `k ≥ K`.
    pub fn forward_view(&self, k: usize, volume: &[Array2<f64>]) -> Result<Array2<f64>> {
        self.view_index(k)?;
        self.check("volume", volume, self.planes())?;
        let specs = self.blurred_spectra(volume);
        let mut acc = vec![Complex64::default(); self.half * self.rows];
        for (p, s) in specs.iter().enumerate() {
            self.accumulate(&mut acc, s, self.shifts[p][k], false);
        }
        Ok(self.images(vec![acc]).remove(0))
    }

    fn view_index(&self, k: usize) -> Result<()> {
        if k < self.views {
            Ok(())
        } else {
            Err(Error::invalid(
                "view",
                k,
                format!("must be below {}", self.views),
            ))
        }
    }

    /// `Aᵀ y` restricted to the planes `planes` (indices into the table),
    /// from the view spectra.
    fn adjoint_planes(
        &self,
        specs: &[(usize, Vec<Complex64>)],
        planes: &[usize],
    ) -> Vec<Array2<f64>> {
        let out: Vec<Vec<Complex64>> = planes
            .par_iter()
            .map(|&p| {
                let mut acc = vec![Complex64::default(); self.half * self.rows];
                for (k, s) in specs {
                    self.accumulate(&mut acc, s, self.shifts[p][*k], true);
                }
                if let Some(o) = &self.otfs[p] {
                    acc.iter_mut().zip(o).for_each(|(a, o)| *a *= o.conj());
                }
                acc
            })
            .collect();
        self.images(out)
    }

    /// `Aᵀ y`: the `P` planes of the adjoint applied to the `K` views.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for another view count or size, or
    /// non-finite values.
    pub fn adjoint(&self, views: &[Array2<f64>]) -> Result<Vec<Array2<f64>>> {
        self.check("views", views, self.views)?;
        let specs: Vec<(usize, Vec<Complex64>)> =
            self.spectra(views).into_iter().enumerate().collect();
        let planes: Vec<usize> = (0..self.planes()).collect();
        Ok(self.adjoint_planes(&specs, &planes))
    }

    /// Plane `p`'s image `img` as each view sees it: `S(s_kp)·H_p·img` for
    /// every `k` (the building block of the occluding model).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for `p ≥ P` or an image of another size.
    pub fn plane_views(&self, p: usize, img: &Array2<f64>) -> Result<Vec<Array2<f64>>> {
        if p >= self.planes() {
            return Err(Error::invalid(
                "plane",
                p,
                format!("must be below {}", self.planes()),
            ));
        }
        self.check("image", std::slice::from_ref(img), 1)?;
        let mut spec = self.spectra(std::slice::from_ref(img)).remove(0);
        if let Some(o) = &self.otfs[p] {
            spec.iter_mut().zip(o).for_each(|(s, o)| *s *= o);
        }
        let out = (0..self.views)
            .map(|k| {
                let mut acc = vec![Complex64::default(); spec.len()];
                self.accumulate(&mut acc, &spec, self.shifts[p][k], false);
                acc
            })
            .collect();
        Ok(self.images(out))
    }

    /// `A_kᵀ y_k`: the adjoint of view `k` alone.
    ///
    /// # Errors
    /// As [`Self::adjoint`] for the one view, and for `k ≥ K`.
    pub fn adjoint_view(&self, k: usize, view: &Array2<f64>) -> Result<Vec<Array2<f64>>> {
        self.view_index(k)?;
        self.check("view", std::slice::from_ref(view), 1)?;
        let spec = self.spectra(std::slice::from_ref(view)).remove(0);
        let planes: Vec<usize> = (0..self.planes()).collect();
        Ok(self.adjoint_planes(&[(k, spec)], &planes))
    }
}

/// OTF half spectrum of a centred PSF wrapped onto the grid, unit sum.
fn otf_of(psf: &Array2<f64>, (rows, cols): (usize, usize), p: usize) -> Result<Vec<Complex64>> {
    let field = format!("optics[{p}]");
    check_array(&field, psf)?;
    let (h, w) = psf.dim();
    if h > rows || w > cols {
        return Err(Error::invalid(
            field,
            format!("{h}×{w}"),
            format!("the PSF must fit the {rows}×{cols} grid"),
        ));
    }
    let sum: f64 = psf.sum();
    if !(sum.is_finite() && sum.abs() > 0.0) {
        return Err(Error::invalid(
            field,
            sum,
            "the PSF must have a non-zero finite sum",
        ));
    }
    let mut grid = vec![0.0; rows * cols];
    for ((i, j), v) in psf.indexed_iter() {
        let r = (i + rows - h / 2) % rows;
        let c = (j + cols - w / 2) % cols;
        grid[r * cols + c] += v / sum;
    }
    let mut fft = Rfft2::new(rows, cols);
    let mut spec = vec![Complex64::default(); (cols / 2 + 1) * rows];
    fft.forward(&grid, &mut spec);
    Ok(spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pseudo(dim: (usize, usize), seed: u64) -> Array2<f64> {
        let mut s = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        Array2::from_shape_fn(dim, |_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
    }

    fn dot(a: &[Array2<f64>], b: &[Array2<f64>]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x * y).sum()).sum()
    }

    fn operator(dim: (usize, usize)) -> LightFieldOperator {
        let shifts: ShiftTable = (0..3)
            .map(|p| {
                (0..4)
                    .map(|k| {
                        (
                            0.37 * k as f64 - 1.1 * p as f64,
                            -0.61 * (k * p) as f64 + 0.25,
                        )
                    })
                    .collect()
            })
            .collect();
        let psf = Array2::from_shape_fn((3, 4), |(i, j)| 1.0 + (i * 4 + j) as f64 * 0.3);
        let optics = vec![
            PlaneOptics::None,
            PlaneOptics::PixelPsf(psf),
            PlaneOptics::None,
        ];
        LightFieldOperator::new(dim, shifts, &optics).unwrap()
    }

    #[test]
    fn adjoint_passes_the_dot_test_on_even_and_odd_grids() {
        for dim in [(16, 12), (9, 7), (3, 10)] {
            let op = operator(dim);
            let x: Vec<_> = (0..3).map(|p| pseudo(dim, p)).collect();
            let y: Vec<_> = (0..4).map(|k| pseudo(dim, 10 + k)).collect();
            let lhs = dot(&op.forward(&x).unwrap(), &y);
            let rhs = dot(&x, &op.adjoint(&y).unwrap());
            assert!(
                (lhs - rhs).abs() <= 1e-10 * lhs.abs().max(1.0),
                "{dim:?}: {lhs} vs {rhs}"
            );
            // one view at a time adds up to the whole
            let k = 2;
            let yk = op.forward_view(k, &x).unwrap();
            assert!((&yk - &op.forward(&x).unwrap()[k])
                .iter()
                .all(|d| d.abs() < 1e-12));
            let lhs = (&yk * &y[k]).sum();
            let rhs = dot(&x, &op.adjoint_view(k, &y[k]).unwrap());
            assert!((lhs - rhs).abs() <= 1e-10 * lhs.abs().max(1.0));
        }
    }

    #[test]
    fn integer_shift_moves_content_towards_larger_indices() {
        let dim = (8, 10);
        let op = LightFieldOperator::new(
            dim,
            vec![vec![(2.0, 0.0), (0.0, -3.0)]],
            &[PlaneOptics::None],
        )
        .unwrap();
        let mut x = Array2::zeros(dim);
        x[[4, 5]] = 1.0;
        let y = op.forward(&[x]).unwrap();
        assert!((y[0][[4, 7]] - 1.0).abs() < 1e-12);
        assert!((y[1][[1, 5]] - 1.0).abs() < 1e-12);
        // row and column sums: A·1 = P, Aᵀ·1 = K
        let ones = Array2::from_elem(dim, 1.0);
        let back = op.adjoint(&[ones.clone(), ones]).unwrap();
        assert!(back[0].iter().all(|v| (v - 2.0).abs() < 1e-12));
    }

    #[test]
    fn psf_blurs_and_bad_input_is_named() {
        let dim = (8, 8);
        let psf = Array2::from_shape_vec((1, 3), vec![1.0, 2.0, 1.0]).unwrap();
        let op =
            LightFieldOperator::new(dim, vec![vec![(0.0, 0.0)]], &[PlaneOptics::PixelPsf(psf)])
                .unwrap();
        let mut x = Array2::zeros(dim);
        x[[3, 3]] = 4.0;
        let y = &op.forward(std::slice::from_ref(&x)).unwrap()[0];
        assert!(
            (y[[3, 2]] - 1.0).abs() < 1e-12
                && (y[[3, 3]] - 2.0).abs() < 1e-12
                && (y[[3, 4]] - 1.0).abs() < 1e-12
        );
        let e = op
            .forward(&[Array2::zeros((8, 9))])
            .unwrap_err()
            .to_string();
        assert!(e.contains("volume[0]"), "{e}");
        let mut nan = x.clone();
        nan[[0, 0]] = f64::NAN;
        assert!(op.forward(&[nan]).is_err());
        let big = PlaneOptics::PixelPsf(Array2::ones((9, 9)));
        assert!(LightFieldOperator::new(dim, vec![vec![(0.0, 0.0)]], &[big]).is_err());
    }
}
