//! A volume from the views: backprojection, SIRT, SART and CGLS on the
//! light-field operator `A` of [`crate::operator`].
//!
//! - **Backprojection**: `x = Aᵀy / K` (the focal stack: every plane
//!   refocused; a point is spread along the lines of its views).
//! - **SIRT** (Gilbert 1972; Kak & Slaney 1988, §7.4): `x ← x + λ·C·Aᵀ·R·(y − A x)`
//!   with `R`, `C` the inverse row and column sums of `A`. Every transfer of
//!   the operator is 1 at zero frequency, so the row sums are `P` and the
//!   column sums `K`: `x ← x + λ/(P·K)·Aᵀ(y − A x)`, which converges for
//!   `0 < λ < 2` because `‖A‖² ≤ P·K` (each frequency's `P × P` normal
//!   matrix `Σ_k T_kᴴ T_k` has entries of modulus at most `K`).
//! - **SART** (Andersen & Kak 1984): the same update one view at a time,
//!   `x ← x + λ/P·A_kᵀ(y_k − A_k x)` for `k = 0 … K−1` in order (the column
//!   sums of `A_k` are 1).
//! - **CGLS** (Hestenes & Stiefel 1952; Björck 1996, §7.4): conjugate
//!   gradients on the normal equations `AᵀA x = Aᵀy`, started at zero.
//!
//! Non-negativity (SIRT, SART) clips the estimate at zero after each update.
//! Limited-angle geometry leaves the null space of `A` unresolved: a point
//! is elongated along the depth axis by about `1/tan α` (α the half angle
//! of the views), less after iterating.

use crate::operator::LightFieldOperator;
use aperture::{Error, Result};
use ndarray::Array2;

/// A reconstruction method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// `Aᵀy/K`.
    Backproject,
    /// SIRT with relaxation `λ`.
    Sirt {
        /// Relaxation `λ ∈ (0, 2)`.
        relaxation: f64,
    },
    /// SART with relaxation `λ`.
    Sart {
        /// Relaxation `λ ∈ (0, 2)`.
        relaxation: f64,
    },
    /// CGLS.
    Cgls,
}

/// A reconstructed volume.
#[derive(Debug, Clone)]
pub struct Volume {
    /// The planes, in the operator's plane order.
    pub planes: Vec<Array2<f64>>,
    /// Iterations run (0 for backprojection).
    pub iterations: usize,
    /// `‖y − A x‖ / ‖y‖` at the end.
    pub relative_residual: f64,
}

fn dot(a: &[Array2<f64>], b: &[Array2<f64>]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x * y).sum()).sum()
}

fn axpy(y: &mut [Array2<f64>], a: f64, x: &[Array2<f64>]) {
    for (y, x) in y.iter_mut().zip(x) {
        y.scaled_add(a, x);
    }
}

fn residual(
    op: &LightFieldOperator,
    x: &[Array2<f64>],
    views: &[Array2<f64>],
) -> Result<Vec<Array2<f64>>> {
    Ok(op
        .forward(x)?
        .iter()
        .zip(views)
        .map(|(ax, y)| y - ax)
        .collect())
}

/// Reconstructs the planes of `op` from `views` with `method` and
/// `iterations` (ignored by backprojection), clipping at zero when
/// `non_negative` (SIRT, SART).
///
/// # Errors
/// [`Error::InvalidInput`] for views that do not match the operator, a
/// relaxation outside `(0, 2)` or zero iterations of an iterative method.
pub fn reconstruct(
    op: &LightFieldOperator,
    views: &[Array2<f64>],
    method: Method,
    iterations: usize,
    non_negative: bool,
) -> Result<Volume> {
    let k = op.views() as f64;
    let p = op.planes() as f64;
    let norm_y = dot(views, views).sqrt();
    let finish = |planes: Vec<Array2<f64>>, iterations: usize| -> Result<Volume> {
        let r = residual(op, &planes, views)?;
        let relative_residual = if norm_y > 0.0 {
            dot(&r, &r).sqrt() / norm_y
        } else {
            0.0
        };
        Ok(Volume {
            planes,
            iterations,
            relative_residual,
        })
    };
    if method == Method::Backproject {
        let x = op.adjoint(views)?.into_iter().map(|x| x / k).collect();
        return finish(x, 0);
    }
    if iterations == 0 {
        return Err(Error::invalid(
            "iterations",
            0,
            "an iterative method needs at least one iteration",
        ));
    }
    let clip = |x: &mut [Array2<f64>]| {
        if non_negative {
            x.iter_mut().for_each(|a| a.mapv_inplace(|v| v.max(0.0)));
        }
    };
    let relax = |l: f64| {
        if l > 0.0 && l < 2.0 {
            Ok(l)
        } else {
            Err(Error::invalid("relaxation", l, "must be in (0, 2)"))
        }
    };
    let dim = op.dim();
    let mut x = vec![Array2::<f64>::zeros(dim); op.planes()];
    match method {
        Method::Sirt { relaxation } => {
            let l = relax(relaxation)?;
            for _ in 0..iterations {
                let g = op.adjoint(&residual(op, &x, views)?)?;
                axpy(&mut x, l / (p * k), &g);
                clip(&mut x);
            }
        }
        Method::Sart { relaxation } => {
            let l = relax(relaxation)?;
            op.adjoint(views)?; // checks the views once
            for _ in 0..iterations {
                for (v, y) in views.iter().enumerate() {
                    let r = y - &op.forward_view(v, &x)?;
                    axpy(&mut x, l / p, &op.adjoint_view(v, &r)?);
                    clip(&mut x);
                }
            }
        }
        Method::Cgls => x = cgls(op, views, iterations)?,
        Method::Backproject => unreachable!("handled above"),
    }
    finish(x, iterations)
}

/// CGLS from zero (Björck 1996, Algorithm 7.4.1).
fn cgls(
    op: &LightFieldOperator,
    views: &[Array2<f64>],
    iterations: usize,
) -> Result<Vec<Array2<f64>>> {
    let mut x = vec![Array2::<f64>::zeros(op.dim()); op.planes()];
    let mut r: Vec<Array2<f64>> = views.to_vec();
    let mut s = op.adjoint(&r)?;
    let mut d = s.clone();
    let mut gamma = dot(&s, &s);
    let gamma0 = gamma;
    for _ in 0..iterations {
        if gamma <= 1e-28 * gamma0 || gamma == 0.0 {
            break;
        }
        let q = op.forward(&d)?;
        let qq = dot(&q, &q);
        if qq <= 0.0 {
            break;
        }
        let alpha = gamma / qq;
        axpy(&mut x, alpha, &d);
        axpy(&mut r, -alpha, &q);
        s = op.adjoint(&r)?;
        let g = dot(&s, &s);
        let beta = g / gamma;
        gamma = g;
        for (d, s) in d.iter_mut().zip(&s) {
            *d *= beta;
            *d += s;
        }
    }
    Ok(x)
}
