//! Total-variation regularised deconvolution by the first-order primal–dual
//! algorithm of Chambolle and Pock (J. Math. Imaging Vis. 40, 120 (2011),
//! Algorithm 1 with `θ = 1`).
//!
//! ## Problem
//! `min_x ½‖h ⊛ x − y‖² + λ·TV(x)`, `TV(x) = Σ √((∂x x)² + (∂y x)²)`
//! (isotropic), with forward differences and periodic boundaries, like the
//! circular blur (see [`crate::restore`]); sums run over all pixels, so `λ`
//! is in the units of the image (for a noise standard deviation `σ`,
//! `λ ≈ σ` is a reasonable start).
//!
//! ## Iteration
//! With the dual field `p` (two components per pixel) and `K = ∇`:
//! - `p ← proj_{|p| ≤ λ}(p + σ·∇x̄)`, pixel by pixel;
//! - `x⁺ = prox_{τG}(x + τ·div p)` for `G = ½‖h ⊛ x − y‖²`, exactly in the
//!   Fourier domain: `X⁺ = (V + τ·H*·Y)/(1 + τ·|H|²)`;
//! - `x̄ = 2x⁺ − x`.
//!
//! The steps satisfy `τ·σ·‖∇‖² < 1` with `‖∇‖² ≤ 8`:
//! `τ = r/√8`, `σ = 0.99/(r·√8)` for the step ratio `r`. The iteration is
//! unchanged when the image and `λ` are scaled together, so `r` depends on
//! the blur and the scene rather than on the intensity unit; the default
//! [`DEFAULT_STEP_RATIO`] = 10 reached the lowest objective after 50–300
//! iterations in a sweep over `r ∈ {0.3, 1, 3, 10, 30}` and
//! `λ ∈ {0.002, 0.004, 0.008}` on a 256² piecewise-constant scene blurred by
//! one wave of defocus (`r = 1` needed about three times as many
//! iterations). An iteration costs two real 2D FFTs;
//! the objective is recorded at every iterate (the data term by Parseval,
//! without an extra transform). The primal–dual iteration is not monotone
//! step by step but its objective decreases on average and converges.
//!
//! ## Precision
//! [`TotalVariation::precision`]: with [`Precision::F32`] the two FFTs of
//! an iteration, the spectra and the Fourier-domain prox run in `f32`; the
//! primal and dual fields, the projection, the divergence and every sum
//! (objective, residual) stay `f64`. `f64` (the default) is the same
//! computation as before the option, bit for bit.

use super::{Boundary, Deconvolver, Precision, Problem, RestoreReport};
use crate::error::{Error, Result};
use crate::fft::real2::{narrow_c, widen_c, Pooled};
use ndarray::Array2;
use num_complex::Complex;
use rayon::prelude::*;
use std::time::Instant;

/// Default ratio of the primal to the dual step (see the module doc).
pub const DEFAULT_STEP_RATIO: f64 = 10.0;

/// Largest iteration count accepted.
pub const MAX_TV_ITERATIONS: usize = 100_000;

/// TV deconvolution settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TotalVariation {
    /// Weight `λ > 0` of the TV term.
    pub lambda: f64,
    /// Iterations to run (1 to [`MAX_TV_ITERATIONS`]).
    pub iterations: usize,
    /// Ratio `r` of the primal to the dual step (see the module doc), > 0.
    pub step_ratio: f64,
    /// Edge handling.
    pub boundary: Boundary,
    /// Width of the transforms (see the module doc).
    pub precision: Precision,
}

impl TotalVariation {
    /// Weight `lambda`, `iterations` iterations, the default step ratio,
    /// periodic boundaries, `f64` transforms.
    pub fn new(lambda: f64, iterations: usize) -> Self {
        TotalVariation {
            lambda,
            iterations,
            step_ratio: DEFAULT_STEP_RATIO,
            boundary: Boundary::Periodic,
            precision: Precision::F64,
        }
    }

    /// The same settings with transforms in another precision.
    pub fn precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// The same settings with another boundary treatment.
    pub fn boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }

    fn validate(&self) -> Result<()> {
        if !(self.lambda.is_finite() && self.lambda > 0.0) {
            return Err(Error::invalid(
                "tv.lambda",
                self.lambda,
                "must be a positive finite weight",
            ));
        }
        if !(1..=MAX_TV_ITERATIONS).contains(&self.iterations) {
            return Err(Error::invalid(
                "tv.iterations",
                self.iterations,
                format!("must be in 1..={MAX_TV_ITERATIONS}"),
            ));
        }
        if !(self.step_ratio.is_finite() && self.step_ratio > 0.0) {
            return Err(Error::invalid(
                "tv.step_ratio",
                self.step_ratio,
                "must be a positive finite ratio (default 10)",
            ));
        }
        Ok(())
    }
}

/// Isotropic total variation with periodic forward differences (row sums
/// added in row order, the same for any thread count).
fn total_variation(x: &[f64], rows: usize, cols: usize) -> f64 {
    x.par_chunks(cols)
        .enumerate()
        .map(|(i, row)| {
            let next = &x[((i + 1) % rows) * cols..((i + 1) % rows + 1) * cols];
            (0..cols)
                .map(|j| {
                    let gx = row[(j + 1) % cols] - row[j];
                    let gy = next[j] - row[j];
                    (gx * gx + gy * gy).sqrt()
                })
                .sum::<f64>()
        })
        .collect::<Vec<f64>>()
        .iter()
        .sum()
}

impl Deconvolver for TotalVariation {
    fn name(&self) -> &str {
        "tv-chambolle-pock"
    }

    fn restore(
        &self,
        measured: &Array2<f64>,
        psf: &Array2<f64>,
    ) -> Result<(Array2<f64>, RestoreReport)> {
        let start = Instant::now();
        self.validate()?;
        let b = self.boundary;
        match self.precision {
            Precision::F64 => self.run(Problem::new(measured, psf, b, 6)?, start),
            Precision::F32 => self.run(
                Problem::<f32>::build(measured, psf, b, 6, true, true, None)?,
                start,
            ),
        }
    }
}

impl TotalVariation {
    /// The iterations on a built problem whose transforms run in `T`.
    fn run<T: Pooled>(
        &self,
        mut problem: Problem<T>,
        start: Instant,
    ) -> Result<(Array2<f64>, RestoreReport)> {
        let (rows, cols) = (problem.fft.rows(), problem.fft.cols());
        let n = rows * cols;
        let lambda = self.lambda;
        let tau = self.step_ratio / 8f64.sqrt();
        let sigma = 0.99 / (self.step_ratio * 8f64.sqrt());

        let data = std::mem::take(&mut problem.data);
        let mut y_spec = problem.fft.spectrum();
        problem.fft.forward(&data, &mut y_spec);
        let otf = problem.otf.stored();
        // τ·H*·Y and 1/(1 + τ|H|²), both on the half spectrum
        // (computed in f64 and rounded to T: the identity for f64)
        let hty: Vec<Complex<T>> = y_spec
            .par_iter()
            .zip(otf.par_iter())
            .map(|(y, h)| narrow_c(widen_c(*h).conj() * widen_c(*y) * tau))
            .collect();
        let inv_den: Vec<T> = otf
            .par_iter()
            .map(|h| T::narrow(1.0 / (1.0 + tau * widen_c(*h).norm_sqr())))
            .collect();
        let data_term = |fft: &super::Fft2<T>, x_spec: &[Complex<T>]| -> f64 {
            0.5 * fft.energy(|kx, ky| {
                let k = kx * rows + ky;
                (widen_c(otf[k]) * widen_c(x_spec[k]) - widen_c(y_spec[k])).norm_sqr()
            })
        };
        let y_energy = problem
            .fft
            .energy(|kx, ky| widen_c(y_spec[kx * rows + ky]).norm_sqr());

        let mut objective = Vec::with_capacity(self.iterations + 1);
        let mut last_data = data_term(&problem.fft, &y_spec);
        objective.push(last_data + lambda * total_variation(&data, rows, cols));
        let mut x = data.clone();
        let mut xbar = data.clone();
        let mut px = vec![0.0; n];
        let mut py = vec![0.0; n];
        let mut v = vec![0.0; n];
        let mut spec = problem.fft.spectrum();

        for _ in 0..self.iterations {
            // dual ascent and projection on the λ-ball, row by row
            px.par_chunks_mut(cols)
                .zip(py.par_chunks_mut(cols))
                .enumerate()
                .for_each(|(i, (qx, qy))| {
                    let row = &xbar[i * cols..(i + 1) * cols];
                    let inext = (i + 1) % rows;
                    let next = &xbar[inext * cols..(inext + 1) * cols];
                    for j in 0..cols {
                        let gx = row[(j + 1) % cols] - row[j];
                        let gy = next[j] - row[j];
                        let ax = qx[j] + sigma * gx;
                        let ay = qy[j] + sigma * gy;
                        let s = ((ax * ax + ay * ay).sqrt() / lambda).max(1.0);
                        qx[j] = ax / s;
                        qy[j] = ay / s;
                    }
                });
            // v = x + τ·div p
            v.par_chunks_mut(cols).enumerate().for_each(|(i, out)| {
                let iprev = (i + rows - 1) % rows;
                let (qx, qy) = (&px[i * cols..(i + 1) * cols], &py[i * cols..(i + 1) * cols]);
                let qy_prev = &py[iprev * cols..(iprev + 1) * cols];
                let xr = &x[i * cols..(i + 1) * cols];
                for j in 0..cols {
                    let jprev = (j + cols - 1) % cols;
                    let div = qx[j] - qx[jprev] + qy[j] - qy_prev[j];
                    out[j] = xr[j] + tau * div;
                }
            });
            // proximal step of the data term in the Fourier domain
            problem.fft.forward(&v, &mut spec);
            spec.par_iter_mut()
                .zip(hty.par_iter().zip(inv_den.par_iter()))
                .for_each(|(s, (b, d))| *s = (*s + *b) * *d);
            last_data = data_term(&problem.fft, &spec);
            problem.fft.inverse(&mut spec, &mut v);
            // x̄ = 2x⁺ − x, x = x⁺
            xbar.par_iter_mut()
                .zip(x.par_iter().zip(v.par_iter()))
                .for_each(|(b, (old, new))| *b = 2.0 * new - old);
            std::mem::swap(&mut x, &mut v);
            objective.push(last_data + lambda * total_variation(&x, rows, cols));
        }
        problem.data = data;
        let residual = if y_energy > 0.0 {
            (2.0 * last_data / y_energy).sqrt()
        } else {
            (2.0 * last_data).sqrt()
        };
        Ok((
            problem.crop(&x),
            RestoreReport {
                iterations: self.iterations,
                residual,
                seconds: start.elapsed().as_secs_f64(),
                objective_at: (0..objective.len()).collect(),
                objective,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_image_is_a_fixed_point_and_errors_are_caught() {
        let img = Array2::from_elem((8, 6), 0.25);
        let psf = Array2::from_elem((3, 3), 1.0);
        let (out, rep) = TotalVariation::new(0.01, 5).restore(&img, &psf).unwrap();
        assert!(out.iter().all(|v| (v - 0.25).abs() < 1e-12));
        assert_eq!(rep.objective.len(), 6);
        assert!(
            rep.objective.iter().all(|o| o.abs() < 1e-14),
            "{:?}",
            rep.objective
        );
        assert!(TotalVariation::new(0.0, 5).restore(&img, &psf).is_err());
        assert!(TotalVariation::new(0.1, 0).restore(&img, &psf).is_err());
        let mut bad = TotalVariation::new(0.1, 3);
        bad.step_ratio = -1.0;
        assert!(bad.restore(&img, &psf).is_err());
    }
}
