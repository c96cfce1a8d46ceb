//! TwIST with a denoiser: J. M. Bioucas-Dias & M. A. T. Figueiredo, "A new
//! TwIST: two-step iterative shrinkage/thresholding algorithms for image
//! restoration", IEEE TIP 16, 2992 (2007), eqs. (15)–(16) and §IV-A.
//!
//! On the normalised operator `Φ̃ = Φ/√m`, `m = max R` (so the largest
//! eigenvalue of `Φ̃ᵀΦ̃` is at most 1 for one shot):
//! - `Γ(x) = D(x + Φ̃ᵀ(ỹ − Φ̃x); w_k)`, `ỹ = y/√m`, i.e.
//!   `x + Φᵀ(y − Φx)/m`;
//! - `x₁ = Γ(x₀)`, then `x_{t+1} = (1 − α)x_{t−1} + (α − β)x_t + β·Γ(x_t)`;
//! - with `κ = ξ₁/ξ_m` (`ξ_m = 1`): `ρ = (1 − κ)/(1 + κ)`,
//!   `α = 2/(1 + √(1 − ρ²))`, `β = 2α/(ξ₁ + ξ_m)` (the authors' code).
//!
//! The denoiser weight of iteration `k` is the schedule's `w_k`, the TV
//! weight of the normalised problem `½‖ỹ − Φ̃x‖² + w·TV(x)`; `x₀ = Φᵀ(y/R)`.
//! Monotone safeguard (the paper's MTwIST, §IV-B): when the two-step
//! candidate raises that objective above the current iterate's, the
//! plain IST step `Γ(x_t)` is taken instead.

use super::{residual_into, Denoiser, Report, Settings, Tracker};
use crate::operator::CassiOperator;
use crate::tv::tv_norm;
use crate::{Planes, Result};

pub(crate) fn run(
    op: &CassiOperator,
    y: &Planes,
    settings: &Settings,
    denoiser: &mut dyn Denoiser,
    truth: Option<&Planes>,
) -> Result<(Planes, Report)> {
    let mut tracker = Tracker::new(settings, y, truth);
    let m = (0..op.shots())
        .flat_map(|s| op.phi_sum(s).iter().cloned())
        .fold(0.0f64, f64::max)
        * op.shots() as f64;
    let l1 = settings.twist_lambda1;
    let rho = (1.0 - l1) / (1.0 + l1);
    let alpha = 2.0 / (1.0 + (1.0 - rho * rho).sqrt());
    let beta = 2.0 * alpha / (l1 + 1.0);
    let mut x = op.baseline(y)?;
    let mut x_prev = x.clone();
    let mut xi = x.clone();
    let mut g = x.clone();
    let mut r = Planes::zeros(y.planes, y.rows, y.cols);
    residual_into(op, y, &x, &mut r);
    let mut r_cand = r.clone();
    for k in 0..settings.iterations {
        let w = settings.weight(k);
        xi.data.copy_from_slice(&x.data);
        op.adjoint_add_weighted(&r, None, 1.0 / m, &mut xi);
        denoiser.denoise(&xi, &mut g, w, k)?;
        // the two-step candidate, written into x_prev (x_{t−1} is not needed after)
        if k == 0 {
            x_prev.data.copy_from_slice(&g.data);
        } else {
            x_prev
                .data
                .iter_mut()
                .zip(x.data.iter().zip(&g.data))
                .for_each(|(p, (c, gg))| *p = (1.0 - alpha) * *p + (alpha - beta) * c + beta * gg);
        }
        residual_into(op, y, &x_prev, &mut r_cand);
        let objective = |res: &Planes, v: &Planes| 0.5 * res.norm().powi(2) / m + w * tv_norm(v);
        if k > 0 && objective(&r_cand, &x_prev) > objective(&r, &x) {
            // monotone safeguard: fall back to the IST step Γ(x_t)
            x_prev.data.copy_from_slice(&g.data);
            residual_into(op, y, &x_prev, &mut r_cand);
        }
        std::mem::swap(&mut x_prev, &mut x);
        std::mem::swap(&mut r, &mut r_cand);
        if tracker.record(k, &x, Some(&r), Some(&x_prev))? {
            break;
        }
    }
    Ok((x, tracker.finish()))
}
