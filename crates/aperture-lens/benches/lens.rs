//! Real-ray throughput: 1 M rays (a uniform 1128 × 1128 grid cut to the
//! unit circle, 999,329 rays) through the Cooke triplet at 550 nm, 14° off
//! axis, traced in parallel to the image plane. Setup (indices, aiming, the
//! pupil grid) is not timed; the trace and the collection of results are
//! (`_into`: into a reused buffer, without the 80 MB allocation).

use aperture_lens::glass::Material;
use aperture_lens::launch::Launcher;
use aperture_lens::paraxial::first_order;
use aperture_lens::prescription::{Lens, LensSpec, Object, SurfaceSpec};
use aperture_lens::sampling::Sampling;
use aperture_lens::spot::{trace_points, trace_points_into};
use aperture_lens::trace::Tracer;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

fn cooke() -> Lens {
    let s = |r: f64, t: f64, m: &str, stop: bool| SurfaceSpec {
        radius_mm: r,
        conic: 0.0,
        thickness_mm: Some(t),
        material: Material::named(m, 1).unwrap(),
        stop,
        semi_diameter_mm: None,
    };
    Lens::new(&LensSpec {
        surfaces: vec![
            s(22.01359, 3.25896, "SK16-HIKARI", false),
            s(-435.76044, 6.00755, "air", false),
            s(-22.21328, 0.99997, "F2", false),
            s(20.29192, 4.75041, "air", true),
            s(79.68360, 2.95208, "SK16-HIKARI", false),
            s(-18.39533, 42.20778, "air", false),
        ],
        entrance_pupil_diameter_mm: 10.0,
        field_angles_deg: vec![14.0],
        wavelengths_nm: vec![550.0],
        primary_wavelength_nm: 550.0,
        object: Object::Infinite,
        aim: Default::default(),
    })
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let lens = cooke();
    let fo = first_order(&lens, 550.0).unwrap();
    let tracer = Tracer::new(&lens, 550.0);
    let launcher = Launcher::aimed(&lens, &fo, &tracer, 14.0).unwrap();
    let pupil = Sampling::Uniform(1128).points();
    let mut g = c.benchmark_group("lens");
    g.throughput(Throughput::Elements(pupil.len() as u64));
    g.sample_size(10);
    g.bench_function("cooke_1M_rays", |b| {
        b.iter(|| black_box(trace_points(&tracer, &launcher, black_box(&pupil))).len())
    });
    let mut out = trace_points(&tracer, &launcher, &pupil);
    g.bench_function("cooke_1M_rays_into", |b| {
        b.iter(|| trace_points_into(&tracer, &launcher, black_box(&pupil), black_box(&mut out)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
