//! TwIST with a denoiser: J. M. Bioucas-Dias & M. A. T. Figueiredo, "A new
//! TwIST: two-step iterative shrinkage/thresholding algorithms for image
//! restoration", IEEE TIP 16, 2992 (2007), eqs. (15)–(16), §IV-A (the
//! parameters) and §IV-B (the monotone variant).
//!
//! The data term is measured in the metric `P = (ΦΦᵀ)⁻¹` (the unblurred
//! `ΦΦᵀ`, see [`CassiOperator::weighted_norm_sq`]), so the objective is
//! `f(x) = ½(y − Φx)ᵀP(y − Φx) + w·TV(x)`. Its gradient step of length 1 is
//! GAP's data step, and the eigenvalues of `ΦᵀPΦ` lie in `[0, 1]`
//! (`ξ_m = 1`, the largest; exactly 1 without blur) — the preconditioned
//! form of the paper's normalised operator:
//! - the IST step `Γ(x) = D(x + Φᵀ P(y − Φx); w_k)` (`D` the denoiser, the
//!   proximal map of `w·TV`);
//! - `x₀ = Φᵀ P y` (the baseline), `x₁ = Γ(x₀)`, then the two-step update
//!   `x_{t+1} = (1 − α)x_{t−1} + (α − β)x_t + β·Γ(x_t)`;
//! - with `κ = ξ₁/ξ_m`: `ρ = (1 − κ)/(1 + κ)`, `α = 2/(1 + √(1 − ρ²))`,
//!   `β = 2α/(ξ₁ + ξ_m)` (eq. (27) of the paper and the authors' code);
//!   `ξ₁` is [`super::Settings::twist_lambda1`].
//! - Monotone safeguard (MTwIST, §IV-B): when the two-step candidate raises
//!   `f` (at this iteration's weight) above `f(x_t)`, the IST step `Γ(x_t)` is
//!   taken instead; when that raises it too (the TV prox is inexact: a few
//!   Chambolle passes), `x_t` is kept. So at a fixed weight the objective
//!   trace never rises (tested); along the falling weight schedule each step
//!   is compared at its own weight.
//!
//! Defaults ([`super::Settings::new`]): `ξ₁ = 10⁻³` (`α = 1.881`,
//! `β = 3.759`) and the weight falling geometrically from 0.1 to 0.001, a
//! third of GAP's start and a tenth of its end: the two-step update weighs
//! the denoised point by `β`, and with GAP's 0.3 → 0.01 TwIST ends about 2 dB
//! lower. Chosen once on the ColorChecker chart (256² × 28, d = 2, mask seed
//! 4: 25.18 dB against 23.06 with GAP's schedule; `ξ₁ = 10⁻⁴` 24.94), the
//! same for every cube; the astronaut scene and other mask seeds check it.
//!
//! The objective trace of the report is this `f` at the iterate's weight. A
//! kept iterate ends the run by the stopping rule only when the weight is
//! fixed (`weight_start = weight_stop`); on the schedule the next weight may
//! descend again.

use super::{residual_into, Denoiser, Report, Settings, Tracker};
use crate::operator::CassiOperator;
use crate::tv::tv_norm;
use crate::{Planes, Result};

/// `α` and `β` of the two-step update from `ξ₁` (with `ξ_m = 1`).
pub fn twist_parameters(lambda1: f64) -> (f64, f64) {
    let rho = (1.0 - lambda1) / (1.0 + lambda1);
    let alpha = 2.0 / (1.0 + (1.0 - rho * rho).sqrt());
    (alpha, 2.0 * alpha / (lambda1 + 1.0))
}

pub(crate) fn run(
    op: &CassiOperator,
    y: &Planes,
    settings: &Settings,
    denoiser: &mut dyn Denoiser,
    truth: Option<&Planes>,
) -> Result<(Planes, Report)> {
    let mut tracker = Tracker::new(settings, y, truth);
    let (alpha, beta) = twist_parameters(settings.twist_lambda1);
    let objective =
        |res: &Planes, v: &Planes, w: f64| 0.5 * op.weighted_norm_sq(res) + w * tv_norm(v);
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
        op.project_add(&r, 0.0, &mut xi);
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
        let mut f_cand = objective(&r_cand, &x_prev, w);
        let mut stalled = false;
        if k > 0 {
            let f_now = objective(&r, &x, w);
            if f_cand > f_now {
                // monotone safeguard: fall back to the IST step Γ(x_t)
                x_prev.data.copy_from_slice(&g.data);
                residual_into(op, y, &x_prev, &mut r_cand);
                f_cand = objective(&r_cand, &x_prev, w);
                if f_cand > f_now {
                    // the inexact prox did not descend either: keep x_t
                    x_prev.data.copy_from_slice(&x.data);
                    r_cand.data.copy_from_slice(&r.data);
                    f_cand = f_now;
                    stalled = true;
                }
            }
        }
        std::mem::swap(&mut x_prev, &mut x);
        std::mem::swap(&mut r, &mut r_cand);
        let trace = settings.trace.then(|| (f_cand, r.norm()));
        // a stall ends the run only at a fixed weight (the next weight may descend)
        let fixed = settings.weight_start == settings.weight_stop;
        let prev = (!stalled || fixed).then_some(&x_prev);
        if tracker.record_objective(k, &x, trace, prev)? {
            break;
        }
    }
    Ok((x, tracker.finish()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::bernoulli;
    use crate::operator::tests::pseudo;
    use crate::operator::Architecture;
    use crate::recon::{reconstruct, Method};

    fn planes(planes: usize, rows: usize, cols: usize, seed: u64) -> Planes {
        Planes {
            planes,
            rows,
            cols,
            data: pseudo(planes * rows * cols, seed),
        }
    }

    #[test]
    fn parameters_reduce_to_ist_when_the_spectrum_is_flat() {
        // ξ₁ → ξ_m: ρ → 0, α → 1, β → 1, so x_{t+1} = Γ(x_t) (plain IST)
        let (a, b) = twist_parameters(1.0 - 1e-12);
        assert!((a - 1.0).abs() < 1e-5 && (b - 1.0).abs() < 1e-5, "{a} {b}");
        // closed forms: 1 − ρ² = 4κ/(1 + κ)², so α = 2(1 + κ)/(1 + √κ)² and
        // β = 4/(1 + √κ)²
        for k in [1e-4, 1e-3, 0.3] {
            let (a, b) = twist_parameters(k);
            let s = (1.0 + k.sqrt()).powi(2);
            assert!((a - 2.0 * (1.0 + k) / s).abs() < 1e-12, "{k}: {a}");
            assert!((b - 4.0 / s).abs() < 1e-12, "{k}: {b}");
        }
    }

    #[test]
    fn weighted_norm_is_the_norm_of_the_data_step() {
        // rᵀ(ΦΦᵀ)⁺r = ‖Φᵀ(ΦΦᵀ)⁺r‖², for one shot and two
        for shots in [1, 2] {
            let (n, l, d) = (12, 5, 2);
            let masks = (0..shots)
                .map(|s| bernoulli(n, n, 0.5, 7 + s as u64).unwrap())
                .collect();
            let op = CassiOperator::new(Architecture::SingleDisperser, d, masks, n, n, l).unwrap();
            let (_, dc) = op.detector();
            let r = planes(shots, n, dc, 3);
            let mut step = Planes::zeros(l, n, n);
            op.project_add(&r, 0.0, &mut step);
            let want = step.norm().powi(2);
            let got = op.weighted_norm_sq(&r);
            assert!((got - want).abs() <= 1e-10 * want, "{shots}: {got} {want}");
        }
    }

    #[test]
    fn objective_never_rises_at_a_fixed_weight() {
        let (n, l) = (32, 8);
        let t = bernoulli(n, n, 0.5, 5).unwrap();
        let op = CassiOperator::new(Architecture::SingleDisperser, 2, vec![t], n, n, l).unwrap();
        // a piecewise-constant cube (TV-friendly) with a little texture
        let mut x = planes(l, n, n, 11);
        for (idx, v) in x.data.iter_mut().enumerate() {
            let (k, i, j) = (idx / (n * n), (idx / n) % n, idx % n);
            *v = 0.05 * *v
                + if (i / 8 + j / 8 + k) % 2 == 0 {
                    0.8
                } else {
                    0.2
                };
        }
        let y = op.forward(&x).unwrap();
        let mut s = Settings::new(Method::Twist).iterations(60);
        s.weight_start = 0.02;
        s.weight_stop = 0.02;
        s.tolerance = 0.0;
        let (_, rep) = reconstruct(&op, &y, &s, None).unwrap();
        let f = &rep.objective;
        assert_eq!(f.len(), 60);
        for (k, w) in f.windows(2).enumerate() {
            assert!(w[1] <= w[0], "iteration {}: {} > {}", k + 1, w[1], w[0]);
        }
        // and it descends: the last objective well below the first
        assert!(f[59] < 0.5 * f[0], "{} vs {}", f[59], f[0]);
    }
}
