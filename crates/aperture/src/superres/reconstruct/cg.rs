//! Regularised least squares on the full forward model, matrix-free.
//!
//! Minimises `‖A·x − y‖² + λ·R(x)` over the fine image `x`, with `A` the
//! [`MultiFrameOperator`] and `y` the stacked frames:
//! - **Tikhonov** (`R = ‖L·x‖²`, `L` the periodic forward-difference
//!   gradient): the normal equations `(AᵀA + λ·LᵀL)·x = Aᵀy` are solved by
//!   conjugate gradients (Hestenes & Stiefel 1952).
//! - **Total variation** (`R = Σ √(|∇x|² + ε²)`, isotropic): lagged
//!   diffusivity (Vogel & Oman 1996): repeat `(AᵀA + (λ/2)·LᵀW·L)·x = Aᵀy`
//!   with `W = 1/√(|∇x|² + ε²)` frozen at the previous iterate, each solve by
//!   CG warm-started from the previous one.
//!
//! CG stops after `max_iterations` or once `‖b − N·x‖ ≤ tolerance·‖b‖`. It
//! starts from `(r²/K)·Aᵀy` (for constant frames of level c this is the
//! constant c), and makes no allocation inside its loop.
//!
//! ## Choosing λ
//! Never from the truth. [`Lambda::Fixed`] takes a stated value;
//! [`Lambda::Discrepancy`] applies Morozov's discrepancy principle: λ is the
//! value whose solution fits the data to the noise, `‖A·x_λ − y‖² = M·σ²`
//! (`M` measurements, `σ` the noise std, known from the sensor model or
//! estimated), found by bisection on `log10 λ` over `[−8, 1]` (12 steps; the
//! residual grows with λ), each solve warm-started from the previous one.

use super::gradient::{add_gradient_normal, gradient};
use super::SuperresReport;
use crate::error::{Error, Result};
use crate::superres::{LinearOperator, MultiFrameOperator};
use ndarray::Array2;
use rayon::prelude::*;
use std::time::Instant;

/// Largest [`crate::superres::shift_condition`] accepted for unregularised
/// least squares (λ = 0).
pub const SHIFT_CONDITION_LIMIT: f64 = 1e8;

/// The regulariser.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Prior {
    /// `‖L·x‖²`, L the periodic forward-difference gradient.
    Tikhonov,
    /// Isotropic total variation `Σ √(|∇x|² + ε²)` by lagged diffusivity.
    TotalVariation {
        /// Smoothing `ε` of the TV norm, in image units (e.g. 0.01 for images in 0..1).
        epsilon: f64,
        /// Number of re-weightings (outer iterations).
        reweightings: usize,
    },
}

/// How the regularisation weight λ is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lambda {
    /// A stated value (≥ 0; 0 only when the frames determine the image, K ≥ r²).
    Fixed(f64),
    /// Morozov's discrepancy principle for a noise std `sigma` (> 0).
    Discrepancy {
        /// Standard deviation of the noise in the frames.
        sigma: f64,
    },
    /// The Gaussian MAP weight `λ = σ²/ŝ²`: the objective
    /// `‖A·x − y‖²/(2σ²) + ‖L·x‖²/(2ŝ²)` for white noise of std `σ` and
    /// gradient components of variance `ŝ²`, estimated from the frames
    /// themselves as the mean square of their neighbour differences less
    /// the noise's share `2σ²` (at least `σ²`). Needs one solve only and does
    /// not depend on the data residual, so it is not thrown off by model
    /// (e.g. registration) errors the way the discrepancy principle is.
    GradientPrior {
        /// Standard deviation of the noise in the frames.
        sigma: f64,
    },
}

/// `ŝ²` of [`Lambda::GradientPrior`]: mean squared periodic neighbour
/// difference of the frames (both axes pooled) less `2σ²`, at least `σ²`.
pub fn gradient_variance(frames: &[Array2<f64>], sigma: f64) -> f64 {
    let mut sum = 0.0;
    let mut count = 0usize;
    for f in frames {
        let (m, n) = f.dim();
        for i in 0..m {
            for j in 0..n {
                let v = f[[i, j]];
                let dx = f[[i, (j + 1) % n]] - v;
                let dy = f[[(i + 1) % m, j]] - v;
                sum += dx * dx + dy * dy;
                count += 2;
            }
        }
    }
    let s2 = sum / count.max(1) as f64 - 2.0 * sigma * sigma;
    s2.max(sigma * sigma)
}

/// Regularised least-squares reconstruction by conjugate gradients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeastSquares {
    /// The regulariser.
    pub prior: Prior,
    /// The rule for λ.
    pub lambda: Lambda,
    /// CG iterations per linear solve at most.
    pub max_iterations: usize,
    /// Relative residual of the normal equations at which CG stops.
    pub tolerance: f64,
}

impl LeastSquares {
    /// Tikhonov with the given λ rule, 100 iterations, tolerance 1e-6.
    pub fn tikhonov(lambda: Lambda) -> Self {
        LeastSquares {
            prior: Prior::Tikhonov,
            lambda,
            max_iterations: 100,
            tolerance: 1e-6,
        }
    }

    /// TV (ε = 0.01, 6 re-weightings of 30 CG iterations) with the given λ rule.
    pub fn total_variation(lambda: Lambda) -> Self {
        LeastSquares {
            prior: Prior::TotalVariation {
                epsilon: 0.01,
                reweightings: 6,
            },
            lambda,
            max_iterations: 30,
            tolerance: 1e-6,
        }
    }

    fn check(&self, frames: usize, scale: usize) -> Result<()> {
        if self.max_iterations == 0 {
            return Err(Error::invalid(
                "max_iterations",
                0,
                "run at least one CG iteration",
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(Error::invalid(
                "tolerance",
                self.tolerance,
                "must be finite and ≥ 0",
            ));
        }
        if let Prior::TotalVariation {
            epsilon,
            reweightings,
        } = self.prior
        {
            crate::error::require_positive("prior.epsilon", epsilon)?;
            if reweightings == 0 {
                return Err(Error::invalid(
                    "prior.reweightings",
                    0,
                    "run at least one re-weighting",
                ));
            }
        }
        match self.lambda {
            Lambda::Fixed(l) => {
                if !(l.is_finite() && l >= 0.0) {
                    return Err(Error::invalid(
                        "lambda",
                        l,
                        "the regularisation weight must be finite and ≥ 0",
                    ));
                }
                if l == 0.0 && frames < scale * scale {
                    return Err(Error::invalid(
                        "lambda",
                        l,
                        format!(
                            "{frames} frames cannot determine a {scale}× finer image (the system \
                             is underdetermined below {} frames): give λ > 0 or more frames",
                            scale * scale
                        ),
                    ));
                }
                if l == 0.0 && matches!(self.prior, Prior::TotalVariation { .. }) {
                    return Err(Error::invalid("lambda", l, "TV needs a positive weight"));
                }
            }
            Lambda::Discrepancy { sigma } | Lambda::GradientPrior { sigma } => {
                crate::error::require_positive("lambda.sigma", sigma)?;
            }
        }
        Ok(())
    }

    /// Reconstructs the fine image from `frames` under `op`.
    ///
    /// # Errors
    /// As [`MultiFrameOperator::stack`]; [`Error::InvalidInput`] for bad
    /// settings: no iterations, λ < 0, λ = 0 with fewer than r² frames
    /// (underdetermined), a non-positive σ or ε.
    pub fn solve(
        &self,
        op: &mut MultiFrameOperator,
        frames: &[Array2<f64>],
    ) -> Result<(Array2<f64>, SuperresReport)> {
        let t0 = Instant::now();
        self.check(op.frame_count(), op.scale())?;
        let y = op.stack(frames)?;
        let cond = crate::superres::shift_condition(op.shifts(), op.scale());
        if self.lambda == Lambda::Fixed(0.0) && cond > SHIFT_CONDITION_LIMIT {
            return Err(Error::invalid(
                "shifts",
                format!("shift condition {cond:.3e}"),
                format!(
                    "the shifts cannot separate the {s}×{s} aliases (frames coincide modulo a pixel): \
                     unregularised least squares would be singular; give λ > 0 or frames with \
                     distinct sub-pixel shifts",
                    s = op.scale()
                ),
            ));
        }
        let dims = op.fine_dim();
        let r2k = (op.scale() * op.scale()) as f64 / op.frame_count() as f64;
        let mut solver = Solver::new(op, dims, &y);
        // starting point (r²/K)·Aᵀy
        solver.x.copy_from_slice(&solver.aty);
        solver.x.iter_mut().for_each(|v| *v *= r2k);
        let (lambda, rule) = match self.lambda {
            Lambda::Fixed(l) => {
                solver.run(self, l);
                (l, "fixed".to_string())
            }
            Lambda::GradientPrior { sigma } => {
                let s2 = gradient_variance(frames, sigma);
                let l = sigma * sigma / s2;
                solver.run(self, l);
                (
                    l,
                    format!("Gaussian MAP: sigma² / gradient variance = {sigma:.4e}² / {s2:.4e}"),
                )
            }
            Lambda::Discrepancy { sigma } => {
                let target = sigma * sigma * y.len() as f64;
                let start = solver.x.clone();
                let (mut lo, mut hi) = (-8.0f64, 1.0f64);
                let mut best = (f64::INFINITY, 0.0);
                for _ in 0..12 {
                    let mid = 0.5 * (lo + hi);
                    solver.x.copy_from_slice(&start);
                    solver.run(self, 10f64.powf(mid));
                    let res = solver.residual_sq();
                    let miss = (res / target).ln().abs();
                    if miss < best.0 {
                        best = (miss, mid);
                    }
                    if res > target {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                let l = 10f64.powf(best.1);
                solver.x.copy_from_slice(&start);
                solver.run(self, l);
                (
                    l,
                    format!("discrepancy principle, sigma = {sigma:.4e}, ‖Ax−y‖² = M·σ²"),
                )
            }
        };
        let residual = solver.residual_sq().sqrt() / dot(&y, &y).sqrt().max(f64::MIN_POSITIVE);
        let report = SuperresReport {
            method: match self.prior {
                Prior::Tikhonov => "cg-tikhonov".into(),
                Prior::TotalVariation { .. } => "cg-tv".into(),
            },
            iterations: solver.iterations,
            residual,
            solver_residual: solver.last_residual,
            lambda,
            lambda_rule: rule,
            seconds: t0.elapsed().as_secs_f64(),
            shift_condition: cond,
        };
        let x = Array2::from_shape_vec(dims, solver.x).expect("fine size");
        Ok((x, report))
    }
}

/// State of one reconstruction: operator, data, iterate and work vectors.
struct Solver<'a, O: LinearOperator> {
    op: &'a mut O,
    dims: (usize, usize),
    y: &'a [f64],
    aty: Vec<f64>,
    x: Vec<f64>,
    weights: Option<Vec<f64>>,
    work: CgWork,
    ybuf: Vec<f64>,
    gx: Vec<f64>,
    gy: Vec<f64>,
    iterations: usize,
    last_residual: f64,
}

impl<'a, O: LinearOperator> Solver<'a, O> {
    fn new(op: &'a mut O, dims: (usize, usize), y: &'a [f64]) -> Self {
        let n = op.domain_len();
        let mut aty = vec![0.0; n];
        op.adjoint(y, &mut aty);
        Solver {
            ybuf: vec![0.0; op.range_len()],
            op,
            dims,
            y,
            aty,
            x: vec![0.0; n],
            weights: None,
            work: CgWork::new(n),
            gx: vec![0.0; n],
            gy: vec![0.0; n],
            iterations: 0,
            last_residual: f64::NAN,
        }
    }

    /// Solves for weight `lambda` from the current `x` (Tikhonov: one CG
    /// solve; TV: the re-weightings).
    fn run(&mut self, cfg: &LeastSquares, lambda: f64) {
        match cfg.prior {
            Prior::Tikhonov => {
                self.weights = None;
                self.solve(lambda, cfg);
            }
            Prior::TotalVariation {
                epsilon,
                reweightings,
            } => {
                for _ in 0..reweightings {
                    let mut w = self.weights.take().unwrap_or_default();
                    w.resize(self.x.len(), 0.0);
                    gradient(&self.x, self.dims, &mut self.gx, &mut self.gy);
                    let e2 = epsilon * epsilon;
                    w.par_iter_mut()
                        .zip(self.gx.par_iter().zip(self.gy.par_iter()))
                        .for_each(|(w, (a, b))| *w = 1.0 / (a * a + b * b + e2).sqrt());
                    self.weights = Some(w);
                    self.solve(0.5 * lambda, cfg);
                }
            }
        }
    }

    fn solve(&mut self, lambda: f64, cfg: &LeastSquares) {
        let Solver {
            op,
            dims,
            aty,
            x,
            weights,
            work,
            ybuf,
            gx,
            gy,
            ..
        } = self;
        let dims = *dims;
        let weights = weights.as_deref();
        let mut normal = |p: &[f64], out: &mut [f64]| {
            op.apply(p, ybuf);
            op.adjoint(ybuf, out);
            if lambda > 0.0 {
                add_gradient_normal(p, dims, lambda, weights, gx, gy, out);
            }
        };
        let (it, res) =
            conjugate_gradient(&mut normal, aty, x, work, cfg.max_iterations, cfg.tolerance);
        self.iterations += it;
        self.last_residual = res;
    }

    /// `‖A·x − y‖²`.
    fn residual_sq(&mut self) -> f64 {
        self.op.apply(&self.x, &mut self.ybuf);
        crate::ordered::sum_pairs(&self.ybuf, self.y, |a, b| (a - b) * (a - b))
    }
}

/// Work vectors of [`conjugate_gradient`] for a problem of size `n`.
pub struct CgWork {
    r: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl CgWork {
    /// Allocates the work vectors for `n` unknowns.
    pub fn new(n: usize) -> Self {
        CgWork {
            r: vec![0.0; n],
            p: vec![0.0; n],
            q: vec![0.0; n],
        }
    }
}

/// Parallel dot product, the same bits on any thread count
/// ([`crate::ordered`]).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    crate::ordered::dot(a, b)
}

/// Conjugate gradients for `N·x = b` with `N` symmetric positive
/// (semi-)definite, applied by `normal(p, out)` (`out = N·p`). Starts from
/// the given `x`, runs at most `max_iterations`, stops once
/// `‖b − N·x‖ ≤ tolerance·‖b‖`; returns the iterations run and the final
/// relative residual (the recursively updated one).
///
/// # Panics
/// If the work vectors or `x` do not have the length of `b`.
pub fn conjugate_gradient<F: FnMut(&[f64], &mut [f64])>(
    normal: &mut F,
    b: &[f64],
    x: &mut [f64],
    work: &mut CgWork,
    max_iterations: usize,
    tolerance: f64,
) -> (usize, f64) {
    let n = b.len();
    assert!(x.len() == n && work.r.len() == n, "CG vector lengths");
    let CgWork { r, p, q } = work;
    normal(x, q);
    r.par_iter_mut()
        .zip(b.par_iter().zip(q.par_iter()))
        .for_each(|(r, (b, q))| *r = b - q);
    p.copy_from_slice(r);
    let bnorm = dot(b, b).sqrt();
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return (0, 0.0);
    }
    let mut rs = dot(r, r);
    let mut it = 0;
    while it < max_iterations && rs.sqrt() > tolerance * bnorm {
        normal(p, q);
        let pq = dot(p, q);
        // stop on a non-positive or NaN curvature (converged, or N not positive definite)
        if pq.is_nan() || pq <= 0.0 {
            break;
        }
        let alpha = rs / pq;
        x.par_iter_mut()
            .zip(p.par_iter())
            .for_each(|(x, p)| *x += alpha * p);
        r.par_iter_mut()
            .zip(q.par_iter())
            .for_each(|(r, q)| *r -= alpha * q);
        let rs_new = dot(r, r);
        let beta = rs_new / rs;
        rs = rs_new;
        p.par_iter_mut()
            .zip(r.par_iter())
            .for_each(|(p, r)| *p = r + beta * *p);
        it += 1;
    }
    (it, rs.sqrt() / bnorm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cg_solves_a_small_spd_system() {
        // tridiagonal SPD system with known solution
        let n = 50;
        let truth: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let apply = |v: &[f64], o: &mut [f64]| {
            for i in 0..n {
                let l = if i > 0 { v[i - 1] } else { 0.0 };
                let r = if i + 1 < n { v[i + 1] } else { 0.0 };
                o[i] = 4.0 * v[i] - l - r;
            }
        };
        let mut b = vec![0.0; n];
        apply(&truth, &mut b);
        let mut x = vec![0.0; n];
        let mut w = CgWork::new(n);
        let mut f = apply;
        let (it, res) = conjugate_gradient(&mut f, &b, &mut x, &mut w, 200, 1e-12);
        assert!(it <= 50 && res <= 1e-12, "{it} {res}");
        let err = x
            .iter()
            .zip(&truth)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 1e-10, "{err}");
    }
}
