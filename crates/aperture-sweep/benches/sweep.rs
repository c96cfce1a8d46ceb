//! The sweep's own cost per point, on trivial points (`command =
//! "validate"`: edit the base table, write and re-parse the design, check
//! it, format the record line), against one PSF point of the clear f/2
//! lens (256² pupil, Q = 2) for scale.

use aperture_sweep::points::{all, base_table};
use aperture_sweep::run_point::run_point;
use aperture_sweep::store::line;
use aperture_sweep::SweepSpec;
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn spec(command: &str) -> SweepSpec {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let text = format!("base = \"clear_f2.toml\"\ncommand = \"{command}\"\n[[axis]]\nkey = \"optics.f_number\"\nrange = {{ start = 2.0, stop = 8.0, count = 100 }}\n[[axis]]\nkey = \"optics.wavelength_nm\"\nrange = {{ start = 450.0, stop = 650.0, count = 100 }}\n");
    SweepSpec::parse(&text, &examples, "bench.toml").expect("bench spec")
}

fn per_point(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(20);
    let s = spec("validate");
    let base = base_table(&s).unwrap();
    let pts = all(&s);
    let mut k = 0;
    g.bench_function("overhead_per_point", |b| {
        b.iter(|| {
            let p = &pts[k % pts.len()];
            k += 1;
            let r = run_point(&s, &base, p).unwrap();
            line(&s.hash, &r)
        })
    });
    let s = spec("psf");
    let base = base_table(&s).unwrap();
    let p = all(&s)[0].clone();
    g.bench_function("psf_point", |b| {
        b.iter(|| line(&s.hash, &run_point(&s, &base, &p).unwrap()))
    });
    g.bench_function("points_10k", |b| b.iter(|| all(&s).len()));
    g.finish();
}

criterion_group!(benches, per_point);
criterion_main!(benches);
