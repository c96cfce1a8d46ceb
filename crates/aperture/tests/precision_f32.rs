//! The f32 FFT path of the wave core against the f64 path and against
//! analytic values, on the acceptance cases of issue 16 (release mode):
//! W1 (clear circle, 512 across, Q = 2), W2 (41 planes W20 ∈ [−2, 2],
//! 256 across) and W3 (square cubic-phase pupil, α = 20 waves, 41 planes).
//!
//! Stated accuracy: every f32 PSF within 1e-6 of its f64 peak
//! (max |Δ| / max PSF), Strehl within 1e-5, MTF within 1e-5 (absolute,
//! MTF = 1 at DC). The f64 path is itself checked against a naive DFT
//! (propagation::focus tests) and the Airy pattern (tests/physics.rs).

use aperture::fft::Precision;
use aperture::otf::{mtf_of_psf, mtf_of_psf_in};
use aperture::psf::system_psf;
use aperture::pupil::{Aperture, PhaseTerm, Pupil};
use aperture::system::System;
use aperture::through_focus::{linspace, through_focus};

const LAMBDA_M: f64 = 550e-9;
const F_NUMBER: f64 = 10.0;

fn system(pupil: Pupil, n: usize, precision: Precision) -> System {
    let mut s = System::new(LAMBDA_M, 0.1, F_NUMBER, pupil, n, 2.0);
    s.sampling.precision = precision;
    s
}

/// `max |a − b| / max b`.
fn peak_relative(a: &[f64], b: &[f64]) -> f64 {
    let peak = b.iter().cloned().fold(0.0, f64::max);
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    d / peak
}

fn cubic_square() -> Pupil {
    Pupil {
        aperture: Aperture::Square,
        phase: vec![PhaseTerm::Cubic {
            alpha_waves: 20.0,
            beta_waves: 0.0,
        }],
    }
}

#[test]
fn w1_clear_512_f32_within_1e6_of_the_f64_peak_and_of_the_analytic_peak() {
    let p64 = system_psf(&system(Pupil::circle(), 512, Precision::F64), 0.0).unwrap();
    let p32 = system_psf(&system(Pupil::circle(), 512, Precision::F32), 0.0).unwrap();
    let (a, b) = (p32.data.as_slice().unwrap(), p64.data.as_slice().unwrap());
    let e = peak_relative(a, b);
    assert!(e < 1e-6, "W1 f32 max|Δ|/peak = {e:e}");
    // the f32 path really runs in f32: rounding leaves a trace well above f64's
    assert!(
        e > 1e-12,
        "W1 f32 identical to f64 ({e:e}): f32 path not taken"
    );
    // analytic on-axis value of a real pupil: (ΣA)²/(M²·ΣA²) (Parseval, unit sum)
    let pupil = Pupil::circle().sample(512, 0.01);
    let m = p32.grid.cols as f64;
    let peak0 = pupil.amplitude_sum().powi(2) / (m * m * pupil.energy());
    let c = p32.centre_value();
    assert!(
        (c - peak0).abs() / peak0 < 1e-6,
        "f32 centre {c:e} vs analytic {peak0:e}"
    );
    // unit sum holds to f32 rounding of the terms, the sum itself in f64
    assert!((p32.data.sum() - 1.0).abs() < 1e-6);
    assert!((p32.strehl - p64.strehl).abs() < 1e-5);
    // the MTF of the f32 PSF by an f32 FFT against the f64 chain
    let (m32, m64) = (mtf_of_psf_in(&p32, Precision::F32), mtf_of_psf(&p64));
    let d = m32
        .data
        .iter()
        .zip(m64.data.iter())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(d < 1e-5, "W1 f32 MTF max|Δ| = {d:e}");
}

#[test]
fn w1_aberrated_general_path_f32_matches_f64() {
    // a phase forces the complex (general) path; Strehl ≈ exp(−(2π·0.05)²) region
    let pupil = Pupil::circle().with(PhaseTerm::Zernike {
        noll: 11,
        rms_waves: 0.05,
    });
    let p64 = system_psf(&system(pupil.clone(), 512, Precision::F64), 0.3).unwrap();
    let p32 = system_psf(&system(pupil, 512, Precision::F32), 0.3).unwrap();
    let e = peak_relative(p32.data.as_slice().unwrap(), p64.data.as_slice().unwrap());
    assert!(e < 1e-6 && e > 1e-12, "general path max|Δ|/peak = {e:e}");
    assert!((p32.strehl - p64.strehl).abs() < 1e-5);
    assert!(
        p64.strehl < 0.99,
        "the case is aberrated: S = {}",
        p64.strehl
    );
}

/// Through focus in f32 against f64: every plane's PSF, Strehl and MTF.
fn stack_agrees(pupil: Pupil, label: &str) {
    let planes = linspace(-2.0, 2.0, 41);
    let cutoff = 1.0 / (LAMBDA_M * F_NUMBER);
    let freqs = [0.1 * cutoff, 0.25 * cutoff, 0.5 * cutoff];
    let t64 = through_focus(&system(pupil.clone(), 256, Precision::F64), &planes, &freqs).unwrap();
    let t32 = through_focus(&system(pupil, 256, Precision::F32), &planes, &freqs).unwrap();
    let mm = t64.grid.cols * t64.grid.rows;
    let mut worst = 0.0f64;
    for k in 0..planes.len() {
        let r = k * mm..(k + 1) * mm;
        worst = worst.max(peak_relative(&t32.stack[r.clone()], &t64.stack[r]));
        assert!(
            (t32.strehl[k] - t64.strehl[k]).abs() < 1e-5,
            "{label} plane {k}: Strehl {} vs {}",
            t32.strehl[k],
            t64.strehl[k]
        );
        for (a, b) in t32.mtf_x[k]
            .iter()
            .chain(&t32.mtf_y[k])
            .zip(t64.mtf_x[k].iter().chain(&t64.mtf_y[k]))
        {
            assert!((a - b).abs() < 1e-5, "{label} plane {k}: MTF {a} vs {b}");
        }
    }
    assert!(worst < 1e-6, "{label}: worst max|Δ|/peak = {worst:e}");
    assert!(
        worst > 1e-12,
        "{label}: f32 identical to f64, f32 path not taken"
    );
}

#[test]
fn w2_through_focus_41_planes_f32_within_1e6_of_f64() {
    stack_agrees(Pupil::circle(), "W2");
}

#[test]
fn w3_cubic_phase_41_planes_f32_within_1e6_of_f64() {
    stack_agrees(cubic_square(), "W3");
}
