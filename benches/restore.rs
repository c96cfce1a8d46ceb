//! Benchmarks of the issue-3 §8 restoration and image-formation workloads,
//! set beside scikit-image and a numpy/scipy reference by `bench/compare.sh`
//! (the Python side is `bench/peers_restore.py`, which builds the same inputs).
//!
//! Inputs (built once, not timed): a deterministic synthetic scene (sines plus
//! a 128-pixel checkerboard, see [`scene`]) blurred by periodic convolution
//! with the 128² PSF of a circular pupil, 64 samples across, Q = 2, with one
//! wave of defocus.
//!
//! - `wiener_2048`: the flat noise-to-signal Wiener filter `H*/(|H|² + K)`,
//!   K = 1e-3, on 2048².
//! - `wiener_prior_2048`: our default kind of Wiener filter, with the signal
//!   power law fitted from the measured image (`SignalPrior::FitPowerLaw`).
//! - `wiener_prior_2048_cached`: the same filter with the prior fitted once
//!   per scene (`Wiener::prepare_for_scene`, not timed) and one frame
//!   restored with it (`PreparedWiener::restore`): the cost per frame of a
//!   scene's many frames.
//! - `wiener_2048_f32`, `wiener_prior_2048_cached_f32`: those with the
//!   transforms in f32 (`Precision::F32`; images in and out in f64).
//! - `rl50_1024`: 50 Richardson–Lucy iterations on 1024².
//! - `layers16_1024`: a 1024² scene split into 16 depth layers (block labels,
//!   see [`depth_label`]); each masked layer `mask_l·image` is convolved with
//!   its own PSF (W20 = linspace(−2, 2, 16) waves, zero-padded linear
//!   convolution, `'same'` crop) and the results are summed, by
//!   `ConvolutionSum::add_masked` (the layer spectra times the PSF spectra
//!   are summed before one inverse FFT). Everything is timed: the plan, the
//!   mask products, the 16 PSF transforms, the 16 layer transforms and the
//!   inverse, the same work as the peers' 16 × `fftconvolve(mask·image, psf)`.
//!   `layers16_1024_separate` is the same sum by 16 separate
//!   `fft_convolve_same` calls (one inverse FFT per layer), shown beside it.
//! - FFT floors (`fft_floor_rfft2_{1024,1152,2048}`): one forward and one
//!   inverse real 2D FFT of that size with the same planned transforms
//!   (`aperture::fft::real2::Rfft2`), buffers made outside the loop.
//!   `wiener_2048` does about one such pair plus the PSF's transform;
//!   `rl50_1024` does 100 pairs of 1024²; `layers16_1024` does 16 forward
//!   transforms of 1152² (the padded grid) plus one inverse, about 8.5 pairs,
//!   plus the 16 PSF transforms.

use aperture::fft::real2::Rfft2;
use aperture::fft::Precision;
use aperture::imaging::formation::Edges;
use aperture::imaging::{fft_convolve_same, ConvolutionSum};
use aperture::psf::system_psf;
use aperture::pupil::{PhaseTerm, Pupil};
use aperture::restore::{
    convolve_periodic, Deconvolver, NoiseLevel, RichardsonLucy, SignalPrior, Wiener,
};
use aperture::system::System;
use aperture::through_focus::linspace;
use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, SamplingMode};
use ndarray::Array2;
use std::hint::black_box;
use std::time::Duration;

#[path = "bench_scene.rs"]
mod bench_scene;
use bench_scene::scene;

/// Depth layer (0..16) of pixel `(i, j)`: 64-pixel blocks labelled
/// `(i/64 + 3·(j/64)) mod 16`, as in `bench/peers_restore.py`.
fn depth_label(i: usize, j: usize) -> usize {
    (i / 64 + 3 * (j / 64)) % 16
}

/// The 128² unit-sum PSF of a circular pupil (64 samples, Q = 2) with
/// `base_w20` waves of defocus in the pupil and `extra_w20` more at evaluation.
fn defocus_psf(base_w20: f64, extra_w20: f64) -> Array2<f64> {
    let pupil = if base_w20 == 0.0 {
        Pupil::circle()
    } else {
        Pupil::circle().with(PhaseTerm::Defocus {
            w20_waves: base_w20,
        })
    };
    let system = System::new(550e-9, 0.05, 2.0, pupil, 64, 2.0);
    let psf = system_psf(&system, extra_w20).expect("defocus PSF").data;
    assert_eq!(psf.dim(), (128, 128));
    psf
}

fn wiener(g: &mut BenchmarkGroup<'_, WallTime>, psf: &Array2<f64>) {
    let measured = convolve_periodic(&scene(2048), psf).expect("blur");
    let flat = Wiener::flat(1e-3);
    let prior = Wiener::new(SignalPrior::FitPowerLaw, NoiseLevel::Variance(1e-6));
    // fail here, not inside the timing loop, if a filter rejects the input
    flat.restore(&measured, psf).expect("flat Wiener");
    prior.restore(&measured, psf).expect("prior Wiener");
    g.bench_function("wiener_2048", |b| {
        b.iter(|| black_box(flat.restore(black_box(&measured), psf).unwrap()))
    });
    g.bench_function("wiener_prior_2048", |b| {
        b.iter(|| black_box(prior.restore(black_box(&measured), psf).unwrap()))
    });
    // the prior fitted once per scene (not timed), one frame restored with it
    let cached = prior
        .prepare_for_scene(psf, &measured)
        .expect("scene prior");
    g.bench_function("wiener_prior_2048_cached", |b| {
        b.iter(|| black_box(cached.restore(black_box(&measured)).unwrap()))
    });
    let flat32 = flat.clone().precision(Precision::F32);
    g.bench_function("wiener_2048_f32", |b| {
        b.iter(|| black_box(flat32.restore(black_box(&measured), psf).unwrap()))
    });
    let cached32 = prior
        .clone()
        .precision(Precision::F32)
        .prepare_for_scene(psf, &measured)
        .expect("scene prior f32");
    g.bench_function("wiener_prior_2048_cached_f32", |b| {
        b.iter(|| black_box(cached32.restore(black_box(&measured)).unwrap()))
    });
}

fn rl50(g: &mut BenchmarkGroup<'_, WallTime>, psf: &Array2<f64>) {
    let measured = convolve_periodic(&scene(1024), psf).expect("blur");
    let rl = RichardsonLucy::new(50);
    g.bench_function("rl50_1024", |b| {
        b.iter(|| black_box(rl.restore(black_box(&measured), psf).unwrap()))
    });
}

fn layers16(g: &mut BenchmarkGroup<'_, WallTime>) {
    let n = 1024;
    let image = scene(n);
    let psfs: Vec<Array2<f64>> = linspace(-2.0, 2.0, 16)
        .iter()
        .map(|w| defocus_psf(0.0, *w))
        .collect();
    let masks: Vec<Array2<f64>> = (0..16)
        .map(|l| {
            Array2::from_shape_fn(
                (n, n),
                |(i, j)| {
                    if depth_label(i, j) == l {
                        1.0
                    } else {
                        0.0
                    }
                },
            )
        })
        .collect();
    g.bench_function("layers16_1024", |b| {
        b.iter(|| {
            let mut sum = ConvolutionSum::new((n, n), (128, 128), Edges::Zero).unwrap();
            for (mask, psf) in masks.iter().zip(&psfs) {
                sum.add_masked(black_box(&image), mask, psf).unwrap();
            }
            black_box(sum.finish())
        })
    });
    g.bench_function("layers16_1024_separate", |b| {
        b.iter(|| {
            let mut sum = Array2::<f64>::zeros((n, n));
            for (mask, psf) in masks.iter().zip(&psfs) {
                let layer = &image * mask;
                sum += &fft_convolve_same(&layer, psf).unwrap();
            }
            black_box(sum)
        })
    });
}

/// The bare forward + inverse real 2D FFT of an `n × n` image.
fn fft_floor(g: &mut BenchmarkGroup<'_, WallTime>, n: usize) {
    let img: Vec<f64> = scene(n).iter().copied().collect();
    let mut fft = Rfft2::new(n, n);
    let mut spec = fft.spectrum();
    let mut out = vec![0.0; n * n];
    g.bench_function(format!("fft_floor_rfft2_{n}"), |b| {
        b.iter(|| {
            fft.forward(black_box(&img), &mut spec);
            fft.inverse(&mut spec, &mut out);
            black_box(out[0])
        })
    });
}

fn restore(c: &mut Criterion) {
    let mut g = c.benchmark_group("restore");
    // every benchmark here takes 0.1 s or more per call: flat sampling (the same
    // iteration count in each sample) keeps the whole group near 1½ minutes
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4));
    let psf = defocus_psf(1.0, 0.0);
    wiener(&mut g, &psf);
    rl50(&mut g, &psf);
    layers16(&mut g);
    for n in [1024, 1152, 2048] {
        fft_floor(&mut g, n);
    }
    g.finish();
}

criterion_group!(benches, restore);
criterion_main!(benches);
