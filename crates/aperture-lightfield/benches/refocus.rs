//! Refocusing a 4×4 array of 256² frames to a 32-plane focal stack.

use aperture_lightfield::{focal_stack, LensletArray};
use criterion::{criterion_group, criterion_main, Criterion};
use ndarray::Array2;

fn bench(c: &mut Criterion) {
    let array = LensletArray::new(4, 2.5e-3, 5e-3, 1.65e-6, true).unwrap();
    let frames: Vec<Array2<f64>> = (0..16)
        .map(|k| {
            Array2::from_shape_fn((256, 256), |(i, j)| {
                ((i * 7 + j * 13 + k * 5) % 17) as f64 / 17.0
            })
        })
        .collect();
    let depths: Vec<f64> = (0..32).map(|i| 2.0 + 0.1 * i as f64).collect();
    c.bench_function("lightfield refocus 4x4 of 256^2 to 32 planes", |b| {
        b.iter(|| focal_stack(&array, &frames, &depths).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
