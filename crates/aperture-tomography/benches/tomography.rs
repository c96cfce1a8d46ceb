//! Tomography benches: the Radon transform and FBP of a 400² image at 400
//! angles, and ten SART sweeps on 160² at 160 angles (the problems of the
//! scikit-image side, `bench/peers_tomography.py`).

use aperture_tomography::{fbp, radon, sart::Sart, Angles, Filter};
use criterion::{criterion_group, criterion_main, Criterion};
use ndarray::Array2;
use std::hint::black_box;

/// A centred disc with an off-centre inclusion, zero outside the inscribed circle.
fn phantom(n: usize) -> Array2<f64> {
    let c = (n / 2) as f64;
    Array2::from_shape_fn((n, n), |(i, j)| {
        let (y, x) = (i as f64 - c, j as f64 - c);
        let r = n as f64;
        let mut v = if x * x + y * y < (0.4 * r).powi(2) {
            0.5
        } else {
            0.0
        };
        if (x - 0.1 * r).powi(2) + (y + 0.05 * r).powi(2) < (0.08 * r).powi(2) {
            v += 0.4;
        }
        v
    })
}

fn benches(c: &mut Criterion) {
    let img = phantom(400);
    let angles = Angles::grid(0.0, 180.0, 400).unwrap();
    let sino = radon::forward(&img, &angles).unwrap();
    let mut g = c.benchmark_group("tomography");
    g.sample_size(10);
    g.bench_function("radon_400_400", |b| {
        b.iter(|| radon::forward(black_box(&img), &angles).unwrap())
    });
    // the same at full support (non-zero up to the inscribed circle), where
    // the forward projection can skip no samples inside the disc
    let full = Array2::from_shape_fn((400, 400), |(i, j)| {
        let (y, x) = (i as f64 - 200.0, j as f64 - 200.0);
        if x * x + y * y < 199.0 * 199.0 {
            1.0 + 0.001 * x
        } else {
            0.0
        }
    });
    g.bench_function("radon_400_400_full_disc", |b| {
        b.iter(|| radon::forward(black_box(&full), &angles).unwrap())
    });
    g.bench_function("fbp_400_400", |b| {
        b.iter(|| fbp::reconstruct(black_box(&sino), &angles, Filter::Ramp).unwrap())
    });
    let small = phantom(160);
    let a160 = Angles::grid(0.0, 180.0, 160).unwrap();
    let s160 = radon::forward(&small, &a160).unwrap();
    let sart = Sart {
        iterations: 10,
        ..Sart::default()
    };
    g.bench_function("sart10_160", |b| {
        b.iter(|| sart.run(black_box(&s160), &a160, None).unwrap())
    });
    g.finish();
}

criterion_group!(tomography, benches);
criterion_main!(tomography);
