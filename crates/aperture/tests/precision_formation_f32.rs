//! Image formation from depth layers in f32 ([`FormationOptions::precision`])
//! against f64: the camera image (data/images/camera.png, luminance, centre
//! crop 256²) over a depth map of three regions (near, in focus, far at
//! W20 = +1.5, 0, −1.5 waves; f/2, 50 mm, focused at 2 m), blurred by the
//! defocus PSFs of a 64-sample pupil at Q = 2, with and without
//! occlusion, periodic and zero edges; a stack of planes; and the EDOF
//! study's depth-map score.
//!
//! Stated accuracy: the f32 image within 1e-6 of the f64 image's peak;
//! restored PSNR within 0.01 dB. Each check also requires a difference
//! above 1e-12 from f64, so that it fails if the f32 path is not taken.

use aperture::dof;
use aperture::edof::study::{PsfBank, StudyCamera, StudyPrior};
use aperture::fft::Precision;
use aperture::imaging::centre_crop;
use aperture::imaging::formation::{
    form_from_depth_map, form_from_planes, DepthPlane, Edges, FocusedLens, FormationOptions,
    LayerSpec,
};
use aperture::imaging::{fft_convolve_same, fft_convolve_same_in, ConvolutionSum};
use aperture::noise::NoiseModel;
use aperture::psf::system_psf;
use aperture::pupil::{PhaseTerm, Pupil};
use aperture::system::System;
use aperture::Result;
use ndarray::Array2;

const F_M: f64 = 0.05;
const N0: f64 = 2.0;
const LAMBDA_M: f64 = 550e-9;
const FOCUS_M: f64 = 2.0;
/// Scene spacing of the PSFs below: λ·N/Q.
const DX_M: f64 = LAMBDA_M * N0 / 2.0;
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

fn lens() -> FocusedLens {
    FocusedLens::new(F_M, N0, FOCUS_M, LAMBDA_M)
}

fn z_for(w20_waves: f64) -> f64 {
    dof::object_distance_for_w20_m(F_M, N0, FOCUS_M, w20_waves * LAMBDA_M).unwrap()
}

/// Three depth regions: a near disc, a far right half, the rest in focus.
fn depth() -> Array2<f64> {
    let c = SIDE as f64 / 2.0;
    Array2::from_shape_fn((SIDE, SIDE), |(i, j)| {
        let (y, x) = (i as f64 - c, j as f64 - 0.3 * SIDE as f64);
        if x * x + y * y < (0.2 * SIDE as f64).powi(2) {
            z_for(1.5)
        } else if j > SIDE / 2 {
            z_for(-1.5)
        } else {
            FOCUS_M
        }
    })
}

/// 128² defocused PSF (64 pupil samples, Q = 2), unit sum.
fn psf(w20_waves: f64) -> Result<Array2<f64>> {
    let pupil = Pupil::circle().with(PhaseTerm::Defocus { w20_waves });
    Ok(system_psf(&System::new(LAMBDA_M, F_M, N0, pupil, 64, 2.0), 0.0)?.data)
}

fn max_abs_diff(a: &Array2<f64>, b: &Array2<f64>) -> f64 {
    (a - b).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// max |Δ| / peak of the f64 image: below 1e-6, above 1e-12 (f32 taken).
fn check_image(what: &str, a32: &Array2<f64>, a64: &Array2<f64>) {
    let peak = a64.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rel = max_abs_diff(a32, a64) / peak;
    assert!(rel < 1e-6, "{what}: |Δ|/peak = {rel:.3e}");
    assert!(rel > 1e-12, "{what}: identical to f64, f32 path not taken");
}

fn options(occlusion: bool, edges: Edges, precision: Precision) -> FormationOptions {
    FormationOptions {
        occlusion,
        edges,
        precision,
        ..FormationOptions::default()
    }
}

#[test]
fn depth_map_formation_in_f32_matches_f64() {
    let (image, z) = (scene(), depth());
    let spec = LayerSpec::EvenDiopters { count: 5 };
    for occlusion in [false, true] {
        for edges in [Edges::Periodic, Edges::Zero] {
            let form = |p| {
                form_from_depth_map(
                    &image,
                    &z,
                    DX_M,
                    &lens(),
                    &spec,
                    &options(occlusion, edges, p),
                    &psf,
                )
                .unwrap()
            };
            let (f64_image, f32_image) = (form(Precision::F64), form(Precision::F32));
            let what = format!("occlusion {occlusion}, {edges:?}");
            check_image(&what, &f32_image.blurred, &f64_image.blurred);
            assert_eq!(f32_image.layer_index, f64_image.layer_index, "{what}");
        }
    }
}

#[test]
fn plane_stack_formation_in_f32_matches_f64() {
    let image = scene();
    let half = Array2::from_shape_fn((SIDE, SIDE), |(_, j)| if j < SIDE / 2 { 1.0 } else { 0.0 });
    let planes = vec![
        DepthPlane {
            distance_m: z_for(-1.0),
            radiance: image.clone(),
            alpha: Array2::ones((SIDE, SIDE)),
        },
        DepthPlane {
            distance_m: z_for(1.0),
            radiance: image.mapv(|v| 1.0 - v),
            alpha: half,
        },
    ];
    for occlusion in [false, true] {
        let form = |p| {
            form_from_planes(
                &planes,
                DX_M,
                &lens(),
                &options(occlusion, Edges::Periodic, p),
                &psf,
            )
            .unwrap()
        };
        let what = format!("planes, occlusion {occlusion}");
        check_image(
            &what,
            &form(Precision::F32).blurred,
            &form(Precision::F64).blurred,
        );
    }
}

#[test]
fn convolutions_in_f32_match_f64() {
    let image = scene();
    let k = psf(0.7).unwrap();
    let same64 = fft_convolve_same(&image, &k).unwrap();
    let same32 = fft_convolve_same_in(&image, &k, Precision::F32).unwrap();
    check_image("fft_convolve_same", &same32, &same64);
    // the f64 path of the generic sum is the default one bit for bit
    let mut a = ConvolutionSum::new(image.dim(), k.dim(), Edges::Periodic).unwrap();
    let mut b = ConvolutionSum::<f64>::new_in(image.dim(), k.dim(), Edges::Periodic).unwrap();
    let mut c = ConvolutionSum::<f32>::new_in(image.dim(), k.dim(), Edges::Periodic).unwrap();
    for s in [&mut a, &mut b] {
        s.add(&image, &k).unwrap();
    }
    c.add(&image, &k).unwrap();
    let (ra, rb, rc) = (a.finish(), b.finish(), c.finish());
    assert_eq!(ra, rb);
    check_image("ConvolutionSum<f32>", &rc, &ra);
}

#[test]
fn edof_depth_score_in_f32_matches_f64() {
    let (image, z) = (scene(), depth());
    let distances: Vec<f64> = [1.5, 0.0, -1.5].iter().map(|&w| z_for(w)).collect();
    let score = |p: Precision| {
        let camera = StudyCamera::new(
            lens(),
            128,
            2.0,
            NoiseModel::new(20_000.0, 3.0, 12, 1).unwrap(),
        )
        .with_precision(p);
        let bank = PsfBank::new(
            &camera,
            &Pupil::circle(),
            N0,
            image.dim(),
            &distances,
            FOCUS_M,
        )
        .unwrap();
        bank.score_depth_map(
            &camera,
            &image,
            &z,
            &camera.noise,
            StudyPrior::SceneSpectrum,
        )
        .unwrap()
    };
    let (s64, s32) = (score(Precision::F64), score(Precision::F32));
    assert!((s32.psnr_db - s64.psnr_db).abs() < 0.01);
    assert!(max_abs_diff(&s32.restored, &s64.restored) > 1e-12);
    assert_eq!(s32.layers.len(), s64.layers.len());
    for (a, b) in s32.layers.iter().zip(&s64.layers) {
        assert_eq!(a.pixels, b.pixels);
        let d = (a.row.psnr_db - b.row.psnr_db).abs();
        assert!(d < 0.01, "layer at {} m: ΔPSNR {d} dB", b.row.distance_m);
    }
}
