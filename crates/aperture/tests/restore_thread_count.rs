//! Restoration gives the same bits whatever the thread count: every parallel
//! sum (the prior's ring averages, spectrum energies, residuals, the TV
//! objective) adds fixed blocks in block order, where rayon's own `sum` and
//! `reduce` would associate as the work happens to split.

use aperture::restore::{
    convolve_periodic, Deconvolver, NoiseLevel, RadialSpectrum, RestoreReport, RichardsonLucy,
    SignalPrior, TotalVariation, Wiener,
};
use ndarray::Array2;

/// A 300 × 260 scene with edges and texture (not square, not a power of 2).
fn scene() -> Array2<f64> {
    Array2::from_shape_fn((300, 260), |(i, j)| {
        let (x, y) = (j as f64, i as f64);
        0.5 + 0.2 * (x / 7.0).sin() * (y / 11.0).cos()
            + if (i / 37 + j / 29) % 2 == 0 { 0.2 } else { 0.0 }
    })
}

/// A 15 × 15 Gaussian-like PSF, unit sum.
fn psf() -> Array2<f64> {
    let p = Array2::from_shape_fn((15, 15), |(i, j)| {
        let (dx, dy) = (i as f64 - 7.0, j as f64 - 7.0);
        (-(dx * dx + dy * dy) / 8.0).exp()
    });
    let s = p.sum();
    p / s
}

/// Output image bits and report numbers of every restorer, on `threads` threads.
fn run_all(threads: usize) -> Vec<(Vec<u64>, Vec<u64>)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let truth = scene();
        let h = psf();
        let y = convolve_periodic(&truth, &h).expect("blur");
        let spectrum = RadialSpectrum::measure(&truth).expect("spectrum");
        let methods: Vec<Box<dyn Deconvolver>> = vec![
            Box::new(Wiener::flat(1e-3)),
            Box::new(Wiener::new(
                SignalPrior::FitPowerLaw,
                NoiseLevel::Variance(1e-5),
            )),
            Box::new(Wiener::new(
                SignalPrior::Spectrum(spectrum),
                NoiseLevel::Variance(1e-5),
            )),
            Box::new(RichardsonLucy::new(8)),
            Box::new(TotalVariation::new(0.01, 12)),
        ];
        methods
            .iter()
            .map(|m| {
                let (x, report): (Array2<f64>, RestoreReport) = m.restore(&y, &h).expect("restore");
                let mut numbers = vec![report.residual.to_bits()];
                numbers.extend(report.objective.iter().map(|v| v.to_bits()));
                (x.iter().map(|v| v.to_bits()).collect(), numbers)
            })
            .collect()
    })
}

#[test]
fn every_restorer_gives_the_same_bits_on_1_2_and_3_threads() {
    let one = run_all(1);
    for threads in [2, 3] {
        let other = run_all(threads);
        for (k, (a, b)) in one.iter().zip(&other).enumerate() {
            assert!(a.0 == b.0, "method {k}: image differs on {threads} threads");
            assert!(
                a.1 == b.1,
                "method {k}: report differs on {threads} threads"
            );
        }
    }
}
