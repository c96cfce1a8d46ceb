//! Benchmark of issue 4 §6 "CG reconstruction of a 4×4 capture to 1024²",
//! set beside a numpy/scipy CG on the same operator by `bench/peers_superres.py`
//! (workload S2, `cg_1024`).
//!
//! Inputs (built once, not timed): the synthetic 1024² scene of
//! `benches/restore.rs` (sines plus a 128-pixel checkerboard), captured by the
//! acceptance TOMBO design ([`TomboDesign::acceptance`]): 4×4 sub-imagers at
//! M = 0.25 on the quarter-pixel grid, diffraction-limited optics with cutoff
//! 1.5 cycles per low-resolution pixel, box pixels, 40 dB, seed 1; 16 frames
//! of 256². The operator (plans, OTF, shift factors) is built untimed.
//!
//! Timed: `LeastSquares::solve` with Tikhonov, λ = 1e-3 fixed, exactly 30
//! CG iterations (tolerance 0): `Aᵀy`, the start `(r²/K)·Aᵀy`, 30 iterations
//! of `(AᵀA + λLᵀL)·p`, and the final data residual.
//!
//! Also timed, `estimate_noise_16x256`: the noise estimate of the same 16
//! frames (not a peer workload), and the stages of the reconstruction alone
//! (issue 16 §1, the per-stage profile): `tombo_apply_1024` (one `A·x`, the
//! 1024² scene to 16 frames), `tombo_adjoint_1024` (one `Aᵀ·y`) and
//! `tombo_shift_add_1024` (the shift-and-add start image). One CG iteration
//! costs one `A·x` and one `Aᵀ·y` plus the regulariser and vector updates,
//! so `cg_1024 − 31·(apply + adjoint)` is what the solver adds around the
//! operator. Registration has its own bench (`register16_256`,
//! benches/registration.rs).

use aperture::superres::{
    estimate_noise, shift_and_add, simulate, Combine, Lambda, LeastSquares, LinearOperator,
    TomboDesign,
};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use std::hint::black_box;
use std::time::Duration;

#[path = "bench_scene.rs"]
mod bench_scene;
use bench_scene::scene;

fn superres(c: &mut Criterion) {
    let mut g = c.benchmark_group("superres");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(6));
    let design = TomboDesign::acceptance((256, 256), 1);
    let capture = simulate(&design, &scene(1024)).expect("capture");
    let mut op = capture.operator().expect("operator");
    let ls = LeastSquares {
        max_iterations: 30,
        tolerance: 0.0,
        ..LeastSquares::tikhonov(Lambda::Fixed(1e-3))
    };
    g.bench_function("cg_1024", |b| {
        b.iter(|| {
            let (x, report) = ls.solve(&mut op, &capture.frames).expect("solve");
            assert_eq!(report.iterations, 30);
            black_box(x)
        })
    });
    // `estimate_noise` on the same 16 frames of 256² (cross-frame residual
    // MAD; its accuracy is tested in crates/aperture/tests/superres.rs).
    g.bench_function("estimate_noise_16x256", |b| {
        b.iter(|| black_box(estimate_noise(&capture.frames).expect("estimate")))
    });
    stages(&mut g, &mut op, &capture);
    g.finish();
}

/// The operator's two products and the shift-and-add start, alone.
fn stages(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    op: &mut aperture::superres::MultiFrameOperator,
    capture: &aperture::superres::Capture,
) {
    let x = vec![0.5; op.domain_len()];
    let mut y = vec![0.0; op.range_len()];
    g.bench_function("tombo_apply_1024", |b| {
        b.iter(|| {
            op.apply(black_box(&x), &mut y);
            black_box(y[0])
        })
    });
    let y_frames = op.stack(&capture.frames).expect("stack");
    let mut xt = vec![0.0; op.domain_len()];
    g.bench_function("tombo_adjoint_1024", |b| {
        b.iter(|| {
            op.adjoint(black_box(&y_frames), &mut xt);
            black_box(xt[0])
        })
    });
    g.bench_function("tombo_shift_add_1024", |b| {
        b.iter(|| {
            black_box(
                shift_and_add(
                    &capture.frames,
                    &capture.shifts,
                    capture.scale,
                    Combine::Mean,
                )
                .expect("shift and add"),
            )
        })
    });
}

criterion_group!(benches, superres);
criterion_main!(benches);
