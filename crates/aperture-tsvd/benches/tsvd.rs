//! Benchmark of the truncated SVD (Hansen, BIT 27, 1987): the thin SVD of the 2025 × 2500
//! point-scan matrix of a 3×3 array (50×50 object, 15×15 sub-images of
//! 3-pixel boxes, Gaussian blur σ = 1 object pixel, zero boundary), set
//! beside `numpy.linalg.svd(full_matrices=False)` by
//! `bench/compare.sh --suite superres` (the Python side,
//! `bench/peers_registration.py`, builds the same matrix).
//!
//! - `s3_svd_2025x2500`: `Tsvd::new(&h)` (copy into faer, thin SVD, copy
//!   out), faer's own threading over all cores.
//! - `s3_characterise_50x50`: building `H` by the point-source scan (2500
//!   applications of the forward model, rayon), no Python counterpart.

use aperture_tsvd::array_model::{Boundary, ShiftBoxArray};
use aperture_tsvd::{characterise, Tsvd};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use std::hint::black_box;
use std::time::Duration;

fn tsvd(c: &mut Criterion) {
    let model = ShiftBoxArray::three_by_three(50, 15, 1.0, Boundary::Zero).expect("model");
    let scan = || characterise(model.object_shape(), model.n_out(), |o| model.apply(o)).unwrap();
    let h = scan();
    assert_eq!(h.dim(), (2025, 2500));
    let t = Tsvd::new(&h).expect("svd");
    // printed for comparison with the peer script's notes (same matrix)
    eprintln!("tsvd bench: {}", t.report());

    let mut g = c.benchmark_group("tsvd");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20));
    g.bench_function("s3_svd_2025x2500", |b| {
        b.iter(|| black_box(Tsvd::new(black_box(&h)).unwrap()))
    });
    g.measurement_time(Duration::from_secs(5));
    g.bench_function("s3_characterise_50x50", |b| b.iter(|| black_box(scan())));
    g.finish();
}

criterion_group!(benches, tsvd);
criterion_main!(benches);
