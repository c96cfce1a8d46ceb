//! Generalized alternating projection (GAP) with a denoiser.
//!
//! X. Yuan, "Generalized alternating projection based total variation
//! minimization for compressive sensing", ICIP 2016, eqs. (8)–(10): from
//! `v₀ = Φᵀ(y/R)` (the baseline), for `k = 1, 2, …`
//! - accelerated: `y_k = y_{k−1} + (y − Φv_{k−1})`, `y₀ = y`; plain: `y_k = y`;
//! - `x_k = v_{k−1} + Φᵀ((y_k − Φv_{k−1})/R)` — the Euclidean projection of
//!   `v_{k−1}` on `{x : Φx = y_k}`, exact because `ΦΦᵀ = diag(R)` (for
//!   several shots the per-pixel `S × S` block solve; with an objective blur
//!   a preconditioned step with the unblurred `ΦΦᵀ`, see
//!   [`crate::operator`]);
//! - `v_k = D(x_k; w_k)`, the denoiser.

use super::{Denoiser, Report, Settings, Tracker};
use crate::operator::CassiOperator;
use crate::{Planes, Result};

pub(crate) fn run(
    op: &CassiOperator,
    y: &Planes,
    settings: &Settings,
    denoiser: &mut dyn Denoiser,
    truth: Option<&Planes>,
) -> Result<(Planes, Report)> {
    let mut tracker = Tracker::new(settings, y, truth);
    let mut v = op.baseline(y)?;
    let mut x = v.clone();
    let mut prev = v.clone();
    let mut y_acc = y.clone();
    let mut r = Planes::zeros(y.planes, y.rows, y.cols);
    // Φv of the current iterate, kept so the accelerated update needs no
    // second forward per iteration (the same bits: Φ is deterministic)
    let mut phi_v = Planes::zeros(y.planes, y.rows, y.cols);
    let residual = |phi_v: &mut Planes, r: &mut Planes, v: &Planes| {
        op.forward_into(v, phi_v);
        r.data
            .iter_mut()
            .zip(y.data.iter().zip(&phi_v.data))
            .for_each(|(a, (b, p))| *a = b - p);
    };
    residual(&mut phi_v, &mut r, &v);
    for k in 0..settings.iterations {
        // r holds y − Φv_{k−1}, phi_v holds Φv_{k−1}
        if settings.accelerated {
            y_acc
                .data
                .iter_mut()
                .zip(&r.data)
                .for_each(|(a, b)| *a += b);
            r.data
                .iter_mut()
                .zip(y_acc.data.iter().zip(&phi_v.data))
                .for_each(|(a, (b, p))| *a = b - p);
        }
        x.data.copy_from_slice(&v.data);
        op.project_add(&r, 0.0, &mut x);
        std::mem::swap(&mut prev, &mut v);
        denoiser.denoise(&x, &mut v, settings.weight(k), k)?;
        residual(&mut phi_v, &mut r, &v);
        if tracker.record(k, &v, Some(&r), Some(&prev))? {
            break;
        }
    }
    Ok((v, tracker.finish()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::bernoulli;
    use crate::operator::Architecture;
    use crate::recon::{residual_into, Method, TvDenoiser};

    /// The accelerated loop as written in the paper, with Φv computed again
    /// at the top of each iteration (two forwards per iteration).
    fn two_forward_gap(op: &CassiOperator, y: &Planes, s: &Settings) -> Planes {
        let mut tv = TvDenoiser::for_settings(s, op);
        let mut v = op.baseline(y).unwrap();
        let mut x = v.clone();
        let mut y_acc = y.clone();
        let mut r = Planes::zeros(y.planes, y.rows, y.cols);
        residual_into(op, y, &v, &mut r);
        for k in 0..s.iterations {
            y_acc
                .data
                .iter_mut()
                .zip(&r.data)
                .for_each(|(a, b)| *a += b);
            residual_into(op, &y_acc, &v, &mut r);
            x.data.copy_from_slice(&v.data);
            op.project_add(&r, 0.0, &mut x);
            tv.denoise(&x, &mut v, s.weight(k), k).unwrap();
            residual_into(op, y, &v, &mut r);
        }
        v
    }

    #[test]
    fn one_forward_per_iteration_gives_the_same_bits() {
        let (n, l) = (24, 6);
        let t = bernoulli(n, n, 0.5, 3).unwrap();
        let op = CassiOperator::new(Architecture::SingleDisperser, 2, vec![t], n, n, l).unwrap();
        let x = Planes {
            data: crate::operator::tests::pseudo(n * n * l, 9)
                .iter()
                .map(|v| v.abs())
                .collect(),
            ..Planes::zeros(l, n, n)
        };
        let y = op.forward(&x).unwrap();
        let mut s = Settings::new(Method::GapTv).iterations(12);
        s.tolerance = 0.0;
        s.trace = false;
        let want = two_forward_gap(&op, &y, &s);
        let mut tv = TvDenoiser::for_settings(&s, &op);
        let (got, _) = run(&op, &y, &s, &mut tv, None).unwrap();
        let bits = |p: &Planes| p.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&got), bits(&want));
        assert!(want.norm() > 0.0);
    }
}
