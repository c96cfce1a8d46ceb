//! The Dowski–Cathey cubic phase plate: the defocused 1D OTF `|H(u, ψ)|` for
//! ψ = 0…30 rad with α = 90 rad, against the clear pupil (Brady §10.2.3,
//! eqs. 10.14–10.15; E. R. Dowski and W. T. Cathey, Appl. Opt. 34, 1859
//! (1995)).
//!
//! `H` is the autocorrelation of `exp{i(αx³ + ψx²)}` on `|x| ≤ 1`, computed
//! by quadrature ([`aperture::edof::cubic::cubic_otf_1d`]); `u` in pupil
//! half-widths, cutoff 2. By stationary phase `|H| ≈ √(π/(12αu))`,
//! independent of ψ while the stationary point `−ψ/(3α)` lies inside the
//! overlap (eq. 10.15). The clear pupil's `H = sin(2ψuL)/(2ψu)`,
//! `L = 1 − u/2`, collapses with ψ.
//!
//! Checks, on `u ∈ [0.25, 1.5]`: the cubic plate's `|H(u, ψ)|` stays within
//! ±20 % of the ψ-free stationary-phase value for every ψ = 0, 1, …, 30
//! (the invariance band; the largest deviation, 12 %, is at u = 1.5 where
//! the edge ripple of the chirp, `1/(2L·√(3παu))` ≈ 6 %, is largest); the
//! clear pupil's `|H(u, 30)|/H(u, 0)` stays below 0.1 (its collapse), with
//! its quadrature equal to the closed form. The spread of the cubic curves
//! relative to the in-focus one (the two ripples add) is reported too.

use crate::figure::{linspace, Axis, Check, Figure, LinePanel, Panel, Parameter, Quantity, Series};
use crate::FigureResult;
use aperture::edof::cubic::{
    clear_otf_1d, clear_otf_1d_closed_form, cubic_otf_1d, stationary_phase_mtf,
};

/// Title.
pub const TITLE: &str = "Cubic phase plate: defocus-invariant OTF against the clear pupil";

/// Cubic strength at the pupil edge, rad.
pub const ALPHA_RAD: f64 = 90.0;
/// Misfocus values drawn, rad.
pub const PSI_DRAWN_RAD: [f64; 4] = [0.0, 10.0, 20.0, 30.0];
/// The band of u over which invariance is checked.
pub const BAND: (f64, f64) = (0.25, 1.5);

const SAMPLES: usize = 201;

fn band(u: &[f64]) -> impl Iterator<Item = (usize, f64)> + '_ {
    u.iter()
        .copied()
        .enumerate()
        .filter(|(_, x)| (BAND.0..=BAND.1).contains(x))
}

/// Computes the figure.
///
/// # Errors
/// None in practice (the quadrature is refused only for absurd phases).
pub fn figure() -> FigureResult<Figure> {
    let u = linspace(0.0, 2.0, SAMPLES);
    let mtf = |alpha: f64, psi: f64| -> Vec<f64> {
        u.iter()
            .map(|x| cubic_otf_1d(alpha, psi, *x).norm())
            .collect()
    };
    // invariance over ψ = 0, 1, …, 30 on the band
    let base = mtf(ALPHA_RAD, 0.0);
    let mut worst = 0.0_f64;
    for p in 0..=30 {
        let m = mtf(ALPHA_RAD, p as f64);
        for (i, _) in band(&u) {
            worst = worst.max((m[i] / base[i] - 1.0).abs());
        }
    }
    let mut sp = 0.0_f64;
    for p in 0..=30 {
        let m = mtf(ALPHA_RAD, p as f64);
        for (i, x) in band(&u) {
            sp = sp.max((m[i] / stationary_phase_mtf(ALPHA_RAD, x) - 1.0).abs());
        }
    }
    let clear0: Vec<f64> = u.iter().map(|x| clear_otf_1d(0.0, *x).re).collect();
    let clear30: Vec<f64> = u.iter().map(|x| clear_otf_1d(30.0, *x).norm()).collect();
    let collapse = band(&u)
        .map(|(i, _)| clear30[i] / clear0[i])
        .fold(0.0, f64::max);
    let closed = band(&u)
        .map(|(i, x)| (clear30[i] - clear_otf_1d_closed_form(30.0, x).abs()).abs())
        .fold(0.0, f64::max);
    let cubic30 = mtf(ALPHA_RAD, 30.0);
    let gain = band(&u)
        .map(|(i, _)| cubic30[i] / clear30[i].max(1e-300))
        .fold(f64::INFINITY, f64::min);
    let checks = vec![
        Check::at_most(
            "cubic: worst | |H(u,ψ)|/√(π/(12αu)) − 1 | over ψ ≤ 30, u in [0.25, 1.5]",
            sp,
            0.2,
        ),
        Check::at_most(
            "clear: largest |H(u,30)|/H(u,0) on the band (collapse)",
            collapse,
            0.1,
        ),
        Check::at_most(
            "clear: quadrature against closed form at ψ = 30, absolute",
            closed,
            1e-9,
        ),
    ];
    let quantities = vec![
        Quantity::new("cubic_worst_deviation_from_stationary_phase", sp, ""),
        Quantity::new("cubic_worst_deviation_from_in_focus", worst, ""),
        Quantity::new("clear_collapse_largest_ratio", collapse, ""),
        Quantity::new("cubic_over_clear_at_psi30_smallest_on_band", gain, ""),
        Quantity::new(
            "cubic_mtf_u1_psi0",
            cubic_otf_1d(ALPHA_RAD, 0.0, 1.0).norm(),
            "",
        ),
    ];
    let series = |alpha: f64, dashed: bool| -> Vec<Series> {
        PSI_DRAWN_RAD
            .iter()
            .map(|psi| Series {
                label: format!("ψ = {psi} rad"),
                x: u.clone(),
                y: mtf(alpha, *psi),
                dashed,
                points: false,
            })
            .collect()
    };
    let mut cubic = series(ALPHA_RAD, false);
    cubic.push(Series {
        label: "stationary phase √(π/(12αu))".into(),
        x: u.iter().copied().filter(|x| *x >= 0.1).collect(),
        y: u.iter()
            .copied()
            .filter(|x| *x >= 0.1)
            .map(|x| stationary_phase_mtf(ALPHA_RAD, x))
            .collect(),
        dashed: true,
        points: false,
    });
    let axis_y = Axis::new("|H(u, ψ)|", "");
    Ok(Figure {
        id: "dowski-cathey".into(),
        title: TITLE.into(),
        caption: format!("Modulus of the 1D optical transfer function against frequency u (units of the pupil half-width; cutoff 2) for misfocus ψ = 0, 10, 20, 30 rad: (a) with a cubic phase plate of strength α = {ALPHA_RAD} rad, (b) the clear pupil. The cubic plate's curves lie on top of each other and of the stationary-phase value: between u = 0.25 and 1.5 they stay within {:.0} % of that ψ-free value for every ψ up to 30 rad, while the clear pupil's transfer function drops below {:.2} of its in-focus value and passes through zeros (contrast reversals). Reconstructed: the band u = 0.25…1.5 and the ±20 % tolerance on which invariance is judged (our reading of the text).", sp * 100.0, collapse),
        parameters: vec![
            Parameter::given("alpha_rad", ALPHA_RAD, "rad", "cubic strength as in the text"),
            Parameter::given("psi_max_rad", 30.0, "rad", "misfocus range ψ = 0…30"),
            Parameter::chosen("band_u", BAND.1, "", "invariance checked on u in [0.25, 1.5] (the issue's band)"),
        ],
        quantities,
        checks,
        panels: vec![
            Panel::Lines(LinePanel { stem: "fig_dowski_cathey_a".into(), title: format!("(a) cubic phase, α = {ALPHA_RAD} rad"), x: Axis::new("u", "pupil half-widths"), y: axis_y.clone(), log_y: false, series: cubic }),
            Panel::Lines(LinePanel { stem: "fig_dowski_cathey_b".into(), title: "(b) clear pupil".into(), x: Axis::new("u", "pupil half-widths"), y: axis_y, log_y: false, series: series(0.0, false) }),
        ],
    })
}
