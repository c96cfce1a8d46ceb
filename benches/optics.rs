//! Benchmarks of the issue-2 workloads, defined as in ../shared/bench/README.md
//! so that `bench/compare.sh` can set them beside prysm, POPPY, HCIPy and numpy.
//! Setup (plans, grids) is not timed; pupil evaluation, propagation,
//! normalisation (and MTF for W2/W3) are.

use aperture::fft::Precision;
use aperture::propagation::fft2::{
    fft_rows, fill_transposed_modulated, map_rows, pack_row_pairs, transpose_into,
    transpose_map_mirror, transpose_unpack_pairs,
};
use aperture::propagation::FocusPlan;
use aperture::psf::PsfEngine;
use aperture::pupil::sampling::{max_phase_step_waves, padded_size};
use aperture::pupil::{Aperture, PhaseTerm, Pupil};
use aperture::through_focus::plane_psf_mtf;
use criterion::{criterion_group, criterion_main, Criterion};
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::hint::black_box;
use std::time::Duration;

#[path = "w2_workload.rs"]
mod w2_workload;
use w2_workload::{Floor, Stack, FNUM, LAMBDA};

/// W1: clear circular pupil, 512 across, Q = 2, unit-sum PSF (real-input
/// path); `_f32` runs the same with single-precision FFTs.
fn w1(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    let n = 512;
    let pupil = Pupil::circle();
    let plan32 = FocusPlan::with_precision(n, padded_size(n, 2.0), Precision::F32).unwrap();
    let mut work32 = plan32.workspace();
    let mut out32 = vec![0.0; plan32.m() * plan32.m()];
    g.bench_function("w1_psf512_f32", |b| {
        b.iter(|| {
            let sampled = pupil.sample(n, 0.01);
            let engine = PsfEngine::with_plan(&sampled, plan32.clone(), 2.0, LAMBDA, FNUM);
            black_box(
                engine
                    .psf_into(1.0, 0.0, &mut work32, &mut out32, true)
                    .unwrap(),
            );
        })
    });
    let plan = FocusPlan::new(n, padded_size(n, 2.0)).unwrap();
    let m = plan.m();
    let mut work = plan.workspace();
    let mut out = vec![0.0; m * m];
    g.bench_function("w1_psf512", |b| {
        b.iter(|| {
            let sampled = pupil.sample(n, 0.01);
            let engine = PsfEngine::with_plan(&sampled, plan.clone(), 2.0, LAMBDA, FNUM);
            black_box(
                engine
                    .psf_into(1.0, 0.0, &mut work, &mut out, true)
                    .unwrap(),
            );
        })
    });
    // the general complex path, as any pupil with phase takes (tiny tilt forces it)
    let general = Pupil::circle().with(PhaseTerm::Tilt {
        x_waves: 1e-12,
        y_waves: 0.0,
    });
    g.bench_function("w1_psf512_general", |b| {
        b.iter(|| {
            let sampled = general.sample(n, 0.01);
            let engine = PsfEngine::with_plan(&sampled, plan.clone(), 2.0, LAMBDA, FNUM);
            black_box(
                engine
                    .psf_into(1.0, 0.0, &mut work, &mut out, true)
                    .unwrap(),
            );
        })
    });
}

/// W2/W3 (`w2_workload::Stack`): 41 planes, PSF + 2D MTF per plane.
fn stack(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    pupil: Pupil,
    precision: Precision,
) {
    let mut stack = Stack::new(pupil, precision);
    g.bench_function(name, |b| b.iter(|| stack.run()));
}

/// The row FFTs W2 needs, alone (`w2_workload::Floor`).
fn w2_floor(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    let floor = Floor::default();
    g.bench_function("w2_fft_floor", |b| b.iter(|| floor.run()));
}

/// One W2 plane (W20 = 1 wave, f64, one core), stage by stage through the
/// unfused building blocks (`w2_stage_*`), beside the whole plane unfused
/// and fused: where the time of `w2_through_focus_41x256` goes.
fn w2_stages(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    let (n, w20) = (256usize, 1.0);
    let m = padded_size(n, 2.0);
    let (h, o) = (m / 2 + 1, (m - n) / 2);
    let pupil = Pupil::circle();
    let sampled = pupil.sample(n, 0.01);
    let plan = FocusPlan::new(n, m).unwrap();
    let engine = PsfEngine::with_plan(&sampled, plan.clone(), 2.0, LAMBDA, FNUM);
    let fft = aperture::fft::plan(m, false);
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut base = vec![Complex64::default(); n * n];
    sampled.field_into(1.0, 0.0, &mut base);
    let e: Vec<Complex64> = sampled
        .coords
        .iter()
        .map(|c| Complex64::from_polar(1.0, two_pi * w20 * c * c))
        .collect();
    let mut field = vec![Complex64::default(); n * n];
    let mut cols = vec![Complex64::default(); n * m];
    let mut spec = vec![Complex64::default(); m * m];
    let mut psf = vec![0.0; m * m];
    let mut mtf = vec![0.0; m * m];
    g.bench_function("w2_stage_sample_and_engine", |b| {
        b.iter(|| {
            let s = pupil.sample(n, 0.01);
            black_box(PsfEngine::with_plan(&s, plan.clone(), 2.0, LAMBDA, FNUM).grid());
        })
    });
    g.bench_function("w2_stage_workspace", |b| {
        b.iter(|| black_box(plan.workspace().field.len()))
    });
    g.bench_function("w2_stage_phase_check", |b| {
        b.iter(|| black_box(max_phase_step_waves(&sampled, 1.0, w20)))
    });
    g.bench_function("w2_stage_field_and_sum", |b| {
        b.iter(|| {
            for i in 0..n {
                for j in 0..n {
                    field[i * n + j] = base[i * n + j] * (e[j] * e[i]);
                }
            }
            black_box(field.iter().sum::<Complex64>());
        })
    });
    g.bench_function("w2_stage_fill_columns", |b| {
        b.iter(|| fill_transposed_modulated(&field, n, &mut cols, m, o, false))
    });
    g.bench_function("w2_stage_fft_columns", |b| {
        b.iter(|| fft_rows(&mut cols, m, &fft, false))
    });
    g.bench_function("w2_stage_transpose_zero_fill", |b| {
        b.iter(|| transpose_into(&cols, n, m, &mut spec, m, o, false))
    });
    g.bench_function("w2_stage_fft_rows", |b| {
        b.iter(|| fft_rows(&mut spec, m, &fft, false))
    });
    g.bench_function("w2_stage_abs2", |b| {
        b.iter(|| map_rows(&spec, &mut psf, m, |c| 0.5 * c.norm_sqr(), false))
    });
    let mut packed = vec![Complex64::default(); (m / 2) * m];
    g.bench_function("w2_stage_mtf_pack", |b| {
        b.iter(|| pack_row_pairs(&psf, m, &mut packed, false))
    });
    g.bench_function("w2_stage_mtf_fft_rows", |b| {
        b.iter(|| fft_rows(&mut packed, m, &fft, false))
    });
    g.bench_function("w2_stage_mtf_unpack_transpose", |b| {
        b.iter(|| transpose_unpack_pairs(&packed, m, &mut spec[..h * m], m, 0, false))
    });
    g.bench_function("w2_stage_mtf_fft_columns", |b| {
        b.iter(|| fft_rows(&mut spec[..h * m], m, &fft, false))
    });
    g.bench_function("w2_stage_mtf_abs_transpose_mirror", |b| {
        b.iter(|| {
            transpose_map_mirror(
                &spec[..h * m],
                h,
                m,
                &mut mtf,
                |c| c.norm_sqr().sqrt(),
                false,
            )
        })
    });
    let mut work = plan.workspace();
    g.bench_function("w2_stage_plane_unfused", |b| {
        b.iter(|| {
            black_box(max_phase_step_waves(&sampled, 1.0, w20));
            for i in 0..n {
                for j in 0..n {
                    field[i * n + j] = base[i * n + j] * (e[j] * e[i]);
                }
            }
            black_box(field.iter().sum::<Complex64>());
            plan.intensity(&field, 0.5, &mut work, &mut psf, false);
            plan.mtf_real(&psf, &mut work, &mut mtf, false);
        })
    });
    g.bench_function("w2_stage_plane_fused", |b| {
        b.iter(|| {
            black_box(plane_psf_mtf(&engine, w20, &mut work, &mut psf, &mut mtf, false).unwrap())
        })
    });
}

/// The matrix Fourier transform's PSF (the path of polychromatic and
/// off-axis lens PSFs, the EDOF study's off-grid banks, CASSI and light-field
/// blurs) beside the FFT PSF of the same pupil: a 128-sample circle with a
/// 1-wave defocus onto 256² at Q = 2, where both give the same intensity;
/// `mft_psf_128_stretched` lays it out 1.06 × 1.21 wider (an off-axis field).
fn mft(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    use aperture::grid::{Grid, Plane};
    use aperture::psf::mono_psf_stretched;
    let n = 128;
    let sampled = Pupil::circle().sample(n, 0.01);
    let grid = Grid::centred(padded_size(n, 2.0), LAMBDA * FNUM / 2.0, Plane::Image);
    for (name, stretch) in [
        ("mft_psf_128", [1.0, 1.0]),
        ("mft_psf_128_stretched", [1.06, 1.21]),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    mono_psf_stretched(&sampled, 1.0, 1.0, LAMBDA, FNUM, &grid, stretch).unwrap(),
                )
            })
        });
    }
    let engine = PsfEngine::new(&sampled, 2.0, LAMBDA, FNUM).unwrap();
    g.bench_function("fft_psf_128", |b| {
        b.iter(|| black_box(engine.psf(1.0).unwrap()))
    });
}

/// W4: the bare 2D complex FFT (rows, transpose, rows), both cores.
fn w4(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    for m in [512usize, 1024, 2048] {
        let fft = FftPlanner::new().plan_fft_forward(m);
        let mut a: Vec<Complex64> = (0..m * m)
            .map(|k| Complex64::new((k % 7) as f64, (k % 3) as f64))
            .collect();
        let mut b = vec![Complex64::default(); m * m];
        g.bench_function(format!("w4_fft2_{m}"), |bch| {
            bch.iter(|| {
                fft_rows(&mut a, m, &fft, true);
                transpose_into(&a, m, m, &mut b, m, 0, true);
                fft_rows(&mut b, m, &fft, true);
                black_box(&b[0]);
            })
        });
    }
}

fn optics(c: &mut Criterion) {
    let mut g = c.benchmark_group("optics");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    w1(&mut g);
    stack(
        &mut g,
        "w2_through_focus_41x256",
        Pupil::circle(),
        Precision::F64,
    );
    stack(
        &mut g,
        "w2_through_focus_41x256_f32",
        Pupil::circle(),
        Precision::F32,
    );
    stack(
        &mut g,
        "w3_cubic_mtf_41x256",
        Pupil {
            aperture: Aperture::Square,
            phase: vec![PhaseTerm::Cubic {
                alpha_waves: 20.0,
                beta_waves: 0.0,
            }],
        },
        Precision::F64,
    );
    w2_floor(&mut g);
    w2_stages(&mut g);
    w4(&mut g);
    mft(&mut g);
    g.finish();
}

criterion_group!(benches, optics);
criterion_main!(benches);
