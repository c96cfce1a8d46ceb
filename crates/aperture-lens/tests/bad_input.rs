//! Bad prescriptions: clear errors or counted warnings, never a NaN.

mod common;

use aperture_lens::glass::Material;
use aperture_lens::paraxial::{aperture_warnings, first_order};
use aperture_lens::prescription::Lens;
use aperture_lens::sampling::Sampling;
use aperture_lens::spot::Bundle;
use aperture_lens::{LensError, LensWarning};

#[test]
fn no_stop_and_two_stops_are_errors() {
    let mut spec = common::cooke_spec();
    spec.surfaces[3].stop = false;
    assert_eq!(
        Lens::new(&spec).unwrap_err(),
        LensError::StopCount {
            found: 0,
            surfaces: vec![]
        }
    );
    spec.surfaces[3].stop = true;
    spec.surfaces[0].stop = true;
    let e = Lens::new(&spec).unwrap_err();
    assert_eq!(
        e,
        LensError::StopCount {
            found: 2,
            surfaces: vec![1, 4]
        }
    );
    assert!(e.to_string().contains("exactly one"));
}

#[test]
fn negative_thickness_into_glass_is_an_error_in_air_it_is_not() {
    let mut spec = common::cooke_spec();
    spec.surfaces[2].thickness_mm = Some(-1.0);
    let e = Lens::new(&spec).unwrap_err();
    assert!(
        matches!(e, LensError::NegativeThicknessInGlass { surface: 3, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("F2"));
    let mut spec = common::cooke_spec();
    spec.surfaces[5].thickness_mm = Some(-1.0);
    assert!(Lens::new(&spec).is_ok());
}

#[test]
fn non_finite_and_zero_values_are_errors() {
    let mut spec = common::cooke_spec();
    spec.surfaces[1].radius_mm = 0.0;
    assert!(Lens::new(&spec)
        .unwrap_err()
        .to_string()
        .contains("surface 2: radius_mm"));
    let mut spec = common::cooke_spec();
    spec.surfaces[1].material = Material::Index(f64::NAN);
    assert!(Lens::new(&spec).is_err());
    let mut spec = common::cooke_spec();
    spec.entrance_pupil_diameter_mm = -1.0;
    assert!(Lens::new(&spec)
        .unwrap_err()
        .to_string()
        .contains("entrance_pupil_diameter_mm"));
    let mut spec = common::cooke_spec();
    spec.surfaces[2].thickness_mm = None;
    assert!(Lens::new(&spec)
        .unwrap_err()
        .to_string()
        .contains("only the last surface"));
}

#[test]
fn an_omitted_last_thickness_is_the_paraxial_image() {
    let mut spec = common::cooke_spec();
    spec.surfaces[5].thickness_mm = None;
    let lens = Lens::new(&spec).unwrap();
    let fo = first_order(&lens, 550.0).unwrap();
    assert!(lens.image_solved);
    assert!((lens.surfaces[5].thickness_mm - fo.bfl_mm).abs() < 1e-12);
    assert!((lens.surfaces[5].thickness_mm - 42.41486).abs() < 1e-4);
}

#[test]
fn rays_that_miss_a_surface_are_counted_and_named() {
    // a 10 mm radius front surface under a 25 mm pupil: the rim rays miss it
    let mut spec = common::singlet_spec(587.5618);
    spec.surfaces[0].radius_mm = 10.0;
    spec.surfaces[1].thickness_mm = None;
    let lens = Lens::new(&spec).unwrap();
    let fo = first_order(&lens, 587.5618).unwrap();
    let w = aperture_warnings(&lens, &fo);
    assert!(
        matches!(w[0], LensWarning::ApertureExceeded { surface: 1, .. }),
        "{w:?}"
    );
    let b = Bundle::trace(&lens, 0.0, 587.5618, Sampling::Uniform(33)).unwrap();
    assert!(b.counts.missed > 0);
    assert_eq!(b.counts.first_surface, 1);
    assert_eq!(
        b.counts.valid + b.counts.missed + b.counts.tir + b.counts.clipped,
        b.counts.traced
    );
    let msg = b.warning().unwrap().to_string();
    assert!(
        msg.contains("missed a surface") && msg.contains("surface 1"),
        "{msg}"
    );
    let s = b.spot();
    for v in [
        s.rms_um,
        s.geo_um,
        s.rms_chief_um,
        s.rms_best_um,
        s.best_focus_shift_mm,
    ] {
        assert!(v.is_finite());
    }
}

#[test]
fn total_internal_reflection_is_counted() {
    // flat entry into n = 1.9, exit through a sphere: sin I = y/R > 1/1.9 for y > 4.2 mm
    let mut spec = common::singlet_spec(550.0);
    spec.surfaces[0].radius_mm = f64::INFINITY;
    spec.surfaces[0].material = Material::Index(1.9);
    spec.surfaces[1].radius_mm = 8.0;
    spec.entrance_pupil_diameter_mm = 12.0;
    spec.surfaces[1].thickness_mm = Some(10.0);
    let lens = Lens::new(&spec).unwrap();
    let b = Bundle::trace(&lens, 0.0, 550.0, Sampling::Uniform(41)).unwrap();
    assert!(b.counts.tir > 0 && b.counts.missed == 0, "{:?}", b.counts);
    assert_eq!(b.counts.first_surface, 2);
    assert!(b
        .warning()
        .unwrap()
        .to_string()
        .contains("totally internally reflected"));
    // the TIR boundary: the rays kept are those with y < R/n
    let r_max = b
        .rays
        .iter()
        .filter(|r| r.status.is_valid())
        .map(|r| r.pupil[0].hypot(r.pupil[1]) * 6.0)
        .fold(0.0, f64::max);
    assert!(r_max <= 8.0 / 1.9 + 1e-9, "{r_max}");
}

#[test]
fn a_semi_diameter_clips_and_a_lens_that_loses_every_ray_is_an_error() {
    let mut spec = common::singlet_spec(587.5618);
    spec.surfaces[0].semi_diameter_mm = Some(10.0);
    let lens = Lens::new(&spec).unwrap();
    let b = Bundle::trace(&lens, 0.0, 587.5618, Sampling::Uniform(33)).unwrap();
    assert!(b.counts.clipped > 0 && b.counts.first_surface == 1);
    let fo = first_order(&lens, 587.5618).unwrap();
    // every ray but the axial one is clipped: a bundle without it has none left
    let rim: Vec<[f64; 2]> = Sampling::Hexapolar(3).points()[1..].to_vec();
    assert_eq!(rim.len(), 36);
    let mut spec = common::singlet_spec(587.5618);
    spec.surfaces[0].semi_diameter_mm = Some(1e-3);
    let lens = Lens::new(&spec).unwrap();
    let e = Bundle::trace_with(&lens, &fo, 0.0, 587.5618, &rim).unwrap_err();
    assert!(
        matches!(e, LensError::NoValidRays { clipped: 36, .. }),
        "{e}"
    );
}

#[test]
fn a_lost_chief_ray_names_its_fate_and_surface() {
    // a 0.5 mm radius on surface 5 of the Cooke triplet: the 14° chief ray
    // misses that sphere (its aperture is smaller than the beam)
    let mut spec = common::cooke_spec();
    spec.surfaces[4].radius_mm = 0.5;
    let lens = Lens::new(&spec).unwrap();
    let e = Bundle::trace(&lens, 14.0, 480.0, Sampling::Uniform(9)).unwrap_err();
    assert_eq!(
        e,
        LensError::ChiefRayLost {
            field_deg: 14.0,
            wavelength_nm: 480.0,
            how: "missed",
            surface: 5,
            image: 7
        }
    );
    assert!(e.to_string().contains("missed surface 5"), "{e}");
}

#[test]
fn an_image_plane_at_the_exit_pupil_is_an_error_naming_the_last_thickness() {
    // the singlet's stop is its rear surface, so with a last thickness of 0
    // the image plane holds the exit pupil: the reference sphere has radius 0
    let mut spec = common::singlet_spec(587.5618);
    let last = spec.surfaces.len() - 1;
    spec.surfaces[last].thickness_mm = Some(0.0);
    let lens = Lens::new(&spec).unwrap();
    let fo = first_order(&lens, 587.5618).unwrap();
    let e = aperture_lens::opd::opd_map(&lens, &fo, 0.0, 587.5618, 32, 0.0).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, LensError::Paraxial { .. }), "{text}");
    assert!(
        text.contains("exit pupil") && text.contains("thickness_mm"),
        "{text}"
    );
}
