//! Shared fixtures of the acceptance tests: the 256² × 28-band cubes of the
//! numpy/scikit-image reference (450–650 nm) and their measurements.
#![allow(dead_code)]

use aperture_cassi::mask::bernoulli;
use aperture_cassi::operator::{Architecture, CassiOperator};
use aperture_cassi::synthetic::{
    centre_crop, colorchecker_chart, reference_bands_nm, scene_from_srgb,
};
use aperture_cassi::{Cube, Planes};
use ndarray::Array3;

pub const N: usize = 256;
pub const L: usize = 28;

pub fn bands() -> Vec<f64> {
    reference_bands_nm(450.0, 650.0, L)
}

pub fn chart() -> Cube {
    colorchecker_chart(N, N, &bands()).unwrap()
}

/// The astronaut test image (public domain, NASA; as shipped with
/// scikit-image, see data/images/LICENSES.md), sRGB in [0, 1].
pub fn astronaut_srgb() -> Array3<f64> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/images/astronaut.png"
    );
    let img = image::open(path).unwrap().to_rgb8();
    let (w, h) = img.dimensions();
    Array3::from_shape_fn((h as usize, w as usize, 3), |(i, j, c)| {
        img.get_pixel(j as u32, i as u32)[c] as f64 / 255.0
    })
}

pub fn astronaut() -> Cube {
    let rgb = astronaut_srgb();
    let crop = centre_crop(rgb.view(), N, N).unwrap();
    scene_from_srgb(crop.view(), &bands()).unwrap()
}

pub fn sd_operator(d: usize, fill: f64, seed: u64) -> CassiOperator {
    let t = bernoulli(N, N, fill, seed).unwrap();
    CassiOperator::new(Architecture::SingleDisperser, d, vec![t], N, N, L).unwrap()
}

pub fn measure(op: &CassiOperator, cube: &Cube) -> (Planes, Planes) {
    let x = cube.to_planes();
    let y = op.forward(&x).unwrap();
    (x, y)
}
