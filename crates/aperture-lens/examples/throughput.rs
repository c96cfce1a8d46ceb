//! Traces 1 M rays (a 1128² uniform grid cut to the circle) through the
//! Cooke triplet at 14°, ten times, and prints the wall-clock rate. Run it
//! under `/usr/bin/time` to see the CPU time as well: on a loaded machine
//! rays per CPU-second is the fairer figure.
//!
//! `cargo run --release -p aperture-lens --example throughput`

use aperture_lens::glass::Material;
use aperture_lens::launch::Launcher;
use aperture_lens::paraxial::first_order;
use aperture_lens::prescription::{Lens, LensSpec, Object, SurfaceSpec};
use aperture_lens::sampling::Sampling;
use aperture_lens::spot::{trace_points, trace_points_into};
use aperture_lens::trace::Tracer;

fn main() {
    let s = |r: f64, t: f64, m: &str, stop: bool| SurfaceSpec {
        radius_mm: r,
        conic: 0.0,
        thickness_mm: Some(t),
        material: Material::named(m, 1).expect("a glass of the table"),
        stop,
        semi_diameter_mm: None,
    };
    let lens = Lens::new(&LensSpec {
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
    .expect("the Cooke triplet is valid");
    let fo = first_order(&lens, 550.0).expect("first order");
    let tracer = Tracer::new(&lens, 550.0);
    let launcher = Launcher::aimed(&lens, &fo, &tracer, 14.0).expect("aimed");
    let pupil = Sampling::Uniform(1128).points();
    let mut out = trace_points(&tracer, &launcher, &pupil);
    let t0 = std::time::Instant::now();
    let mut valid = 0;
    for _ in 0..10 {
        trace_points_into(&tracer, &launcher, &pupil, &mut out);
        valid += out.iter().filter(|r| r.status.is_valid()).count();
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{} rays x 10 in {dt:.3} s: {:.2} M rays/s wall clock ({valid} valid)",
        pupil.len(),
        10.0 * pupil.len() as f64 / dt / 1e6
    );
}
