//! The EDOF study in f32 ([`StudyCamera::with_precision`]) against the f64
//! study, on the acceptance case of `examples/edof.toml`: the camera image
//! (data/images/camera.png, luminance, centre crop 256²), a clear f/2,
//! 50 mm lens focused at 2 m, 256 pupil samples at Q = 2, nine distances
//! from W20 = +2 to −2 waves, 20 000 e⁻ full well, 3 e⁻ read noise,
//! 12 bits, seed 1, the scene-spectrum prior. Designs: the clear lens, the
//! lens stopped down, a square cubic mask and a log asphere, each at fixed
//! parameters (the study's search only picks among such banks).
//!
//! Stated accuracy: every folded PSF in f32 within 1e-6 of its f64 peak;
//! every restored PSNR within 0.01 dB of f64. Each check also requires a
//! difference above 1e-12 from f64, so that it fails if the f32 path is
//! not taken.

use aperture::dof;
use aperture::edof::log_asphere_for_range;
use aperture::edof::study::{
    fft_exact_f_number, square_cubic_pupil, PsfBank, StudyCamera, StudyPrior,
};
use aperture::fft::Precision;
use aperture::imaging::centre_crop;
use aperture::imaging::formation::FocusedLens;
use aperture::noise::NoiseModel;
use aperture::pupil::Pupil;
use ndarray::Array2;

const F_M: f64 = 0.05;
const N0: f64 = 2.0;
const LAMBDA_M: f64 = 550e-9;
const FOCUS_M: f64 = 2.0;
const SIDE: usize = 256;

/// The camera test image as BT.709 luminance in [0, 1], centre crop `SIDE`².
fn scene() -> Array2<f64> {
    let path = format!(
        "{}/../../data/images/camera.png",
        env!("CARGO_MANIFEST_DIR")
    );
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .to_rgb8();
    let (w, h) = img.dimensions();
    let full = Array2::from_shape_fn((h as usize, w as usize), |(i, j)| {
        let p = img.get_pixel(j as u32, i as u32);
        let c = |k: usize| p[k] as f64 / 255.0;
        (0.2126 * c(0) + 0.7152 * c(1) + 0.0722 * c(2)).clamp(0.0, 1.0)
    });
    centre_crop(&full, SIDE, SIDE).0
}

fn camera(precision: Precision) -> StudyCamera {
    StudyCamera::new(
        FocusedLens::new(F_M, N0, FOCUS_M, LAMBDA_M),
        256,
        2.0,
        NoiseModel::new(20_000.0, 3.0, 12, 1).unwrap(),
    )
    .with_precision(precision)
}

/// Nine distances with W20 from +2 to −2 waves at f/2.
fn distances() -> Vec<f64> {
    (0..9)
        .map(|k| {
            let w20_waves = 2.0 - 0.5 * k as f64;
            dof::object_distance_for_w20_m(F_M, N0, FOCUS_M, w20_waves * LAMBDA_M).unwrap()
        })
        .collect()
}

/// The compared designs: (name, pupil, f-number).
fn designs() -> Vec<(&'static str, Pupil, f64)> {
    let w20 = |w: f64| dof::object_distance_for_w20_m(F_M, N0, FOCUS_M, w * LAMBDA_M).unwrap();
    let terms = log_asphere_for_range(F_M, N0, LAMBDA_M, FOCUS_M, w20(2.0), w20(-2.0)).unwrap();
    let log_asphere = terms.into_iter().fold(Pupil::circle(), |p, t| p.with(t));
    let stopped = fft_exact_f_number(&camera(Precision::F64), 256, 4.0);
    vec![
        ("clear", Pupil::circle(), N0),
        ("stopped", Pupil::circle(), stopped),
        ("cubic", square_cubic_pupil(8.0), N0),
        ("log_asphere", log_asphere, N0),
    ]
}

fn bank(precision: Precision, pupil: &Pupil, f_number: f64) -> PsfBank {
    PsfBank::new(
        &camera(precision),
        pupil,
        f_number,
        (SIDE, SIDE),
        &distances(),
        FOCUS_M,
    )
    .unwrap()
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    (a - b).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// max |Δ| / peak of the f64 PSF: below 1e-6, above 1e-12 (f32 taken).
fn check_psf(what: &str, p32: &Array2<f64>, p64: &Array2<f64>) {
    let peak = p64.iter().fold(0.0f64, |m, v| m.max(*v));
    let rel = max_abs_diff(p32, p64) / peak;
    assert!(rel < 1e-6, "{what}: PSF |Δ|/peak = {rel:.3e}");
    assert!(
        rel > 1e-12,
        "{what}: PSF identical to f64, f32 path not taken"
    );
    let sum: f64 = p32.sum();
    assert!((sum - 1.0).abs() < 1e-12, "{what}: f32 PSF sum {sum}");
}

#[test]
fn edof_study_in_f32_matches_f64_on_the_acceptance_case() {
    let scene = scene();
    let noise = camera(Precision::F64).noise;
    for (name, pupil, n) in designs() {
        let b64 = bank(Precision::F64, &pupil, n);
        let b32 = bank(Precision::F32, &pupil, n);
        assert!(b64.fft_grid && b32.fft_grid, "{name}: not on the FFT grid");
        assert_eq!(b32.precision, Precision::F32);
        check_psf(&format!("{name} filter"), &b32.filter_psf, &b64.filter_psf);
        for (e32, e64) in b32.entries.iter().zip(&b64.entries) {
            assert_eq!(e32.0, e64.0);
            check_psf(&format!("{name} at {} m", e64.0), &e32.2, &e64.2);
        }
        let s64 = b64
            .score_images(&scene, &noise, StudyPrior::SceneSpectrum)
            .unwrap();
        let s32 = b32
            .score_images(&scene, &noise, StudyPrior::SceneSpectrum)
            .unwrap();
        for (a, b) in s32.iter().zip(&s64) {
            let d = (a.row.psnr_db - b.row.psnr_db).abs();
            assert!(
                d < 0.01,
                "{name} at {} m: PSNR f32 {} vs f64 {} dB",
                b.row.distance_m,
                a.row.psnr_db,
                b.row.psnr_db
            );
            let img = max_abs_diff(&a.restored, &b.restored);
            assert!(img > 1e-12, "{name}: restored image identical to f64");
            // observed: ΔPSNR ≤ 1.5e-3 dB, ΔSSIM ≤ 3.5e-4 (a few Poisson
            // draws flip where the f32 blur moves the mean)
            let ds = (a.row.ssim - b.row.ssim).abs();
            assert!(
                ds < 1e-3,
                "{name}: SSIM f32 {} vs f64 {}",
                a.row.ssim,
                b.row.ssim
            );
        }
    }
}

#[test]
fn power_law_prior_in_f32_matches_f64() {
    let scene = scene();
    let noise = camera(Precision::F64).noise;
    let (b64, b32) = (
        bank(Precision::F64, &Pupil::circle(), N0),
        bank(Precision::F32, &Pupil::circle(), N0),
    );
    let p64 = b64
        .psnr_at(&scene, &noise, StudyPrior::FitPowerLaw)
        .unwrap();
    let p32 = b32
        .psnr_at(&scene, &noise, StudyPrior::FitPowerLaw)
        .unwrap();
    for (a, b) in p32.iter().zip(&p64) {
        assert!((a - b).abs() < 0.01, "PSNR f32 {a} vs f64 {b} dB");
    }
}

#[test]
fn default_camera_precision_is_f64() {
    let c = StudyCamera::new(
        FocusedLens::new(F_M, N0, FOCUS_M, LAMBDA_M),
        64,
        2.0,
        NoiseModel::new(20_000.0, 3.0, 12, 1).unwrap(),
    );
    assert_eq!(c.precision, Precision::F64);
}
