//! The 1D optical transfer function of a cubic phase plate through focus, by
//! quadrature, with its clear-pupil and stationary-phase limits.
//!
//! # Model
//!
//! A 1D pupil on `x ∈ [−1, 1]` with phase `α·x³ + ψ·x²` (radians; `α` the
//! cubic strength at the edge, `ψ = 2π·W20` the misfocus). Its normalised
//! incoherent OTF at frequency `u` (pupil half-widths, cutoff `u = 2`) is the
//! autocorrelation
//!
//! ```text
//! H(u, ψ) = ½ ∫ P(x + u/2) P*(x − u/2) dx,   P(x) = exp{i(αx³ + ψx²)} on |x| ≤ 1.
//! ```
//!
//! The two shifted pupils overlap on `|x| ≤ L = 1 − u/2`, and with `s = u/2`,
//! `(x+s)³ − (x−s)³ = 6s·x² + 2s³ = 3u·x² + u³/4` and
//! `(x+s)² − (x−s)² = 4s·x = 2u·x`, so
//!
//! ```text
//! H(u, ψ) = ½ · e^{iαu³/4} ∫_{−L}^{L} exp{i(3αu·x² + 2ψu·x)} dx,
//! ```
//!
//! with `H(0, ψ) = 1` (Brady eq. 10.14 in this notation). The integrand is a
//! chirp: [`try_cubic_otf_1d`] integrates it by composite 16-point
//! Gauss–Legendre quadrature, with one panel per 2π of a bound on the phase
//! variation over the overlap (the bound is at most 1 + √2 ≈ 2.4 times the
//! true variation), plus four: at least 16 nodes per oscillation, converged to
//! rounding, about 1e-15 (the module tests double the panel count to show
//! it). For `u < 0` it returns `H(−u)*` (a real PSF has a Hermitian OTF), and
//! 0 for `|u| ≥ 2`.
//!
//! # Limits
//!
//! * **Clear pupil** (`α = 0`): `H = sin(2ψuL)/(2ψu)`, i.e.
//!   `(1 − u/2)·sinc` of the phase `2ψu(1 − u/2)`; real, and negative
//!   (contrast reversal) between its zeros ([`clear_otf_1d_closed_form`]).
//! * **Stationary phase** (large `|α|`): the chirp has one stationary point at
//!   `x_s = −ψ/(3α)`; while it lies well inside `|x| < L` (the design range
//!   `|ψ| < 3|α|(1 − u/2)`) the integral is about `√(π/(3|α|u))`, so
//!   `|H| ≈ √(π/(12|α|u))`, independent of `ψ` to first order (Brady
//!   eq. 10.15; Dowski & Cathey 1995). Each edge of the overlap adds an
//!   oscillating term of relative size about `1/(2L·√(3π|α|u))` (the endpoint
//!   term `1/|φ'(±L)|` of the chirp over its stationary value `√(π/(3|α|u))`):
//!   about 3 % at `α = 90` rad, `u = 1`, and 6 % at `u = 1.5`
//!   ([`stationary_phase_mtf`]).
//!
//! # Conventions
//!
//! Phases in radians at the pupil edge; [`waves_to_rad`] converts the
//! project's waves (`α = 2π·alpha_waves` of
//! [`crate::pupil::PhaseTerm::Cubic`], `ψ = 2π·w20_waves` of
//! [`crate::pupil::PhaseTerm::Defocus`]). Frequency `u = 2ν` with `ν` the
//! project's frequency normalised to `1/(λN)`. On a square pupil both project
//! terms are separable in `x` and `y`, so the 2D MTF along the x axis equals
//! `|H(2ν)|`. `H` as written is the complex conjugate of the project's
//! [`crate::otf::otf_of_psf`] (whose forward kernel is `exp(−i2πf·x)`); the
//! MTF is the same.
//!
//! # Sources
//!
//! D. J. Brady, *Optical Imaging and Spectroscopy* (Wiley, 2009), §10.2.3,
//! eqs. 10.14–10.15; E. R. Dowski and W. T. Cathey, Appl. Opt. 34, 1859
//! (1995).

use crate::error::{Error, Result};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Gauss–Legendre nodes per panel.
const NODES_PER_PANEL: usize = 16;

/// Most panels one evaluation may use (16 nodes each: about 1.7·10⁷
/// exponentials, a fraction of a second). It bounds the phase variation
/// across the overlap to about `2π·MAX_PANELS ≈ 6.6·10⁶` rad.
const MAX_PANELS: usize = 1 << 20;

/// Radians of a phase given in waves: `2π·waves`.
pub fn waves_to_rad(waves: f64) -> f64 {
    2.0 * PI * waves
}

/// Normalised 1D OTF `H(u, ψ)` of the cubic phase plate `α·x³` with misfocus
/// `ψ·x²` (radians at the pupil edge), at frequency `u` (pupil half-widths,
/// cutoff 2), by quadrature; see the module doc for the integral.
///
/// `H(0) = 1`; `H(−u) = H(u)*`; `H = 0` for `|u| ≥ 2`.
///
/// # Errors
/// [`Error::InvalidInput`] when an argument is not finite, or when the phase
/// varies across the overlap by more than about `6·10⁶` rad (it would need
/// over 2²⁰ quadrature panels; such plates are far outside the paraxial
/// model anyway). The cost grows linearly with `(|α| + |ψ|)·|u|`: about
/// 15 µs at `α = 90` rad, 0.3 s at `α = ψ = 10⁶` rad.
pub fn try_cubic_otf_1d(alpha_rad: f64, psi_rad: f64, u: f64) -> Result<Complex64> {
    for (field, value) in [("alpha_rad", alpha_rad), ("psi_rad", psi_rad), ("u", u)] {
        if !value.is_finite() {
            return Err(Error::invalid(field, value, "must be a finite number"));
        }
    }
    let au = u.abs();
    if au >= 2.0 {
        return Ok(Complex64::new(0.0, 0.0));
    }
    let panels = panel_count(alpha_rad, psi_rad, au).ok_or_else(|| {
        Error::invalid(
            "alpha_rad, psi_rad",
            format!("α = {alpha_rad}, ψ = {psi_rad} at u = {u}"),
            "the phase varies by more than about 6e6 rad across the pupil overlap; \
             keep |α| and |ψ| below about 1e6 rad",
        )
    })?;
    let h = otf_with_panels(alpha_rad, psi_rad, au, panels);
    Ok(if u < 0.0 { h.conj() } else { h })
}

/// As [`try_cubic_otf_1d`], returning `NaN + i·NaN` where that returns an
/// error (a non-finite argument, or an absurdly strong phase).
///
/// ```
/// use aperture::edof::cubic::{cubic_otf_1d, stationary_phase_mtf};
/// let h = cubic_otf_1d(90.0, 0.0, 1.0);
/// assert!((h.norm() - 0.0515).abs() < 1e-3);
/// assert!((stationary_phase_mtf(90.0, 1.0) / h.norm() - 1.0).abs() < 0.07);
/// ```
pub fn cubic_otf_1d(alpha_rad: f64, psi_rad: f64, u: f64) -> Complex64 {
    try_cubic_otf_1d(alpha_rad, psi_rad, u).unwrap_or(Complex64::new(f64::NAN, f64::NAN))
}

/// Normalised 1D OTF of a clear pupil (`α = 0`) with misfocus `ψ·x²` (radians)
/// at frequency `u`, by the same quadrature as [`cubic_otf_1d`]; it equals
/// [`clear_otf_1d_closed_form`] to rounding.
pub fn clear_otf_1d(psi_rad: f64, u: f64) -> Complex64 {
    cubic_otf_1d(0.0, psi_rad, u)
}

/// Closed form of the clear-pupil OTF: with `L = 1 − |u|/2`,
/// `H = ½∫_{−L}^{L} e^{i2ψu·x} dx = sin(2ψuL)/(2ψu) = L·sin(θ)/θ`,
/// `θ = 2ψuL`; `1 − |u|/2` in focus, 0 for `|u| ≥ 2`. Real (even in `u`), and
/// negative where the defocused contrast is reversed.
pub fn clear_otf_1d_closed_form(psi_rad: f64, u: f64) -> f64 {
    let au = u.abs();
    if au >= 2.0 {
        return 0.0;
    }
    let l = 1.0 - au / 2.0;
    let theta = 2.0 * psi_rad * au * l;
    if theta.abs() < 1e-8 {
        // sin θ/θ = 1 − θ²/6 + …; the θ² term is below rounding here
        l
    } else {
        l * theta.sin() / theta
    }
}

/// Stationary-phase MTF of the cubic plate, `√(π/(12·|α|·|u|))` (Brady
/// eq. 10.15), independent of the misfocus to first order.
///
/// Valid for `3|α|u ≫ 1` with the stationary point `x_s = −ψ/(3α)` inside the
/// overlap `|x| < 1 − u/2`; it ignores the ripple from the overlap edges
/// (a few per cent at `α = 90` rad). Diverges (`+∞`) as `α·u → 0`, where the
/// true MTF tends to 1.
pub fn stationary_phase_mtf(alpha_rad: f64, u: f64) -> f64 {
    (PI / (12.0 * (alpha_rad * u).abs())).sqrt()
}

/// Quadrature panels for `|u| = au < 2`: one per 2π of the bound
/// `(2|a|L + |b|)·2L` on the phase variation of `a·x² + b·x` over `[−L, L]`
/// (`a = 3αu`, `b = 2ψu`), plus four; `None` beyond [`MAX_PANELS`].
fn panel_count(alpha_rad: f64, psi_rad: f64, au: f64) -> Option<usize> {
    let l = 1.0 - au / 2.0;
    let (a, b) = (3.0 * alpha_rad * au, 2.0 * psi_rad * au);
    let variation = (2.0 * a.abs() * l + b.abs()) * 2.0 * l;
    let panels = (variation / (2.0 * PI)).ceil() + 4.0;
    if panels <= MAX_PANELS as f64 {
        Some(panels as usize)
    } else {
        None
    }
}

/// `H(u)` for `0 ≤ au < 2` with a given number of equal panels.
fn otf_with_panels(alpha_rad: f64, psi_rad: f64, au: f64, panels: usize) -> Complex64 {
    let l = 1.0 - au / 2.0;
    let (a, b) = (3.0 * alpha_rad * au, 2.0 * psi_rad * au);
    let width = 2.0 * l / panels as f64;
    let half = 0.5 * width;
    let rule = gauss_legendre_16();
    let mut sum = Complex64::new(0.0, 0.0);
    for p in 0..panels {
        let mid = -l + (p as f64 + 0.5) * width;
        let mut panel = Complex64::new(0.0, 0.0);
        for &(t, w) in rule {
            let x = mid + half * t;
            panel += Complex64::from_polar(w, (a * x + b) * x);
        }
        sum += panel;
    }
    let constant = Complex64::from_polar(0.5 * half, alpha_rad * au.powi(3) / 4.0);
    sum * constant
}

/// The 16-point Gauss–Legendre rule on `[−1, 1]`, computed once.
fn gauss_legendre_16() -> &'static [(f64, f64)] {
    static RULE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    RULE.get_or_init(|| gauss_legendre(NODES_PER_PANEL))
}

/// Nodes and weights of the `n`-point Gauss–Legendre rule on `[−1, 1]`: the
/// roots of `P_n` by Newton's method from the asymptotic guess
/// `cos(π(k + 3/4)/(n + 1/2))`, weights `2/((1 − x²)·P_n'(x)²)`.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| {
            let mut x = (PI * (k as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..50 {
                let (p, dp) = legendre(n, x);
                let step = p / dp;
                x -= step;
                if step.abs() < 1e-15 {
                    break;
                }
            }
            let (_, dp) = legendre(n, x);
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// `(P_n(x), P_n'(x))` by the three-term recurrence, for `n ≥ 1`, `|x| < 1`.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut prev, mut cur) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let next = ((2.0 * kf - 1.0) * x * cur - (kf - 1.0) * prev) / kf;
        prev = cur;
        cur = next;
    }
    (cur, n as f64 * (x * cur - prev) / (x * x - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_is_exact_to_degree_31() {
        let rule = gauss_legendre_16();
        assert_eq!(rule.len(), 16);
        let wsum: f64 = rule.iter().map(|(_, w)| w).sum();
        assert!((wsum - 2.0).abs() < 1e-14, "Σw = {wsum}");
        // every monomial up to degree 2·16 − 1 = 31, odd ones included
        // (Abramowitz & Stegun 25.4.29)
        for deg in 0..=31_i32 {
            let q: f64 = rule.iter().map(|(x, w)| w * x.powi(deg)).sum();
            let exact = if deg % 2 == 0 {
                2.0 / (deg as f64 + 1.0)
            } else {
                0.0
            };
            assert!((q - exact).abs() < 1e-14, "x^{deg}: {q} vs {exact}");
        }
        // degree 32 is not integrated exactly: the rule has 16 nodes, and its
        // error on x³² is 2³³(16!)⁴/(33·(32!)²) ≈ 7.2e-10
        let q32: f64 = rule.iter().map(|(x, w)| w * x.powi(32)).sum();
        assert!(
            (2.0 / 33.0 - q32 - 7.2e-10).abs() < 1e-11,
            "{:e}",
            2.0 / 33.0 - q32
        );
    }

    #[test]
    fn doubling_the_panels_changes_nothing() {
        // convergence by doubling: the default panel count against twice and
        // four times as many, over the design range and beyond
        let mut worst: f64 = 0.0;
        for alpha in [0.0, 5.0, 90.0, 300.0, 2000.0] {
            for psi in [0.0, 15.0, -30.0, 120.0] {
                for u in [0.01, 0.25, 0.5, 1.0, 1.5, 1.99] {
                    let p = panel_count(alpha, psi, u).unwrap_or(0);
                    let h1 = otf_with_panels(alpha, psi, u, p);
                    let h2 = otf_with_panels(alpha, psi, u, 2 * p);
                    let h4 = otf_with_panels(alpha, psi, u, 4 * p);
                    worst = worst.max((h1 - h2).norm()).max((h2 - h4).norm());
                }
            }
        }
        assert!(worst < 1e-14, "largest change on doubling: {worst:e}");
        // the margin is real but not wasteful: a quarter of the panels
        // (16 nodes per 8π of the bound) is measurably off
        let p = panel_count(90.0, 0.0, 0.25).unwrap_or(0);
        let fine = otf_with_panels(90.0, 0.0, 0.25, p);
        let coarse = otf_with_panels(90.0, 0.0, 0.25, p / 4);
        assert!(
            (coarse - fine).norm() > 1e-13,
            "{:e}",
            (coarse - fine).norm()
        );
    }

    #[test]
    fn clear_pupil_quadrature_equals_closed_form() {
        for psi in [0.0, 0.3, 5.0, 15.0, 30.0, -30.0, 400.0] {
            for k in 0..=40 {
                let u = k as f64 * 0.05 - 0.0001;
                let h = clear_otf_1d(psi, u);
                let c = clear_otf_1d_closed_form(psi, u);
                assert!(
                    (h.re - c).abs() < 1e-13 && h.im.abs() < 1e-13,
                    "ψ={psi} u={u}: {h} vs {c}"
                );
            }
        }
        // in focus the clear OTF is the triangle 1 − u/2
        assert!((clear_otf_1d_closed_form(0.0, 0.5) - 0.75).abs() < 1e-15);
    }

    #[test]
    fn otf_is_normalised_hermitian_and_band_limited() {
        for (alpha, psi) in [(90.0, 0.0), (90.0, 30.0), (-40.0, 7.0)] {
            let h0 = cubic_otf_1d(alpha, psi, 0.0);
            assert!((h0 - Complex64::new(1.0, 0.0)).norm() < 1e-14);
            let (hp, hm) = (
                cubic_otf_1d(alpha, psi, 0.7),
                cubic_otf_1d(alpha, psi, -0.7),
            );
            assert!((hp - hm.conj()).norm() < 1e-15);
            assert_eq!(cubic_otf_1d(alpha, psi, 2.0), Complex64::new(0.0, 0.0));
            assert_eq!(cubic_otf_1d(alpha, psi, -2.5), Complex64::new(0.0, 0.0));
            // the MTF vanishes continuously at the cutoff
            assert!(cubic_otf_1d(alpha, psi, 1.9999).norm() < 1e-4);
        }
        // reversing the plate and the misfocus conjugates the OTF
        let (a, b) = (
            cubic_otf_1d(90.0, 12.0, 0.8),
            cubic_otf_1d(-90.0, -12.0, 0.8),
        );
        assert!((a - b.conj()).norm() < 1e-14);
    }

    #[test]
    fn bad_arguments_are_refused_by_name() {
        for (alpha, psi, u, name) in [
            (f64::NAN, 0.0, 0.5, "alpha_rad"),
            (90.0, f64::INFINITY, 0.5, "psi_rad"),
            (90.0, 0.0, f64::NAN, "u"),
            (1e9, 0.0, 0.5, "alpha_rad, psi_rad"),
        ] {
            match try_cubic_otf_1d(alpha, psi, u) {
                Err(Error::InvalidInput { field, .. }) => assert_eq!(field, name),
                other => panic!("({alpha}, {psi}, {u}) gave {other:?}"),
            }
            assert!(cubic_otf_1d(alpha, psi, u).re.is_nan());
        }
        assert!(try_cubic_otf_1d(1e5, 1e5, 1.0).is_ok());
    }

    #[test]
    fn stationary_phase_formula() {
        assert!((stationary_phase_mtf(90.0, 1.0) - (PI / 1080.0).sqrt()).abs() < 1e-16);
        assert_eq!(
            stationary_phase_mtf(-90.0, 0.5),
            stationary_phase_mtf(90.0, 0.5)
        );
        assert!(stationary_phase_mtf(0.0, 0.5).is_infinite());
        // far inside its range the approximation is close: α = 2·10⁴ rad, u = 1
        // (edge terms of relative size 1/(2L·√(3παu)) ≈ 0.5 % each)
        let exact = cubic_otf_1d(2e4, 0.0, 1.0).norm();
        assert!((stationary_phase_mtf(2e4, 1.0) / exact - 1.0).abs() < 0.01);
    }

    #[test]
    fn waves_convert_to_radians() {
        // the project's α = 14.32 waves is Brady's 90 rad: one wave is 2π rad
        assert!((waves_to_rad(90.0 / (2.0 * PI)) - 90.0).abs() < 1e-13);
    }
}
