//! Acceptance numbers of independent tracers (optiland 0.6.3, rayoptics
//! 0.9.10) for the Cooke triplet and a LAC9 singlet, plus closed forms.

mod common;

use aperture_lens::paraxial::first_order;
use aperture_lens::sampling::Sampling;
use aperture_lens::seidel::{seidel, wavefront_coefficients};
use aperture_lens::spot::Bundle;
use aperture_lens::trace::Tracer;

#[test]
fn cooke_first_order() {
    let lens = common::cooke();
    let fo = first_order(&lens, 550.0).unwrap();
    assert!((fo.efl_mm - 49.99978).abs() < 1e-3, "{}", fo.efl_mm);
    assert!((fo.f_number - 5.0000).abs() < 5e-5, "{}", fo.f_number);
    // with the object at infinity the working f-number is EFL/EPD exactly
    assert!((fo.f_number - fo.efl_mm / 10.0).abs() < 1e-12);
    // the image plane of the prescription lies 0.207 mm behind the paraxial
    // focus (the designer's compromise focus)
    assert!((fo.image_distance_mm - fo.bfl_mm).abs() < 1e-12);
}

#[test]
fn cooke_seidel_sums() {
    let lens = common::cooke();
    let fo = first_order(&lens, 550.0).unwrap();
    let s = seidel(&lens, &fo).total;
    let want = [0.00696, -0.00123, -0.00891, 0.02572, -0.00186];
    let got = [s.s1, s.s2, s.s3, s.s4, s.s5];
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() < 2e-5, "S{}: {g} vs {w}", k + 1);
    }
    let w = wavefront_coefficients(&s, 550.0);
    assert!((w.w040 - s.s1 / (8.0 * 550e-6)).abs() < 1e-12);
    assert!((w.w220 - (s.s3 + s.s4) / (4.0 * 550e-6)).abs() < 1e-12);
}

#[test]
fn cooke_hexapolar_rms_spots_on_axis() {
    let lens = common::cooke();
    for (lam, want) in [(480.0, 3.791), (550.0, 4.294), (650.0, 6.196)] {
        let b = Bundle::trace(&lens, 0.0, lam, Sampling::Hexapolar(6)).unwrap();
        let s = b.spot();
        assert_eq!(s.rays, 127);
        assert!(
            (s.rms_chief_um / want - 1.0).abs() < 0.01,
            "{lam}: {} vs {want}",
            s.rms_chief_um
        );
    }
}

#[test]
fn off_axis_chief_ray_is_aimed_at_the_stop_centre() {
    let lens = common::cooke();
    let fo = first_order(&lens, 550.0).unwrap();
    let tracer = Tracer::new(&lens, 550.0);
    let l = aperture_lens::launch::Launcher::aimed(&lens, &fo, &tracer, 20.0).unwrap();
    let mut r = l.ray(0.0, 0.0);
    assert!(tracer.trace_to(&mut r, lens.stop).is_valid());
    assert!(r.p[1].abs() < 1e-9, "{}", r.p[1]);
    // the paraxial pupil centre misses the stop centre off axis (pupil aberration)
    let p = aperture_lens::launch::Launcher::paraxial(&lens, &fo, 20.0);
    let mut q = p.ray(0.0, 0.0);
    tracer.trace_to(&mut q, lens.stop);
    assert!(q.p[1].abs() > 1e-3, "{}", q.p[1]);
    // image height of the chief ray against f·tan θ: distortion is small
    let b = Bundle::trace(&lens, 20.0, 550.0, Sampling::Hexapolar(2)).unwrap();
    let ideal = fo.efl_mm * 20f64.to_radians().tan();
    assert!((b.chief.p[1] / ideal - 1.0).abs() < 0.01);
}

/// Thick lens: 1/f = (n−1)(1/R1 − 1/R2 + (n−1)t/(n R1 R2)).
#[test]
fn singlet_efl_matches_the_thick_lens_formula() {
    let lam = 587.5618;
    let lens = common::singlet(lam);
    let fo = first_order(&lens, lam).unwrap();
    let n = lens.indices(lam).0[1];
    let (r1, r2, t) = (63.73364157, 653.29392320, 10.0);
    let f = 1.0 / ((n - 1.0) * (1.0 / r1 - 1.0 / r2 + (n - 1.0) * t / (n * r1 * r2)));
    assert!((fo.efl_mm - f).abs() < 1e-9, "{} vs {f}", fo.efl_mm);
    assert!((fo.efl_mm - 101.50183).abs() < 1e-4, "{}", fo.efl_mm);
}

fn singlet_best_rms(rays: usize) -> f64 {
    let lam = 587.5618;
    let lens = common::singlet(lam);
    let efl = first_order(&lens, lam).unwrap().efl_mm;
    let f8 = lens.with_entrance_pupil(efl / 8.0);
    Bundle::trace(&f8, 0.0, lam, Sampling::Uniform(rays))
        .unwrap()
        .spot()
        .rms_best_um
}

#[test]
fn singlet_best_focus_rms_at_f8() {
    let r128 = singlet_best_rms(128);
    assert!((r128 - 2.8947).abs() < 1e-4, "{r128}");
    // converges to about 2.90 as the grid is refined
    let r512 = singlet_best_rms(512);
    assert!((r512 - 2.90).abs() < 0.01, "{r512}");
    assert!((r512 - 2.90).abs() < (r128 - 2.90).abs());
}

#[test]
fn the_closed_form_best_focus_minimises_the_through_focus_rms() {
    let lens = common::cooke();
    let b = Bundle::trace(&lens, 14.0, 650.0, Sampling::Uniform(48)).unwrap();
    let s = b.spot();
    let dz = s.best_focus_shift_mm;
    let tf = b.through_focus_rms_um(&[dz - 1e-3, dz, dz + 1e-3, 0.0]);
    assert!((tf[1] - s.rms_best_um).abs() < 1e-9);
    assert!(tf[0] > tf[1] && tf[2] > tf[1]);
    assert!((tf[3] - s.rms_um).abs() < 1e-9);
}

/// optiland 0.6.3 (tests/fixtures/optiland_cooke_spots.py, its output in
/// optiland_cooke_spots.txt) launches the chief ray through the paraxial
/// pupil centre: with `aim = paraxial` the hexapolar RMS about the chief
/// ray of the primary wavelength matches it at every field, and the
/// default stop aiming differs off axis by the pupil aberration (13.31 µm
/// against 12.12 µm at 20°).
#[test]
fn paraxial_aiming_matches_optiland_off_axis() {
    use aperture_lens::prescription::Aim;
    let text = include_str!("fixtures/optiland_cooke_spots.txt");
    let table: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    let stop = common::cooke();
    let mut paraxial = stop.clone();
    paraxial.aim = Aim::Paraxial;
    for (k, field) in [0.0, 14.0, 20.0].into_iter().enumerate() {
        let theirs = table[k][1];
        let ours = Bundle::trace(&paraxial, field, 550.0, Sampling::Hexapolar(6))
            .unwrap()
            .spot();
        assert_eq!(ours.rays, 127);
        assert!(
            (ours.rms_chief_um / theirs - 1.0).abs() < 1e-6,
            "{field}°: {} vs optiland {theirs}",
            ours.rms_chief_um
        );
    }
    let aimed = Bundle::trace(&stop, 20.0, 550.0, Sampling::Hexapolar(6))
        .unwrap()
        .spot();
    assert!(
        (aimed.rms_chief_um - 13.31).abs() < 0.01,
        "{}",
        aimed.rms_chief_um
    );
}
