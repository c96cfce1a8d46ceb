//! The superresolution solvers give the same bits whatever the thread
//! count: their dot products and residuals add fixed blocks in order
//! (`aperture::ordered`), where rayon's `sum` would associate as the work
//! happens to split.

use aperture::superres::{simulate, Lambda, LeastSquares, TomboDesign};
use ndarray::Array2;

/// Bits of the Tikhonov and TV reconstructions (image, residual, iterations)
/// of a small noisy 2×2 TOMBO capture, on `threads` threads.
fn solve_on(threads: usize) -> Vec<Vec<u64>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let scene = Array2::from_shape_fn((192, 192), |(i, j)| {
            let (x, y) = (j as f64, i as f64);
            0.5 + 0.3 * (x / 5.0).sin() * (y / 9.0).cos()
                + if (i / 23 + j / 17) % 2 == 0 {
                    0.15
                } else {
                    0.0
                }
        });
        let design = TomboDesign {
            apertures_per_axis: 2,
            magnification: 0.5,
            lowres: (96, 96),
            cutoff_cyc_per_lowres_px: None,
            fill_factor: 1.0,
            snr_db: Some(40.0),
            seed: 3,
        };
        let cap = simulate(&design, &scene).expect("capture");
        [
            LeastSquares::tikhonov(Lambda::Fixed(1e-3)),
            LeastSquares::total_variation(Lambda::Fixed(1e-3)),
        ]
        .iter()
        .map(|ls| {
            let mut op = cap.operator().expect("operator");
            let (x, rep) = ls.solve(&mut op, &cap.frames).expect("solve");
            let mut bits: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
            bits.push(rep.residual.to_bits());
            bits.push(rep.iterations as u64);
            bits
        })
        .collect()
    })
}

#[test]
fn cg_reconstructions_are_the_same_on_one_two_and_three_threads() {
    let one = solve_on(1);
    for t in [2, 3] {
        let other = solve_on(t);
        for (k, (a, b)) in one.iter().zip(&other).enumerate() {
            let differ = a.iter().zip(b).filter(|(x, y)| x != y).count();
            assert_eq!(
                differ, 0,
                "solver {k}: {differ} values differ on {t} threads"
            );
        }
    }
}
