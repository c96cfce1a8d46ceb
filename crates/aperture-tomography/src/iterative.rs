//! One entry point for every reconstruction method ([`Solver`]) and the
//! operator-based solvers SIRT, CGLS and TV-regularised least squares.
//!
//! The unknowns of the operator-based solvers are the pixels of the
//! reconstruction disc (see [`crate::geometry::disc_mask`]); the operator
//! is `A = R·M`, the Radon transform ([`crate::radon`]) of the image masked
//! to the disc, with adjoint `Aᵀ = M·Rᵀ`. All start from zero except TV.
//!
//! - **SIRT** (Kak & Slaney ch. 7.4, in the form of the ASTRA toolbox):
//!   `x ← x + C·Aᵀ·W·(b − A·x)` with `W = diag(1/Σ_j a_ij)` (inverse ray
//!   sums, `A·1`) and `C = diag(1/Σ_i a_ij)` (inverse pixel sums, `Aᵀ·1`),
//!   zero where a sum vanishes.
//! - **CGLS** (Björck §7.4): conjugate gradients on the normal equations
//!   `AᵀA·x = Aᵀb` without forming them; `r = b − A·x`, `s = Aᵀr`,
//!   `p ← s + (‖s‖²/‖s_prev‖²)·p`, `x ← x + (‖s‖²/‖A·p‖²)·p`. With the
//!   non-negativity option the final estimate is clipped at zero (CGLS
//!   itself has no constraint).
//! - **TV**: `min_x ½‖A·x − b‖² + λ·L·TV(x)` by FISTA (Beck & Teboulle
//!   2009): a gradient step `v = z − Aᵀ(A·z − b)/L` with `L ≥ ‖A‖²` (power
//!   iteration, 30 steps, +2 %), then the proximal step of `λ·TV`, the TV
//!   denoising `argmin ½‖x − v‖² + λ·TV(x)`, solved by the core's
//!   Chambolle–Pock TV restorer with a unit (identity) kernel, then the
//!   momentum step. `λ` is in the units of the image (the weight of TV
//!   relative to the data term scaled by `1/L`). It starts from the ramp
//!   FBP, which saves the first tens of iterations.
//! - SART and FBP are in [`crate::sart`] and [`crate::fbp`].
//!
//! With the non-negativity option SIRT and TV clip at zero after every
//! iteration (a projection onto the constraint).

use crate::fbp::{self, Filter};
use crate::geometry::{check_sinogram, disc_mask, Angles};
use crate::radon::{backproject, from_sinogram, project};
use crate::sart::Sart;
use aperture::restore::{Deconvolver, TotalVariation};
use aperture::{Error, Result};
use ndarray::Array2;
use rayon::prelude::*;

/// Largest iteration count accepted.
pub const MAX_ITERATIONS: usize = 100_000;

/// Inner iterations of the TV proximal step.
const TV_INNER_ITERATIONS: usize = 40;

/// A reconstruction method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Filtered backprojection ([`crate::fbp`]).
    Fbp,
    /// SART in scikit-image's form ([`crate::sart`]).
    Sart,
    /// SIRT (see the module doc).
    Sirt,
    /// CGLS (see the module doc).
    Cgls,
    /// TV-regularised least squares by FISTA (see the module doc).
    Tv,
}

impl Method {
    /// The method's name on the command line and in summaries.
    pub fn name(self) -> &'static str {
        match self {
            Method::Fbp => "fbp",
            Method::Sart => "sart",
            Method::Sirt => "sirt",
            Method::Cgls => "cgls",
            Method::Tv => "tv",
        }
    }

    /// The default iteration count (1 for FBP, which does not iterate).
    pub fn default_iterations(self) -> usize {
        match self {
            Method::Fbp | Method::Sart => 1,
            Method::Sirt => 200,
            Method::Cgls => 20,
            Method::Tv => 50,
        }
    }
}

/// How to reconstruct: the method and its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solver {
    /// The method.
    pub method: Method,
    /// The FBP filter (FBP only; TV starts from the ramp FBP).
    pub filter: Filter,
    /// Iterations (sweeps over all projections for SART; ignored by FBP).
    pub iterations: usize,
    /// Clip at zero (see the module doc).
    pub non_negative: bool,
    /// SART's relaxation (default 0.15).
    pub relaxation: f64,
    /// TV weight `λ` in image units (default 0.002).
    pub tv_weight: f64,
}

/// What a reconstruction produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Reconstruction {
    /// The `N×N` image.
    pub image: Array2<f64>,
    /// Iterations run (1 for FBP).
    pub iterations: usize,
    /// Relative data residual `‖R·x − b‖/‖b‖` of the result (0 for `b = 0`).
    pub residual: f64,
}

impl Solver {
    /// `method` with its default settings.
    pub fn new(method: Method) -> Self {
        Solver {
            method,
            filter: Filter::Ramp,
            iterations: method.default_iterations(),
            non_negative: false,
            relaxation: crate::sart::DEFAULT_RELAXATION,
            tv_weight: 0.002,
        }
    }

    /// Reconstructs the `N×N` image of an `(N, K)` sinogram.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the field: a sinogram not matching
    /// the angles, non-finite values, an iteration count outside
    /// `1..=MAX_ITERATIONS`, a relaxation outside (0, 2), a TV weight that
    /// is not positive.
    pub fn run(&self, sinogram: &Array2<f64>, angles: &Angles) -> Result<Reconstruction> {
        check_sinogram(sinogram, angles)?;
        if !(1..=MAX_ITERATIONS).contains(&self.iterations) {
            return Err(Error::invalid(
                "iterations",
                self.iterations,
                format!("must be in 1..={MAX_ITERATIONS}"),
            ));
        }
        if !(self.tv_weight.is_finite() && self.tv_weight > 0.0) {
            return Err(Error::invalid(
                "tv-weight",
                self.tv_weight,
                "must be a positive finite weight in image units (e.g. 0.002)",
            ));
        }
        let n = sinogram.nrows();
        let op = Operator::new(n, angles);
        let b = from_sinogram(sinogram.view());
        let (x, iterations) = match self.method {
            Method::Fbp => {
                let mut img = fbp::reconstruct(sinogram, angles, self.filter)?;
                if self.non_negative {
                    img.mapv_inplace(|v| v.max(0.0));
                }
                (img.into_raw_vec_and_offset().0, 1)
            }
            Method::Sart => {
                let sart = Sart {
                    iterations: self.iterations,
                    relaxation: self.relaxation,
                    non_negative: self.non_negative,
                };
                (
                    sart.run(sinogram, angles, None)?
                        .into_raw_vec_and_offset()
                        .0,
                    self.iterations,
                )
            }
            Method::Sirt => (
                sirt(&op, &b, self.iterations, self.non_negative),
                self.iterations,
            ),
            Method::Cgls => (
                cgls(&op, &b, self.iterations, self.non_negative),
                self.iterations,
            ),
            Method::Tv => {
                let start = fbp::reconstruct(sinogram, angles, Filter::Ramp)?;
                let x = tv(
                    &op,
                    &b,
                    start.into_raw_vec_and_offset().0,
                    self.tv_weight,
                    self.iterations,
                    self.non_negative,
                )?;
                (x, self.iterations)
            }
        };
        let residual = relative_residual(&op, &x, &b);
        let image = Array2::from_shape_vec((n, n), x).expect("n×n image");
        Ok(Reconstruction {
            image,
            iterations,
            residual,
        })
    }
}

/// `A = R·M` on the disc of an `n×n` image.
pub(crate) struct Operator {
    n: usize,
    cos_sin: Vec<(f64, f64)>,
    mask: Vec<bool>,
}

impl Operator {
    pub(crate) fn new(n: usize, angles: &Angles) -> Self {
        Operator {
            n,
            cos_sin: angles.cos_sin(),
            mask: disc_mask(n),
        }
    }

    fn masked(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(&self.mask)
            .map(|(v, &m)| if m { *v } else { 0.0 })
            .collect()
    }

    pub(crate) fn apply(&self, x: &[f64]) -> Vec<f64> {
        project(&self.masked(x), self.n, &self.cos_sin)
    }

    pub(crate) fn adjoint(&self, y: &[f64]) -> Vec<f64> {
        self.masked(&backproject(y, self.n, &self.cos_sin))
    }
}

/// Parallel dot product, the same bits on any thread count
/// ([`aperture::ordered`]).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    aperture::ordered::dot(a, b)
}

/// `y ← y + α·x`.
fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.par_iter_mut().zip(x).for_each(|(v, u)| *v += alpha * u);
}

fn relative_residual(op: &Operator, x: &[f64], b: &[f64]) -> f64 {
    let ax = project(x, op.n, &op.cos_sin);
    let r2: f64 = ax.iter().zip(b).map(|(a, v)| (a - v) * (a - v)).sum();
    let b2 = dot(b, b);
    if b2 > 0.0 {
        (r2 / b2).sqrt()
    } else {
        r2.sqrt()
    }
}

fn clip_non_negative(x: &mut [f64]) {
    x.iter_mut().for_each(|v| *v = v.max(0.0));
}

fn inverse_or_zero(v: Vec<f64>) -> Vec<f64> {
    v.into_iter()
        .map(|s| if s > 1e-12 { 1.0 / s } else { 0.0 })
        .collect()
}

fn sirt(op: &Operator, b: &[f64], iterations: usize, non_negative: bool) -> Vec<f64> {
    let n2 = op.n * op.n;
    let w = inverse_or_zero(op.apply(&vec![1.0; n2]));
    let c = inverse_or_zero(op.adjoint(&vec![1.0; b.len()]));
    let mut x = vec![0.0; n2];
    for _ in 0..iterations {
        let ax = op.apply(&x);
        let r: Vec<f64> = b
            .iter()
            .zip(&ax)
            .zip(&w)
            .map(|((bv, av), wv)| (bv - av) * wv)
            .collect();
        let g = op.adjoint(&r);
        x.iter_mut()
            .zip(g.iter().zip(&c))
            .for_each(|(v, (gv, cv))| *v += cv * gv);
        if non_negative {
            clip_non_negative(&mut x);
        }
    }
    x
}

fn cgls(op: &Operator, b: &[f64], iterations: usize, non_negative: bool) -> Vec<f64> {
    let mut x = vec![0.0; op.n * op.n];
    let mut r = b.to_vec();
    let mut s = op.adjoint(&r);
    let mut p = s.clone();
    let mut gamma = dot(&s, &s);
    for _ in 0..iterations {
        if gamma == 0.0 {
            break;
        }
        let q = op.apply(&p);
        let qq = dot(&q, &q);
        if qq == 0.0 {
            break;
        }
        let alpha = gamma / qq;
        axpy(alpha, &p, &mut x);
        axpy(-alpha, &q, &mut r);
        s = op.adjoint(&r);
        let next = dot(&s, &s);
        let beta = next / gamma;
        gamma = next;
        p.par_iter_mut()
            .zip(&s)
            .for_each(|(pv, sv)| *pv = sv + beta * *pv);
    }
    if non_negative {
        clip_non_negative(&mut x);
    }
    x
}

/// An upper bound on `‖A‖²` by power iteration on `AᵀA`.
fn operator_norm_squared(op: &Operator) -> f64 {
    let mut v = vec![1.0; op.n * op.n];
    let mut est = 0.0;
    for _ in 0..30 {
        let norm = dot(&v, &v).sqrt();
        if norm == 0.0 {
            return 0.0;
        }
        v.iter_mut().for_each(|x| *x /= norm);
        let w = op.adjoint(&op.apply(&v));
        est = dot(&v, &w);
        v = w;
    }
    1.02 * est
}

fn tv(
    op: &Operator,
    b: &[f64],
    start: Vec<f64>,
    weight: f64,
    iterations: usize,
    non_negative: bool,
) -> Result<Vec<f64>> {
    let n = op.n;
    let l = operator_norm_squared(op);
    if l == 0.0 {
        return Ok(vec![0.0; n * n]);
    }
    let denoise = TotalVariation::new(weight, TV_INNER_ITERATIONS);
    let identity = Array2::from_elem((1, 1), 1.0);
    let mut x = op.masked(&start);
    let mut z = x.clone();
    let mut t: f64 = 1.0;
    for _ in 0..iterations {
        let az = op.apply(&z);
        let r: Vec<f64> = az.iter().zip(b).map(|(a, v)| a - v).collect();
        let g = op.adjoint(&r);
        let v: Vec<f64> = z.iter().zip(&g).map(|(zv, gv)| zv - gv / l).collect();
        let v = Array2::from_shape_vec((n, n), v).expect("n×n");
        let (prox, _) = denoise.restore(&v, &identity)?;
        let mut next = op.masked(prox.as_slice().expect("standard layout"));
        if non_negative {
            clip_non_negative(&mut next);
        }
        let t_next = (1.0 + (1.0 + 4.0 * t * t).sqrt()) / 2.0;
        let mom = (t - 1.0) / t_next;
        z = next
            .iter()
            .zip(&x)
            .map(|(a, o)| a + mom * (a - o))
            .collect();
        x = next;
        t = t_next;
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disc_phantom(n: usize) -> Array2<f64> {
        let c = (n / 2) as f64;
        Array2::from_shape_fn((n, n), |(i, j)| {
            let (y, x) = (i as f64 - c, j as f64 - c);
            let big = if x * x + y * y < (0.4 * n as f64).powi(2) {
                0.5
            } else {
                0.0
            };
            let small = if (x - 5.0).powi(2) + (y + 3.0).powi(2) < 16.0 {
                0.4
            } else {
                0.0
            };
            big + small
        })
    }

    #[test]
    fn cgls_lowers_the_residual_monotonically_and_beats_fbp() {
        let n = 48;
        let truth = disc_phantom(n);
        let angles = Angles::grid(0.0, 180.0, 48).unwrap();
        let sino = crate::radon::forward(&truth, &angles).unwrap();
        let mut last = f64::INFINITY;
        for it in [2, 5, 10, 20] {
            let mut s = Solver::new(Method::Cgls);
            s.iterations = it;
            let rec = s.run(&sino, &angles).unwrap();
            assert!(rec.residual < last, "{it}: {} !< {last}", rec.residual);
            last = rec.residual;
        }
        let err = |m: Method| {
            let rec = Solver::new(m).run(&sino, &angles).unwrap();
            aperture::restore::rmse(&rec.image, &truth).unwrap()
        };
        let (fbp, cg) = (err(Method::Fbp), err(Method::Cgls));
        assert!(cg < fbp, "CGLS {cg} vs FBP {fbp}");
    }

    #[test]
    fn cgls_solves_a_small_least_squares_problem_in_few_iterations() {
        // conjugate gradients reach the least-squares solution of a problem
        // with m unknowns in at most m steps (exact arithmetic); here 37
        // unknowns (the disc of a 7×7 image) and 60 steps: the normal-equation
        // residual ‖Aᵀ(b − Ax)‖ must vanish to rounding
        let n = 7;
        let angles = Angles::grid(0.0, 180.0, 9).unwrap();
        let op = Operator::new(n, &angles);
        let b: Vec<f64> = (0..n * 9).map(|k| ((k * 37 % 11) as f64) / 11.0).collect();
        let x = cgls(&op, &b, 60, false);
        let ax = op.apply(&x);
        let r: Vec<f64> = b.iter().zip(&ax).map(|(u, v)| u - v).collect();
        let g = op.adjoint(&r);
        let atb = op.adjoint(&b);
        let rel = (dot(&g, &g) / dot(&atb, &atb)).sqrt();
        assert!(rel < 1e-9, "normal residual {rel}");
    }

    #[test]
    fn sirt_and_tv_converge_towards_the_truth() {
        let n = 40;
        let truth = disc_phantom(n);
        let angles = Angles::grid(0.0, 180.0, 20).unwrap();
        let sino = crate::radon::forward(&truth, &angles).unwrap();
        let err = |s: Solver| {
            aperture::restore::rmse(&s.run(&sino, &angles).unwrap().image, &truth).unwrap()
        };
        let mut sirt = Solver::new(Method::Sirt);
        sirt.iterations = 10;
        let e10 = err(sirt);
        sirt.iterations = 100;
        let e100 = err(sirt);
        assert!(e100 < 0.8 * e10, "SIRT 10: {e10}, 100: {e100}");
        let fbp = err(Solver::new(Method::Fbp));
        let tv = err(Solver::new(Method::Tv));
        assert!(tv < fbp, "TV {tv} vs FBP {fbp}");
    }

    #[test]
    fn bad_settings_are_named() {
        let angles = Angles::grid(0.0, 180.0, 4).unwrap();
        let sino = Array2::zeros((16, 4));
        let mut s = Solver::new(Method::Cgls);
        s.iterations = 0;
        assert!(s
            .run(&sino, &angles)
            .unwrap_err()
            .to_string()
            .contains("iterations"));
        let mut s = Solver::new(Method::Tv);
        s.tv_weight = -1.0;
        assert!(s
            .run(&sino, &angles)
            .unwrap_err()
            .to_string()
            .contains("tv-weight"));
        let zero = Solver::new(Method::Sirt).run(&sino, &angles).unwrap();
        assert!(zero.image.iter().all(|v| *v == 0.0) && zero.residual == 0.0);
    }
}
