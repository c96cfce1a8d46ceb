//! The prescriptions of the acceptance tests.
#![allow(dead_code)]

use aperture_lens::glass::Material;
use aperture_lens::prescription::{Lens, LensSpec, Object, SurfaceSpec};

pub fn surface(r: f64, t: Option<f64>, glass: &str, stop: bool) -> SurfaceSpec {
    SurfaceSpec {
        radius_mm: r,
        conic: 0.0,
        thickness_mm: t,
        material: Material::named(glass, 1).unwrap(),
        stop,
        semi_diameter_mm: None,
    }
}

/// The Cooke triplet (EPD 10, fields 0/14/20°, 480/550/650 nm).
pub fn cooke_spec() -> LensSpec {
    LensSpec {
        surfaces: vec![
            surface(22.01359, Some(3.25896), "SK16-HIKARI", false),
            surface(-435.76044, Some(6.00755), "air", false),
            surface(-22.21328, Some(0.99997), "F2", false),
            surface(20.29192, Some(4.75041), "air", true),
            surface(79.68360, Some(2.95208), "SK16-HIKARI", false),
            surface(-18.39533, Some(42.20778), "air", false),
        ],
        entrance_pupil_diameter_mm: 10.0,
        field_angles_deg: vec![0.0, 14.0, 20.0],
        wavelengths_nm: vec![480.0, 550.0, 650.0],
        primary_wavelength_nm: 550.0,
        object: Object::Infinite,
        aim: Default::default(),
    }
}

pub fn cooke() -> Lens {
    Lens::new(&cooke_spec()).unwrap()
}

/// The LAC9-HOYA singlet (EPD 25, stop on the rear surface).
pub fn singlet_spec(wavelength_nm: f64) -> LensSpec {
    LensSpec {
        surfaces: vec![
            surface(63.73364157, Some(10.0), "LAC9-HOYA", false),
            surface(653.29392320, Some(92.7383463), "air", true),
        ],
        entrance_pupil_diameter_mm: 25.0,
        field_angles_deg: vec![0.0],
        wavelengths_nm: vec![wavelength_nm],
        primary_wavelength_nm: wavelength_nm,
        object: Object::Infinite,
        aim: Default::default(),
    }
}

pub fn singlet(wavelength_nm: f64) -> Lens {
    Lens::new(&singlet_spec(wavelength_nm)).unwrap()
}
