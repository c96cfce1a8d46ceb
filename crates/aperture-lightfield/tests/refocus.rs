//! Refocusing: the adjoint on one plane, exact for a plane at the chosen
//! range, and the focal stack peaks in sharpness at the true range.

mod common;
use aperture_lightfield::operator::{LightFieldOperator, PlaneOptics};
use aperture_lightfield::{all_in_focus, focal_stack, refocus};
use common::*;
use ndarray::Array2;

/// A periodic band-limited plane (integer cycles across the grid, below
/// half Nyquist): Fourier shifts are exact on it.
fn periodic(dim: (usize, usize)) -> Array2<f64> {
    let (h, w) = (dim.0 as f64, dim.1 as f64);
    Array2::from_shape_fn(dim, |(i, j)| {
        let (y, x) = (i as f64 / h, j as f64 / w);
        0.5 + 0.2 * (std::f64::consts::TAU * (3.0 * x + 5.0 * y)).cos()
            + 0.15 * (std::f64::consts::TAU * (11.0 * x - 7.0 * y) + 0.4).sin()
    })
}

#[test]
fn refocus_at_the_plane_range_returns_the_plane() {
    let a = array();
    let dim = (64, 64);
    let plane = periodic(dim);
    let z0 = 2.7;
    let op =
        LightFieldOperator::new(dim, a.shift_table(&[z0]).unwrap(), &[PlaneOptics::None]).unwrap();
    let views = op.forward(std::slice::from_ref(&plane)).unwrap();
    let back = refocus(&a, &views, z0).unwrap();
    let err = (&back - &plane).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(err < 1e-10, "{err}");
    // the refocused image is the adjoint over K
    let adj = &op.adjoint(&views).unwrap()[0] / 16.0;
    assert!((&adj - &back).iter().all(|v| v.abs() < 1e-12));
    // at another range the views do not line up: the image differs
    let off = refocus(&a, &views, 4.0).unwrap();
    assert!((&off - &plane).iter().fold(0.0f64, |m, v| m.max(v.abs())) > 0.05);
}

#[test]
fn focal_stack_is_sharpest_at_the_true_range() {
    let scene = aperture_io::images::embedded_camera().unwrap();
    let z = Array2::from_elem(scene.dim(), 3.0);
    let (frames, _) = capture(&scene, &z, 4);
    let depths: Vec<f64> = (0..15).map(|i| 2.0 + 0.15 * i as f64).collect();
    let stack = focal_stack(&array(), &frames, &depths).unwrap();
    let aif = all_in_focus(&stack, 3, 0.3).unwrap();
    let mut d: Vec<f64> = aif
        .depth_m
        .iter()
        .copied()
        .filter(|z| z.is_finite())
        .collect();
    d.sort_by(f64::total_cmp);
    let med = d[d.len() / 2];
    println!(
        "depth from focus: median {med:.3} m over {} pixels",
        d.len()
    );
    assert!((med - 3.0).abs() < 0.15, "{med}");
    // bad input: frames of different sizes, a range of 0
    let mut bad = frames.clone();
    bad[3] = Array2::zeros((10, 10));
    let e = focal_stack(&array(), &bad, &depths)
        .unwrap_err()
        .to_string();
    assert!(e.contains("views[3]"), "{e}");
    assert!(focal_stack(&array(), &frames, &[0.0])
        .unwrap_err()
        .to_string()
        .contains("depths_m[0]"));
}
