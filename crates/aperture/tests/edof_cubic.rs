//! Acceptance of the cubic-phase EDOF model (Brady §10.2.3, eqs. 10.14–10.15;
//! Dowski & Cathey 1995) at α = 90 rad: misfocus insensitivity, the clear
//! pupil's loss of contrast, the in-focus values, the stationary-phase
//! approximation, and the 1D quadrature against the project's 2D FFT path.
//! Run with `--nocapture` to see the measured numbers.

use aperture::edof::cubic::{
    clear_otf_1d, clear_otf_1d_closed_form, cubic_otf_1d, stationary_phase_mtf,
};
use aperture::otf::{interpolate, mtf_of_psf, otf_of_psf};
use aperture::psf::system_psf;
use aperture::pupil::{Aperture, PhaseTerm, Pupil};
use aperture::system::System;
use aperture::Error;
use num_complex::Complex64;
use std::f64::consts::PI;

const ALPHA: f64 = 90.0;
const US: [f64; 4] = [0.25, 0.5, 1.0, 1.5];
const PSIS: [f64; 3] = [0.0, 15.0, 30.0];
/// The exact in-focus MTF (quadrature of the 1D cubic-phase OTF, Brady
/// eqs. 10.14–10.15) at α = 90 rad and the four `US`.
const IN_FOCUS: [f64; 4] = [0.1130, 0.0752, 0.0515, 0.0413];

fn mtf(alpha: f64, psi: f64, u: f64) -> f64 {
    cubic_otf_1d(alpha, psi, u).norm()
}

/// Square pupil with the cubic plate and a defocus term, both in waves.
fn cubic_system(psi_rad: f64, n: usize) -> System {
    let pupil = Pupil {
        aperture: Aperture::Square,
        phase: vec![
            PhaseTerm::Cubic {
                alpha_waves: ALPHA / (2.0 * PI),
                beta_waves: 0.0,
            },
            PhaseTerm::Defocus {
                w20_waves: psi_rad / (2.0 * PI),
            },
        ],
    };
    System::new(550e-9, 0.05, 2.0, pupil, n, 2.0)
}

/// 2D FFT MTF along +x at `ν = u/2` for the four `US`.
fn fft_mtf_x(psi_rad: f64, n: usize) -> Vec<f64> {
    let psf = system_psf(&cubic_system(psi_rad, n), 0.0).unwrap();
    let s = mtf_of_psf(&psf).slices();
    US.iter()
        .map(|&u| {
            // ν = u/2 falls on a frequency sample (k/n): the interpolation is exact
            let k = (u / 2.0 * n as f64).round() as usize;
            assert!((s.freq_norm[k] - u / 2.0).abs() < 1e-12);
            interpolate(&s.freq_norm, &s.x, u / 2.0)
        })
        .collect()
}

#[test]
fn in_focus_values_match_the_quadrature_table() {
    for (u, want) in US.iter().zip(IN_FOCUS) {
        let h = mtf(ALPHA, 0.0, *u);
        eprintln!("ψ = 0, u = {u}: |H| = {h:.6} (table {want})");
        assert!((h / want - 1.0).abs() < 0.02, "u={u}: {h} vs {want}");
        // and it rounds to the reference's four decimals
        assert!((h - want).abs() < 5e-5, "u={u}: {h} vs {want}");
    }
}

#[test]
fn stationary_phase_is_within_minus_5_plus_7_percent() {
    let mut rel = Vec::new();
    for u in US {
        let (sp, h) = (stationary_phase_mtf(ALPHA, u), mtf(ALPHA, 0.0, u));
        let r = sp / h - 1.0;
        eprintln!(
            "u = {u}: √(π/12αu) = {sp:.6}, exact {h:.6}, {:+.2} %",
            100.0 * r
        );
        assert!((-0.05..=0.07).contains(&r), "u={u}: {r}");
        rel.push(r);
    }
    // the approximation undershoots at low u and overshoots towards the cutoff,
    // where the overlap edges (L = 1 − u/2) come close to the stationary point
    assert!(rel[0] < 0.0 && rel[3] > 0.05);
}

#[test]
fn cubic_mtf_stays_within_20_percent_through_misfocus() {
    let mut worst = (0.0_f64, 0.0, 0.0);
    for psi in [15.0, 30.0] {
        for u in US {
            let r = mtf(ALPHA, psi, u) / mtf(ALPHA, 0.0, u) - 1.0;
            eprintln!("ψ = {psi}, u = {u}: |H|/|H(ψ=0)| − 1 = {:+.2} %", 100.0 * r);
            assert!(r.abs() <= 0.20, "ψ={psi} u={u}: {r}");
            if r.abs() > worst.0.abs() {
                worst = (r, psi, u);
            }
        }
    }
    eprintln!(
        "largest change {:+.2} % at ψ = {}, u = {}",
        100.0 * worst.0,
        worst.1,
        worst.2
    );
    // exact quadrature: largest change +18 % at u = 1.5, ψ = 30
    assert_eq!((worst.1, worst.2), (30.0, 1.5));
    assert!((worst.0 - 0.18).abs() < 0.01, "{}", worst.0);
}

#[test]
fn clear_pupil_loses_contrast_where_the_cubic_keeps_it() {
    let (focus, out) = (clear_otf_1d(0.0, 0.5), clear_otf_1d(30.0, 0.5));
    let drop = focus.norm() / out.norm();
    eprintln!(
        "clear pupil u = 0.5: H(ψ=0) = {:.6}, H(ψ=30) = {:.6} ({drop:.1}× lower)",
        focus.re, out.re
    );
    assert!(out.norm() < focus.norm() / 10.0);
    assert!((drop - 46.0).abs() < 1.0, "{drop}");
    // closed form: 0.75·sin(22.5)/22.5, negative (contrast reversal)
    let closed = clear_otf_1d_closed_form(30.0, 0.5);
    assert!((out.re - closed).abs() < 1e-14 && closed < 0.0);
    // the cubic plate at the same misfocus holds over four times the contrast
    let gain = mtf(ALPHA, 30.0, 0.5) / out.norm();
    eprintln!("cubic/clear at ψ = 30, u = 0.5: {gain:.2}");
    assert!(gain > 4.0);
}

#[test]
fn fft_2d_mtf_matches_the_1d_quadrature_within_2_percent() {
    // ψ = 30 rad needs about 206 samples to be resolved; 512 leaves the
    // midpoint-rule error of the sampled pupil at a quarter per cent
    let n = 512;
    let mut worst: f64 = 0.0;
    for psi in PSIS {
        let fft = fft_mtf_x(psi, n);
        for (u, f) in US.iter().zip(&fft) {
            let h = mtf(ALPHA, psi, *u);
            let r = f / h - 1.0;
            eprintln!(
                "n = {n}, ψ = {psi}, u = {u}: FFT {f:.6}, 1D {h:.6}, {:+.3} %",
                100.0 * r
            );
            assert!(r.abs() < 0.02, "ψ={psi} u={u}: {f} vs {h}");
            worst = worst.max(r.abs());
        }
    }
    eprintln!("largest |FFT/1D − 1| = {:.3} %", 100.0 * worst);
    assert!(worst < 0.005);
}

#[test]
fn fft_residual_is_the_pupil_sampling_falling_as_one_over_n_squared() {
    // the sampled pupil's autocorrelation is the midpoint rule of the 1D
    // integral (separable pupil, ky = 0), so doubling n quarters the error
    let psi = 30.0;
    let err = |n: usize| -> f64 {
        fft_mtf_x(psi, n)
            .iter()
            .zip(US)
            .map(|(f, u)| (f - mtf(ALPHA, psi, u)).abs())
            .fold(0.0, f64::max)
    };
    let (e256, e512) = (err(256), err(512));
    eprintln!("ψ = 30: max |FFT − 1D| = {e256:.3e} (n = 256), {e512:.3e} (n = 512)");
    assert!((3.0..5.5).contains(&(e256 / e512)), "{}", e256 / e512);
}

#[test]
fn coarse_pupil_sampling_is_refused_with_the_samples_needed() {
    match system_psf(&cubic_system(30.0, 128), 0.0) {
        Err(Error::Undersampled { needed_samples, .. }) => {
            eprintln!("n = 128 at ψ = 30: the library asks for {needed_samples}");
            assert!((200..=256).contains(&needed_samples), "{needed_samples}");
            assert!(system_psf(&cubic_system(30.0, needed_samples), 0.0).is_ok());
        }
        other => panic!("expected Undersampled, got {other:?}"),
    }
}

#[test]
fn project_otf_is_the_complex_conjugate_of_h() {
    let (n, psi) = (512, 15.0);
    let psf = system_psf(&cubic_system(psi, n), 0.0).unwrap();
    let otf = otf_of_psf(&psf);
    let c = psf.grid.cols / 2;
    let (mut to_conj, mut to_h) = (0.0, 0.0);
    for u in US {
        let k = (u / 2.0 * n as f64).round() as usize;
        let (o, h): (Complex64, Complex64) = (otf[[c, c + k]], cubic_otf_1d(ALPHA, psi, u));
        assert!((o - h.conj()).norm() < 1e-3, "u={u}: {o} vs conj {h}");
        to_conj += (o - h.conj()).norm();
        to_h += (o - h).norm();
    }
    eprintln!("Σ|OTF − H*| = {to_conj:.2e}, Σ|OTF − H| = {to_h:.2e}");
    assert!(to_h > 10.0 * to_conj);
}
