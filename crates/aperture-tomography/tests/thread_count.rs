//! CGLS and SIRT give the same bits whatever the thread count: their dot
//! products add fixed blocks in order (`aperture::ordered`).

use aperture_tomography::{radon, Angles, Method, Solver};
use ndarray::Array2;

fn reconstruct_on(threads: usize) -> Vec<Vec<u64>> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
        .install(|| {
            let n = 96;
            let c = n as f64 / 2.0;
            let image = Array2::from_shape_fn((n, n), |(i, j)| {
                let (x, y) = (j as f64 - c, i as f64 - c);
                let r2 = x * x + 1.5 * y * y;
                let disc = if r2 < 900.0 { 1.0 } else { 0.0 };
                let bar = if (x - 8.0).abs() < 6.0 && y.abs() < 10.0 {
                    0.5
                } else {
                    0.0
                };
                disc + bar
            });
            let angles = Angles::grid(0.0, 180.0, 90).expect("angles");
            let sino = radon::forward(&image, &angles).expect("sinogram");
            [Method::Cgls, Method::Sirt]
                .iter()
                .map(|m| {
                    let r = Solver::new(*m).run(&sino, &angles).expect("reconstruct");
                    r.image.iter().map(|v| v.to_bits()).collect()
                })
                .collect()
        })
}

#[test]
fn cgls_and_sirt_are_the_same_on_one_two_and_three_threads() {
    let one = reconstruct_on(1);
    for t in [2, 3] {
        for (k, (a, b)) in one.iter().zip(&reconstruct_on(t)).enumerate() {
            let differ = a.iter().zip(b).filter(|(x, y)| x != y).count();
            assert_eq!(
                differ, 0,
                "method {k}: {differ} pixels differ on {t} threads"
            );
        }
    }
}
