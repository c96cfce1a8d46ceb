//! The f32 transform path of restoration (Wiener, flat and with the fitted
//! prior, per call and cached per scene; Richardson–Lucy; total variation) and of the
//! periodic forward model, against the f64 path, on the acceptance cases:
//! the camera image (data/images/camera.png, 512², luminance) blurred by a
//! defocus PSF (circle, 64 samples, Q = 2, one wave of W20) and by a cubic
//! PSF (square pupil, α = 5 waves), with seeded white noise.
//!
//! Stated accuracy: restored PSNR in f32 within 0.01 dB of f64; the f32
//! blur within 1e-6 of the f64 peak. Each check also requires a difference
//! above 1e-12 from f64, so that it fails if the f32 path is not taken.

use aperture::fft::Precision;
use aperture::psf::system_psf;
use aperture::pupil::{Aperture, PhaseTerm, Pupil};
use aperture::restore::{
    convolve_periodic, convolve_periodic_in, psnr, Boundary, Deconvolver, NoiseLevel,
    RichardsonLucy, SignalPrior, TotalVariation, Wiener,
};
use aperture::system::System;
use ndarray::Array2;

/// The camera test image as BT.709 luminance in [0, 1].
fn camera() -> Array2<f64> {
    let path = format!(
        "{}/../../data/images/camera.png",
        env!("CARGO_MANIFEST_DIR")
    );
    let img = image::open(&path)
        .unwrap_or_else(|e| panic!("{path}: {e}"))
        .to_luma8();
    let (w, h) = img.dimensions();
    Array2::from_shape_fn((h as usize, w as usize), |(i, j)| {
        img.get_pixel(j as u32, i as u32)[0] as f64 / 255.0
    })
}

fn psfs() -> Vec<(&'static str, Array2<f64>)> {
    let defocus = Pupil::circle().with(PhaseTerm::Defocus { w20_waves: 1.0 });
    let cubic = Pupil {
        aperture: Aperture::Square,
        phase: vec![PhaseTerm::Cubic {
            alpha_waves: 5.0,
            beta_waves: 0.0,
        }],
    };
    [("defocus", defocus), ("cubic", cubic)]
        .into_iter()
        .map(|(name, pupil)| {
            let s = System::new(550e-9, 0.05, 2.0, pupil, 64, 2.0);
            (name, system_psf(&s, 0.0).expect("psf").data)
        })
        .collect()
}

/// `truth ⊛ psf` (f64) plus seeded uniform noise of standard deviation `sigma`.
fn measure(truth: &Array2<f64>, psf: &Array2<f64>, sigma: f64) -> Array2<f64> {
    let mut s = 0x5eed_u64;
    let mut y = convolve_periodic(truth, psf).unwrap();
    y.mapv_inplace(|v| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        v + sigma * 12f64.sqrt() * u
    });
    y
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    (a - b).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// PSNR of the f32 and the f64 restoration against `truth`: |Δ| < 0.01 dB,
/// and the two images differ (above 1e-12) so the f32 path was taken.
fn check(what: &str, r32: &Array2<f64>, r64: &Array2<f64>, truth: &Array2<f64>) {
    let (p32, p64) = (
        psnr(r32, truth, 1.0).unwrap(),
        psnr(r64, truth, 1.0).unwrap(),
    );
    let d = max_abs_diff(r32, r64);
    assert!(
        r32.iter().all(|v| v.is_finite()),
        "{what}: non-finite f32 output"
    );
    assert!(
        (p32 - p64).abs() < 0.01,
        "{what}: PSNR f32 {p32} dB, f64 {p64} dB"
    );
    assert!(
        d > 1e-12,
        "{what}: f32 identical to f64 ({d:e}): f32 path not taken"
    );
}

#[test]
fn blur_in_f32_is_within_1e6_of_the_f64_peak() {
    let truth = camera();
    for (name, psf) in psfs() {
        let b64 = convolve_periodic_in(&truth, &psf, Precision::F64).unwrap();
        let b32 = convolve_periodic_in(&truth, &psf, Precision::F32).unwrap();
        assert_eq!(b64, convolve_periodic(&truth, &psf).unwrap());
        let peak = b64.iter().cloned().fold(0.0, f64::max);
        let e = max_abs_diff(&b32, &b64) / peak;
        assert!(e < 1e-6, "{name}: f32 blur max|Δ|/peak = {e:e}");
        assert!(e > 1e-12, "{name}: f32 blur identical to f64 ({e:e})");
    }
}

#[test]
fn wiener_in_f32_restores_within_001_db_of_f64() {
    let truth = camera();
    for (name, psf) in psfs() {
        let y = measure(&truth, &psf, 1e-3);
        let filters = [
            ("flat", Wiener::flat(1e-3)),
            (
                "prior",
                Wiener::new(SignalPrior::FitPowerLaw, NoiseLevel::Variance(1e-6)),
            ),
        ];
        for (kind, w) in filters {
            let (r64, _) = w.restore(&y, &psf).unwrap();
            let w32 = w.clone().precision(Precision::F32);
            let (r32, _) = w32.restore(&y, &psf).unwrap();
            check(&format!("{name} {kind}"), &r32, &r64, &truth);
            // cached per scene: the same filter as the per-call one
            let cached = w32.prepare_for_scene(&psf, &y).unwrap();
            let (c32, _) = cached.restore(&y).unwrap();
            check(&format!("{name} {kind} cached"), &c32, &r64, &truth);
            assert!(
                max_abs_diff(&c32, &r32) < 1e-5,
                "{name} {kind}: cached vs per call"
            );
        }
    }
}

#[test]
fn richardson_lucy_in_f32_restores_within_001_db_of_f64() {
    let truth = camera();
    for (name, psf) in psfs() {
        let y = measure(&truth, &psf, 1e-3).mapv(|v| v.max(0.0));
        let rl = RichardsonLucy::new(20);
        let (r64, _) = rl.restore(&y, &psf).unwrap();
        let (r32, _) = rl.precision(Precision::F32).restore(&y, &psf).unwrap();
        check(&format!("{name} RL"), &r32, &r64, &truth);
    }
}

#[test]
fn total_variation_in_f32_restores_within_001_db_of_f64() {
    let truth = camera();
    for (name, psf) in psfs() {
        let y = measure(&truth, &psf, 1e-3);
        for boundary in [Boundary::Periodic, Boundary::Mirror] {
            // 60 Chambolle–Pock iterations at λ ≈ σ: the rounding of the f32
            // transforms enters every iterate
            let tv = TotalVariation::new(1e-3, 60).boundary(boundary);
            let (r64, rep64) = tv.restore(&y, &psf).unwrap();
            let (r32, rep32) = tv.precision(Precision::F32).restore(&y, &psf).unwrap();
            let what = format!("{name} TV {boundary:?}");
            check(&what, &r32, &r64, &truth);
            // the objective (sums in f64) follows the f64 run's
            let (o32, o64) = (
                rep32.objective.last().unwrap(),
                rep64.objective.last().unwrap(),
            );
            assert!(
                (o32 - o64).abs() < 1e-4 * o64,
                "{what}: objective {o32} vs {o64}"
            );
        }
    }
}
